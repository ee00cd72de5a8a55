"""When does the dynamic check change the outcome? Paired closed-loop trials of foothold
selectors (what ``footholds experiment`` runs and writes).

Every selector (:data:`~footholds.closed_loop.planner.SELECTORS`: ``nominal``, ``vfa``,
``vfa+convex``, ``vfa+nonlinear``) walks the same randomized trials
(:mod:`footholds.closed_loop.trials`): trial ``i`` of every selector has the seed ``seed + i``,
so the same terrain (the stones of a ``tilted_stones`` seed, the stairs' steps), friction, push
and state noise. Only the choice of each swing leg's foothold differs; every selector's
references are solved alike. Selectors are then compared pairwise by McNemar's exact test on
the discordant seeds (one selector succeeds, the other fails): under the null hypothesis that
both succeed equally often, the discordant pairs split as a fair coin, and the two-sided p-value
is that of a binomial test of the split.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

from ..closed_loop.planner import SELECTORS, PlannerSettings
from ..closed_loop.trials import TRIAL_SCENARIOS, course, draw, run_trial
from ..errors import ProblemError
from ..gait import Gait
from ..io.files import write_bytes_atomic, write_json_atomic
from ..robot import RobotModel, robot_defaults
from ..validation import choice, number
from ..viz.experiment import plot_success_rates
from .forked import forked_map

SLIP_M = 0.02
"""A stance whose foot slides more than this [m] counts as a slip."""


def mcnemar_exact(a_succeeded: Sequence[bool], b_succeeded: Sequence[bool]) -> dict:
    """McNemar's exact test on paired outcomes: ``a_only`` seeds where only A succeeded,
    ``b_only`` where only B did, and the two-sided p-value of a fair split of the discordant
    pairs (1.0 without any)."""
    if len(a_succeeded) != len(b_succeeded):
        raise ProblemError(
            "trials", f"paired outcomes need equal counts, got {len(a_succeeded)} and {len(b_succeeded)}"
        )
    a_only = sum(bool(a) and not bool(b) for a, b in zip(a_succeeded, b_succeeded))
    b_only = sum(bool(b) and not bool(a) for a, b in zip(a_succeeded, b_succeeded))
    n, k = a_only + b_only, min(a_only, b_only)
    p = 1.0 if n == 0 else min(1.0, 2.0 * sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n)
    return {"a_only": a_only, "b_only": b_only, "p_value": p}


def failure_cause(trial: dict) -> str | None:
    """Why a trial failed, from its metrics, None if it succeeded: "fell" (the trunk touched,
    the base sank below the fall height, or the robot left the map) or "did not arrive"
    (standing at the end, short of the goal), with when and how far it got and, before it, a
    foot that slid more than :data:`SLIP_M` or a leg that touched the ground."""
    if trial["success"]:
        return None
    how = "fell" if trial["fell"] else "did not arrive"
    if trial.get("left_map"):
        how = "fell off the map"
    text = f"{how} after {trial['duration_s']:.1f} s, {trial['distance_m']:.2f} m in"
    signs = []
    if trial["foot_slip_m"]["max"] > SLIP_M:
        signs.append(f"a foot slid {100 * trial['foot_slip_m']['max']:.1f} cm")
    if trial["leg_contact_s"] > 0.0:
        signs.append(f"a leg touched the ground for {trial['leg_contact_s']:.2f} s")
    return text + (f" ({'; '.join(signs)})" if signs else "")


def run_experiment(
    robot: RobotModel,
    gait: Gait | None,
    scenario: str,
    selectors: Sequence[str],
    trials: int,
    seed: int = 0,
    planner: PlannerSettings | None = None,
    progress: Callable[[str, int, int, bool], None] | None = None,
    workers: int = 1,
) -> dict:
    """The paired trials of every selector (module doc); the summary ``summary.json`` holds.

    Args:
        robot, gait: The robot and its gait (None: the robot's crawl).
        scenario: One of :data:`~footholds.closed_loop.trials.TRIAL_SCENARIOS`.
        selectors: Names from :data:`~footholds.closed_loop.planner.SELECTORS`, each once.
        trials: Trials per selector (seeds ``seed .. seed + trials - 1``).
        planner: The other planner settings (velocity, angular mode, ...), the same for every
            selector; its ``selector`` is replaced.
        progress: Called after each trial with (selector, done, total, success), in trial order.
        workers: Processes that walk the trials (forked from this one; each trial is
            independent and deterministic, so the outcomes are the same for any count).
    """
    choice(scenario, "scenario", TRIAL_SCENARIOS)
    if not selectors:
        raise ProblemError("selectors", f"name at least one of {list(SELECTORS)}")
    for name in selectors:
        choice(name, "selectors", SELECTORS)
    if len(set(selectors)) != len(selectors):
        raise ProblemError("selectors", f"each selector once, got {list(selectors)}")
    count = number(trials, "trials", low=1, high=10_000, integer=True)
    first = number(seed, "seed", low=0, high=2**31 - 1, integer=True)
    processes = number(workers, "workers", low=1, high=64, integer=True)
    defaults = robot_defaults(robot)
    gait = defaults.gait("crawl") if gait is None else gait
    planner = planner or PlannerSettings()
    duration = course(robot, gait, draw(first, 1.0, robot, scenario), planner, scenario).duration_s
    setups = [draw(first + i, duration, robot, scenario) for i in range(count)]
    work = [(robot, gait, setup, replace(planner, selector=name), scenario) for name in selectors for setup in setups]
    runs: dict[str, list[dict]] = {name: [] for name in selectors}
    for (_, _, _, settings, _), trial in zip(work, forked_map(_walk, work, processes)):
        runs[settings.selector].append(trial)
        if progress is not None:
            progress(settings.selector, len(runs[settings.selector]), count, trial["success"])
    summary = {
        "scenario": scenario,
        "gait": gait.name,
        "robot": robot.name,
        "seed": first,
        "trials": count,
        "duration_s": duration,
        **_angular(planner.for_robot(robot).for_gait(robot, gait)),
        "selectors": {name: _selector_summary(runs[name]) for name in selectors},
        "comparisons": [
            {"a": a, "b": b, **mcnemar_exact(*([t["success"] for t in runs[x]] for x in (a, b)))}
            for i, a in enumerate(selectors)
            for b in selectors[i + 1 :]
        ],
        "per_trial": {name: runs[name] for name in selectors},
    }
    return summary


def _walk(args: tuple) -> dict:
    """One trial of the experiment: ``run_trial(*args)``."""
    return run_trial(*args)


def _angular(planner: PlannerSettings) -> dict:
    """The angular mode every selector's problems were posed in, and its bound [N m] (None
    unless bounded)."""
    bound = planner.angular_bound_nm if planner.angular == "bounded" else None
    return {"angular": planner.angular, "angular_bound_nm": bound}


def _selector_summary(trials: list[dict]) -> dict:
    successes = [t["success"] for t in trials]
    return {
        "trials": len(trials),
        "successes": int(sum(successes)),
        "success_rate": sum(successes) / len(trials),
        "failed_seeds": [t["setup"]["seed"] for t in trials if not t["success"]],
        "falls": int(sum(t["fell"] for t in trials)),
        "slips": int(sum(_slips(t) for t in trials)),
        "leg_contact_s": float(sum(t["leg_contact_s"] for t in trials)),
        "unverified_steps": int(sum(t["unverified_steps"] for t in trials)),
        "fallback_steps": int(sum(t["fallback_steps"] for t in trials)),
        "planning_steps": int(sum(t["planning_steps"] for t in trials)),
        "moved_steps": int(sum(t["moved_steps"] for t in trials)),
        "failures": {str(t["setup"]["seed"]): failure_cause(t) for t in trials if not t["success"]},
    }


def _slips(trial: dict) -> int:
    """1 if a stance of the trial slid more than :data:`SLIP_M`, else 0."""
    return int(trial["foot_slip_m"]["max"] > SLIP_M)


def write_experiment(summary: dict, out_dir: str | Path) -> list[Path]:
    """``summary.json``, ``report.md`` (the table, the comparisons, each failure's cause) and
    ``success.png`` (success rate per selector) in ``out_dir``; returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "summary.json", out / "success.png", out / "report.md"]
    write_json_atomic(paths[0], summary)
    plot_success_rates(summary, paths[1])
    write_bytes_atomic(paths[2], report_markdown(summary).encode())
    return paths


def report_markdown(summary: dict) -> str:
    """The experiment's report in Markdown: what ran, the table, the paired comparisons and the
    failures."""
    lines = [
        f"# Foothold selectors: {summary['robot']} {summary['gait']} on {summary['scenario']}",
        "",
        *selector_tables(summary, "success.png"),
        "",
        "## Failures",
        "",
    ]
    failures = [
        (name, seed, cause) for name, s in summary["selectors"].items() for seed, cause in s["failures"].items()
    ]
    if not failures:
        lines.append("None.")
    for name, seed, cause in failures:
        lines.append(f"- {name}, seed {seed}: {cause}")
    return "\n".join(lines) + "\n"


def selector_tables(summary: dict, figure: str) -> list[str]:
    """Markdown lines: what ran, the figure ``figure``, the table per selector and the paired
    comparisons (McNemar's exact test)."""
    lines = [
        f"{summary['trials']} paired trials per selector (seeds {summary['seed']}–"
        f"{summary['seed'] + summary['trials'] - 1}; {summary['duration_s']:g} s each): the same terrain, "
        "friction, push and state noise for every selector.",
        "",
        f"![success rate per selector]({figure})",
        "",
        "| selector | successes | success rate | falls | slips | leg contact [s] | unverified steps "
        "| steps moved by the check | failed seeds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, s in summary["selectors"].items():
        failed = ", ".join(str(x) for x in s["failed_seeds"]) or "—"
        moved = f"{s['moved_steps']} of {s['planning_steps']}" if "moved_steps" in s else "—"
        lines.append(
            f"| {name} | {s['successes']}/{s['trials']} | {100 * s['success_rate']:.0f} % | {s['falls']} | "
            f"{s['slips']} | {s['leg_contact_s']:.2f} | {s['unverified_steps']} | {moved} | {failed} |"
        )
    lines += ["", "Paired comparisons (McNemar's exact test):", ""]
    lines += ["| A | B | only A succeeded | only B succeeded | p-value |", "|---|---|---|---|---|"]
    for c in summary["comparisons"]:
        lines.append(f"| {c['a']} | {c['b']} | {c['a_only']} | {c['b_only']} | {c['p_value']:.3g} |")
    return lines
