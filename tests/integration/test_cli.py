"""The ``footholds`` command end to end: a real process's exit codes, plans that check replays, terrain
files, and every robot of the catalog (or a URDF) on the command line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from footholds.cli import main
from footholds.robot import ROBOTS, load, robot_defaults
from helpers import SRC_DIR, delete_field, fresh, infeasible, read_strict, write_json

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


# --------------------------------------------------------------------------- robots


def urdf_total_mass_kg(path) -> float:
    """The sum of the URDF's link masses, read from the XML (not through pinocchio)."""
    links = ET.parse(path).getroot().iter("link")
    return sum(float(mass.get("value")) for link in links if (mass := link.find("inertial/mass")) is not None)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_every_robot_plans_a_feasible_crawl_whose_problem_carries_its_urdf_mass(name, tmp_path, capsys):
    plan_path, problem_path = tmp_path / "plan.json", tmp_path / "problem.json"
    argv = ["plan", "--robot", name, "--scenario", "flat", "--gait", "crawl", "-o", plan_path]
    code = main([*map(str, argv), "--emit-problem", str(problem_path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "verdict: FEASIBLE" in out and "verification: ok" in out
    plan, problem = read_strict(plan_path), read_strict(problem_path)
    assert plan["robot"] == name and plan["result"]["feasible"] is True
    d = robot_defaults(load(name))
    assert plan["velocity"] == [pytest.approx(d.velocity_m_s), 0.0]
    assert problem["robot"] == name
    assert problem["mass"] == pytest.approx(urdf_total_mass_kg(load(name).urdf_path), rel=1e-12)
    assert problem["max_normal_force"] == pytest.approx(d.max_normal_force_n)
    assert sum(p["duration"] for p in problem["phases"]) == pytest.approx(d.crawl_period_s)


@pytest.mark.parametrize(
    "named, option, robot",
    [
        (None, [], "hyq 86.77 kg"),
        (None, ["--robot", "go2"], "go2 16.09 kg"),
        ("solo12", ["--robot", "go2"], "solo12 2.50 kg"),
    ],
    ids=["neither", "--robot", "the file's"],
)
def test_check_reads_a_problem_with_its_own_robot_else_that_of_robot(
    named, option, robot, tmp_path, capsys, crawl_dict
):
    data = fresh(crawl_dict)
    for field in ("robot", "mass", "inertia"):
        delete_field([field])(data)
    if named:
        data["robot"] = named
    assert main(["check", str(write_json(tmp_path / "p.json", data)), *option, "--no-verify"]) == 0
    out, err = capsys.readouterr()
    assert f"problem 'crawl RF step 0.2 m': {robot}" in out, err


def test_a_problem_file_naming_an_unknown_robot_exits_2_naming_the_field(tmp_path, capsys, crawl_dict):
    source = write_json(tmp_path / "p.json", [fresh(crawl_dict), {**fresh(crawl_dict), "robot": "spot"}])
    assert main(["check", str(source)]) == 2
    err = capsys.readouterr().err
    assert "[1].robot" in err and "spot" in err and '"go2"' in err and "Traceback" not in err


def test_a_urdf_robot_plans_and_check_replays_its_problem_with_the_same_urdf(tmp_path, capsys):
    urdf, frames = load("go2").urdf_path, dict(load("go2").foot_frames)
    problem_path, replay_path = tmp_path / "problem.json", tmp_path / "replay.json"
    option = ",".join(f"{leg}={frame}" for leg, frame in frames.items())
    argv = ["plan", "--urdf", urdf, "--foot-frames", option, "--scenario", "stairs", "--emit-problem", problem_path]
    assert main([*map(str, argv), "-o", str(tmp_path / "plan.json")]) == 0, capsys.readouterr().err
    plan, problem = read_strict(tmp_path / "plan.json"), read_strict(problem_path)
    assert plan["urdf"] == urdf and plan["foot_frames"] == frames
    assert problem["robot"] == plan["robot"] == "go2_description"  # the URDF's own name
    assert problem["mass"] == pytest.approx(urdf_total_mass_kg(urdf), rel=1e-12)
    assert main(["check", str(problem_path), "--urdf", urdf, "-o", str(replay_path)]) == 0
    assert read_strict(replay_path)["cost"] == pytest.approx(plan["result"]["cost"], rel=1e-9)
    capsys.readouterr()
    assert main(["check", str(problem_path)]) == 2  # its robot is known only with the URDF
    err = capsys.readouterr().err
    assert "robot: " in err and "go2_description" in err and "--urdf" in err
