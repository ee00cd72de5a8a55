"""Robots named in files and on the command line: RobotSource and the --foot-frames syntax."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest

from footholds import ProblemError
from footholds.io.robots import RobotSource, parse_foot_frames
from footholds.robot import DEFAULT_ROBOT, load

pytest.importorskip("example_robot_data")


def test_foot_frames_are_read_per_leg_in_any_order_or_as_four_names():
    per_leg = parse_foot_frames("RH=rr, LF=fl,RF=fr , LH=rl")
    assert per_leg == (("LF", "fl"), ("RF", "fr"), ("LH", "rl"), ("RH", "rr"))
    assert parse_foot_frames("a,b,c,d") == ("a", "b", "c", "d")


@pytest.mark.parametrize(
    "text",
    ["LF=a,RF=b,LH=c", "LF=a,RF=b,LH=c,XX=d", "LF=a,RF=b,LH=c,LF=d", "LF=a,RF=b,LH=a,RH=d", "LF=a,b,c,d", "a,,c,d"],
    ids=["three", "unknown leg", "a leg twice", "a frame twice", "mixed forms", "empty entry"],
)
def test_malformed_foot_frames_are_rejected_naming_the_field(text):
    with pytest.raises(ProblemError) as info:
        parse_foot_frames(text)
    assert info.value.field == "foot_frames"


def test_a_source_is_a_known_name_or_a_urdf_with_optional_frames():
    assert RobotSource().name == DEFAULT_ROBOT and RobotSource().is_default
    assert not RobotSource("go2").is_default and RobotSource("go2").label == "go2"
    with pytest.raises(ProblemError) as info:
        RobotSource("spot")
    assert info.value.field == "robot" and '"go2"' in info.value.reason
    with pytest.raises(ProblemError) as info:
        RobotSource("go2", foot_frames=("a", "b", "c", "d"))
    assert info.value.field == "foot_frames"
    with pytest.raises(ProblemError) as info:
        RobotSource("go2", urdf="robot.urdf")
    assert info.value.field == "robot"
    urdf = RobotSource(None, "robots/my.urdf", {"LF": "a", "RF": "b", "LH": "c", "RH": "d"})
    assert urdf.label == "my" and urdf.urdf == Path("robots/my.urdf") and not urdf.is_default


@pytest.mark.parametrize(
    "source",
    [
        RobotSource("anymal_c"),
        RobotSource(None, "my.urdf"),
        RobotSource(None, "my.urdf", ("a", "b", "c", "d")),
        RobotSource(None, "my.urdf", {"LF": "a", "RF": "b", "LH": "c", "RH": "d"}),
    ],
    ids=["name", "urdf", "four frames", "frames per leg"],
)
def test_a_source_survives_its_json_form_and_pickling(source):
    assert RobotSource.from_dict(source.to_dict()) == source
    assert pickle.loads(pickle.dumps(source)) == source


def test_a_named_source_loads_the_catalog_s_model_and_a_urdf_source_reads_the_file():
    go2 = load("go2")
    assert RobotSource("go2").load() is go2
    from_file = RobotSource(None, go2.urdf_path, dict(go2.foot_frames)).load()
    assert from_file.mass_kg == pytest.approx(go2.mass_kg)
    assert dict(from_file.foot_frames) == dict(go2.foot_frames)
    assert RobotSource(None, go2.urdf_path).load().foot_frames == from_file.foot_frames  # found by name
