"""The paper's comparisons (Sec. V), re-run in simulation: what ``footholds reproduce`` writes.

Runs on the stairs scenario (two 8 cm steps up, a landing, two down), crawl at 0.05 m/s: HyQ,
the paper's robot. Another robot runs the same experiment on the stairs, gait and speed scaled
to it (:func:`footholds.robot.robot_defaults`):

* ``zero``: convex references with L̇ = 0 (paper Fig. 5, left);
* ``nonlinear``: nonlinear references, the base orientation optimized (Fig. 5 right, Fig. 7);
* ``convex``: convex references with L̇ tracked, the paper's convex formulation (Fig. 7);

and the RF foothold patch on the first step (Fig. 6). Unless quick, it also runs the selector
experiment (:mod:`.selectors`): the robot's crawl over tilted stones, :data:`EXPERIMENT_TRIALS`
paired trials from seed :data:`EXPERIMENT_SEED` for the reference footholds, geometry alone and
geometry + the convex check, L̇ bounded at the robot's 3° bound for the crawl
(:data:`EXPERIMENT_PLANNER`; with L̇ free the check never moves a crawl's foothold there), two
trials at a time, and the convex angular modes' confusion matrices against the
nonlinear formulation on a quick sample (:mod:`.angular_modes`). The report puts the measured figures next to the paper's claims: the ratio of peak pitch rates (zero vs nonlinear), the ratio of lateral
CoM velocity amplitudes (convex vs nonlinear), the time per optimization next to 2.90 s and
12.78 s, and whether each run crossed the steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..closed_loop.metrics import metrics, stairs_goal_x_m
from ..closed_loop.planner import PlannerSettings
from ..closed_loop.simulate import LoopSettings, run_closed_loop
from ..io.files import write_bytes_atomic, write_json_atomic
from ..robot import RobotModel, hyq, robot_defaults
from ..selection.pipeline import evaluate_foothold_patch
from ..viz.experiment import plot_success_rates
from ..viz.patch import plot_patch
from ..viz.tracking import plot_comparison, plot_tracking
from . import angular_modes
from .selectors import run_experiment, selector_tables

RUNS = {
    "zero": PlannerSettings(angular="zero"),
    "nonlinear": PlannerSettings(formulation="nonlinear"),
    "convex": PlannerSettings(angular="tracked"),
}
PAPER = {"convex_s": 2.90, "nonlinear_s": 12.78}
EXPERIMENT_SELECTORS = ("nominal", "vfa", "vfa+convex")
EXPERIMENT_TRIALS, EXPERIMENT_SEED = 10, 100
"""The selector experiment of a full reproduction: trials per selector and the first seed."""
EXPERIMENT_PLANNER = PlannerSettings(angular="bounded")
"""The selector experiment's planner: L̇ bounded at the robot's bound for the gait
(:func:`~footholds.robot.defaults.angular_bound_nm`, a 3° tilt over a phase; HyQ's crawl 26.28 N m)."""
EXPERIMENT_WORKERS = 2
CROSS_CYCLES, QUICK_CYCLES = 11, 7.5
"""Simulated gait cycles: the whole crossing, or (quick) the two steps up (HyQ: 44 s, 30 s)."""


@dataclass(frozen=True, eq=False)
class Reproduction:
    """The runs' metrics and logs, the patch, and the figures' file names."""

    figures: dict[str, dict]
    logs: dict[str, dict]
    patch: object
    duration_s: float
    quick: bool
    robot: str = "hyq"
    speed_m_s: float = 0.05
    step_height_m: float = 0.08
    experiment: dict | None = None  # the selector experiment's summary (None: not run)
    angular_modes: str = ""  # the angular modes' confusion matrices, Markdown ("" : not run)


def reproduce(
    robot: RobotModel | None = None, quick: bool = False, progress=None, experiment_trials: int | None = None
) -> Reproduction:
    """Run the comparisons (module doc) for ``robot`` (default HyQ); ``quick`` climbs the two steps
    only and skips the selector experiment; ``experiment_trials`` its trials per selector
    (default :data:`EXPERIMENT_TRIALS`; 0 skips it)."""

    robot = robot or hyq()
    defaults = robot_defaults(robot)
    stairs, gait = defaults.stairs(), defaults.gait("crawl")
    start_xy = (defaults.stairs_start_x_m, 0.0)
    duration = (QUICK_CYCLES if quick else CROSS_CYCLES) * gait.period_s
    goal = stairs_goal_x_m(stairs, risers=2 if quick else None, robot=robot)
    figures, logs = {}, {}
    for name, settings in RUNS.items():
        if progress is not None:
            progress(name)
        result = run_closed_loop(robot, gait, stairs, settings, LoopSettings(duration_s=duration, start_xy_w=start_xy))
        figures[name] = metrics(result, goal_x_m=goal, duration_s=duration)
        logs[name] = result.log
    if progress is not None:
        progress("patch")
    patch = evaluate_foothold_patch(robot, gait, stairs, "RF", start_base_xy=start_xy, angular="zero", workers=2)
    speed = defaults.velocity_m_s
    trials = EXPERIMENT_TRIALS if experiment_trials is None else experiment_trials
    experiment = None
    if not quick and trials > 0:
        if progress is not None:
            progress("selector experiment")
        experiment = run_experiment(
            robot,
            gait,
            "tilted_stones",
            EXPERIMENT_SELECTORS,
            trials,
            EXPERIMENT_SEED,
            EXPERIMENT_PLANNER,
            workers=EXPERIMENT_WORKERS,
        )
    matrices = ""
    if not quick:
        if progress is not None:
            progress("angular modes against the NLP")
        rows = angular_modes.run(angular_modes.cases(quick=True), quick=True)
        matrices = "\n".join(
            angular_modes.confusion_markdown([r for r in rows if r.dynamic == dynamic], title)
            for dynamic, title in ((True, "Trots and paces"), (False, "Crawls"))
        )
    return Reproduction(
        figures, logs, patch, duration, quick, robot.name, speed, stairs.step_height_m, experiment, matrices
    )


def write_report(rep: Reproduction, out: Path) -> list[str]:
    """DIR/report.md and its figures; returns the file names written."""

    plot_comparison(
        {"L_dot = 0 (convex)": rep.logs["zero"], "nonlinear": rep.logs["nonlinear"]},
        out / "fig5_pitch_rate.png",
        ("pitch_rate", "pitch"),
    )
    plot_comparison(
        {"convex (L_dot tracked)": rep.logs["convex"], "nonlinear": rep.logs["nonlinear"]},
        out / "fig7_convex_vs_nonlinear.png",
        ("com_y", "com_vel_y", "pitch"),
    )
    p = rep.patch
    plot_patch(
        out / "fig6_patch.png",
        p.cells_w,
        p.geometry.safe,
        p.dynamics.evaluated,
        p.dynamics.feasible,
        p.dynamics.cost,
        p.nominal_w,
        p.selected_w,
        f"{rep.robot}, stairs, RF, L_dot = 0",
    )
    for name, log in rep.logs.items():
        plot_tracking(log, out / f"tracking_{name}.png", f"{rep.robot}, stairs, {name}")
    write_json_atomic(out / "metrics.json", rep.figures)
    extra = []
    if rep.experiment is not None:
        write_json_atomic(out / "experiment_summary.json", rep.experiment)
        plot_success_rates(rep.experiment, out / "experiment_success.png")
        extra = ["experiment_summary.json", "experiment_success.png"]
    write_bytes_atomic(out / "report.md", _markdown(rep).encode("utf-8"))
    return [
        "report.md",
        "metrics.json",
        "fig5_pitch_rate.png",
        "fig6_patch.png",
        "fig7_convex_vs_nonlinear.png",
        *(f"tracking_{name}.png" for name in rep.logs),
        *extra,
    ]


def _robot_line(rep: Reproduction) -> str:
    if rep.robot == "hyq":
        return "HyQ (example-robot-data URDF)"
    return (
        f"{rep.robot} (the paper's experiment is HyQ's; here its stairs, gait and speed scaled to {rep.robot}: "
        f"steps of {100 * rep.step_height_m:.3g} cm)"
    )


def _experiment_section(rep: Reproduction) -> str:
    """The selector experiment's section of the report (empty when it did not run)."""
    if rep.experiment is None:
        return ""
    e = rep.experiment
    lines = selector_tables(e, "experiment_success.png")
    return (
        f"## When the dynamic check changes the outcome\n\n{e['robot']} {e['gait']} over tilted stones "
        "(`footholds experiment`): the reference generator's footholds (nominal), the geometric checks alone "
        "(vfa) and the geometric checks with the convex dynamic check (vfa+convex), L̇ bounded at the crawl's 3° "
        f"bound ({e['angular_bound_nm']:g} N m). "
        + "\n".join(lines)
        + "\n\n`experiment_summary.json` holds every trial.\n\n"
    )


def _angular_section(rep: Reproduction) -> str:
    """The angular modes' confusion matrices (empty when they did not run)."""
    if not rep.angular_modes:
        return ""
    return (
        "## The convex angular modes against the nonlinear formulation\n\n"
        "A quick sample (`python examples/gait_angular_modes.py --quick`: a HyQ trot on flat ground, a Go2 trot "
        "on its stairs, a HyQ pace and a HyQ crawl, each swing leg on its nominal cell, a neighbour, an edge cell "
        "and a cell beyond the patch). TP: both feasible; FP: convex feasible, NLP infeasible. The full study "
        "(`python examples/gait_angular_modes.py`, `--stones`) is in docs/formulations.md.\n\n"
        f"{rep.angular_modes}\n"
    )


def _markdown(rep: Reproduction) -> str:
    f = rep.figures
    zero, nl, cv = f["zero"], f["nonlinear"], f["convex"]
    pitch_ratio = zero["peak_pitch_rate_rad_s"] / max(nl["peak_pitch_rate_rad_s"], 1e-12)
    rms_ratio = zero["pitch_rate_rms_rad_s"] / max(nl["pitch_rate_rms_rad_s"], 1e-12)
    lateral_ratio = cv["lateral_velocity_amplitude_m_s"] / max(nl["lateral_velocity_amplitude_m_s"], 1e-12)
    safe = rep.patch.geometry.safe
    infeasible = int((safe & ~rep.patch.dynamics.feasible).sum())
    what = "the two steps up" if rep.quick else "two steps up and two down"
    rows = "\n".join(
        f"| {name} | {'yes' if m['success'] else 'no'} | {m['distance_m']:.2f} | {100 * m['com_tracking_rms_m']:.2f} | "
        f"{m['pitch_tracking_rms_rad']:.4f} | {m['peak_pitch_rate_rad_s']:.3f} | {m['lateral_velocity_amplitude_m_s']:.3f} | "
        f"{1e3 * m['planner_time_per_step_s']['median']:.0f} / {1e3 * m['planner_time_per_step_s']['max']:.0f} | "
        f"{m['real_time_factor']:.2f} |"
        for name, m in f.items()
    )
    return f"""# The paper's comparisons in simulation

{_robot_line(rep)} in MuJoCo, crawl at {rep.speed_m_s:.3g} m/s over the stairs scenario ({what};
{rep.duration_s:.0f} s simulated), the closed loop of `footholds simulate`: re-planning at every
sub-horizon from the real footholds, the foothold chosen by VFA + the convex check nearest first,
references from the named formulation, a whole-body controller (force QP) at 500 Hz.

| run | crossed | distance [m] | CoM RMS [cm] | pitch RMS [rad] | peak pitch rate [rad/s] | lateral velocity amplitude [m/s] | planner ms/step (median / max) | real-time factor |
|---|---|---|---|---|---|---|---|---|
{rows}

## Fig. 5: pitch rate, L̇ = 0 against the nonlinear formulation

![pitch rate](fig5_pitch_rate.png)

The ratio of peak pitch rates is **{pitch_ratio:.2f}** (L̇ = 0 / nonlinear); the ratio of RMS pitch
rates is **{rms_ratio:.2f}** ({zero["pitch_rate_rms_rad_s"]:.3f} against {nl["pitch_rate_rms_rad_s"]:.3f} rad/s).
The paper shows a visibly larger pitch rate with L̇ = 0. A peak ratio far from the RMS ratio
comes from single spikes (touch-down impacts), not from the whole motion. Here both references
pitch the base with the stairs: the convex one follows the designed orientation, the nonlinear
one optimizes it but stays close to it. The controller tracks the orientation reference in
both cases, even when the convex plan assumed L̇ = 0, so the difference between the runs is
small.

## Fig. 6: the RF patch on the first step (L̇ = 0)

![patch](fig6_patch.png)

{int(safe.sum())} cells are geometrically safe; {infeasible} of them are dynamically infeasible
(black), which is the paper's observation.

## Fig. 7: convex against nonlinear on the stairs

![convex vs nonlinear](fig7_convex_vs_nonlinear.png)

The ratio of lateral CoM velocity amplitudes is **{lateral_ratio:.2f}** (convex / nonlinear). In the
paper the nonlinear formulation moves the way-points and reduces the lateral motion.

## Computation times

The planner's median time per step is {1e3 * cv["planner_time_per_step_s"]["median"]:.0f} ms with the
convex formulation and {1e3 * nl["planner_time_per_step_s"]["median"]:.0f} ms with the nonlinear one.
Each step includes the geometric checks, the dynamic foothold check and the reference solve over
two sub-horizons. The paper reports {PAPER["convex_s"]} s and {PAPER["nonlinear_s"]} s per
optimization.

{_experiment_section(rep)}{_angular_section(rep)}## Where this differs from the paper

These runs use this project's planner (FRG footholds, sway toward the support triangles, way-point
states from the commanded velocity) and controller. The paper used IIT's own planner and controller
on its HyQ simulation. Figures that depend on those choices are reported as measured, whether or
not they match the paper's. The tracking numbers come from a rigid controller that tracks the
references closely. How much the formulations differ therefore shows in the references themselves
(pitch rate, lateral velocity), not in tracking errors.
"""
