"""Robot model: HyQ numbers from the URDF, from parameters, validation."""

from __future__ import annotations

import dataclasses
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from footholds import RobotModelError
from footholds.robot import (
    LEG_NAMES,
    LegModel,
    RobotModel,
    from_parameters,
    from_urdf,
    hyq,
    leg_forward_kinematics,
    leg_inverse_kinematics,
    load,
)
from helpers import SIGN_X, SIGN_Y, SRC_DIR

pytest.importorskip("pinocchio")
pytest.importorskip("example_robot_data")


LEG_FIELDS = [f.name for f in dataclasses.fields(LegModel) if f.name != "capsules"]


def assert_same_model(a: RobotModel, b: RobotModel) -> None:
    assert (a.name, a.urdf_path) == (b.name, b.urdf_path)
    for field in ("mass_kg", "inertia_body", "com_in_base", "foot_radius_m", "standing_base_height_m"):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-12, err_msg=field)
    assert list(a.legs) == list(b.legs) == list(LEG_NAMES)
    for leg in LEG_NAMES:
        for field in LEG_FIELDS:
            np.testing.assert_allclose(
                getattr(a.legs[leg], field), getattr(b.legs[leg], field), rtol=0, atol=1e-12, err_msg=f"{leg}.{field}"
            )
        assert a.legs[leg].capsules == b.legs[leg].capsules


# --- HyQ numbers -------------------------------------------------------------------------------


def test_hyq_total_mass_is_86_774_kg(robot):
    assert robot.mass_kg == pytest.approx(86.774, abs=1e-3)


def test_hyq_hips_sit_at_the_trunk_corners_with_per_leg_signs(robot):
    for leg, hip in robot.hip_positions_in_base().items():
        np.testing.assert_allclose(hip, [SIGN_X[leg] * 0.3735, SIGN_Y[leg] * 0.207, 0.0], atol=1e-9)


def test_hyq_segment_lengths_are_8_35_and_34_6_cm(robot):
    for leg in robot.legs.values():
        assert (leg.haa_to_hfe_m, leg.upper_leg_m, leg.lower_leg_m) == pytest.approx((0.08, 0.35, 0.346), abs=1e-3)


def test_hyq_joint_limits_have_front_knees_negative_and_hind_knees_positive(robot):
    for name, leg in robot.legs.items():
        front = name[1] == "F"
        np.testing.assert_allclose(leg.joint_lower_rad[:2], [-1.2217, -0.8727 if front else -1.2217], atol=1e-4)
        np.testing.assert_allclose(leg.joint_upper_rad[:2], [0.4363, 1.2217 if front else 0.8727], atol=1e-4)
        knee = (leg.joint_lower_rad[2], leg.joint_upper_rad[2])
        assert knee == pytest.approx((-2.4435, -0.3491) if front else (0.3491, 2.4435), abs=1e-4)
        assert np.all(leg.joint_lower_rad <= leg.standing_joints_rad)
        assert np.all(leg.standing_joints_rad <= leg.joint_upper_rad)


def test_hyq_every_joint_has_150_nm_and_12_rad_s(robot):
    for leg in robot.legs.values():
        np.testing.assert_array_equal(leg.torque_limit_nm, 150.0)
        np.testing.assert_array_equal(leg.velocity_limit_rad_s, 12.0)


def test_hyq_composite_inertia_is_symmetric_positive_definite_and_near_the_notes(robot):
    inertia = robot.inertia_body
    np.testing.assert_array_equal(inertia, inertia.T)
    eigenvalues = np.linalg.eigvalsh(inertia)
    assert eigenvalues.min() > 0.0
    assert 2.0 * eigenvalues.max() <= eigenvalues.sum()  # triangle inequality of a physical body
    np.testing.assert_allclose(np.diag(inertia), [4.08, 11.39, 12.61], atol=0.05)


def test_hyq_standing_feet_are_mirror_symmetric_and_touch_the_ground(robot):
    feet = robot.standing_feet_in_base()
    for leg, foot in feet.items():
        np.testing.assert_allclose(foot[:2], [SIGN_X[leg] * 0.3708, SIGN_Y[leg] * 0.3241], atol=1e-3)
        assert robot.standing_base_height_m + foot[2] == pytest.approx(robot.foot_radius_m, abs=1e-9)
    assert robot.standing_base_height_m == pytest.approx(0.5993, abs=2e-3)
    np.testing.assert_allclose(feet["LF"] * [1, -1, 1], feet["RF"], atol=1e-12)
    np.testing.assert_allclose(feet["LF"] * [-1, 1, 1], feet["LH"], atol=1e-12)


def test_hyq_standing_com_is_above_the_support_rectangle(robot):
    feet = np.array(list(robot.standing_feet_in_base().values()))
    assert np.all(feet[:, :2].min(axis=0) < robot.com_in_base[:2])
    assert np.all(robot.com_in_base[:2] < feet[:, :2].max(axis=0))
    assert robot.standing_com_height_m == pytest.approx(robot.standing_base_height_m + robot.com_in_base[2])
    assert 0.4 < robot.standing_com_height_m < robot.standing_base_height_m


def test_hyq_foot_radius_is_the_collision_sphere_radius(robot):
    assert robot.foot_radius_m == pytest.approx(0.02175, abs=1e-12)


def test_hyq_is_built_once(robot):
    assert hyq() is robot


# --- from_urdf ---------------------------------------------------------------------------------


def test_from_urdf_with_the_srdf_standing_posture_equals_hyq_field_by_field(robot):
    import example_robot_data

    srdf_path = example_robot_data.load_full("hyq")[3]
    assert_same_model(from_urdf(robot.urdf_path, srdf_path=srdf_path), robot)


def _edited_urdf(robot, tmp_path: Path, old: str, new: str) -> Path:
    text = Path(robot.urdf_path).read_text()
    assert old in text
    path = tmp_path / "edited.urdf"
    path.write_text(text.replace(old, new))
    return path


def test_from_urdf_rejects_a_leg_without_three_revolute_joints_and_names_it(robot, tmp_path):
    joint = '<joint name="rh_kfe_joint" type="{}">'
    path = _edited_urdf(robot, tmp_path, joint.format("revolute"), joint.format("fixed"))
    with pytest.raises(RobotModelError, match="leg RH: expected exactly 3 revolute joints"):
        from_urdf(path)


def test_from_urdf_reads_a_leg_of_another_layout_and_solves_it_numerically(robot, tmp_path, pinocchio_model):
    # Turn LH's HFE axis from base y to base z: still 3 revolute joints, no closed form any more.
    old = '<origin rpy="1.57079632679 0 0" xyz="0.08 0 0"/>\n    <parent link="lh_hipassembly"/>'
    path = _edited_urdf(robot, tmp_path, old, old.replace('rpy="1.57079632679 0 0"', 'rpy="0 0 0"'))
    model = from_urdf(
        path, foot_radius_m=0.02, standing_joints={n: leg.standing_joints_rad for n, leg in robot.legs.items()}
    )
    leg = model.legs["LH"]
    assert not leg.closed_form and model.legs["LF"].closed_form
    rng = np.random.default_rng(3)
    q = rng.uniform(leg.joint_lower_rad + 0.1, leg.joint_upper_rad - 0.1, (40, 3))
    joints, reachable = leg_inverse_kinematics(leg, leg_forward_kinematics(leg, q))
    assert reachable.mean() > 0.9
    np.testing.assert_allclose(
        leg_forward_kinematics(leg, joints[reachable]), leg_forward_kinematics(leg, q[reachable]), atol=1e-8
    )
    assert np.all((joints[reachable] >= leg.joint_lower_rad) & (joints[reachable] <= leg.joint_upper_rad))


def test_from_urdf_names_the_srdf_postures_when_standing_is_missing(robot, tmp_path):
    srdf = tmp_path / "robot.srdf"
    srdf.write_text('<robot name="hyq"><group_state name="sit" group="all_legs"/></robot>')
    with pytest.raises(RobotModelError, match=r"no group_state 'standing'; it has \['sit'\]"):
        from_urdf(robot.urdf_path, srdf_path=srdf)


def test_from_urdf_lists_foot_frames_when_one_is_unknown(robot):
    with pytest.raises(RobotModelError, match=r"'lf_toe'.*lf_foot"):
        from_urdf(robot.urdf_path, foot_frames={"LF": "lf_toe", "RF": "rf_foot", "LH": "lh_foot", "RH": "rh_foot"})


def test_from_urdf_reads_the_foot_sphere_from_the_xml_when_meshes_are_missing(robot, tmp_path):
    path = _edited_urdf(robot, tmp_path, "<robot", "<robot")  # a copy whose package:// meshes do not resolve
    copy = from_urdf(path, standing_joints={leg: robot.legs[leg].standing_joints_rad for leg in LEG_NAMES})
    assert copy.foot_radius_m == pytest.approx(0.02175, abs=1e-12)
    assert copy.standing_base_height_m == pytest.approx(robot.standing_base_height_m, abs=1e-12)


def test_from_urdf_without_a_standing_posture_stays_inside_the_joint_limits(robot):
    zero = from_urdf(robot.urdf_path)
    for leg in zero.legs.values():
        assert np.all(leg.joint_lower_rad <= leg.standing_joints_rad)
        assert np.all(leg.standing_joints_rad <= leg.joint_upper_rad)


def test_hyq_without_example_robot_data_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "example_robot_data", None)
    with pytest.raises(RobotModelError, match="pip install pin example-robot-data-loaders example-robot-data"):
        load.__wrapped__("hyq")


def test_importing_the_robot_package_does_not_import_pinocchio():
    code = "import sys, footholds.robot; print('pinocchio' in sys.modules)"
    src = str(SRC_DIR)
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env={"PYTHONPATH": src, "PATH": ""}
    )
    assert out.stdout.strip() == "False"


# --- from_parameters and validation ------------------------------------------------------------


def test_default_parameters_reproduce_the_hyq_leg_geometry(robot):
    model = from_parameters()
    for leg in LEG_NAMES:
        for field in LEG_FIELDS:
            np.testing.assert_allclose(getattr(model.legs[leg], field), getattr(robot.legs[leg], field), atol=1e-9)
    assert model.standing_base_height_m == pytest.approx(robot.standing_base_height_m, abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"mass_kg": -1.0}, "mass_kg"),
        ({"mass_kg": float("nan")}, "mass_kg"),
        ({"inertia_body": [[4.0, 0.1, 0.0], [0.0, 11.0, 0.0], [0.0, 0.0, 12.0]]}, "inertia_body"),
        ({"inertia_body": np.diag([4.0, -1.0, 12.0])}, "inertia_body"),
        ({"inertia_body": np.eye(2)}, "inertia_body"),
        ({"hip_in_base": {"LF": (0.3, 0.2, 0.0), "RF": (0.3, -0.2, 0.0), "LH": (-0.3, 0.2, 0.0)}}, "hip_in_base"),
        ({"upper_leg_m": 0.0}, "upper_leg_m"),
        ({"joint_lower_rad": (1.0, 1.0, 1.0)}, "joint_lower_rad"),
        ({"torque_limit_nm": -150.0}, "torque_limit_nm"),
        ({"standing_joints": (0.0, 0.0, 0.0)}, "standing_joints_rad"),
        ({"joint_axis_signs": (0.5, 1.0, 1.0)}, "joint_axis_signs"),
        ({"foot_radius_m": -0.01}, "foot_radius_m"),
    ],
)
def test_invalid_parameters_raise_an_error_naming_the_field(kwargs, field):
    with pytest.raises(RobotModelError, match=field):
        from_parameters(**kwargs)


def _fields(model: RobotModel) -> dict:
    return {f.name: getattr(model, f.name) for f in dataclasses.fields(RobotModel)}


def test_a_robot_missing_a_leg_is_rejected_naming_legs_and_the_missing_leg(robot):
    fields = _fields(robot) | {"legs": {n: robot.legs[n] for n in ("LF", "RF", "LH")}}
    with pytest.raises(RobotModelError, match=r"RobotModel\.legs.*missing \['RH'\]"):
        RobotModel(**fields)


def test_a_base_height_that_leaves_the_feet_in_the_air_is_rejected(robot):
    with pytest.raises(RobotModelError, match="standing_base_height_m"):
        RobotModel(**(_fields(robot) | {"standing_base_height_m": robot.standing_base_height_m + 0.01}))


def test_a_standing_foot_inconsistent_with_the_kinematics_is_rejected(robot):
    leg = robot.legs["LF"]
    with pytest.raises(RobotModelError, match="foot_in_base_standing"):
        dataclasses.replace(leg, foot_in_base_standing=leg.foot_in_base_standing + [0.0, 0.0, 0.01])


def test_with_overrides_changes_mass_and_inertia_and_keeps_the_rest(robot):
    heavier = robot.with_overrides(mass_kg=100.0)
    assert heavier.mass_kg == 100.0 and robot.mass_kg == pytest.approx(86.774, abs=1e-3)
    assert_same_model(dataclasses.replace(heavier, mass_kg=robot.mass_kg), robot)
    stiffer = robot.with_overrides(inertia_body=2.0 * robot.inertia_body)
    np.testing.assert_allclose(stiffer.inertia_body, 2.0 * robot.inertia_body)
    assert stiffer.mass_kg == robot.mass_kg
    with pytest.raises(RobotModelError, match="mass_kg"):
        robot.with_overrides(mass_kg=0.0)


def test_model_arrays_and_legs_are_read_only(robot):
    arrays = [robot.inertia_body, robot.com_in_base]
    for leg in robot.legs.values():
        arrays += [getattr(leg, f) for f in LEG_FIELDS if isinstance(getattr(leg, f), np.ndarray)]
    assert len(arrays) == 2 + 4 * 9
    for arr in arrays:
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(TypeError):
        robot.legs["LF"] = robot.legs["RF"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.mass_kg = 1.0


def test_inputs_are_copied_not_aliased():
    hip = np.array([0.3735, 0.207, 0.0])
    hips = {"LF": hip, "RF": hip * [1, -1, 1], "LH": hip * [-1, 1, 1], "RH": hip * [-1, -1, 1]}
    model = from_parameters(hip_in_base=hips)
    hip[0] = 9.0
    assert model.legs["LF"].hip_in_base[0] == pytest.approx(0.3735)


def test_pickling_round_trips_and_keeps_arrays_read_only(robot):
    copy = pickle.loads(pickle.dumps(robot))
    assert_same_model(copy, robot)
    assert not copy.inertia_body.flags.writeable
    assert not copy.legs["RH"].foot_in_base_standing.flags.writeable
