"""`footholds simulate`: bad options exit 2 and write nothing; a run records its robot and where
its wall time went."""

import json

import pytest

from footholds.cli import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "--duration", "0"], "--duration"),
        (["simulate", "--angular", "bounded"], "--angular-bound"),
        (["reproduce", "--experiment-trials", "-1"], "--experiment-trials"),
    ],
)
def test_simulate_rejects_bad_options_with_exit_2_and_writes_nothing(argv, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "--trials", "3"], "--randomize"),
        (["simulate", "--trials", "3", "--randomize", "--scenario", "gap"], "--scenario"),
        (["simulate", "--velocity", "0.3", "--yaw-rate", "99"], "--yaw-rate"),
        (["simulate", "--velocity", "30"], "--velocity"),
        (["simulate", "--commands", "0:0,0,0;1:0.4,0,0", "--velocity", "0.2"], "--commands"),
        (["simulate", "--commands", "1:0.4,0,0;0:0,0,0"], "--commands"),
        (["simulate", "--trials", "0", "--randomize"], "--trials"),
    ],
)
def test_trials_reject_bad_options(argv, message, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    assert message in capsys.readouterr().err and not (tmp_path / "out").exists()


def test_a_short_simulation_records_the_robot_and_where_it_started(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["simulate", "--scenario", "flat", "--duration", "0.6", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    figures = json.loads((out / "metrics.json").read_text())
    settings = figures["settings"]
    assert settings["robot"] == "hyq" and settings["scenario"] == "flat"
    assert settings["start_x_m"] == 0.0 and settings["duration_s"] == 0.6
    split = figures["loop_time_split_s"]
    parts = ("physics_s", "state_s", "planner_s", "references_s", "swing_s", "controller_s", "logging_s")
    assert set(split) == {*parts, "inverse_kinematics_s"}
    assert split["inverse_kinematics_s"] > 0.0  # the crawl's first swings
    assert all(seconds >= 0.0 for seconds in split.values())


def test_a_short_trot_records_its_commands_and_their_tracking(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["simulate", "--scenario", "flat", "--gait", "trot", "--velocity", "0.3,0.05", "--yaw-rate", "0.1"]
    assert main([*argv, "--duration", "0.6", "--out", str(out)]) == 0, capsys.readouterr().err
    figures = json.loads((out / "metrics.json").read_text())
    settings = figures["settings"]
    assert settings["gait"] == "trot" and settings["velocity_m_s"] == [0.3, 0.05] and settings["yaw_rate_rad_s"] == 0.1
    for key in ("mean_forward_velocity_m_s", "velocity_tracking_rms_m_s", "yaw_change_rad", "heading_tracking_rms_rad"):
        assert isinstance(figures[key], float)
    assert figures["foot_slip_m"]["stances"] >= 2


def test_velocity_steps_from_the_command_line_are_recorded_and_followed(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["simulate", "--scenario", "flat", "--gait", "trot", "--commands", "0:0,0,0;0.3:0.3,0,0"]
    assert main([*argv, "--duration", "0.9", "--out", str(out)]) == 0, capsys.readouterr().err
    figures = json.loads((out / "metrics.json").read_text())
    assert figures["settings"]["commands"] == [[0.0, 0.0, 0.0, 0.0], [0.3, 0.3, 0.0, 0.0]]
    assert figures["distance_m"] > 0.05  # it set off at the step
