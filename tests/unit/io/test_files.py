"""The safe JSON writer (footholds.io.write_json_atomic): strict JSON, no half-written or temporary files."""

import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest

import footholds
from footholds import ProblemError, TransitionResult
from footholds.io import write_json_atomic
from helpers import strict_loads


def test_write_json_atomic_writes_strict_json_with_nan_as_null(tmp_path):
    path = tmp_path / "out.json"
    write_json_atomic(
        path,
        {
            "a": float("nan"),
            "b": [1.0, float("inf"), (float("-inf"), 2)],
            "c": {"d": np.float64("nan"), "e": "text", "f": None, "g": True},
        },
    )
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert strict_loads(text) == {
        "a": None,
        "b": [1.0, None, [None, 2]],
        "c": {"d": None, "e": "text", "f": None, "g": True},
    }
    assert text.endswith("\n")


def test_write_json_atomic_leaves_no_temporary_files(tmp_path):
    path = tmp_path / "out.json"
    write_json_atomic(path, [1, 2, 3])
    write_json_atomic(path, {"again": 1})
    assert sorted(os.listdir(tmp_path)) == ["out.json"]
    assert json.loads(path.read_text()) == {"again": 1}


def test_write_json_atomic_accepts_a_bare_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_json_atomic("bare.json", {"x": 1})
    assert sorted(os.listdir(tmp_path)) == ["bare.json"]
    assert json.loads(Path("bare.json").read_text()) == {"x": 1}


def test_write_json_atomic_keeps_the_old_file_when_the_data_cannot_be_serialized(tmp_path):
    path = tmp_path / "out.json"
    path.write_text('{"old": true}\n')
    with pytest.raises(TypeError):
        write_json_atomic(path, {"bad": object()})
    assert path.read_text() == '{"old": true}\n'
    assert sorted(os.listdir(tmp_path)) == ["out.json"]


def test_write_json_atomic_refuses_a_folder_as_target(tmp_path):
    target = tmp_path / "is_a_dir"
    (target / "child").mkdir(parents=True)
    with pytest.raises(ProblemError, match="folder"):
        write_json_atomic(target, {"x": 1})
    assert sorted(os.listdir(tmp_path)) == ["is_a_dir"]


def test_write_json_atomic_removes_its_temporary_file_when_the_rename_fails(tmp_path, monkeypatch):
    def failing_replace(src, dst):
        raise OSError("disk went away")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk went away"):
        write_json_atomic(tmp_path / "out.json", {"x": 1})
    assert os.listdir(tmp_path) == []


def test_write_json_atomic_creates_files_with_the_usual_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        path = tmp_path / "out.json"
        write_json_atomic(path, {"x": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_check_results_round_trip_through_write_json_atomic(tmp_path, crawl_problem):
    result = footholds.check(crawl_problem)
    path = tmp_path / "result.json"
    write_json_atomic(path, result.to_dict())
    data = strict_loads(path.read_text())
    reloaded = TransitionResult.from_dict(data, crawl_problem)
    assert reloaded.to_dict() == result.to_dict()
    assert reloaded.verify().ok


def test_json_text_is_the_json_modules_data_a_line_per_item_down_to_its_levels():
    data = {
        "results": [{"samples": [{"t": 0.0, "forces": {"LF": [1.0, 2.0, 3.0]}}], "cost": float("nan")}],
        "masks": [[True, False], [False, True]],
        "cells": [0.5, -1e-20, 3],
        7: "seven",
        None: [],
        2.5: {},
    }
    text = footholds.io.json_text(data)
    assert strict_loads(text) == json.loads(json.dumps(footholds.io.json_safe(data)))
    lines = text.splitlines()
    assert '  "cells": [0.5, -1e-20, 3],' in lines  # a list of numbers on one line
    assert "    [true, false]," in lines  # the items of a list of lists a line each
    # below the indented levels (3) a value is one line: here the fourth level, a result's samples
    assert '      "samples": [{"t": 0.0, "forces": {"LF": [1.0, 2.0, 3.0]}}],' in lines
    assert '  "7": "seven",' in lines and '  "null": [],' in lines and '  "2.5": {}' in lines
    with pytest.raises(TypeError):
        footholds.io.json_text({(1, 2): 0})
    with pytest.raises(TypeError):
        footholds.io.json_text([{"a": np.arange(3)}])
