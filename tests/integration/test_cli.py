"""The ``footholds`` command end to end: a real process's exit codes, plans that check replays, terrain files."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from footholds.cli import main
from helpers import SRC_DIR, fresh, infeasible, read_strict, write_json

# --------------------------------------------------------------------------- real process


def test_module_entry_point_returns_real_exit_codes_without_tracebacks(tmp_path, crawl_dict):
    env = {**os.environ, "PYTHONPATH": str(SRC_DIR)}
    good = write_json(tmp_path / "good.json", [fresh(crawl_dict), infeasible(crawl_dict)])
    bad = fresh(crawl_dict)
    bad["phases"][1]["duration"] = -1.0
    bad_path = write_json(tmp_path / "bad.json", [fresh(crawl_dict), bad])
    out_path = tmp_path / "out.json"

    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", "footholds.cli", "check", *map(str, args)],
            capture_output=True,
            text=True,
            env=env,
            cwd=tmp_path,
            timeout=120,
        )

    ok = run(good, "-o", out_path)
    assert ok.returncode == 0, ok.stderr
    assert "Traceback" not in ok.stderr
    assert [r["feasible"] for r in read_strict(out_path)] == [True, False]

    out_path.unlink()
    failed = run(bad_path, "-o", out_path)
    assert failed.returncode == 2
    assert "Traceback" not in failed.stderr
    assert "[1].phases[1].duration" in failed.stderr
    assert not out_path.exists()


def test_plan_writes_a_problem_that_check_replays_to_the_same_verdict(tmp_path, capsys):
    plan_path, problem_path, replay_path = tmp_path / "plan.json", tmp_path / "problem.json", tmp_path / "replay.json"
    code = main(
        ["plan", "--scenario", "stairs", "--gait", "crawl", "-o", str(plan_path), "--emit-problem", str(problem_path)]
    )
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "verdict: FEASIBLE" in out and "verification: ok" in out
    plan = read_strict(plan_path)
    assert plan["scenario"] == "stairs" and plan["result"]["feasible"] is True
    assert len(plan["result"]["com"]["segments"]) == 4  # one per sub-horizon of the crawl cycle
    assert {f["leg"] for f in plan["footholds"]} == {"LF", "RF", "LH", "RH"}
    assert main(["check", str(problem_path), "-o", str(replay_path)]) == 0
    replay = read_strict(replay_path)
    assert replay["feasible"] is True
    assert replay["cost"] == pytest.approx(plan["result"]["cost"], rel=1e-9)


def test_plan_reads_a_terrain_file(tmp_path, capsys):
    source = tmp_path / "steps.yaml"
    source.write_text("scenario: stairs\nparams:\n  step_height_m: 0.06\n  tread_m: 0.35\n")
    out = tmp_path / "plan.json"
    assert main(["plan", "--terrain", str(source), "--start-x", "0.3", "-o", str(out)]) == 0
    plan = json.loads(out.read_text())
    assert plan["terrain_file"] == str(source) and plan["scenario"] is None
    heights = {round(f["position"][2], 3) for f in plan["footholds"]}
    assert 0.06 in heights  # a foot lands on the 6 cm first step
