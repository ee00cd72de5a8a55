"""What the subcommands share: the scenario names they offer, and the robot options
(--robot, --urdf, --foot-frames) with their errors."""

import json

import pytest

from footholds.cli import SCENARIO_NAMES, main
from footholds.robot import load
from footholds.terrain import SCENARIOS

ROBOT_COMMANDS = {
    "check": ["check", "--example", "crawl"],
    "plan": ["plan"],
    "patch": ["patch"],
    "sweep": ["sweep", "--grid"],
    "bench": ["bench", "--quick"],
    "simulate": ["simulate"],
    "reproduce": ["reproduce"],
    "example": ["example"],
}
"""Every subcommand that works with a robot, with what it needs besides the robot."""


def test_the_cli_offers_every_scenario():
    assert sorted(SCENARIO_NAMES) == sorted(SCENARIOS)


def run(capsys, argv: list[str], out_dir) -> tuple[int, str]:
    """``footholds ARGV --out/-o ...`` in this process: the exit code and stderr."""
    where = ["-o", str(out_dir / "out.json")] if argv[0] in ("check", "plan", "example") else []
    where = where or ([] if argv[0] == "bench" else ["--out", str(out_dir / "out")])
    try:
        code = main([*argv, *where])
    except SystemExit as exit_:  # argparse's own usage errors
        code = exit_.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("command", list(ROBOT_COMMANDS))
def test_every_robot_command_rejects_an_unknown_robot_naming_the_option(command, capsys, tmp_path):
    code, err = run(capsys, [*ROBOT_COMMANDS[command], "--robot", "spot"], tmp_path)
    assert code == 2 and "--robot" in err and "go2" in err  # lists the known robots
    assert "Traceback" not in err and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", list(ROBOT_COMMANDS))
def test_every_robot_command_rejects_a_missing_urdf_before_any_work(command, capsys, tmp_path):
    code, err = run(capsys, [*ROBOT_COMMANDS[command], "--urdf", str(tmp_path / "none.urdf")], tmp_path)
    assert code == 2 and "--urdf" in err and "not found" in err
    assert "Traceback" not in err and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "extra, option",
    [
        (["--robot", "go2", "--urdf", "x.urdf"], "--urdf"),  # one robot at a time (argparse)
        (["--foot-frames", "LF=a,RF=b,LH=c,RH=d"], "--foot-frames"),  # without --urdf
        (["--urdf", "GO2", "--foot-frames", "LF=a,RF=b"], "--foot-frames"),
        (["--urdf", "GO2", "--foot-frames", "LF=a,RF=b,LH=c,XX=d"], "--foot-frames"),
        (["--urdf", "GO2", "--foot-frames", "LF=FL_foot,RF=FR_foot,LH=RL_foot,RH=no_such_frame"], "--foot-frames"),
    ],
    ids=["robot and urdf", "frames without urdf", "three frames", "unknown leg", "frame not in the urdf"],
)
def test_bad_robot_options_exit_2_naming_the_option(extra, option, capsys, tmp_path):
    extra = [load("go2").urdf_path if value == "GO2" else value for value in extra]
    code, err = run(capsys, ["plan", *extra], tmp_path)
    assert code == 2 and option in err
    assert "Traceback" not in err and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "argv, option",
    [
        (["plan", "--scenario", "flat", "--step-height", "0.05"], "--step-height"),
        (["patch", "--scenario", "gap", "--tread", "0.2"], "--tread"),
        (["plan", "--scenario", "stairs", "--step-height", "-0.05"], "--step-height"),
        (["simulate", "--scenario", "flat", "--tread", "0.2"], "--tread"),
        (["simulate", "--trials", "2", "--randomize", "--step-height", "0.05"], "--step-height"),
        (["sweep", "--grid", "--scenarios", "flat", "--step-height", "0.05"], "--step-height"),
        (["sweep", "--grid", "--tread", "0"], "--tread"),
    ],
)
def test_stairs_options_apply_to_the_stairs_only_and_must_be_positive(argv, option, capsys, tmp_path):
    code, err = run(capsys, argv, tmp_path)
    assert code == 2 and option in err
    assert "Traceback" not in err and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "scenario, start_x", [("tilted_stones", "0.45"), ("narrow_stones", "0.45"), ("high_steps", "0.5")]
)
def test_the_stone_and_step_scenarios_run_in_patch_plan_and_simulate(scenario, start_x, tmp_path, capsys):
    patch = tmp_path / "patch"
    common = ["--scenario", scenario, "--start-x", start_x]
    assert main(["patch", *common, "--leg", "RF", "--search", "nearest_first", "--out", str(patch)]) == 0
    written = json.loads((patch / "patch.json").read_text())
    assert len(written["cells"]) == len(written["safe"])
    if scenario == "tilted_stones":  # its friction layer: a coefficient per cell
        mus = [mu for row in written["frictions"] for mu in row]
        assert all(0.3 / 2**0.5 - 1e-9 <= mu <= 0.5 / 2**0.5 + 1e-9 for mu in mus) and len(set(mus)) > 1
    else:
        assert written["frictions"] is None
    assert main(["plan", *common]) == 0
    out = tmp_path / "sim"
    assert main(["simulate", "--scenario", scenario, "--duration", "0.5", "--out", str(out)]) == 0
    assert json.loads((out / "metrics.json").read_text())["settings"]["scenario"] == scenario
    capsys.readouterr()


@pytest.mark.parametrize(
    "argv, names",
    [
        (["check", "--example", "crawl", "--angular", "sideways"], "'zero', 'tracked', 'bounded'"),
        (["check", "--example", "crawl", "--constraints", "dense"], "'sampled', 'continuous'"),
        (["plan", "--angular", "sideways"], "'zero', 'tracked', 'bounded'"),
        (["simulate", "--angular", "sideways"], "'zero', 'tracked', 'bounded'"),
        (["sweep", "--grid", "--angular", "sideways"], "'zero', 'tracked', 'bounded'"),
    ],
    ids=["check angular", "check constraints", "plan", "simulate", "sweep"],
)
def test_a_mode_that_is_not_one_exits_2_listing_the_modes_by_name(argv, names, capsys, tmp_path):
    code, err = run(capsys, argv, tmp_path)
    assert code == 2 and names in err and "Mode." not in err  # the names, not the enums' reprs
    assert "Traceback" not in err and list(tmp_path.iterdir()) == []
