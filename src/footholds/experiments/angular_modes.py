"""Which convex angular mode agrees with the nonlinear formulation: the study behind
``examples/gait_angular_modes.py`` (and the quick sample ``footholds reproduce`` reports).

Transition problems of one gait cycle are planned as the closed loop plans them
(:func:`footholds.planning.plan_setup`, ``cycles=1``): HyQ trots at 0.2, 0.3 and 0.4 m/s and a
pace at 0.2 m/s, Go2 a trot and a pace at 0.4 m/s and, for comparison, each robot's crawl; on
flat ground and on the robot's stairs at three start positions (paces: one). In each, every leg
of the pair that lifts off first is moved, one at a time, to cells around its nominal foothold
(:func:`cell_offsets`): the nominal, its eight neighbours (HyQ 2 cm), four cells at the patch's
edge (HyQ 14 cm) and four beyond the patch, twice as far.

``--stones`` samples HyQ's crawl on tilted stones instead
(:class:`~footholds.terrain.scenarios.TiltedStones`, the randomized trials' course of
:func:`~footholds.closed_loop.trials.stones_course` with tilts from 0°): seeds 0-3 at friction 0.4 (every stone too), the base at
four positions over the stones, the planner's friction the pyramid inscribed in that cone and
its 3 cm edge margin there: where a free L_dot (``tracked``) may say yes to a stone no rotation
of the base stands on.

Each problem is solved by the convex QP in every angular mode — ``tracked``, ``bounded`` at fixed
bounds and at the robot's own bound for a tolerated tilt (:func:`robot_bound_nm`), ``zero`` — and
by the nonlinear formulation with L_dot tied to the base rotation (CasADi + IPOPT, angular mode
``tracked``), the reference. IPOPT starts from the convex solution; where that ends without a
solution it starts again from the hover guess, and the problem is NLP-feasible when either start
converges. Any other ending is an NLP-infeasible verdict, counted as solver trouble when it was
not IPOPT's own infeasibility report (iteration limit, "acceptable" level, restoration failure).
Every feasible answer, convex or nonlinear, is re-checked by ``verify()``. For each problem the
least bound the convex QP accepts is found by bisection and expressed as a tilt.

The report: one confusion matrix per mode and robot (convex feasible/infeasible x NLP
feasible/infeasible) for the trots and paces and for the crawls, the convex solve time per
problem (a structure's first solve, which builds its functions, not timed), the NLP's time (both
starts), and the critical tilts.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..closed_loop.planner import next_swing_legs
from ..closed_loop.trials import STONES_EDGE_MARGIN_M, stones_course
from ..feasibility.convex.solve import solve_convex
from ..feasibility.model.dynamics import inscribed_pyramid_friction
from ..feasibility.problem import TransitionProblem
from ..feasibility.status import Status
from ..planning import plan_setup
from ..robot import load, robot_defaults
from ..selection.dynamic import with_foothold
from ..terrain import scenario
from .forked import forked_map

ROBOT_TILTS_DEG = (1.0, 2.0, 3.0, 4.0)
"""Tolerated base tilts [deg] behind the robot's own L_dot bounds (see :func:`robot_bound_nm`)."""

FIXED_BOUNDS_NM = (5.0, 10.0, 25.0, 50.0, 100.0)
"""Fixed L_dot bounds [N m] of the "bounded" mode, the same for every robot."""

NLP_TROUBLE = frozenset(
    {
        Status.MAX_ITERATIONS,
        Status.TIME_LIMIT,
        Status.RESTORATION_FAILED,
        Status.NUMERICAL_ERROR,
        Status.SOLVER_ERROR,
        Status.ACCEPTABLE,
        Status.INACCURATE,
    }
)
"""Nonlinear endings that are solver trouble, not IPOPT's own infeasibility report."""


def robot_bound_nm(robot, gait, tilt_rad: float) -> float:
    """The robot's own L_dot bound [N m] for a tolerated tilt ``tilt_rad``: the peak L_dot of the
    smoothest rotation out to ``tilt_rad`` and back within one swing, about the base's axis of
    least inertia.

    theta(t) = tilt (1 - cos(2 pi t / T)) / 2 starts and ends at rest, so its peak angular
    acceleration is 2 pi^2 tilt / T^2 and b = 2 pi^2 I_min tilt / T^2, with I_min the smallest
    principal moment of the base inertia (roll for a quadruped: the axis an unmodelled moment
    turns most) and T = (1 - duty factor) x period the swing duration (a trot's or pace's
    two-foot phase). It scales with the robot (I_min / T^2), not with its name.
    """
    inertia_min = float(np.linalg.eigvalsh(np.asarray(robot.inertia_body, dtype=float)).min())
    swing_s = (1.0 - gait.duty_factor) * gait.period_s
    return 2.0 * math.pi**2 * inertia_min * tilt_rad / swing_s**2


@dataclass(frozen=True)
class Case:
    """One planned cycle: a robot's gait at a speed on a terrain, its base starting at x."""

    robot: str
    gait: str
    speed_m_s: float
    terrain: str
    start_x_m: float
    seed: int = 0  # the stones' (tilted_stones)

    @property
    def label(self) -> str:
        seed = f" seed {self.seed}" if self.terrain == "tilted_stones" else ""
        return f"{self.robot} {self.gait} {self.speed_m_s:g} m/s {self.terrain}{seed} x0={self.start_x_m:.2f}"

    @property
    def dynamic(self) -> bool:
        return self.gait in ("trot", "pace")


@dataclass(frozen=True, eq=False)
class Sample:
    """One transition problem: ``case``'s cycle with ``leg`` on the cell ``offset_cells`` (in
    patch cells along x and y) from its nominal foothold."""

    case: Case
    leg: str
    offset_cells: tuple[int, int]
    problem: TransitionProblem
    modes: tuple[tuple[str, str, float | None], ...]  # (name, angular, bound [N m])
    beyond: bool = False  # the cell lies outside the patch
    unit_bound_nm: float = 1.0  # the robot's bound for a 1 rad tilt: N m per rad of tolerated tilt


@dataclass(frozen=True)
class Verdict:
    """One formulation's answer on one sample."""

    feasible: bool
    status: str
    time_s: float
    verified: bool | None = None  # None where not feasible (nothing to verify)
    start: str = ""  # the NLP's start that converged ("convex" or "hover")
    peak_l_dot_nm: float = float("nan")


@dataclass(frozen=True)
class Row:
    """All verdicts on one sample."""

    label: str
    dynamic: bool
    convex: dict[str, Verdict]
    nonlinear: Verdict
    trouble: bool = False  # the NLP ended with solver trouble, not an infeasibility report
    mode_labels: tuple[str, ...] = field(default=())
    beyond: bool = False
    critical_tilt_deg: float = float("inf")  # the least tolerated tilt the convex QP accepts


def cases(quick: bool) -> list[Case]:
    """The planned cycles of the sample (module doc); ``quick``: a trot, a pace and a crawl."""
    if quick:
        return [
            Case("hyq", "trot", 0.3, "flat", 0.0),
            Case("go2", "trot", 0.4, "stairs", _stairs_starts("go2")[1]),
            Case("hyq", "pace", 0.2, "flat", 0.0),
            Case("hyq", "crawl", 0.05, "flat", 0.0),
        ]
    go2_crawl = robot_defaults(load("go2")).velocity_m_s
    runs = [("hyq", "trot", 0.2), ("hyq", "trot", 0.3), ("hyq", "trot", 0.4), ("hyq", "pace", 0.2)]
    runs += [("go2", "trot", 0.4), ("go2", "pace", 0.4), ("hyq", "crawl", 0.05), ("go2", "crawl", go2_crawl)]
    out = []
    for robot, gait, speed in runs:
        # Paces: flat and the stairs walk's start only (every pace the NLP is given refutes it,
        # and its infeasible NLPs are the slowest of the sample).
        starts = _stairs_starts(robot)[:1] if gait == "pace" else _stairs_starts(robot)
        out.append(Case(robot, gait, speed, "flat", 0.0))
        out += [Case(robot, gait, speed, "stairs", x) for x in starts]
    return out


STONES_FRICTION = 0.4
"""The tilted stones' friction (Coulomb) in the ``--stones`` sample."""


def stones_cases() -> list[Case]:
    """HyQ's crawl over tilted stones: seeds 0-3, the base at four positions over the field."""
    speed = robot_defaults(load("hyq")).velocity_m_s
    return [Case("hyq", "crawl", speed, "tilted_stones", x, seed) for seed in range(4) for x in (0.4, 0.6, 0.8, 1.0)]


def _stairs_starts(robot_name: str) -> list[float]:
    """Base start positions on the robot's stairs [m]: its walk's start and two more, half a
    tread apart (the feet then stand before, on and past the first risers)."""
    defaults = robot_defaults(load(robot_name))
    return [round(defaults.stairs_start_x_m + k * defaults.stairs_tread_m, 3) for k in (0.0, 0.5, 1.0)]


def cell_offsets(patch_cells: int, quick: bool = False) -> list[tuple[int, int]]:
    """Cells around a swing leg's nominal foothold, in patch cells along x and y: the nominal,
    its eight neighbours, four cells at the patch's edge and four beyond it, twice as far (HyQ
    28 cm: never a candidate of the loop, there to find footholds the NLP refutes); ``quick``:
    the nominal, one neighbour, one edge and one beyond cell."""
    edge = patch_cells // 2
    if quick:
        return [(0, 0), (1, 1), (edge, 0), (0, -2 * edge)]
    ring = [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)]
    axes = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    return [(0, 0), *ring, *((edge * i, edge * j) for i, j in axes), *((2 * edge * i, 2 * edge * j) for i, j in axes)]


def samples(case: Case, modes_for, quick: bool = False) -> list[Sample]:
    """The case's transition problems: each leg of the first swing pair (``quick``: the first
    leg) on each cell of :func:`cell_offsets`."""
    robot = load(case.robot)
    defaults = robot_defaults(robot)
    gait = defaults.gait(case.gait)
    extra = {}
    if case.terrain == "tilted_stones":
        terrain = stones_course(robot, gait, case.speed_m_s, case.seed, STONES_FRICTION, None, 0.0).terrain  # uniform
        extra = dict(friction=inscribed_pyramid_friction(STONES_FRICTION), edge_margin_m=STONES_EDGE_MARGIN_M)
    else:
        terrain = scenario("flat") if case.terrain == "flat" else defaults.stairs()
    setup = plan_setup(
        robot, gait, terrain, velocity_w=(case.speed_m_s, 0.0), cycles=1, start_base_xy=(case.start_x_m, 0.0), **extra
    )
    t0 = setup.state_times_s[0]
    legs = next_swing_legs(gait, t0)
    modes = modes_for(robot, gait)
    unit = robot_bound_nm(robot, gait, 1.0)
    edge = defaults.patch_cells // 2
    out = []
    for leg in legs[:1] if quick else legs:
        nominal = next(e.foothold_w for e in setup.footholds_of(leg) if e.touch_down_time_s > t0)
        for di, dj in cell_offsets(defaults.patch_cells, quick):
            x, y = nominal[:2] + defaults.patch_resolution_m * np.array([di, dj], dtype=float)
            cell = np.array([x, y, float(terrain.height(x, y))])
            normal = np.asarray(terrain.normal(x, y), dtype=float)
            problem = with_foothold(setup.problem, leg, nominal, cell, normal)
            out.append(Sample(case, leg, (di, dj), problem, modes, max(abs(di), abs(dj)) > edge, unit))
    return out


def default_modes(robot, gait) -> tuple[tuple[str, str, float | None], ...]:
    """(name, angular, bound [N m]): tracked, bounded at the fixed bounds ("bounded 10") and at
    the robot's own for each tolerated tilt ("robot 2deg"), zero."""
    return (
        ("tracked", "tracked", None),
        *((f"bounded {b:g}", "bounded", b) for b in FIXED_BOUNDS_NM),
        *((f"robot {t:g}deg", "bounded", robot_bound_nm(robot, gait, math.radians(t))) for t in ROBOT_TILTS_DEG),
        ("zero", "zero", None),
    )


def _verified(result, problem: TransitionProblem) -> bool | None:
    """``result.verify(problem).ok`` for a feasible result, None otherwise. With sampled
    constraints ``ok`` does not depend on the dense check between the samples (an LP per time,
    ~0.5 s per trot cycle), so it is skipped there: the verdict of ``ok`` is the same."""
    if not result.feasible:
        return None
    dense = {} if problem.constraints != "sampled" else {"dense_per_phase": 0}
    return result.verify(problem, **dense).ok


def _peak_l_dot(result) -> float:
    return float(max(np.abs(s.l_dot).max() for s in result.samples))


def solve_sample(sample: Sample) -> Row:
    """Every convex mode and the nonlinear reference on one sample."""
    from ..feasibility.nonlinear.solve import solve_nonlinear  # CasADi, a heavy import: at the first NLP

    problem = sample.problem
    convex = {}
    for name, angular, bound in sample.modes:
        posed = problem.replace(angular=angular, angular_bound_nm=bound)
        if (sample.case, name) not in _WARMED:  # a structure's first solve builds its functions: not timed
            solve_convex(posed)
            _WARMED.add((sample.case, name))
        began = time.perf_counter()
        result = solve_convex(posed)
        elapsed = time.perf_counter() - began
        verified = _verified(result, posed)
        peak = _peak_l_dot(result) if result.feasible else float("nan")
        convex[name] = Verdict(result.feasible, str(result.status), elapsed, verified, "", peak)
    posed = problem.replace(angular="tracked", angular_bound_nm=None)
    began = time.perf_counter()
    statuses = []
    result = None
    for start in ("convex", "hover"):
        result = solve_nonlinear(posed, start=start)
        statuses.append(str(result.status))
        if result.feasible:
            break
    elapsed = time.perf_counter() - began
    verified = _verified(result, posed)
    peak = _peak_l_dot(result) if result.feasible else float("nan")
    nonlinear = Verdict(result.feasible, "/".join(statuses), elapsed, verified, start if result.feasible else "", peak)
    trouble = not result.feasible and any(s in NLP_TROUBLE for s in statuses)
    label = f"{sample.case.label} {sample.leg} {sample.offset_cells}"
    critical = math.degrees(critical_bound_nm(problem) / sample.unit_bound_nm)
    return Row(label, sample.case.dynamic, convex, nonlinear, trouble, tuple(convex), sample.beyond, critical)


_WARMED: set = set()


def critical_bound_nm(problem: TransitionProblem, low: float = 0.01, high: float = 1e4, steps: int = 10) -> float:
    """The least L_dot bound [N m] at which the convex "bounded" QP accepts ``problem``, to
    within a factor (high / low)^(1 / 2^steps) (bisection in log scale: the feasible set grows
    with the bound); 0 when ``low`` is accepted (so is "zero"), inf when ``high`` is not."""

    def accepts(bound: float) -> bool:
        return solve_convex(problem.replace(angular="bounded", angular_bound_nm=bound)).feasible

    if not accepts(high):
        return math.inf
    if accepts(low):
        return 0.0
    for _ in range(steps):
        middle = math.sqrt(low * high)
        low, high = (low, middle) if accepts(middle) else (middle, high)
    return high


def confusion(rows: Sequence[Row], mode: str) -> dict[str, int]:
    """Counts of (convex verdict, NLP verdict) over ``rows``: tp, fp (convex feasible, NLP not),
    fn (convex infeasible, NLP feasible), tn."""
    counts = {"tp": 0, "fp": 0, "fn": 0, "tn": 0}
    for row in rows:
        convex, nlp = row.convex[mode].feasible, row.nonlinear.feasible
        counts[("t" if convex == nlp else "f") + ("p" if convex else "n")] += 1
    return counts


def verification_failures(rows: Iterable[Row]) -> list[str]:
    """Every feasible answer whose ``verify()`` failed, as 'formulation mode: sample'."""
    failures = []
    for row in rows:
        for mode, verdict in row.convex.items():
            if verdict.verified is False:
                failures.append(f"convex {mode}: {row.label}")
        if row.nonlinear.verified is False:
            failures.append(f"nonlinear: {row.label}")
    return failures


def run(selected: Sequence[Case], workers: int = 1, modes_for=default_modes, quick: bool = False) -> list[Row]:
    """Solve every sample of ``selected`` (in ``workers`` processes)."""
    work = [s for case in selected for s in samples(case, modes_for, quick)]
    if workers <= 1:
        return [solve_sample(s) for s in work]
    # Each (robot, gait) has its own NLP and QP structures: the first sample of each is solved
    # here, so that the forked workers inherit them built. Problems do not pickle: forked_map.
    firsts = {(s.case.robot, s.case.gait): i for i, s in reversed(list(enumerate(work)))}
    warm = {i: solve_sample(work[i]) for i in sorted(firsts.values())}
    solved = iter(list(forked_map(solve_sample, [s for i, s in enumerate(work) if i not in warm], workers)))
    return [warm[i] if i in warm else next(solved) for i in range(len(work))]


def _group(row: Row) -> str:
    """'robot gait speed terrain' of a row (its label without the start and the cell)."""
    return row.label.split(" x0=")[0]


def report_lines(rows: Sequence[Row], title: str) -> list[str]:
    """The confusion matrices per robot, the convex solve times, the feasible counts per case
    group and the critical tilts of ``rows``, as text lines (what the example prints)."""
    lines: list[str] = []
    if not rows:
        return lines
    nlp_feasible = sum(r.nonlinear.feasible for r in rows)
    lines.append(f"\n{title}: {len(rows)} problems, NLP feasible {nlp_feasible}, infeasible {len(rows) - nlp_feasible}")
    lines.append(
        f"  NLP solver trouble (counted infeasible): {sum(r.trouble for r in rows)};"
        f" feasible only from the hover start: {sum(r.nonlinear.start == 'hover' for r in rows)}"
    )
    by_robot: dict[str, list[Row]] = {}
    for row in rows:
        by_robot.setdefault(row.label.split()[0], []).append(row)
    for robot, robot_rows in by_robot.items():
        modes = robot_rows[0].mode_labels
        lines.append(f"  {robot} ({len(robot_rows)} problems)")
        lines.append(f"    {'convex mode':<15} {'TP':>4} {'FP':>4} {'FN':>4} {'TN':>4}   time median / max [ms]")
        for mode in modes:
            c = confusion(robot_rows, mode)
            times = np.array([r.convex[mode].time_s for r in robot_rows]) * 1e3
            lines.append(
                f"    {mode:<15} {c['tp']:>4} {c['fp']:>4} {c['fn']:>4} {c['tn']:>4}"
                f"   {np.median(times):>6.1f} / {times.max():>6.1f}"
            )
        times = np.array([r.nonlinear.time_s for r in robot_rows]) * 1e3
        lines.append(f"    {'nonlinear':<15} {'':>19}   {np.median(times):>6.0f} / {times.max():>6.0f}")
    groups: dict[str, list[Row]] = {}
    for row in rows:
        groups.setdefault(_group(row), []).append(row)
    modes = rows[0].mode_labels
    lines.append("  feasible counts per gait, speed and terrain (NLP, then convex in the order above):")
    for name, group in groups.items():
        counts = " ".join(f"{sum(r.convex[m].feasible for r in group):>3}" for m in modes)
        lines.append(f"    {name:<30} {sum(r.nonlinear.feasible for r in group):>3} / {len(group):<3} | {counts}")
    lines.append("  the least tolerated tilt [deg] (robot_bound_nm) at which the convex QP accepts a problem:")
    lines.append(f"    {'':<22} {'NLP feasible: n, max':>22}   {'NLP infeasible: n, min':>24}")
    for key, (feasible, infeasible) in tilt_windows(rows).items():
        lines.append(f"    {key:<22} {_extreme(feasible, max):>22}   {_extreme(infeasible, min):>24}")
    return lines


def tilt_windows(rows: Sequence[Row]) -> dict[str, tuple[list[float], list[float]]]:
    """The critical tilts [deg] of the NLP-feasible and NLP-infeasible rows, per robot, gait and
    patch (in the patch or beyond it). A robot bound of tilt t has no false positive when t is
    below every NLP-infeasible critical tilt, and every true positive from the largest
    NLP-feasible one on."""
    out: dict[str, tuple[list[float], list[float]]] = {}
    for row in rows:
        robot, gait = row.label.split()[:2]
        key = f"{robot} {gait} {'beyond' if row.beyond else 'patch'}"
        feasible, infeasible = out.setdefault(key, ([], []))
        (feasible if row.nonlinear.feasible else infeasible).append(row.critical_tilt_deg)
    return out


def _extreme(values: Sequence[float], pick) -> str:
    return f"{len(values)}, -" if not values else f"{len(values)}, {pick(values):.2f}"


def confusion_markdown(rows: Sequence[Row], title: str) -> str:
    """The confusion matrix of every mode per robot, as Markdown (what ``footholds reproduce``
    reports)."""
    if not rows:
        return ""
    out = [f"**{title}** ({len(rows)} problems; NLP feasible {sum(r.nonlinear.feasible for r in rows)}):", ""]
    by_robot: dict[str, list[Row]] = {}
    for row in rows:
        by_robot.setdefault(row.label.split()[0], []).append(row)
    robots = list(by_robot)
    out.append("| convex mode | " + " | ".join(f"{r} TP / FP / FN / TN" for r in robots) + " |")
    out.append("|---|" + "---|" * len(robots))
    for mode in rows[0].mode_labels:
        cells = []
        for robot in robots:
            c = confusion(by_robot[robot], mode)
            cells.append(f"{c['tp']} / {c['fp']} / {c['fn']} / {c['tn']}")
        out.append(f"| {mode} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"
