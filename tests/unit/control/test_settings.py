"""The controller's settings derived from the robot: HyQ's are the defaults, the others keep HyQ's
Froude number, damping ratios and discretization margin, and take their limits from the URDF."""

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from footholds import SolverNotFound
from footholds.control import RigidBodyModel, WbcSettings
from footholds.control.settings import resolve_qp_solver
from footholds.robot import ROBOTS, load, robot_defaults

DT_S = 0.002  # the closed loop's control period


@pytest.fixture(scope="module", params=list(ROBOTS))
def derived(request):
    """(robot, its derived settings, its legs' joint-space inertias at standing [kg m²])."""
    pytest.importorskip("example_robot_data")
    robot = load(request.param)
    return robot, WbcSettings.for_robot(robot), RigidBodyModel(robot).standing_joint_inertias_kg_m2()


def test_hyqs_derived_settings_are_the_defaults(robot):
    derived, defaults = WbcSettings.for_robot(robot), WbcSettings()
    for field in dataclasses.fields(WbcSettings):
        np.testing.assert_array_equal(getattr(derived, field.name), getattr(defaults, field.name), err_msg=field.name)


def test_base_gains_keep_hyqs_froude_number_and_damping_ratio(derived):
    robot, settings, _ = derived
    hyq, s = WbcSettings(), robot_defaults(robot).length_scale
    for kp, kd, kp_hyq, kd_hyq in (
        (settings.kp_com, settings.kd_com, hyq.kp_com, hyq.kd_com),
        (settings.kp_rot, settings.kd_rot, hyq.kp_rot, hyq.kd_rot),
    ):
        # ω_n √(L / g) is HyQ's: kp L and kd √L scale together.
        np.testing.assert_allclose(kp * s, kp_hyq, rtol=1e-3)
        np.testing.assert_allclose(kd / (2.0 * np.sqrt(kp)), kd_hyq / (2.0 * np.sqrt(kp_hyq)), rtol=1e-3)


def test_swing_gains_keep_hyqs_damping_ratio_and_stay_stable_at_500_hz(derived, robot):
    test_robot, settings, inertia = derived
    hyq, hyq_inertia = WbcSettings(), RigidBodyModel(robot).standing_joint_inertias_kg_m2()
    ratio = settings.swing_kd / (2.0 * np.sqrt(settings.swing_kp * inertia))
    np.testing.assert_allclose(ratio, hyq.swing_kd / (2.0 * np.sqrt(hyq.swing_kp * hyq_inertia)), rtol=2e-3)
    # Natural frequency: HyQ's × √(L_HyQ / L).
    s = robot_defaults(test_robot).length_scale
    np.testing.assert_allclose(
        np.sqrt(settings.swing_kp / inertia), np.sqrt(hyq.swing_kp / hyq_inertia) / math.sqrt(s), rtol=2e-3
    )
    assert np.all(settings.swing_kd * DT_S / inertia < 1.0)  # well below the explicit bound 2


def test_limits_come_from_the_urdf_and_the_planners_f_max(derived):
    robot, settings, _ = derived
    f_max = robot_defaults(robot).max_normal_force_n
    assert settings.max_normal_force_n == pytest.approx(f_max * 1000.0 / 1500.0, rel=1e-3)
    assert settings.min_normal_force_n == pytest.approx(10.0 * robot.mass_kg / 86.774, rel=1e-3)
    assert settings.max_torque_nm == max(float(np.max(leg.torque_limit_nm)) for leg in robot.legs.values())
    s = robot_defaults(robot).length_scale
    np.testing.assert_allclose(
        settings.wrench_weights * [1, 1, 1, s**2, s**2, s**2], WbcSettings().wrench_weights, rtol=1e-3
    )


def test_derived_settings_take_overrides_and_refuse_unknown_fields(robot):
    assert WbcSettings.for_robot(robot, friction=0.5).friction == 0.5
    with pytest.raises(ValueError, match="unknown"):
        WbcSettings.for_robot(robot, stiffness=1.0)


def test_the_default_force_qp_backend_is_daqp_found_without_qpsolvers():
    # qpsolvers imports every backend it wraps (~0.5 s): the default controller does not need it.
    code = (
        "import sys; from footholds.control.settings import resolve_qp_solver; "
        "print(resolve_qp_solver(None), resolve_qp_solver('daqp'), 'qpsolvers' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["daqp", "daqp", "False"]


def test_another_force_qp_backend_is_qpsolvers_and_a_missing_one_is_named():
    pytest.importorskip("qpsolvers")
    assert resolve_qp_solver("clarabel") == "clarabel"
    with pytest.raises(SolverNotFound, match="'no_such_solver' is not installed"):
        resolve_qp_solver("no_such_solver")
