"""The sections of ``footholds bench`` (listed in :mod:`.runner`): each measures one figure, side
by side with its reference on the same problems. Times are wall-clock medians [ms].

Each section's problems are the robot's: its crawl, its stairs and where a walk over them starts,
its patch resolution and f_max (:func:`footholds.robot.robot_defaults`; HyQ: the paper's)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable

import numpy as np

from ..api import check
from ..closed_loop import LoopSettings, run_closed_loop
from ..closed_loop.advisor import FootholdAdvisor, RobotState
from ..examples import crawl_transition, plan_stairs_start_x_m
from ..feasibility.batch import MIN_SHARE
from ..feasibility.candidates.evaluator import CandidateEvaluator
from ..feasibility.convex.build import build_convex, clear_assemblers
from ..feasibility.convex.solve import solve_convex
from ..feasibility.problem import BoundaryState
from ..feasibility.qp.backends import piqp_solver
from ..io.robots import RobotSource
from ..planning import plan_problem, plan_setup
from ..processes import process_count
from ..robot import robot_defaults
from ..selection.dynamic import evaluate_patch, with_foothold
from ..selection.grid import PatchGrid
from ..selection.pipeline import evaluate_foothold_patch
from ..sim.simulator import QuadrupedSim
from ..terrain import scenario
from . import ccroc, paper_stack


def _ms(seconds: float) -> float:
    return 1e3 * float(seconds)


def _timed(fn: Callable):
    start = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - start


def _patch_candidates(robot, nominal_w: np.ndarray, cells: int) -> list[np.ndarray]:
    """A ``cells`` x ``cells`` patch of the robot's resolution (HyQ 2 cm) around ``nominal_w``."""
    xy = PatchGrid(nominal_w, cells, robot_defaults(robot).patch_resolution_m).xy_w.reshape(-1, 2)
    return [np.array([x, y, nominal_w[2]]) for x, y in xy]


def _fast_patch(problem, leg: str, nominal_w, candidates, workers: int) -> dict:
    """The fast path on ``candidates``: serially (per candidate) and on ``workers`` processes."""

    evaluator, build_s = _timed(
        lambda: CandidateEvaluator(problem, leg, nominal_w, expected_candidates=len(candidates))
    )
    verdicts, serial_s = _timed(lambda: [evaluator.evaluate(c) for c in candidates])
    cells = np.array(candidates)[None, :, :]
    maps = evaluate_patch(problem, leg, nominal_w, cells, workers=workers)  # builds its own evaluator
    settled = Counter(step for v in verdicts for step in v.settled_by)
    out = {
        "candidates": len(candidates),
        "feasible": int(sum(v.feasible for v in verdicts)),
        "per_candidate_ms": float(np.median([_ms(v.solve_time_s) for v in verdicts])),
        "build_ms": _ms(build_s),
        "patch_serial_ms": _ms(build_s + serial_s),
        "patch_parallel_ms": _ms(maps.solve_time_s),
        "workers": workers,
        "settled_by": {step: settled[step] for step in ("relaxation", "wrench_space", "qp")},
        "verdicts": [bool(v.feasible) for v in verdicts],
        # the screened patch against the cell-by-cell verdicts and costs
        "patch_agrees": int(
            sum(
                bool(f) == v.feasible and (not f or abs(c - v.cost) <= 1e-6 * max(1.0, abs(v.cost)))
                for f, c, v in zip(maps.feasible[0], maps.cost[0], verdicts)
            )
        ),
    }
    solvers = [sub.wrench_space for sub in evaluator.subhorizons if sub.wrench_space is not None]
    if solvers:  # the same candidates with the relaxation's shortcut off: every cell to DAQP
        for solver in solvers:
            solver.check = None
        out["wrench_space_per_candidate_ms"] = float(
            np.median([_ms(evaluator.evaluate(c).solve_time_s) for c in candidates])
        )
    return out


def convex_patch(robot, cells: int, workers: int, straightforward: int) -> dict:
    """Default-mode landing patch: fast path vs the straightforward path (a subset)."""

    problem = crawl_transition(robot=robot)
    nominal = problem.phases[-1].contacts["RF"]
    candidates = _patch_candidates(robot, nominal, cells)
    fast = _fast_patch(problem, "RF", nominal, candidates, workers)
    index = list(range(0, len(candidates), max(1, len(candidates) // straightforward)))[:straightforward]
    runs = [_timed(lambda c=candidates[i]: solve_convex(with_foothold(problem, "RF", nominal, c))) for i in index]
    agree = sum(r.feasible == fast["verdicts"][i] for (r, _), i in zip(runs, index))
    fast["straightforward"] = {
        "candidates": len(runs),
        "per_candidate_ms": float(np.median([_ms(s) for _, s in runs])),
        "verdicts_agree": int(agree),
    }
    fast["mode"] = {
        "angular": problem.angular,
        "constraints": problem.constraints,
        "degree": problem.curve_degree,
        "max_normal_force_n": problem.max_normal_force_n,
    }
    del fast["verdicts"]
    return fast


def versus_ccroc(robot, cells: int, workers: int, repeats: int = 3) -> dict:
    """C-CROC and our fast path on the same landing candidates in C-CROC's terms. C-CROC's
    patch and ``check`` of the same list are each the median of ``repeats`` runs, taken in turn
    (a ratio of single runs moves with the host's speed from one minute to the next)."""
    if not ccroc.available():
        return {"available": False, "install": ccroc.INSTALL}
    nominal = ccroc.nominal_landing_w(robot)
    problems = ccroc.landing_patch_problems(cells, robot_defaults(robot).patch_resolution_m, robot=robot)
    ccroc.solve_ccroc(problems[0])  # loads the library
    check(problems[0])
    theirs, listed_s = [], []
    for _ in range(repeats):
        runs, wall = _timed(lambda: [ccroc.solve_ccroc(p) for p in problems])
        theirs.append(wall)
        listed_s.append(_timed(lambda: check(problems))[1])
    cones = {}
    _, shared_wall = _timed(lambda: [ccroc.solve_ccroc(p, cwc_cache=cones) for p in problems])
    wall = float(np.median(theirs))
    listed = public_check(problems, listed_s)
    ours = _fast_patch(
        ccroc.landing_problem(nominal, robot=robot), "RF", nominal, _patch_candidates(robot, nominal, cells), workers
    )
    agree = sum(a == b.feasible for a, b in zip(ours.pop("verdicts"), runs))
    return {
        "available": True,
        "candidates": len(problems),
        "feasible": int(sum(r.feasible for r in runs)),
        "per_candidate_solve_ms": float(np.median([_ms(r.solve_time_s) for r in runs])),
        "per_candidate_ms": float(np.median([_ms(r.solve_time_s + r.build_time_s) for r in runs])),
        "patch_ms": _ms(wall),
        "patch_runs_ms": [_ms(w) for w in theirs],
        "patch_shared_cones_ms": _ms(shared_wall),
        "verdicts_agree": int(agree),
        "ours_same_problems": ours,
        "check_list": listed,
        "check_list_verdicts_agree": int(sum(a.feasible == b for a, b in zip(runs, listed.pop("verdicts")))),
    }


def public_check(problems: list, list_runs_s: list[float] | None = None, singles: int = 20) -> dict:
    """``footholds.check(problems)`` on a list, as a user calls it (the median of
    ``list_runs_s``, its runs timed by the caller, when given; else one run); one problem per call
    met new (its final CoM moved by a tenth of a millimetre per call, so that no cached term
    serves it), each timed next to C-CROC's call on it; and a list of the same problems each
    made different (its final CoM moved too: no group, every problem solved on its own, shared
    among the cores) next to one process. Each next to C-CROC on the same problems when it is
    installed."""
    check(problems[0])
    results, wall = _timed(lambda: check(problems))
    runs_s = list(list_runs_s) if list_runs_s else [wall]
    new = _final_com_moved(problems[:singles], [1e-4, 0.0, 0.0])
    singles, theirs = [], []
    for p in new:  # each problem by us, then by C-CROC: the host's speed changes from one minute to the next
        singles.append(_timed(lambda p=p: check(p)))
        if ccroc.available():
            theirs.append(_timed(lambda p=p: ccroc.solve_ccroc(p))[1])
    ours = [seconds for _, seconds in singles]
    shared = _final_com_moved(problems, [0.0, 1e-4, 0.0])  # other moves: problems met new again
    alone = _final_com_moved(problems, [0.0, -1e-4, 0.0])
    out = {
        "problems": len(problems),
        "check_list_ms": _ms(float(np.median(runs_s))),
        "check_list_runs_ms": [_ms(w) for w in runs_s],
        "single_ms": _ms(np.median(ours)),
        "single_solvers": dict(Counter(result.solver for result, _ in singles)),
        "verdicts": [r.feasible for r in results],
        "different": {
            "problems": len(shared),
            "processes": process_count(None, len(shared), MIN_SHARE),
            "check_ms": _ms(_timed(lambda: check(shared))[1]),
            "check_one_process_ms": _ms(_timed(lambda: check(alone, workers=1))[1]),
        },
    }
    if ccroc.available():
        out["ccroc_single_ms"] = _ms(np.median(theirs))
        out["different"]["ccroc_ms"] = _ms(_timed(lambda: [ccroc.solve_ccroc(p) for p in shared])[1])
    return out


def _final_com_moved(problems: list, step_m) -> list:
    """Each problem with its final CoM moved by (its index + 1) ``step_m`` [m]."""
    return [
        p.replace(final=BoundaryState(com=p.final.com + np.multiply(i + 1, step_m), orientation=p.final.orientation))
        for i, p in enumerate(problems)
    ]


def closed_loop(robot, duration_s: float) -> dict:
    """``run_closed_loop`` (the robot's crawl on flat ground, ``duration_s`` simulated) with its
    wall time split, next to bare physics in the same run: the same MuJoCo model stepped as
    often in one call from the same standing start, without torques (no controller: the robot
    settles on the ground), as MuJoCo alone would run it."""
    ground = scenario("flat")
    run_closed_loop(robot, None, ground, loop=LoopSettings(duration_s=0.2))  # imports, solver structures
    result = run_closed_loop(robot, None, ground, loop=LoopSettings(duration_s=duration_s))
    sim = QuadrupedSim(robot, ground)
    sim.reset([0.0, 0.0, robot.standing_base_height_m])
    steps = int(round(result.sim_time_s / sim.model.opt.timestep))
    _, wall = _timed(lambda: sim.step(np.zeros(12), steps))
    split = {name: _ms(value) for name, value in result.timing.as_dict().items()}
    return {
        "simulated_s": result.sim_time_s,
        "loop_ms": _ms(result.wall_time_s),
        "real_time_factor": result.sim_time_s / result.wall_time_s,
        "split_ms": split,
        "bare_physics_ms": _ms(wall),
        "bare_physics_real_time_factor": result.sim_time_s / wall,
        "loop_over_physics": wall / result.wall_time_s,
    }


def versus_paper_stack(robot, count: int) -> dict:
    """CVXPY + ECOS rebuilt per solve, and the NLP rebuilt per solve, vs our paths."""

    if not paper_stack.available():
        return {"available": False, "install": paper_stack.INSTALL}
    solver = paper_stack.cvxpy_solver()
    nominal = crawl_transition(robot=robot).phases[-1].contacts["RF"]
    apart = robot_defaults(robot).patch_resolution_m
    offsets = [(apart * i, -apart * i, 0.0) for i in range(count)]
    problems = [crawl_transition(robot=robot, landing_w=nominal + np.array(o)) for o in offsets]
    paper_stack.solve_cvxpy(problems[0], solver)  # imports and CVXPY's own caches
    runs = [_timed(lambda p=p: paper_stack.solve_cvxpy(p, solver)) for p in problems]
    ours = [solve_convex(p) for p in problems]
    rebuilt = [paper_stack.solve_nonlinear_rebuilt(problems[i]) for i in range(min(2, count))]
    return {
        "available": True,
        "solver": solver,
        "problems": count,
        "cvxpy_per_solve_ms": float(np.median([_ms(s) for _, s in runs])),
        "verdicts_agree": int(sum(r[0] == o.feasible for (r, _), o in zip(runs, ours))),
        "nonlinear_rebuilt_per_solve_ms": float(np.median([_ms(s) for _, s in rebuilt])),
        "paper_s": paper_stack.PAPER_S,
    }


def nonlinear(robot, repeats: int) -> dict:
    """Warm-started candidates (2 cm apart) and whole crawl cycles on the stairs."""
    from ..feasibility.nonlinear import stored  # CasADi, a heavy import: loaded at the first nonlinear solve
    from ..feasibility.nonlinear.nlp import STRUCTURES, clear_structures
    from ..feasibility.nonlinear.solve import solve_nonlinear

    defaults = robot_defaults(robot)
    nominal = crawl_transition(robot=robot).phases[-1].contacts["RF"]
    apart = defaults.patch_resolution_m
    cells = [crawl_transition(robot=robot, landing_w=nominal + [apart * i, 0.0, 0.0]) for i in range(repeats + 1)]
    previous, warm = solve_nonlinear(cells[0]), []
    for problem in cells[1:]:
        result, seconds = _timed(lambda p=problem, w=previous: solve_nonlinear(p, warm_start=w))
        warm.append((seconds, result.iterations, result.feasible))
        previous = result if result.feasible else previous
    stairs, gait, start_x = defaults.stairs(), defaults.gait("crawl"), plan_stairs_start_x_m(robot)
    cycles = [plan_problem(robot, gait, stairs, start_base_xy=(start_x + 0.01 * i, 0.0)) for i in range(repeats + 1)]
    # The convex cycles start 5 mm further: problems of their own, whose foothold-free terms
    # neither run finds cached from the other, as a planner meets every problem new (their
    # structures' assemblers are made in the warm-up and timed on their own).
    convex_cycles = [
        plan_problem(robot, gait, stairs, start_base_xy=(start_x + 0.005 + 0.01 * i, 0.0)) for i in range(repeats + 1)
    ]
    clear_assemblers()  # the nonlinear runs' convex warm starts made them; here their set-up is timed
    # the first cycle sets its structures up: sparsity patterns, then (a structure met twice) assemblers
    _, first_convex_s = _timed(lambda: solve_convex(convex_cycles[0]))
    convex_runs = [_timed(lambda p=p: solve_convex(p)) for p in convex_cycles[1:]]
    clear_structures()
    with stored.suspended():  # built, whatever is stored
        _, first_s = _timed(lambda: solve_nonlinear(cycles[0]))  # builds the NLP of the cycle's structure
    build_s = sum(structure.build_time_s for structure in STRUCTURES.values())
    for key, structure in STRUCTURES.items():
        stored.store(key, structure)
    clear_structures()  # as the next process meets the cycle: its NLPs stored
    _, first_stored_s = _timed(lambda: solve_nonlinear(cycles[0]))
    load_s = sum(structure.build_time_s for structure in STRUCTURES.values())
    runs = [_timed(lambda p=p: solve_nonlinear(p)) for p in cycles[1:]]
    return {
        "cycle_convex_ms": float(np.median([_ms(s) for _, s in convex_runs])),
        "cycle_convex_feasible": int(sum(r.feasible for r, _ in convex_runs)),
        "cycle_convex_first_call_ms": _ms(first_convex_s),
        "candidate_warm_ms": float(np.median([_ms(s) for s, _, _ in warm])),
        "candidate_warm_iterations": float(np.median([i for _, i, _ in warm])),
        "candidate_feasible": int(sum(f for _, _, f in warm)),
        "candidates": len(warm),
        "cycle_ms": float(np.median([_ms(s) for _, s in runs])),
        "cycle_iterations": float(np.median([r.iterations for r, _ in runs])),
        "cycle_feasible": int(sum(r.feasible for r, _ in runs)),
        "cycles": len(runs),
        "cycle_subhorizons": cycles[0].n_subhorizons,
        "cycle_nlp_build_ms": _ms(build_s),
        "cycle_first_call_ms": _ms(first_s),
        "cycle_nlp_load_ms": _ms(load_s),
        "cycle_first_call_stored_ms": _ms(first_stored_s),
        "cycle_nlps_loaded": sum(structure.source == "loaded" for structure in STRUCTURES.values()),
    }


def geometry(robot, repeats: int = 10, sizes: tuple[int, ...] = (15, 31)) -> dict:
    """The geometric checks (VFA: every criterion of :func:`~footholds.selection.evaluate_geometry`)
    of the stairs patch of ``footholds patch`` (RF, the robot's cell size), for patches of
    ``sizes`` cells a side, as the pipeline runs them on a planned horizon
    (``evaluate_foothold_patch(formulation=None, setup=...)``: the cells, their normals and the
    stance's base poses included); and planning that horizon (the reference footholds,
    :func:`~footholds.planning.plan_setup`), timed apart."""
    defaults = robot_defaults(robot)
    stairs, gait = defaults.stairs(), defaults.gait("crawl")

    def setup():
        return plan_setup(robot, gait, stairs, cycles=2, start_base_xy=(defaults.stairs_start_x_m, 0.0))

    planned = setup()
    out = {"plan_setup_ms": float(np.median([_ms(_timed(setup)[1]) for _ in range(repeats)])), "sizes": {}}
    for cells in sizes:

        def checks(cells=cells):
            return evaluate_foothold_patch(robot, gait, stairs, "RF", formulation=None, cells=cells, setup=planned)

        runs = [_timed(checks) for _ in range(repeats)]
        out["sizes"][str(cells)] = {
            "cells": cells * cells,
            "ms": float(np.median([_ms(s) for _, s in runs])),
            "safe_cells": int(runs[0][0].geometry.safe.sum()),
        }
    return out


def planning_step(robot, workers: int, steps: int = 5, refine_subhorizons: int = 2) -> dict:
    """Planning steps on the stairs (RF), each a new problem (the start moves 1 cm a step):
    FRG + VFA + the nearest-first convex search with the chosen cell re-solved and verified +
    the nonlinear refinement of the chosen foothold over ``refine_subhorizons`` sub-horizons from
    the landing (2: a CSH of four switches). One step before the timed ones builds what a
    planner builds once per gait (solver patterns, the NLP). The full-map patch of the first
    step (``workers`` processes) is timed for comparison."""
    defaults = robot_defaults(robot)
    stairs, gait = defaults.stairs(), defaults.gait("crawl")

    # Not timed: builds the solver patterns and the NLP of this structure.
    _planning_step(robot, steps, refine_subhorizons)
    full = evaluate_foothold_patch(robot, gait, stairs, "RF", workers=workers)
    runs = []
    for i in range(steps):
        (patch, refined, refined_n), seconds = _timed(lambda i=i: _planning_step(robot, i, refine_subhorizons))
        runs.append((patch, refined, seconds))
    first = runs[0][0]
    return {
        "total_ms": float(np.median([_ms(s) for _, _, s in runs])),
        "total_max_ms": float(max(_ms(s) for _, _, s in runs)),
        "convex_search_ms": float(np.median([_ms(p.dynamics.solve_time_s) for p, _, _ in runs])),
        "nonlinear_refinement_ms": float(np.median([_ms(r.solve_time_s + r.build_time_s) for _, r, _ in runs])),
        "cells_checked": int(max(p.dynamics.evaluated.sum() for p, _, _ in runs)),
        "refined_subhorizons": refined_n,
        "steps": steps,
        "refined_feasible": int(sum(r.feasible for _, r, _ in runs)),
        "same_selection_as_full_map": first.selected == full.selected,
        "safe_cells": int(first.geometry.safe.sum()),
        "subhorizons": len(first.dynamics.subhorizons),
        "full_map_convex_ms": _ms(full.dynamics.solve_time_s),
        "full_map_feasible_cells": int(full.dynamics.feasible.sum()),
        "workers": workers,
    }


def _planning_step(robot, i: int, refine_subhorizons: int = 2):
    """One of :func:`planning_step`'s steps (the start ``i`` cm along x): (the patch, the refined
    result, the refined sub-horizons)."""
    from ..feasibility.nonlinear.solve import (
        solve_nonlinear,
    )  # CasADi, a heavy import: loaded at the first nonlinear solve

    defaults = robot_defaults(robot)
    stairs, gait = defaults.stairs(), defaults.gait("crawl")
    start = (0.01 * i, 0.0)
    patch = evaluate_foothold_patch(robot, gait, stairs, "RF", search="nearest_first", start_base_xy=start)
    span = patch.dynamics.subhorizons
    local = patch.setup.problem.subhorizon_slice(span.start, min(span.start + refine_subhorizons, span.stop))
    chosen = local if patch.selected_w is None else with_foothold(local, "RF", patch.nominal_w, patch.selected_w)
    return patch, solve_nonlinear(chosen), local.n_subhorizons


def advisor(robot, steps: int = 5) -> dict:
    """:meth:`~footholds.closed_loop.advisor.FootholdAdvisor.advise` on the stairs, as a
    controller calls it: the robot standing at the stairs' start (the base 1 cm further at each
    call, a new problem), at the gait time before RF lifts off (three quarters of the crawl's
    period: RF's patch on the first step, as :func:`planning_step`), the robot's crawl speed. One
    call before the timed ones builds what an advisor builds once (the solvers' structures). Each
    call is followed by one of :func:`planning_step`'s steps, timed too: the two are compared in
    the same minutes (the host's speed can change between sections)."""
    defaults = robot_defaults(robot)
    stairs, gait = defaults.stairs(), defaults.gait("crawl")
    advisor = FootholdAdvisor(robot, gait)
    command, t0 = (defaults.velocity_m_s, 0.0), 0.75 * gait.period_s

    def state(i: int) -> RobotState:
        base = np.array([defaults.stairs_start_x_m + 0.01 * i, 0.0, 0.0])
        feet = {leg: base + np.asarray(p) for leg, p in robot.standing_feet_in_base().items()}
        feet = {leg: np.array([p[0], p[1], float(stairs.height(p[0], p[1]))]) for leg, p in feet.items()}
        base[2] = float(stairs.height(base[0], base[1])) + robot.standing_base_height_m
        return RobotState(base, (1.0, 0.0, 0.0, 0.0), feet_w=feet)

    advisor.advise(stairs, state(steps), t0, command)  # not timed: builds the solvers' structures
    _planning_step(robot, steps)
    calls, planned = [], []
    for i in range(steps):
        calls.append(advisor.advise(stairs, state(i), t0, command))
        planned.append(_timed(lambda i=i: _planning_step(robot, i))[1])
    return {
        "advise_ms": float(np.median([_ms(a.time_s) for a in calls])),
        "planning_step_ms": float(np.median([_ms(s) for s in planned])),
        "advise_max_ms": float(max(_ms(a.time_s) for a in calls)),
        "legs": sorted(calls[0].legs),
        "verified": int(sum(all(leg.verified for leg in a.legs.values()) for a in calls)),
        "steps": steps,
    }


def stairs_patch(robot, workers: int, nonlinear: bool, straightforward: int = 10) -> dict:
    """The 15 x 15 RF patch of ``footholds patch --scenario stairs`` (its start, every safe
    cell checked over the sub-horizons it affects), convex and, unless ``nonlinear`` is False,
    nonlinear, on ``workers`` processes. The nonlinear time includes making its NLPs, as a
    fresh ``footholds patch --formulation nonlinear`` does: loaded where they are stored (every
    run on a machine after its first), else built (the report counts which). Untimed: what answered the convex
    patch's sub-horizon QPs, and ``straightforward`` of its cells against their own problems.
    The same patch for the robot's trot is timed too (convex)."""
    from ..feasibility.nonlinear.nlp import (
        STRUCTURES,
        clear_structures,
    )  # CasADi, a heavy import: loaded at the first nonlinear solve

    defaults = robot_defaults(robot)

    def patch(formulation, gait="crawl"):
        return evaluate_foothold_patch(
            robot,
            defaults.gait(gait),
            defaults.stairs(),
            "RF",
            formulation=formulation,
            start_base_xy=(defaults.stairs_start_x_m, 0.0),
            workers=workers,
        )

    convex = patch("convex")
    patch("convex", "trot")  # its structures built: a planner builds them once per gait
    trot = patch("convex", "trot")
    out = {
        "trot_convex_ms": _ms(trot.dynamics.solve_time_s),
        "trot_safe_cells": int(trot.geometry.safe.sum()),
        "safe_cells": int(convex.geometry.safe.sum()),
        "subhorizons": len(convex.dynamics.subhorizons),
        "workers": workers,
        "convex_ms": _ms(convex.dynamics.solve_time_s),
        "convex_feasible": int(convex.dynamics.feasible.sum()),
        "nonlinear_ms": None,
        "nonlinear_feasible": None,
    }
    out.update(_stairs_answers(convex, straightforward))
    if nonlinear:
        clear_structures()
        result = patch("nonlinear")
        sources = Counter(structure.source for structure in STRUCTURES.values())
        out.update(
            nonlinear_ms=_ms(result.dynamics.solve_time_s),
            nonlinear_feasible=int(result.dynamics.feasible.sum()),
            nonlinear_nlps_loaded=sources["loaded"],
            nonlinear_nlps_built=sources["built"],
        )
    return out


def _stairs_answers(patch, straightforward: int) -> dict:
    """What settled each sub-horizon QP of a convex patch's safe cells (evaluated again, one
    process), and how many of ``straightforward`` cells (spread over the patch) the patch's map
    gives as their own problems solved in full do (verdict, and cost to 1e-6)."""

    span = patch.dynamics.subhorizons
    local = patch.setup.problem.subhorizon_slice(span.start, span.stop)
    safe = np.argwhere(patch.geometry.safe)
    cells, normals = patch.cells_w[patch.geometry.safe], patch.normals_w[patch.geometry.safe]
    evaluator = CandidateEvaluator(local, patch.leg, patch.nominal_w, expected_candidates=len(cells))
    evaluator.screen(cells, normals)
    evaluator.settle(cells, normals)
    settled = Counter(step for c, n in zip(cells, normals) for step in evaluator.evaluate(c, n).settled_by)
    agree = 0
    chosen = np.linspace(0, len(safe) - 1, min(straightforward, len(safe))).astype(int)
    for index in safe[chosen]:
        index = tuple(index)
        full = solve_convex(
            with_foothold(local, patch.leg, patch.nominal_w, patch.cells_w[index], patch.normals_w[index])
        )
        ok, cost = patch.dynamics.feasible[index], patch.dynamics.cost[index]
        agree += bool(full.feasible == ok and (not ok or abs(full.cost - cost) <= 1e-6 * max(1.0, abs(full.cost))))
    return {
        "convex_settled_by": {step: settled[step] for step in ("relaxation", "partial", "wrench_space", "qp")},
        "straightforward": {"cells": len(chosen), "agree": agree},
    }


def scaling(robot, quick: bool) -> dict:
    """Convex patch time vs candidates; convex and nonlinear time vs horizon length."""
    from ..feasibility.nonlinear.solve import (
        solve_nonlinear,
    )  # CasADi, a heavy import: loaded at the first nonlinear solve

    problem = crawl_transition(robot=robot)
    nominal = problem.phases[-1].contacts["RF"]
    evaluator = CandidateEvaluator(problem, "RF", nominal)
    by_candidates = []
    for cells in (3, 5, 9) if quick else (3, 5, 9, 15):
        candidates = _patch_candidates(robot, nominal, cells)
        _, seconds = _timed(lambda c=candidates: [evaluator.evaluate(x) for x in c])
        by_candidates.append({"candidates": len(candidates), "serial_ms": _ms(seconds)})
    defaults = robot_defaults(robot)
    horizon = plan_problem(robot, defaults.gait("crawl"), defaults.scenario("flat"), cycles=2)
    by_length = []
    for n in (1, 2, 4) if quick else (1, 2, 4, 8):
        part = horizon.subhorizon_slice(0, n)
        solve_nonlinear(part)  # builds this structure's NLP
        _, convex_s = _timed(lambda p=part: solve_convex(p))
        _, nonlinear_s = _timed(lambda p=part: solve_nonlinear(p))
        switches = sum(
            len(horizon.phases[j].legs) != len(horizon.phases[j + 1].legs)
            for j in range(sum(horizon.subhorizon_phases[:n]) - 1)
        )
        by_length.append(
            {
                "subhorizons": n,
                "contact_switches": int(switches),
                "convex_ms": _ms(convex_s),
                "nonlinear_ms": _ms(nonlinear_s),
            }
        )
    return {"by_candidates": by_candidates, "by_horizon": by_length}


_MEMORY_SCRIPT = """
import json, re, resource, sys
from footholds.io.robots import RobotSource
from footholds.robot import robot_defaults
from footholds.selection.pipeline import evaluate_foothold_patch
robot = RobotSource.from_dict(json.loads(sys.argv[2])).load()
d = robot_defaults(robot)
evaluate_foothold_patch(robot, d.gait("crawl"), d.stairs(), "RF", workers=int(sys.argv[1]))
with open("/proc/self/status") as status:
    own_kb = int(re.search(r"VmHWM:\\s+(\\d+)", status.read()).group(1))
print(own_kb, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
"""


def memory(workers: int, robot: RobotSource | None = None) -> dict:
    """Peak resident set [MB] of a fresh process evaluating ``robot``'s stairs patch (default
    HyQ), and of its workers.

    The workers are forks of that process: most of their pages are shared with it.
    """
    source = json.dumps((robot or RobotSource()).to_dict())
    out = subprocess.run(
        [sys.executable, "-c", _MEMORY_SCRIPT, str(workers), source],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    own_kb, children_kb = (int(v) for v in out.stdout.split()[-2:])
    return {"patch_peak_rss_mb": own_kb / 1024.0, "worker_peak_rss_mb": children_kb / 1024.0, "workers": workers}


def calibration() -> dict:
    """A fixed workload timed before and after the sections: this machine's speed at the time.

    The same 200 re-solves of the built-in crawl transition's QP (PIQP, set up once) and the
    same 200 builds of it (problems met new: by its structure's assembler): shared machines run the same code up to ~40%
    slower at times, and this says how fast the machine was during a run, so that two runs
    can be compared (a slow run shows a larger calibration time).
    """

    problem = crawl_transition()
    solver = piqp_solver(build_convex(problem).qp)
    _, solve_s = _timed(lambda: [solver.solve() for _ in range(200)])
    variants = [problem.translated([0.001 * i, 0.0, 0.0]) for i in range(200)]  # new numbers: no cache hits
    for i in (1, 2):  # a structure met twice has its assembler: the timed builds all use it
        build_convex(problem.translated([-0.001 * i, 0.0, 0.0]))
    _, build_s = _timed(lambda: [build_convex(v) for v in variants])
    return {"qp_solve_ms": _ms(solve_s) / 200, "qp_build_ms": _ms(build_s) / 200}
