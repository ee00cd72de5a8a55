"""``footholds simulate``: the closed loop in MuJoCo, its metrics, figure, log and (optionally) video."""

from __future__ import annotations

import argparse
import io
import os
import sys
from pathlib import Path

import numpy as np

from ..closed_loop import LoopSettings, PlannerSettings, metrics, run_closed_loop
from ..closed_loop.metrics import stairs_goal_x_m
from ..closed_loop.simulate import FRAMES_PER_S
from ..closed_loop.trials import TRIAL_SCENARIOS, run_trials
from ..errors import ProblemError
from ..examples import gait_speed_m_s
from ..experiments.reproduce import CROSS_CYCLES, EXPERIMENT_TRIALS, reproduce, write_report
from ..io.files import write_bytes_atomic, write_json_atomic
from ..planning.path import MAX_YAW_RATE_RAD_S, CommandSchedule
from ..robot import robot_defaults
from ..validation import number
from ..viz.tracking import plot_tracking
from .common import (
    ANGULAR_CHOICES,
    SCENARIO_NAMES,
    add_robot_options,
    add_stairs_options,
    draw_bar,
    robot_fields,
    robot_model,
    start_x_m,
    terrain,
    terrain_fields,
)

FLAT_CRAWL_CYCLES = 2
"""Off the stairs a run lasts this many of the robot's crawl periods by default (HyQ 8 s)."""


def default_duration_s(robot, gait, scenario: str | None, speed_m_s: float) -> float:
    """The simulated time [s] of a run: on the stairs the crawl's :data:`CROSS_CYCLES` periods
    at the crawl speed (enough to cross them, HyQ 44 s), scaled to ``speed_m_s`` [m/s] and
    rounded up to whole periods of ``gait``; elsewhere :data:`FLAT_CRAWL_CYCLES` crawl periods
    (HyQ 8 s)."""
    defaults = robot_defaults(robot)
    if scenario != "stairs":
        return FLAT_CRAWL_CYCLES * defaults.crawl_period_s
    crawl_s = CROSS_CYCLES * defaults.crawl_period_s * defaults.velocity_m_s / max(speed_m_s, 1e-9)
    return float(np.ceil(crawl_s / gait.period_s - 1e-9) * gait.period_s)


def commands_argument(text: str) -> tuple[tuple[float, float, float, float], ...]:
    """``T:VX,VY,W;T:VX,VY,W;...`` as command rows (t [s], vx, vy [m/s], yaw rate [rad/s]) (argparse type)."""
    rows = []
    for item in text.split(";"):
        time_s, _, rest = item.partition(":")
        try:
            values = [float(time_s), *(float(part) for part in rest.split(","))]
        except ValueError:
            values = []
        if len(values) != 4 or not all(np.isfinite(values)):
            raise argparse.ArgumentTypeError(f"must be T:VX,VY,W items separated by ';', got {item!r}")
        rows.append(tuple(values))
    return tuple(rows)


def velocity_argument(text: str) -> tuple[float, float]:
    """``VX`` or ``VX,VY`` [m/s] as a pair (argparse type)."""
    parts = text.split(",")
    try:
        values = [float(part) for part in parts]
    except ValueError:
        values = []
    if len(values) not in (1, 2) or not all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"must be VX or VX,VY in m/s, got {text!r}")
    return (values[0], values[1] if len(values) == 2 else 0.0)


def add_simulate(sub) -> None:
    parser = sub.add_parser(
        "simulate",
        help="walk a quadruped (HyQ by default) in MuJoCo with the closed loop: planner, whole-body controller, physics",
        description="Run the paper's closed loop (Fig. 4) around MuJoCo: at every sub-horizon the planner "
        "re-plans one gait cycle from where the feet are, picks the next footholds (a crawl's swing leg, a trot's or "
        "a pace's pair: VFA, then the dynamic check nearest first, re-checked, a pair together) and solves the "
        "coming sub-horizons; a whole-body controller tracks the CoM and orientation references with a force QP "
        "(friction and torque limits) and moves the swing legs by inverse kinematics. Writes DIR/metrics.json, "
        "DIR/tracking.png (references vs robot), DIR/log.npz and, with --video, DIR/video.mp4.",
    )
    add_robot_options(parser)
    parser.add_argument(
        "--scenario",
        default="stairs",
        choices=SCENARIO_NAMES,
        help="terrain (default: stairs, the paper's scaled to the robot: for HyQ two 8 cm steps up and down, "
        "first riser at x = 0.8 m)",
    )
    parser.add_argument(
        "--terrain",
        metavar="FILE",
        help="a terrain file instead of --scenario (as for patch: a description, a saved .npz, a GeoTIFF, a ROS 2 "
        "bag of grid_map messages; unknown cells take the nearest known height in MuJoCo)",
    )
    parser.add_argument(
        "--start-x", type=float, metavar="X", help="base x at the start [m] (default: 0, or the stairs' start on them)"
    )
    add_stairs_options(parser)
    parser.add_argument(
        "--formulation",
        default="convex",
        choices=["convex", "nonlinear"],
        help="the reference trajectories: convex (default) or nonlinear (base orientation optimized)",
    )
    parser.add_argument(
        "--angular",
        choices=ANGULAR_CHOICES,
        help="angular mode of the convex problems (default: the gait's: tracked for a crawl; bounded at the "
        "robot's bound, a 3-degree tilt within one swing, for a trot or a pace: HyQ 73 N m)",
    )
    parser.add_argument("--angular-bound", type=float, metavar="NM", help="angular_bound [N m] for --angular bounded")
    parser.add_argument(
        "--gait",
        default="crawl",
        choices=["crawl", "trot", "pace"],
        help="crawl (duty 0.9, HyQ period 4 s; default), trot or pace (duty 0.6, HyQ period 0.6 s): the periods "
        "scale with the square root of the robot's leg length",
    )
    parser.add_argument(
        "--velocity",
        type=velocity_argument,
        metavar="VX[,VY]",
        help="commanded velocity [m/s] in the heading frame (default: the robot's, HyQ crawl 0.05, trot and pace "
        "0.2, along x)",
    )
    parser.add_argument(
        "--yaw-rate",
        type=float,
        default=0.0,
        metavar="W",
        help="commanded yaw rate [rad/s] (default 0): the heading turns and the velocity with it",
    )
    parser.add_argument(
        "--commands",
        type=commands_argument,
        metavar="T:VX,VY,W;...",
        help="commands that change over time instead of --velocity and --yaw-rate: from gait time T [s] on, the "
        "velocity VX, VY [m/s] in the heading frame and the yaw rate W [rad/s], e.g. '0:0,0,0;1:0.4,0,0;5:0,0,0' "
        "(velocity steps 0 -> 0.4 -> 0 m/s)",
    )
    parser.add_argument(
        "--duration",
        type=float,
        metavar="S",
        help=f"simulated time [s] (default: on stairs enough to cross them, HyQ's crawl {CROSS_CYCLES * 4:g} s, "
        f"shorter at higher speeds; elsewhere {FLAT_CRAWL_CYCLES} crawl periods, HyQ 8 s)",
    )
    parser.add_argument("--out", default="sim_out", metavar="DIR", help="output folder (default: sim_out)")
    parser.add_argument(
        "--trials",
        type=int,
        metavar="N",
        help="with --randomize (stairs, flat or tilted_stones): run N seeded variations (friction 0.5-1.0, on the "
        "tilted stones 0.3-0.5 for the platforms and for each stone, and the stones; on the stairs step height "
        "6-10 cm and tread depth +-20%% for HyQ; "
        "a lateral push of up to 50 N for 0.1 s, noise on the base state) and write the success rate and the "
        "failures' seeds to DIR/metrics.json",
    )
    parser.add_argument("--randomize", action="store_true", help="randomize each trial (see --trials)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the first trial (default 0)")
    parser.add_argument(
        "--video",
        action="store_true",
        help="also render DIR/video.mp4 offscreen (MUJOCO_GL=egl unless set or a display is there; "
        'needs pip install "footholds[video]")',
    )


def add_reproduce(sub) -> None:
    parser = sub.add_parser(
        "reproduce",
        help="re-run the paper's comparisons in simulation and write a report with figures",
        description="Run the stairs crossing with L_dot = 0, with the nonlinear formulation and with the convex one "
        "(L_dot tracked), and the RF foothold patch; write DIR/report.md with the paper's Fig. 5 (pitch rate), Fig. 6 "
        "(patch), Fig. 7 (convex vs nonlinear), the computation times next to the paper's, whether each run "
        "crossed the two steps up and down, and the selector experiment over tilted stones (reference footholds, "
        "geometry alone, geometry + dynamic check; footholds experiment) and the convex angular modes' confusion "
        "matrices against the nonlinear formulation on a quick sample; DIR/metrics.json holds every run's "
        "metrics. The paper's experiment is "
        "HyQ's; with --robot or --urdf the same runs on that robot's scaled stairs.",
    )
    add_robot_options(
        parser, "the robot of the experiment: the paper's runs on its scaled stairs, gait and speed (default: hyq)"
    )
    parser.add_argument("--out", default="reproduce_out", metavar="DIR", help="output folder (default: reproduce_out)")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="climb the two steps only (7.5 gait cycles simulated instead of 11: HyQ 30 s instead of 44) and skip "
        "the selector experiment and the confusion matrices",
    )
    parser.add_argument(
        "--experiment-trials",
        type=int,
        default=EXPERIMENT_TRIALS,
        metavar="N",
        help=f"paired trials per selector of the selector experiment on tilted stones (default {EXPERIMENT_TRIALS}; "
        "0 skips it; HyQ: 40 s simulated a trial)",
    )


def run_reproduce(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ProblemError("--out", f"{out} exists and is not a folder")
    number(args.experiment_trials, "--experiment-trials", low=0, high=1000, integer=True)
    rep = reproduce(robot_model(args), quick=args.quick, progress=_say, experiment_trials=args.experiment_trials)
    out.mkdir(parents=True, exist_ok=True)
    written = write_report(rep, out)
    for name, m in rep.figures.items():
        print(
            f"  {name:10} crossed {'yes' if m['success'] else 'no '}  peak pitch rate {m['peak_pitch_rate_rad_s']:.3f} rad/s  "
            f"lateral velocity amplitude {m['lateral_velocity_amplitude_m_s']:.3f} m/s  "
            f"planner {1e3 * m['planner_time_per_step_s']['median']:.0f} ms/step"
        )
    print(f"wrote {', '.join(str(out / name) for name in written)}")
    return 0


def run_simulate(args: argparse.Namespace) -> int:
    if args.video and "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "egl"  # offscreen; must be set before mujoco is imported

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ProblemError("--out", f"{out} exists and is not a folder")
    if args.duration is not None:
        number(args.duration, "--duration", low=0.5, high=600.0)
    if args.angular == "bounded" and args.angular_bound is None:
        raise ProblemError("--angular-bound", "--angular bounded needs a bound [N m]")
    if args.video:
        _video_writer()  # fails now, not after the run, if the encoder is missing
    if args.trials is not None or args.randomize:
        if args.terrain or args.start_x is not None:
            raise ProblemError(
                "--terrain" if args.terrain else "--start-x", "randomized trials walk their own courses (--scenario)"
            )
        return _run_trials(args, out)
    robot = robot_model(args)
    gait = robot_defaults(robot).gait(args.gait)
    ground = terrain(args, robot)
    planner = _planner(args, robot, gait)
    speed = planner.top_speed_m_s
    scenario = None if args.terrain else args.scenario  # a terrain file is none of the scenarios
    duration = default_duration_s(robot, gait, scenario, speed) if args.duration is None else args.duration
    start_x = 0.0 if scenario is None and args.start_x is None else start_x_m(args, robot)
    loop = LoopSettings(duration_s=duration, start_xy_w=(start_x, 0.0))
    frames = [] if args.video else None
    result = run_closed_loop(robot, gait, ground, planner, loop, progress=_progress, frames=frames)
    goal = stairs_goal_x_m(ground, robot=robot) if scenario == "stairs" else None
    figures = metrics(result, goal_x_m=goal, duration_s=duration)
    figures["settings"] = {
        **robot_fields(args, robot),
        **terrain_fields(args, ground),
        "formulation": args.formulation,
        "angular": planner.angular,
        "angular_bound_nm": planner.angular_bound_nm,
        "gait": args.gait,
        "velocity_m_s": list(planner.velocity_w),
        "yaw_rate_rad_s": planner.yaw_rate_rad_s,
        "commands": None if planner.commands is None else [list(row) for row in planner.commands],
        "duration_s": duration,
        "start_x_m": start_x,
        "goal_x_m": goal,
    }
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "metrics.json", figures)
    where = args.terrain or args.scenario
    plot_tracking(result.log, out / "tracking.png", f"{where}, {args.formulation}, {planner.angular}")

    buffer = io.BytesIO()
    np.savez_compressed(buffer, **result.log)
    write_bytes_atomic(out / "log.npz", buffer.getvalue())
    written = ["metrics.json", "tracking.png", "log.npz"]
    if frames is not None:
        _write_video(out / "video.mp4", frames)
        written.append("video.mp4")
    verdict = ("crossed" if scenario == "stairs" else "success") if figures["success"] else "FAILED"
    print(
        f"{where}: {verdict} — {figures['distance_m']:.2f} m in {figures['duration_s']:.1f} s, CoM tracking "
        f"RMS {100 * figures['com_tracking_rms_m']:.2f} cm, pitch RMS {figures['pitch_tracking_rms_rad']:.4f} rad, "
        f"planner {1e3 * figures['planner_time_per_step_s']['median']:.0f} ms/step (max "
        f"{1e3 * figures['planner_time_per_step_s']['max']:.0f}), {figures['real_time_factor']:.2f}x real time"
    )
    print(f"wrote {', '.join(str(out / name) for name in written)}")
    return 0


def _run_trials(args: argparse.Namespace, out: Path) -> int:
    if args.trials is None or not args.randomize:
        raise ProblemError("--trials", "--trials N and --randomize go together")
    if args.scenario not in TRIAL_SCENARIOS:
        raise ProblemError(
            "--scenario", f"randomized trials walk {' or '.join(TRIAL_SCENARIOS)}; got {args.scenario!r}"
        )
    if args.video or args.duration is not None:
        raise ProblemError("--trials", "trials choose their own duration and write no video")
    if args.step_height is not None or args.tread is not None:
        raise ProblemError(
            "--step-height" if args.step_height is not None else "--tread", "trials draw their own stairs"
        )
    count = number(args.trials, "--trials", low=1, high=1000, integer=True)
    robot = robot_model(args)
    gait = robot_defaults(robot).gait(args.gait)
    planner = _planner(args, robot, gait)

    def report(done: int, total: int, ok: bool) -> None:
        print(
            f"  trial {done}/{total} (seed {args.seed + done - 1}): {'crossed' if ok else 'FAILED'}",
            file=sys.stderr,
            flush=True,
        )

    summary = run_trials(robot, gait, planner, count, args.seed, progress=report, scenario=args.scenario)
    summary["settings"] = {
        **robot_fields(args, robot),
        "scenario": args.scenario,
        "velocity_m_s": list(planner.velocity_w),
        "yaw_rate_rad_s": planner.yaw_rate_rad_s,
        "formulation": args.formulation,
        "angular": planner.angular,
        "angular_bound_nm": planner.angular_bound_nm,
        "gait": args.gait,
        "seed": args.seed,
    }
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "metrics.json", summary)
    walks = "crossings" if args.scenario == "stairs" else "walks"
    print(
        f"{summary['successes']}/{count} {walks} ({args.gait}, {args.formulation}); "
        f"failed seeds: {summary['failed_seeds'] or 'none'}"
    )
    print(f"wrote {out / 'metrics.json'}")
    return 0


def _planner(args: argparse.Namespace, robot, gait) -> PlannerSettings:
    """The planner of ``args``: the formulation, the angular mode (the gait's when not given,
    :meth:`PlannerSettings.for_gait`) and the commands (the robot's speed for the gait when
    ``--velocity`` is not given)."""
    number(args.yaw_rate, "--yaw-rate", low=-MAX_YAW_RATE_RAD_S, high=MAX_YAW_RATE_RAD_S)
    if args.commands is not None:
        if args.velocity is not None or args.yaw_rate != 0.0:
            raise ProblemError("--commands", "replaces --velocity and --yaw-rate: give one or the other")
        try:
            CommandSchedule.of(args.commands)  # a malformed schedule fails now, named
        except ProblemError as error:
            raise ProblemError("--commands", error.reason) from None
        for row in args.commands:
            for value in row[1:3]:
                number(value, "--commands", low=-10.0, high=10.0)
            number(row[3], "--commands", low=-MAX_YAW_RATE_RAD_S, high=MAX_YAW_RATE_RAD_S)
    if args.velocity is not None:
        for value in args.velocity:
            number(value, "--velocity", low=-10.0, high=10.0)
    velocity = args.velocity if args.velocity is not None else (gait_speed_m_s(robot, args.gait), 0.0)
    return PlannerSettings(
        formulation=args.formulation,
        angular=args.angular,
        angular_bound_nm=args.angular_bound,
        velocity_w=velocity,
        yaw_rate_rad_s=args.yaw_rate,
        commands=args.commands,
    ).for_gait(robot, gait)


def _say(name: str) -> None:
    print(f"reproduce: {name}", file=sys.stderr, flush=True)


def _progress(done_s: float, total_s: float) -> None:
    if sys.stderr.isatty() and (int(done_s * 1000) % 500 == 0 or done_s >= total_s):
        draw_bar("simulating", done_s, total_s, f"{done_s:5.1f}/{total_s:.1f} s")


def _video_writer():
    try:
        import imageio.v2 as imageio  # optional (footholds[video])
    except ImportError:
        raise ProblemError("--video", 'needs imageio and its ffmpeg plugin: pip install "footholds[video]"') from None
    return imageio


def _write_video(path: Path, frames: list) -> None:
    encoded = _video_writer().mimwrite("<bytes>", frames, format="mp4", fps=FRAMES_PER_S, macro_block_size=1)
    write_bytes_atomic(path, encoded)
