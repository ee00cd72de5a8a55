"""Dynamic evaluation of a foothold patch (paper Sec. V-B, Fig. 6) and the selection rule.

For each candidate cell the leg's nominal foothold is replaced by the cell in the horizon
problem, and the transition feasibility is decided for the sub-horizons that the foothold
affects: from the one in which the leg lands to the last one in which it is still standing
there. With the way-points fixed (convex) these are independent problems, so only they are
solved, by a :class:`~footholds.feasibility.candidates.evaluator.CandidateEvaluator` that builds their
QPs once and only rewrites the foothold's numbers per cell; the nonlinear formulation solves
their chain as one horizon, warm-started from the neighbouring cell's solution. The result is a
feasibility mask and a cost map (the sum of the affected sub-horizons' costs) over the patch.
The selected cell is then solved in full and re-checked independently (:func:`confirm_selection`).
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ProblemError
from ..feasibility.candidates.evaluator import CandidateEvaluator
from ..feasibility.convex.options import ConvexOptions
from ..feasibility.convex.solve import solve_convex
from ..feasibility.problem import TransitionProblem
from ..feasibility.qp.backends import PIQP_REGULARIZATION_FLOOR
from ..feasibility.verify import verify
from ..validation import choice, number

SEARCH_MODES = ("full", "nearest_first")
"""full: every (safe) cell is checked, giving the whole feasibility and cost maps (paper Fig. 6);
nearest_first: for the rule "closest", the safe cells are checked ring by ring outwards from
the nominal foothold (the cells at one distance together) until a ring holds a feasible cell
that passes the re-check: the same selection as on the full maps, for a fraction of the checks
(what an online planner needs)."""

SELECTION_RULES = ("closest", "cost")
"""closest: the safe and feasible cell closest to the nominal foothold (ties: lower cost) —
VFA's own rule with the dynamic check as a filter, which keeps the gait's rhythm and the
kinematic margin the nominal foothold was chosen for; cost: the safe and feasible cell of
lowest cost (ties: closer), which follows the paper's "quality" map but drifts to the patch
border for marginal gains."""


def with_foothold(
    problem: TransitionProblem, leg: str, nominal_w, candidate_w, normal_w=None, friction=None
) -> TransitionProblem:
    """``problem`` with ``leg`` standing on ``candidate_w`` wherever it stood on ``nominal_w``,
    on terrain of normal ``normal_w`` and pyramid coefficient ``friction`` there (default: the
    nominal's; see :meth:`TransitionProblem.with_foothold`)."""
    return problem.with_foothold(leg, nominal_w, candidate_w, normal_w, friction)


def affected_subhorizons(problem: TransitionProblem, leg: str, nominal_w) -> range:
    """The sub-horizons whose phases stand ``leg`` on ``nominal_w`` (a contiguous range)."""
    nominal = np.asarray(nominal_w, float)
    hits = [
        i
        for i, phases in enumerate(problem.subhorizon_phase_ranges())
        if any(problem.phases[j].stands_on(leg, nominal) for j in phases)
    ]
    if not hits:
        raise ProblemError("nominal", f"{leg} never stands on {nominal.round(4).tolist()} in this problem")
    return range(hits[0], hits[-1] + 1)


@dataclass(frozen=True, eq=False)
class DynamicMaps:
    """Feasibility and cost over the patch cells (shape of the cell grid).

    Attributes:
        evaluated: Cells that were checked (the safe ones, or all).
        feasible: Feasible cells (False where not evaluated).
        cost: Sum of the affected sub-horizons' costs; NaN where infeasible or not evaluated.
        subhorizons: The affected sub-horizons (indices into the horizon problem).
        solve_time_s: Wall time of the whole sweep [s].
        processes: How many processes evaluated the cells (1: this one alone; more when the
            work was shared with forked workers).
        out_of_time: A nearest-first search stopped at its time budget before a cell passed.
    """

    evaluated: np.ndarray
    feasible: np.ndarray
    cost: np.ndarray
    subhorizons: range
    formulation: str
    solve_time_s: float
    processes: int = 1
    out_of_time: bool = False


def evaluate_patch(
    problem: TransitionProblem,
    leg: str,
    nominal_w,
    cells_w: np.ndarray,
    *,
    formulation: str = "convex",
    mask: np.ndarray | None = None,
    progress: Callable[[int, int], None] | None = None,
    workers: int = 1,
    normals_w: np.ndarray | None = None,
    frictions: np.ndarray | None = None,
) -> DynamicMaps:
    """Feasibility and cost of every cell of ``cells_w`` (..., 3) where ``mask`` is True.

    ``normals_w`` (..., 3): the terrain normal at each cell, which orients its friction
    pyramid (default: the nominal foothold's normal for every cell). ``frictions`` (...): the
    pyramid coefficient at each cell (a friction layer read per cell; NaN or default: the
    problem's for the leg at the nominal foothold). ``workers`` > 1 shares the
    cells between this process and ``workers`` - 1 forked ones when the work is worth their start
    (more than :data:`PARALLEL_MIN_WORK_S`, estimated from the first cells). The verdicts do not
    depend on it; the nonlinear warm starts run within each share.
    """
    workers = number(workers, "workers", low=1, high=64, integer=True)
    cells, mask, span, local = _patch_scope(problem, leg, nominal_w, cells_w, mask, "mask", formulation)
    normals, mus = _cell_normals(normals_w, cells), _cell_frictions(frictions, cells)
    shape = mask.shape
    todo = [index for index in serpentine(shape) if mask[index]]
    start = time.perf_counter()
    nominal = np.asarray(nominal_w, float)
    feasible, cost, processes, done = np.zeros(shape, dtype=bool), np.full(shape, np.nan), 1, 0
    for friction, members in _by_friction(todo, mus).items():  # one evaluator per coefficient
        group = _Job(_on_friction(local, leg, nominal, friction), leg, nominal, [], formulation, None)
        answers, used = _evaluate_group(
            group, [(i, cells[i], normals[i], mus[i]) for i in members], workers, progress, done, len(todo)
        )
        processes, done = max(processes, used), done + len(members)
        for index, (ok, value) in answers:
            feasible[index] = ok
            if ok:
                cost[index] = value
    return DynamicMaps(mask, feasible, cost, span, formulation, time.perf_counter() - start, processes)


def _by_friction(todo: list, mus: np.ndarray) -> dict:
    """The cells of ``todo`` grouped by their pyramid coefficient (None: the problem's), in order."""
    groups: dict = {}
    for index in todo:
        groups.setdefault(mus[index], []).append(index)
    return groups


def _on_friction(local: TransitionProblem, leg: str, nominal: np.ndarray, friction) -> TransitionProblem:
    """``local`` with the leg's ground at the nominal foothold of coefficient ``friction``
    (None: as it is): the problem a group of cells of that coefficient shares."""
    return local if friction is None else local.with_foothold(leg, nominal, nominal, friction=friction)


def _evaluate_group(group: _Job, members: list, workers: int, progress, offset: int, total: int):
    """[(index, (feasible, cost))] of the cells ``members`` (index, cell, normal, friction) of
    one coefficient, and how many processes evaluated them (see :func:`evaluate_patch`)."""
    formulation = group.formulation
    # Built here, before any fork: the convex QPs and their solvers, or (with the first cells)
    # the NLP, are then set up once and inherited by the workers.
    evaluator = (
        CandidateEvaluator(group.local, group.leg, group.nominal, expected_candidates=len(members))
        if formulation == "convex" and members
        else None
    )
    if evaluator is not None:  # the sub-horizons whose relaxation settles cells, all cells at once
        evaluator.screen(np.array([cell for _, cell, _, _ in members]), [normal for _, _, normal, _ in members])
        # Cells with the most QPs left go first (a convex verdict does not depend on the order):
        # they time the work that decides on forking, and are dealt out evenly to the workers.
        members = sorted(members, key=lambda m: -evaluator.pending(m[1], m[2]))
    job = replace(group, candidates=[m[1:] for m in members], evaluator=evaluator)
    processes, count = 1, len(members)
    if workers == 1 or count < 8 * workers:
        answers = _evaluate_cells(job, progress, offset, total)
    else:
        # A few cells first: the nonlinear ones (a cold and a warm-started cell) so that both
        # IPOPT solvers exist before the fork, and all of them to time a cell: the rest is
        # shared with forked workers only when it is worth their start.
        n_first = 2 if formulation == "nonlinear" else 4
        first, per_cell_s = _first_cells(job, n_first, progress, offset, total)
        rest = replace(job, candidates=job.candidates[n_first:])
        if per_cell_s * len(rest.candidates) < PARALLEL_MIN_WORK_S:
            answers = first + _evaluate_cells(rest, progress, offset + n_first, total)
        else:
            answers = first + _evaluate_in_processes(rest, workers, progress, offset + n_first, total)
            processes = workers
    return [(m[0], answer) for m, answer in zip(members, answers)], processes


def _first_cells(job: _Job, count: int, progress, offset: int, total: int) -> tuple[list[tuple[bool, float]], float]:
    """The first ``count`` cells' answers and the time [s] of a cell: the median over convex
    cells timed one by one (one cell slowed by the machine must not decide on forking), the
    mean of nonlinear ones (evaluated in one run: the second warm-starts from the first)."""
    if job.formulation == "nonlinear":
        start = time.perf_counter()
        answers = _evaluate_cells(replace(job, candidates=job.candidates[:count]), progress, offset, total)
        return answers, (time.perf_counter() - start) / count
    answers, times = [], []
    for k in range(count):
        start = time.perf_counter()
        answers += _evaluate_cells(replace(job, candidates=job.candidates[k : k + 1]), progress, offset + k, total)
        times.append(time.perf_counter() - start)
    return answers, float(np.median(times))


PARALLEL_MIN_WORK_S = 0.1
"""evaluate_patch forks workers only for more work than this [s] (estimated from its first
cells): starting them (fork, then copy-on-write faults as they touch the parent's memory)
costs more than a small patch of fast cells saves."""


def serpentine(shape: tuple[int, ...]):
    """The indices of an array of ``shape`` row by row, every other row backwards: consecutive
    cells are neighbours, so each nonlinear solve warm-starts from the cell next to it."""
    if not shape:
        yield ()
        return
    for index in np.ndindex(shape[:-1]):
        row = range(shape[-1]) if sum(index) % 2 == 0 else range(shape[-1] - 1, -1, -1)
        for last in row:
            yield (*index, last)


def _cell_normals(normals_w, cells: np.ndarray) -> np.ndarray:
    """Unit normals of the cells (..., 3), or an array of None (the nominal's normal) if not given."""
    if normals_w is None:
        return np.full(cells.shape[:-1], None, dtype=object)
    normals = np.asarray(normals_w, dtype=float)
    if normals.shape != cells.shape:
        raise ProblemError("normals", f"must have the cells' shape {cells.shape}, got {normals.shape}")
    norms = np.linalg.norm(normals, axis=-1, keepdims=True)
    if not np.all(np.isfinite(normals)) or np.any(norms < 1e-9):
        raise ProblemError("normals", "must be finite nonzero vectors (the terrain normal at each cell)")
    unit = normals / norms
    out = np.empty(cells.shape[:-1], dtype=object)
    for index in np.ndindex(out.shape):
        out[index] = unit[index]
    return out


def _cell_frictions(frictions, cells: np.ndarray) -> np.ndarray:
    """Pyramid coefficients of the cells (...), None where not given (the problem's)."""
    out = np.full(cells.shape[:-1], None, dtype=object)
    if frictions is None:
        return out
    values = np.asarray(frictions, dtype=float)
    if values.shape != cells.shape[:-1]:
        raise ProblemError("frictions", f"must have the cells' shape {cells.shape[:-1]}, got {values.shape}")
    if np.any(values[np.isfinite(values)] <= 0.0) or np.any(np.isinf(values)):
        raise ProblemError("frictions", "must be friction coefficients > 0 (NaN: the problem's) at each cell")
    for index in np.ndindex(out.shape):
        if np.isfinite(values[index]):
            out[index] = float(values[index])
    return out


def _patch_scope(problem: TransitionProblem, leg: str, nominal_w, cells_w, mask, mask_name: str, formulation: str):
    """The checked inputs of a patch evaluation: (cells, boolean mask of the patch's shape (all
    True if None), the affected sub-horizons, the horizon slice they make)."""
    choice(formulation, "formulation", ("convex", "nonlinear"))
    cells = np.asarray(cells_w, dtype=float)
    shape = cells.shape[:-1]
    mask = np.ones(shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if mask.shape != shape:
        raise ProblemError(mask_name, f"must have the patch's shape {shape}, got {mask.shape}")
    span = affected_subhorizons(problem, leg, nominal_w)
    return cells, mask, span, problem.subhorizon_slice(span.start, span.stop)


@dataclass(frozen=True, eq=False)
class _Job:
    """Candidates of one patch to evaluate (inherited by forked workers, never pickled)."""

    local: TransitionProblem
    leg: str
    nominal: np.ndarray
    candidates: list  # (cell [m], its normal or None for the nominal's, its friction or None)
    formulation: str
    evaluator: CandidateEvaluator | None


def _evaluate_cells(job: _Job, progress=None, offset: int = 0, total: int | None = None) -> list[tuple[bool, float]]:
    """(feasible, cost) of each candidate of ``job`` in order; warm starts chain along them."""
    total = len(job.candidates) if total is None else total
    answers, previous = [], None
    if job.evaluator is not None and job.candidates:  # the partial relaxations, all at once
        job.evaluator.settle(np.array([c[0] for c in job.candidates]), [c[1] for c in job.candidates])
    for count, (candidate_w, normal_w, friction) in enumerate(job.candidates):
        if job.evaluator is not None:
            verdict = job.evaluator.evaluate(candidate_w, normal_w)
            answers.append((verdict.feasible, verdict.cost))
        else:
            from ..feasibility.nonlinear.solve import (
                nonlinear_verdict,
            )  # CasADi, a heavy import: loaded at the first nonlinear solve

            moved = with_foothold(job.local, job.leg, job.nominal, candidate_w, normal_w, friction)
            verdict = nonlinear_verdict(moved, warm_start=previous)
            previous = verdict if verdict.feasible else previous
            answers.append((verdict.feasible, verdict.cost))
        if progress is not None:
            progress(offset + count + 1, total)
    return answers


def _evaluate_in_processes(job: _Job, workers: int, progress, offset: int, total: int) -> list[tuple[bool, float]]:
    """The candidates split among this process and ``workers`` - 1 forked ones.

    The forks inherit the built QPs and solvers (or the NLP). Convex candidates are dealt out
    in turn (their costs vary along the patch); nonlinear ones in contiguous runs, so that each
    process warm-starts from neighbouring cells. Progress is reported for this process's share.
    """

    n = len(job.candidates)
    if job.formulation == "convex":
        shares = [list(range(w, n, workers)) for w in range(workers)]
    else:
        edges = np.linspace(0, n, workers + 1).astype(int)
        shares = [list(range(a, b)) for a, b in zip(edges[:-1], edges[1:])]
    context = multiprocessing.get_context("fork")
    children = []
    for share in shares[1:]:
        receive, send = context.Pipe(duplex=False)
        child = context.Process(target=_evaluate_share, args=(job, share, send), daemon=True)
        child.start()
        send.close()
        children.append((share, child, receive))
    answers: list = [None] * n
    own = _evaluate_cells(replace(job, candidates=[job.candidates[i] for i in shares[0]]), progress, offset, total)
    done = offset + len(own)
    for i, answer in zip(shares[0], own):
        answers[i] = answer
    for share, child, receive in children:
        try:
            kind, payload = receive.recv()
        except EOFError:
            kind, payload = "error", f"a worker process died (exit code {child.exitcode})"
        child.join()
        if kind == "error":
            raise RuntimeError(f"patch worker failed: {payload}")
        for i, answer in zip(share, payload):
            answers[i] = answer
        done += len(share)
        if progress is not None:
            progress(done, total)
    return answers


def _evaluate_share(job: _Job, share: list[int], connection) -> None:
    """A forked worker: evaluate the candidates ``share`` and send the answers back."""
    try:
        connection.send(("ok", _evaluate_cells(replace(job, candidates=[job.candidates[i] for i in share]))))
    except BaseException as error:  # reported by the parent, which raises
        connection.send(("error", f"{type(error).__name__}: {error}"))
    finally:
        connection.close()


def select_foothold(
    cells_w: np.ndarray, safe: np.ndarray, dynamic: DynamicMaps, nominal_w, rule: str = "closest"
) -> tuple[int, ...] | None:
    """The chosen cell's index by ``rule`` (see SELECTION_RULES), or None if no cell is both
    geometrically safe and dynamically feasible."""
    choice(rule, "rule", SELECTION_RULES)
    ok = np.asarray(safe, dtype=bool) & dynamic.feasible
    if not ok.any():
        return None
    distance = np.linalg.norm(np.asarray(cells_w)[..., :2] - np.asarray(nominal_w, float)[:2], axis=-1)
    cost = np.where(ok, dynamic.cost, np.inf)
    distance = np.where(ok, distance, np.inf)
    keys = (cost.ravel(), distance.ravel()) if rule == "closest" else (distance.ravel(), cost.ravel())
    flat = np.lexsort(keys)[0]  # lexsort sorts by the last key first
    return tuple(int(i) for i in np.unravel_index(flat, ok.shape))


def search_nearest_first(
    problem: TransitionProblem,
    leg: str,
    nominal_w,
    cells_w: np.ndarray,
    safe: np.ndarray,
    *,
    formulation: str = "convex",
    normals_w: np.ndarray | None = None,
    convex_options: ConvexOptions | None = None,
    frictions: np.ndarray | None = None,
    time_budget_s: float | None = None,
):
    """The selection of the rule "closest" without the full maps (see SEARCH_MODES); cell
    normals and frictions as for :func:`evaluate_patch`; ``convex_options`` for the full solve
    of each chosen cell (the straightforward path; default :data:`SELECTION_CONVEX`). ``time_budget_s``: no new ring of cells is
    started once the search has taken this long [s] (a ring in progress finishes); it then ends
    without a selection and ``out_of_time`` set (None: no budget).

    Returns:
        (index or None, the dynamic maps of the cells checked — ``evaluated`` marks them —, the
        verification of the chosen cell or None), as :func:`confirm_selection`.
    """
    cells, safe, span, local = _patch_scope(problem, leg, nominal_w, cells_w, safe, "safe", formulation)
    normals, mus = _cell_normals(normals_w, cells), _cell_frictions(frictions, cells)
    nominal, shape = np.asarray(nominal_w, dtype=float), safe.shape
    budget = np.inf if time_budget_s is None else number(time_budget_s, "time_budget_s", low=0.0, high=1e4)
    distance = np.round(np.linalg.norm(cells[..., :2] - nominal[:2], axis=-1), 9)
    evaluated, feasible, cost = np.zeros(shape, dtype=bool), np.zeros(shape, dtype=bool), np.full(shape, np.nan)
    elapsed, evaluators = 0.0, {}  # friction -> the CandidateEvaluator of the cells of that coefficient
    for ring in np.unique(distance[safe]):
        if elapsed >= budget:
            return None, DynamicMaps(evaluated, feasible, cost, span, formulation, elapsed, out_of_time=True), None
        start = time.perf_counter()
        members = [index for index in np.ndindex(shape) if safe[index] and distance[index] == ring]
        if len(members) == 1:  # (the nominal cell, typically) solved in full and verified at once
            index = members[0]
            result, report = _solve_and_verify(
                local, leg, nominal, cells[index], formulation, normals[index], convex_options, mus[index]
            )
            ok = report is not None and report.ok
            evaluated[index], feasible[index], cost[index] = True, ok, result.cost if ok else np.nan
            elapsed += time.perf_counter() - start
            if ok:
                return index, DynamicMaps(evaluated, feasible, cost, span, formulation, elapsed), report
            continue
        for friction, group in _by_friction(members, mus).items():
            on_it = _on_friction(local, leg, nominal, friction)
            if friction not in evaluators and formulation == "convex":
                evaluators[friction] = CandidateEvaluator(on_it, leg, nominal, expected_candidates=len(group))
                # The relaxation drops the leg's dynamics rows, so its verdict holds for any coefficient.
                if len(evaluators) == 1 and evaluators[friction].none_feasible:  # certified: no cell is feasible
                    evaluated[safe], feasible[safe] = True, False
                    elapsed += time.perf_counter() - start
                    return None, DynamicMaps(evaluated, feasible, cost, span, formulation, elapsed), None
            cases = [(cells[i], normals[i], mus[i]) for i in group]
            job = _Job(on_it, leg, nominal, cases, formulation, evaluators.get(friction))
            for index, (ok, value) in zip(group, _evaluate_cells(job)):
                evaluated[index], feasible[index], cost[index] = True, ok, value if ok else np.nan
        elapsed += time.perf_counter() - start
        if feasible.any():
            maps = DynamicMaps(evaluated, feasible, cost, span, formulation, elapsed)
            index, maps, report = confirm_selection(
                problem, leg, nominal, cells, safe, maps, "closest", normals_w, convex_options, frictions
            )
            if index is not None:
                return index, maps, report
            feasible, cost = maps.feasible.copy(), maps.cost.copy()  # the ring failed the re-check
    return None, DynamicMaps(evaluated, feasible, cost, span, formulation, elapsed), None


SELECTION_CONVEX = ConvexOptions(piqp_regularization=PIQP_REGULARIZATION_FLOOR)
"""The chosen cell's full solve where no options are given: PIQP's regularization floored at
1e-8, as the candidates' QPs that chose it were solved. A trot's two-foot phases, whose forces are
far from unique, then converge in a few iterations; with PIQP's own floor each sub-horizon ran
to its 250 iterations before Clarabel settled it (HyQ's stairs trot: 345 against 21 ms, the
same cost to 4e-13 relative)."""


def _solve_and_verify(
    local: TransitionProblem,
    leg: str,
    nominal_w,
    cell_w,
    formulation: str,
    normal_w=None,
    convex_options=None,
    friction=None,
):
    """The cell's problem solved and re-checked (:func:`solve_and_verify`; convex with
    ``convex_options``, default :data:`SELECTION_CONVEX`)."""
    moved = with_foothold(local, leg, nominal_w, cell_w, normal_w, friction)
    return solve_and_verify(moved, formulation, SELECTION_CONVEX if convex_options is None else convex_options)


def solve_and_verify(
    problem: TransitionProblem, formulation: str = "convex", convex_options: ConvexOptions | None = None
):
    """``problem`` solved by the straightforward path of ``formulation`` (convex: with
    ``convex_options``) and, if feasible, re-checked by :func:`~footholds.feasibility.verify.verify`
    (at dense times too in the continuous constraint mode): (result, verification or None)."""
    if formulation == "convex":
        result = solve_convex(problem, convex_options)
    else:
        from ..feasibility.nonlinear.solve import (
            solve_nonlinear,
        )  # CasADi, a heavy import: loaded at the first nonlinear solve

        result = solve_nonlinear(problem)
    # Sampled constraints promise nothing between the samples: no dense check needed.
    dense = 0 if problem.constraints == "sampled" else 20
    return result, (verify(result, problem, dense_per_phase=dense) if result.feasible else None)


def confirm_selection(
    problem: TransitionProblem,
    leg: str,
    nominal_w,
    cells_w: np.ndarray,
    safe: np.ndarray,
    dynamic: DynamicMaps,
    rule: str = "closest",
    normals_w: np.ndarray | None = None,
    convex_options: ConvexOptions | None = None,
    frictions: np.ndarray | None = None,
):
    """Select by ``rule``, then solve the chosen cell's problem in full and re-check it
    (on its terrain normal and friction, ``normals_w`` and ``frictions`` as for
    :func:`evaluate_patch`; convex with ``convex_options``, default :data:`SELECTION_CONVEX`).

    The chosen cell's sub-horizons (``dynamic.subhorizons`` of ``problem``) are solved by the
    straightforward path of the formulation (``solve_convex`` / ``solve_nonlinear``) and the
    result is re-checked by :func:`~footholds.feasibility.verify.verify` (at dense times too
    in the continuous constraint mode). A cell that fails
    either is marked infeasible and the next one by the rule is chosen.

    Returns:
        (index or None, the dynamic maps with any rejected cells marked, the verification of
        the chosen cell or None).
    """
    local = problem.subhorizon_slice(dynamic.subhorizons.start, dynamic.subhorizons.stop)
    cells = np.asarray(cells_w, dtype=float)
    normals, mus = _cell_normals(normals_w, cells), _cell_frictions(frictions, cells)
    while (index := select_foothold(cells_w, safe, dynamic, nominal_w, rule)) is not None:
        _, report = _solve_and_verify(
            local, leg, nominal_w, cells[index], dynamic.formulation, normals[index], convex_options, mus[index]
        )
        if report is not None and report.ok:
            return index, dynamic, report
        feasible, cost = dynamic.feasible.copy(), dynamic.cost.copy()
        feasible[index], cost[index] = False, np.nan
        dynamic = replace(dynamic, feasible=feasible, cost=cost)
    return None, dynamic, None
