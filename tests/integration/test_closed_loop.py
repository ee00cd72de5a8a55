"""The closed loop: each robot in MuJoCo under the whole-body controller, with receding-horizon plans."""

import numpy as np
import pytest

from footholds import LEGS
from footholds.closed_loop import LoopSettings, PlannerSettings, metrics, run_closed_loop
from footholds.closed_loop.metrics import STAIRS_START_X_M, stairs_goal_x_m
from footholds.closed_loop.simulate import LoopResult, swing_clearance_m
from footholds.closed_loop.trials import crossing_time_s
from footholds.control import BaseReference, WholeBodyController
from footholds.examples import gait_speed_m_s
from footholds.feasibility.model.dynamics import friction_pyramid_rows
from footholds.gait import crawl
from footholds.planning.nominal import stance_feet_in_base
from footholds.robot import ROBOTS, load, robot_defaults
from footholds.sim import HyqSim
from footholds.terrain import scenario


def test_the_robot_stands_for_2_s_with_forces_and_torques_in_their_limits(robot):
    sim = HyqSim(robot, scenario("flat"))
    sim.reset(base_pos_w=[0.0, 0.0, robot.standing_base_height_m + 0.005])
    wbc = WholeBodyController(robot)
    start = sim.state()
    hold = BaseReference(np.asarray(start.com_w))
    stance = {leg: True for leg in LEGS}
    worst_friction, worst_torque = -np.inf, 0.0
    for _ in range(1000):  # 2 s at 2 ms
        out = wbc.compute(*sim.pinocchio_state(), stance, hold)
        for force in out.forces_w.values():
            worst_friction = max(worst_friction, float(np.max(friction_pyramid_rows([0, 0, 1], 0.6) @ force)))
        worst_torque = max(worst_torque, float(np.max(np.abs(out.torques))))
        sim.step(out.torques, 2)
    end = sim.state()
    assert not end.trunk_contact and all(end.foot_contact.values())
    assert np.linalg.norm(end.com_w - start.com_w) < 0.01
    assert worst_friction <= 1e-6 and worst_torque <= 150.0 + 1e-9


@pytest.fixture(scope="module")
def flat_crawl(robot):
    return run_closed_loop(robot, crawl(), scenario("flat"), PlannerSettings(), LoopSettings(duration_s=2.0))


def test_a_short_flat_crawl_succeeds_and_tracks_its_references(flat_crawl):
    figures = metrics(flat_crawl, duration_s=2.0)
    assert figures["success"] and not figures["fell"]
    assert figures["distance_m"] > 0.03  # it walked (from rest, 0.05 m/s commanded)
    assert figures["com_tracking_rms_m"] < 0.03 and figures["pitch_tracking_rms_rad"] < 0.05
    assert len(flat_crawl.plans) == 2 and all(p.verified and p.feasible for p in flat_crawl.plans)
    lifted = flat_crawl.log["feet_z"].max(axis=0) - flat_crawl.log["feet_z"].min(axis=0)
    assert (lifted > 0.05).sum() == 2  # two legs swung (clearance 8 cm), two stood
    assert 0.0 < figures["mean_forward_velocity_m_s"] < 0.1 and abs(figures["yaw_change_rad"]) < 0.05
    assert 0.0 < figures["velocity_tracking_rms_m_s"] < 0.5  # the crawl's CoM sways over its triangles
    assert figures["heading_tracking_rms_rad"] < 0.05
    assert figures["foot_slip_m"]["stances"] >= 4 and figures["foot_slip_m"]["max"] < 0.02


def test_a_short_trot_lands_both_legs_of_every_pair_where_its_plan_chose(robot):
    gait = robot_defaults(robot).gait("trot")
    duration_s = 2 * gait.period_s
    result = run_closed_loop(
        robot, gait, scenario("flat"), PlannerSettings(velocity_w=(0.3, 0.0)), LoopSettings(duration_s=duration_s)
    )
    figures = metrics(result, duration_s=duration_s)
    assert figures["success"] and figures["leg_contact_s"] == 0.0, figures
    assert figures["distance_m"] > 0.5 * 0.3 * duration_s
    stepping = [plan for plan in result.plans if plan.swings]
    assert stepping and all(len(plan.swings) == 2 and plan.verified for plan in stepping)
    feet = result.log["feet_w"]
    for plan in stepping:
        for swing in plan.swings:
            if swing.touch_down_s + 0.05 < result.log["t_s"][-1]:  # landed: the foot centre is above the foothold
                after = np.searchsorted(result.log["t_s"], swing.touch_down_s + 0.05)
                landed = feet[after, LEGS.index(swing.leg)]
                assert np.linalg.norm(landed[:2] - swing.foothold_w[:2]) < 0.03


def test_a_short_pace_leads_in_on_four_feet_then_sways_over_each_side(robot):
    gait = robot_defaults(robot).gait("pace")
    duration_s = 2 * gait.period_s
    planner = PlannerSettings(velocity_w=(0.2, 0.0))
    result = run_closed_loop(robot, gait, scenario("flat"), planner, LoopSettings(duration_s=duration_s))
    figures = metrics(result, duration_s=duration_s)
    assert figures["success"] and figures["fallback_steps"] == 0 and figures["unverified_steps"] == 0, figures
    lead_in, *stepping = result.plans
    assert lead_in.t0_s < 0.0 and not lead_in.swings and lead_in.feasible
    assert stepping and all(len(plan.swings) == 2 and plan.verified for plan in stepping)
    half_width = stance_feet_in_base(robot, gait, planner.for_terrain(scenario("flat")).friction)["LF"][1]
    start = np.searchsorted(result.log["t_s"], 0.0)
    np.testing.assert_allclose(np.abs(result.log["feet_w"][start, :, 1]), half_width, atol=0.01)  # stood narrow
    t, vy = result.log["t_s"], result.log["com_vel"][:, 1]
    assert vy[(t > 0.2) & (t < 0.4)].mean() > 0.1  # the first half cycle on the right feet swings left


def test_each_plan_starts_where_the_previous_reference_was(flat_crawl):
    first, second = flat_crawl.plans
    a, b = first.reference.at(second.t0_s), second.reference.at(second.t0_s)
    np.testing.assert_allclose(a.com_w, b.com_w, atol=1e-9)
    np.testing.assert_allclose(a.com_vel_w, b.com_vel_w, atol=1e-9)


def test_a_run_whose_base_drops_is_a_failure(flat_crawl):
    log = {k: v.copy() for k, v in flat_crawl.log.items()}
    log["base_height"][-10:] = 0.1
    fallen = LoopResult(log, flat_crawl.plans, False, flat_crawl.wall_time_s, flat_crawl.sim_time_s)
    assert not metrics(fallen, duration_s=2.0)["success"]
    assert not metrics(flat_crawl, duration_s=2.0, goal_x_m=5.0)["success"]  # did not get there


@pytest.mark.slow
@pytest.mark.parametrize("formulation", ["convex", "nonlinear"])
def test_hyq_crosses_the_stairs(robot, formulation):  # about 25-45 s each: pytest -m slow
    stairs = scenario("stairs")
    result = run_closed_loop(
        robot,
        crawl(),
        stairs,
        PlannerSettings(formulation=formulation),
        LoopSettings(duration_s=44.0, start_xy_w=(STAIRS_START_X_M, 0.0)),
    )
    figures = metrics(result, goal_x_m=stairs_goal_x_m(stairs), duration_s=44.0)
    assert figures["success"], figures
    assert figures["com_tracking_rms_m"] <= 0.03 and figures["pitch_tracking_rms_rad"] <= 0.05


def test_simulate_writes_its_files_and_a_video(tmp_path):
    import subprocess
    import sys

    pytest.importorskip("imageio_ffmpeg", reason='the video needs pip install "footholds[video]"')
    out = tmp_path / "sim"
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "footholds.cli",
            "simulate",
            "--scenario",
            "flat",
            "--duration",
            "0.6",
            "--out",
            str(out),
            "--video",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    import json

    figures = json.loads((out / "metrics.json").read_text())
    assert figures["success"] and figures["settings"]["scenario"] == "flat"
    log = np.load(out / "log.npz")
    assert log["t_s"][-1] >= 0.59 and log["com"].shape == (len(log["t_s"]), 3)
    import imageio.v2 as imageio

    frames = imageio.mimread(out / "video.mp4", memtest=False)
    assert len(frames) >= 25 and frames[0].ndim == 3  # 25 per second, settling included
    assert (out / "tracking.png").stat().st_size > 10_000


def test_a_lateral_push_moves_the_robot_and_it_keeps_walking(robot, flat_crawl):
    from footholds.closed_loop.simulate import Disturbances

    push = Disturbances(push_force_w=(0.0, 50.0, 0.0), push_time_s=0.5, push_duration_s=0.1)
    pushed = run_closed_loop(
        robot, crawl(), scenario("flat"), PlannerSettings(), LoopSettings(duration_s=2.0), disturbances=push
    )
    assert metrics(pushed, duration_s=2.0)["success"]
    after = pushed.log["t_s"] > 0.6
    deviation = np.abs(pushed.log["com"][after, 1] - flat_crawl.log["com"][after, 1]).max()
    assert deviation > 1e-4  # 50 N for 0.1 s: 0.06 m/s of lateral velocity, fought by the controller


@pytest.mark.parametrize("name", [name for name in ROBOTS if name != "hyq"])  # HyQ: the tests above
def test_every_robot_crawls_a_gait_cycle_on_flat_ground(name):
    pytest.importorskip("example_robot_data")
    robot = load(name)
    defaults = robot_defaults(robot)
    period_s = defaults.crawl_period_s
    result = run_closed_loop(robot, None, scenario("flat"), loop=LoopSettings(duration_s=period_s))
    figures = metrics(result, duration_s=period_s)
    assert figures["success"] and figures["leg_contact_s"] == 0.0, figures
    assert figures["distance_m"] > 0.5 * defaults.velocity_m_s * period_s  # it walked, from rest
    assert figures["com_tracking_rms_m"] < 0.03 * defaults.length_scale and figures["pitch_tracking_rms_rad"] < 0.05
    assert all(p.feasible for p in result.plans) and not figures["fallback_steps"]
    lifted = result.log["feet_z"].max(axis=0) - result.log["feet_z"].min(axis=0)
    assert np.all(lifted > 0.5 * swing_clearance_m(robot))  # every leg swung


@pytest.mark.parametrize("name", [name for name in ROBOTS if name != "hyq"])  # HyQ: the tests above
def test_every_robot_trots_from_rest_after_its_lead_in(name):
    pytest.importorskip("example_robot_data")
    robot = load(name)
    defaults = robot_defaults(robot)
    gait = defaults.gait("trot")
    speed = gait_speed_m_s(robot, "trot")
    duration_s = 3 * gait.period_s
    planner = PlannerSettings(velocity_w=(speed, 0.0))
    result = run_closed_loop(robot, gait, scenario("flat"), planner, LoopSettings(duration_s=duration_s))
    figures = metrics(result, duration_s=duration_s)
    assert figures["success"] and figures["distance_m"] > 0.5 * speed * duration_s, figures
    lead_in, *stepping = result.plans
    assert lead_in.t0_s == pytest.approx(-gait.period_s, abs=0.01) and lead_in.feasible
    assert sum(p.feasible for p in stepping) >= len(stepping) - 1  # at most one step on the fallback


@pytest.mark.slow
@pytest.mark.parametrize("name", ["go2", "anymal_c", "solo12"])  # HyQ: test_hyq_crosses_the_stairs
def test_a_robot_crosses_its_stairs_without_touching_them_with_a_leg(name):  # about 1 min each: pytest -m slow
    pytest.importorskip("example_robot_data")
    robot = load(name)
    stairs = robot_defaults(robot).scenario("stairs")
    duration = crossing_time_s(stairs, robot)
    result = run_closed_loop(robot, None, stairs, loop=LoopSettings(duration_s=duration))
    figures = metrics(result, goal_x_m=stairs_goal_x_m(stairs, robot=robot), duration_s=duration)
    assert figures["success"] and figures["leg_contact_s"] == 0.0, figures
    assert figures["com_tracking_rms_m"] <= 0.03 * robot_defaults(robot).length_scale
    assert figures["pitch_tracking_rms_rad"] <= 0.05


@pytest.mark.slow
def test_a_pace_walks_ten_seconds(robot):  # about 10 s: pytest -m slow
    gait = robot_defaults(robot).gait("pace")
    result = run_closed_loop(
        robot, gait, scenario("flat"), PlannerSettings(velocity_w=(0.2, 0.0)), LoopSettings(duration_s=10.0)
    )
    figures = metrics(result, duration_s=10.0)
    assert figures["success"] and figures["distance_m"] >= 0.7 * 0.2 * 10.0, figures
    assert figures["fallback_steps"] == 0 and figures["unverified_steps"] == 0


@pytest.mark.slow
def test_a_turning_trot_turns_by_its_yaw_rate(robot):  # about 20 s: pytest -m slow
    gait = robot_defaults(robot).gait("trot")
    planner = PlannerSettings(velocity_w=(0.2, 0.0), yaw_rate_rad_s=0.3)
    result = run_closed_loop(robot, gait, scenario("flat"), planner, LoopSettings(duration_s=10.0))
    figures = metrics(result, duration_s=10.0)
    assert figures["success"] and figures["yaw_change_rad"] == pytest.approx(3.0, rel=0.25), figures
    assert figures["heading_tracking_rms_rad"] < 0.1


@pytest.mark.slow
def test_a_trot_follows_velocity_steps(robot):  # about 15 s: pytest -m slow
    gait = robot_defaults(robot).gait("trot")
    commands = ((0.0, 0.0, 0.0, 0.0), (1.0, 0.4, 0.0, 0.0), (5.0, 0.0, 0.0, 0.0))
    result = run_closed_loop(
        robot, gait, scenario("flat"), PlannerSettings(commands=commands), LoopSettings(duration_s=7.0)
    )
    assert metrics(result, duration_s=7.0)["success"]
    t, vx = result.log["t_s"], result.log["com_vel"][:, 0]
    cruising, stopped = (t > 2.5) & (t < 4.9), t > 6.0
    assert vx[cruising].mean() == pytest.approx(0.4, abs=0.05) and abs(vx[stopped].mean()) < 0.05
