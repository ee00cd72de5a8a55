"""examples/quadruped_pympc_vfa.py runs without Quadruped-PyMPC and steps back from the step's edge."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[3] / "examples" / "quadruped_pympc_vfa.py"


def test_the_example_chooses_a_verified_cell_behind_the_step(capsys):
    pytest.importorskip("mujoco")
    pytest.importorskip("example_robot_data")
    spec = importlib.util.spec_from_file_location("quadruped_pympc_vfa", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
        answer = module.main()
    finally:
        del sys.modules[spec.name]
    assert answer["status"] == "verified" and answer["safe"]
    assert answer["foothold_w"][0] < module.STEP_EDGE_X_M  # on the lower tread, clear of the riser
    assert "chosen cell" in capsys.readouterr().out
