"""Malformed problem and terrain files fed to `footholds check` and `plan`: a clear message and exit
code 2, never a traceback, an internal error or a half-written output file (seeded, 1000 cases each)."""

import copy
import json
import random

from footholds.cli import main

GARBAGE = [
    None,
    True,
    False,
    0,
    -1,
    1e308,
    -1e308,
    1e-320,
    float("nan"),
    float("inf"),
    "",
    "LF",
    "x" * 300,
    [],
    [1],
    [1, 2],
    [1, 2, 3, 4],
    [[1, 2, 3]] * 3,
    {},
    {"a": 1},
    [None, None, None],
    ["1", "2", "3"],
    10**30,
    [1e9, 0, 0],
    [0, 0, 0],
]


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, prefix + (i,))


def _mutate(data, rng: random.Random):
    data = copy.deepcopy(data)
    for _ in range(rng.choice([1, 1, 2, 3])):
        paths = [p for p in _paths(data) if p]
        if not paths:
            break
        path = rng.choice(paths)
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        action = rng.random()
        if action < 0.2 and isinstance(parent, dict):
            del parent[path[-1]]
        elif action < 0.3 and isinstance(parent, dict):
            parent["unknown_" + str(rng.randrange(100))] = rng.choice(GARBAGE)
        else:
            parent[path[-1]] = copy.deepcopy(rng.choice(GARBAGE))
    return data


def test_a_thousand_malformed_problem_files_end_with_a_message_and_exit_2(tmp_path, capsys, crawl_dict):
    rng = random.Random(2026)
    source, output = tmp_path / "problem.json", tmp_path / "out.json"
    codes = {0: 0, 2: 0}
    for case in range(1000):
        data = _mutate(crawl_dict, rng)
        text = json.dumps([data, data] if case % 10 == 0 else data, allow_nan=True)
        if case % 37 == 0:  # truncated files
            text = text[: rng.randrange(1, len(text))]
        source.write_text(text)
        if output.exists():
            output.unlink()
        code = main(["check", str(source), "-o", str(output), "--no-verify"])
        _out, err = capsys.readouterr()
        assert code in (0, 2), f"case {case}: exit {code}: {err}"
        assert "Traceback" not in err and "internal error" not in err, f"case {case}: {err}"
        if code == 2:
            assert err.startswith("footholds: error: ") and not output.exists(), f"case {case}: {err}"
        else:
            assert output.exists()
        codes[code] += 1
    assert codes[2] > 800  # nearly every mutation breaks the problem, and each is caught


def test_malformed_terrain_files_end_with_a_message_and_exit_2(tmp_path, capsys):
    import numpy as np

    np.save(tmp_path / "map.npy", np.zeros((60, 200)))
    crawl_dict = [
        {"scenario": "stairs", "params": {"step_height_m": 0.08, "tread_m": 0.3}},
        {"heightmap": "map.npy", "resolution_m": 0.02, "origin_xy_m": [-1.0, -0.6]},
    ]
    rng = random.Random(7)
    source, output = tmp_path / "terrain.json", tmp_path / "plan.json"
    caught = 0
    for case in range(1000):
        data = _mutate(crawl_dict[case % 2], rng)
        source.write_text(json.dumps(data, allow_nan=True))
        if output.exists():
            output.unlink()
        code = main(["plan", "--terrain", str(source), "-o", str(output), "--no-verify"])
        _, err = capsys.readouterr()
        assert code in (0, 2), f"case {case}: exit {code}: {err}"
        assert "Traceback" not in err and "internal error" not in err, f"case {case}: {err}"
        if code == 2:
            assert err.startswith("footholds: error: ") and not output.exists()
            caught += 1
    assert caught > 700
