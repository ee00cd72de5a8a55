"""Fixtures shared by the test modules (the helpers they share are in helpers.py).

Module-scoped fixtures are built once per test module that uses them.
"""

import pytest

from footholds.examples import crawl_transition
from footholds.io import problem_to_dict
from footholds.robot import hyq
from helpers import problem_family, write_json


@pytest.fixture
def family():
    return problem_family()


@pytest.fixture(scope="module")
def robot():
    """HyQ from its URDF (example-robot-data), built once."""
    pytest.importorskip("example_robot_data")
    return hyq()


@pytest.fixture(scope="module")
def crawl_problem():
    """The built-in crawl transition (RF steps 0.2 m), a TransitionProblem."""
    return crawl_transition()


@pytest.fixture(scope="module")
def crawl_dict(crawl_problem) -> dict:
    """The built-in crawl transition as a problem dict (the JSON format); copy it before mutating."""
    return problem_to_dict(crawl_problem)


@pytest.fixture(scope="module")
def wbc(robot):
    """HyQ's whole-body controller with the default settings."""
    from footholds.control import WholeBodyController

    return WholeBodyController(robot)


@pytest.fixture(scope="module")
def pinocchio_model(robot):
    """HyQ's pinocchio model (free-flyer base) and data, from the same URDF."""
    pin = pytest.importorskip("pinocchio")  # heavy: only the model and simulator tests need it
    model = pin.buildModelFromUrdf(robot.urdf_path, pin.JointModelFreeFlyer())
    return model, model.createData()


@pytest.fixture(scope="module")
def flat_sim(robot):
    """HyQ in MuJoCo on flat ground."""
    from footholds.sim import HyqSim
    from footholds.terrain import scenario

    return HyqSim(robot, scenario("flat"))


@pytest.fixture
def problem_dir(tmp_path, crawl_dict):
    """Five files: feasible, a list (feasible, infeasible), infeasible, and two more crawl steps."""
    folder = tmp_path / "problems"
    folder.mkdir()
    weak = dict(crawl_dict, max_normal_force=10.0, name="too weak")  # cannot carry HyQ
    write_json(folder / "a_feasible.json", crawl_dict)
    write_json(folder / "b_list.json", [crawl_dict, weak])
    write_json(folder / "c_weak.json", weak)
    write_json(folder / "d_lf.json", problem_to_dict(crawl_transition("LF", 0.15)))
    write_json(folder / "e_rh.json", problem_to_dict(crawl_transition("RH", 0.1)))
    write_json(folder / "notes.txt", "not a problem file")
    return folder
