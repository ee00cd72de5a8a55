"""The nonlinear formulation (paper Sec. IV-B): CoM, way-points and base orientation together.

Decision variables, for every sub-horizon i of the horizon:
  * rho_i, the free control point of the CoM Bezier curve (as in the convex formulation);
  * the enhanced end state x_bar_i = x_d,i + x_v,i: offsets dc_i of the CoM position and
    ddc_i of the CoM acceleration at the way-point (and at the final state); the velocity and
    jerk keep their desired values (paper: "keeping fixed the velocity");
  * the base orientation Theta_i(t): a Bezier curve (degree 11 by default) whose three first
    and three last control points are fixed by the desired orientation, rate and (zero)
    angular acceleration at the way-points, leaving degree - 5 free control points per
    sub-horizon. This keeps Theta, Theta_dot and Theta_ddot exactly consistent (they are
    derivatives of one curve, no extra constraints), C2 across way-points, and small (18
    numbers per sub-horizon). Degree 7 is enough for a crawl but not for a trot, whose body
    must roll and pitch within each two-foot phase and come back (see the README);
  * the contact forces at every sample, written on the four edges of each friction pyramid,
    f = sum_g lambda_g v_g with lambda >= 0 (exactly the pyramid |f.t1|, |f.t2| <= mu f.n),
    so that friction is a bound on the variables, which IPOPT handles far more cheaply than
    inequality rows; f.n = sum_g lambda_g makes the force limit one linear row.

Sub-horizon i + 1 starts from exactly the variables sub-horizon i ends with, so the continuity
X0 = Xf of paper eq. 5 holds by construction (the equality constraint is eliminated, not
dropped; a test checks it numerically). L_dot = L_dot_f(Theta, Theta_dot, Theta_ddot) (paper
eq. 3) is substituted into the dynamics. The cost is sum ||L_dot||^2 + ||c''||^2.

The NLP is built once per *structure* (which feet in which phase, phase durations, samples,
modes) with every other number as a parameter, and solved by IPOPT with exact derivatives
(CasADi's, taken per sample and assembled by the chain rule: :mod:`.lifted`). It starts from
the convex solution of the same problem (or from a previous nonlinear solution, for a
neighbouring foothold). Constraints are sampled only: L_dot_f(Theta) is not a
polynomial, so the control-point argument of the "continuous" mode does not apply.

Angular modes: "tracked" (the paper: L_dot free, minimized), "zero" (L_dot = 0 at the samples)
and "bounded" (|L_dot| <= angular_bound per axis).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from ..errors import ProblemError
from .bezier import Bezier
from .convex import orientation_reference, solve_subhorizons
from .dynamics import GRAVITY_MPS2, angular_momentum_rate, contact_frame, phase_edges
from .nonlinear_nlp import NonlinearOptions, _boundary_maps, _orientation_degree, _parameters, _structure, _Structure
from .problem import TransitionProblem
from .result import FEASIBLE_STATUS, ComSegment, Sample, TransitionResult, _frozen

_IPOPT_STATUS = {
    "Solve_Succeeded": "optimal",
    "Solved_To_Acceptable_Level": "acceptable",
    "Infeasible_Problem_Detected": "infeasible",
    "Maximum_Iterations_Exceeded": "max_iterations",
    "Maximum_CpuTime_Exceeded": "time_limit",
    "Maximum_WallTime_Exceeded": "time_limit",
    "Restoration_Failed": "restoration_failed",
    "Error_In_Step_Computation": "numerical_error",
    "Invalid_Number_Detected": "numerical_error",
}


def _initial_guess(problem: TransitionProblem, structure: _Structure, origin: np.ndarray, degree_o: int,
                   start: str) -> tuple[np.ndarray, str]:
    """(x0, the start it is) from the convex formulation (L_dot tracked, way-points fixed) of
    the same problem (``start="convex"``), or a hover guess (``"hover"``, also the fallback
    when the convex problem is infeasible): the weight shared evenly by the feet, the CoM's free
    point midway between the ends. The orientation starts on the designed quintic either way."""
    xs = structure.layout["x"]
    x0 = np.zeros(xs.size)
    parts = solve_subhorizons(replace(problem, angular="tracked", constraints="sampled")) if start == "convex" else []
    convex = len(parts) == problem.n_subhorizons and all(solution.found for _, solution in parts)
    weight = problem.mass_kg * GRAVITY_MPS2
    rho = x0[xs.slices["rho"][0]].reshape(-1, 3)  # views into x0
    theta_free = x0[xs.slices["theta_free"][0]].reshape(problem.n_subhorizons, -1)
    states = problem.boundary_states()
    for i, (sub, phases) in enumerate(zip(problem.subproblems(), problem.subhorizon_phase_ranges())):
        theta_free[i] = orientation_reference(sub).elevate(degree_o).control_points[3 : degree_o - 2].ravel()
        if not convex:  # the weight shared evenly, straight up the normals; a straight-line CoM
            rho[i] = 0.5 * (states[i].com + states[i + 1].com) - origin
            for j in phases:
                x0[xs.slices[f"f{j}"][0]] = 0.25 / len(problem.phases[j].legs)
            continue
        build, solution = parts[i]
        rho[i] = solution.z[:3] + build.origin_w - origin  # the QP's x is the free point about its origin
        for j, block in zip(phases, build.blocks):
            forces = block.forces_at_samples(solution.z, build.scale_n) / weight  # (sample, leg, 3)
            frames = np.array([contact_frame(problem.phases[j].normals[leg]) for leg in block.legs])
            x0[xs.slices[f"f{j}"][0]] = _edge_weights(forces, frames, problem.friction).ravel()  # (sample, leg, edge)
    return x0, "convex" if convex else "hover"


def _edge_weights(forces, frames, friction: float) -> np.ndarray:
    """lambda >= 0 (as far as possible) with sum_g lambda_g v_g = force, v_g the pyramid edges;
    ``forces`` (..., n_legs, 3) and each leg's contact frame (n_legs, 3, 3) (rows t1, t2, n)
    -> (..., n_legs, 4).

    The edges n + mu (+-t1 +-t2) leave one direction free, (1, -1, -1, 1); it is used to
    push the smallest weight up. Forces outside the pyramid give clipped (approximate) weights.
    """
    local = np.einsum("...ld,lkd->...lk", forces, frames)  # (f.t1, f.t2, f.n) per leg
    a, b, c = local[..., 0] / friction, local[..., 1] / friction, local[..., 2]
    base = 0.25 * np.stack([c + a + b, c + a - b, c - a + b, c - a - b], axis=-1)
    shift = 0.5 * (np.minimum(base[..., 1], base[..., 2]) - np.minimum(base[..., 0], base[..., 3]))
    return np.maximum(base + shift[..., None] * np.array([1.0, -1.0, -1.0, 1.0]), 1e-9)


STARTS = ("convex", "hover")


@dataclass(frozen=True)
class NonlinearSolverState:
    """What a warm start needs: the primal solution and the multipliers."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray


def solve_nonlinear(
    problem: TransitionProblem,
    options: NonlinearOptions | None = None,
    warm_start: TransitionResult | None = None,
    start: str = "convex",
) -> TransitionResult:
    """Solve the nonlinear formulation.

    Args:
        options: See :class:`NonlinearOptions`.
        warm_start: A previous nonlinear result of the same structure (e.g. the neighbouring
            foothold): its primal and dual solution start IPOPT (warm-start mode).
        start: Otherwise, where IPOPT starts: "convex" (the convex solution of the same
            problem; default) or "hover" (see :func:`_initial_guess`).
    """
    options = options or NonlinearOptions()
    run = _run(problem, options, getattr(warm_start, "solver_state", None), start)
    common = dict(
        formulation="nonlinear", angular=problem.angular, constraints=problem.constraints,
        solver="ipopt", build_time_s=run.build_time_s, solve_time_s=run.solve_time_s,
        iterations=run.iterations, name=problem.name, problem=problem,
    )
    if run.status != FEASIBLE_STATUS:
        return TransitionResult(False, run.status, None, **common)
    return _decode(problem, run.structure, run.state.x, run.origin, common, run.state, _orientation_degree(problem, options))


@dataclass(frozen=True)
class NonlinearVerdict:
    """The nonlinear verdict on a problem without the trajectories (see :func:`nonlinear_verdict`).

    Attributes:
        feasible: IPOPT reported an optimal solution.
        cost: Its objective, sum ||L_dot||^2 + ||c''||^2 at the samples (NaN when infeasible).
        status: As :attr:`TransitionResult.status`.
        iterations: IPOPT iterations. solve_time_s: Wall time of the IPOPT call [s].
        solver_state: The primal-dual solution, to warm-start a neighbouring problem (None
            when infeasible).
    """

    feasible: bool
    cost: float
    status: str
    iterations: int
    solve_time_s: float
    solver_state: NonlinearSolverState | None = field(default=None, compare=False, repr=False)


def nonlinear_verdict(
    problem: TransitionProblem,
    options: NonlinearOptions | None = None,
    warm_start: NonlinearVerdict | TransitionResult | None = None,
) -> NonlinearVerdict:
    """:func:`solve_nonlinear`'s verdict and cost only: no trajectories are read back.

    For the many candidates of a foothold patch; the chosen one is solved again in full and
    checked by :func:`footholds.feasibility.verify` (see
    :func:`footholds.selection.patch.confirm_selection`).
    """
    run = _run(problem, options or NonlinearOptions(), getattr(warm_start, "solver_state", None), "convex")
    feasible = run.status == FEASIBLE_STATUS
    return NonlinearVerdict(feasible, run.cost if feasible else float("nan"), run.status, run.iterations,
                            run.solve_time_s, run.state if feasible else None)


@dataclass(frozen=True)
class _Run:
    """One IPOPT call and what its callers read from it."""

    status: str
    cost: float
    iterations: int
    state: NonlinearSolverState | None
    structure: _Structure
    origin: np.ndarray
    build_time_s: float
    solve_time_s: float


def _run(problem: TransitionProblem, options: NonlinearOptions, state: NonlinearSolverState | None, start: str) -> _Run:
    """Solve ``problem``'s NLP, its normal-force limit added only when needed.

    The NLP without the limit is solved first (a crawl cycle's 1160 rows become 720; IPOPT
    then takes about one iteration fewer, each ~10% cheaper). Its optimum, when every normal
    force is within the limit, is an optimum with it (the limit's multipliers are zero);
    otherwise the NLP with the limit is solved. That first attempt is given at most
    :data:`RELAXED_MAX_ITERATIONS`: it is a shortcut, and when it has not converged by then
    the NLP with the limit decides. (The convex QP keeps its limit rows: PIQP needs more
    iterations without them, 14 instead of 11 on a landing patch.)
    """
    if start not in STARTS:
        raise ProblemError("start", f"must be one of {list(STARTS)}, got {start!r}")
    if problem.constraints != "sampled":
        raise ProblemError("constraints", 'the nonlinear formulation supports "sampled" only: '
                           "L_dot(Theta) is not a polynomial, so constraints cannot be made to hold for every t")
    guess = []

    def initial_guess(structure: _Structure, origin: np.ndarray) -> tuple[np.ndarray, str]:
        """(x0, the start it is) from ``start`` for ``problem`` as given (its convex start keeps
        the force limit), computed once: the NLPs with and without the limit share the
        variables' layout."""
        if not guess:
            guess.append(_initial_guess(problem, structure, origin, _orientation_degree(problem, options), start))
        return guess[0]

    if problem.max_normal_force_n is None:
        return _run_structure(problem, options, state, initial_guess)
    shortcut = replace(options, max_iterations=min(options.max_iterations, RELAXED_MAX_ITERATIONS))
    relaxed = _run_structure(problem._derived(max_normal_force_n=None), shortcut, state, initial_guess)
    if relaxed.status == FEASIBLE_STATUS and _max_normal_force(problem, relaxed) <= problem.max_normal_force_n:
        return relaxed
    full = _run_structure(problem, options, state, initial_guess)
    return replace(full, build_time_s=full.build_time_s + relaxed.build_time_s + relaxed.solve_time_s,
                   iterations=full.iterations + relaxed.iterations)


RELAXED_MAX_ITERATIONS = 80
"""IPOPT's iteration limit for the NLP without the normal-force limit (see :func:`_run`).
Over 35 horizons (crawl cycles up and down the stairs and on rough ground, trots on flat
ground and on the stairs) it converged in at most 45 iterations, or ran out of 300 (a stairs
trot from the convex start, which the NLP with the limit then solved in 15)."""


def _max_normal_force(problem: TransitionProblem, run: _Run) -> float:
    """The largest normal force [N] of a solution: f.n = m |g| sum_g lambda_g per foot."""
    xs = run.structure.layout["x"]
    weights = [run.state.x[xs.slices[f"f{j}"][0]].reshape(-1, 4).sum(axis=1) for j in range(len(problem.phases))]
    return float(np.max(np.concatenate(weights))) * problem.mass_kg * GRAVITY_MPS2


def _run_structure(problem: TransitionProblem, options: NonlinearOptions, state: NonlinearSolverState | None,
                   initial_guess) -> _Run:
    """Build (or reuse) the NLP of ``problem``'s structure and solve it, warm from ``state``
    when it is of the same structure, else from ``initial_guess(structure, origin)`` (x0 and
    which start it is, which sets IPOPT's initial barrier)."""
    t_begin = time.perf_counter()
    structure = _structure(problem, options)
    origin = np.array(problem.initial.com)
    args = dict(p=_parameters(problem, structure, origin), lbx=structure.lbx, ubx=structure.ubx,
                lbg=structure.lbg, ubg=structure.ubg)
    warm = state is not None and state.x.shape == structure.lbx.shape and state.lam_g.shape == structure.lbg.shape
    if warm:
        args.update(x0=state.x, lam_x0=state.lam_x, lam_g0=state.lam_g)
        start = "warm"
    else:
        args["x0"], start = initial_guess(structure, origin)
    solver = structure.solver(start)
    build = time.perf_counter() - t_begin
    solve_start = time.perf_counter()
    out = solver(**args)
    solve = time.perf_counter() - solve_start
    stats = solver.stats()
    status = _IPOPT_STATUS.get(stats["return_status"], "solver_error")
    z = np.array(out["x"]).ravel()
    if status == "optimal" and not np.all(np.isfinite(z)):
        status = "numerical_error"
    state = None
    if status == FEASIBLE_STATUS:
        state = NonlinearSolverState(z, np.array(out["lam_x"]).ravel(), np.array(out["lam_g"]).ravel())
    return _Run(status, float(out["f"]), int(stats["iter_count"]), state, structure, origin, build, solve)


def _decode(problem, structure, z, origin, common, solver_state, degree_o: int) -> TransitionResult:
    """Physical trajectories, forces and offsets from the NLP solution."""
    xs = structure.layout["x"]
    k, n_samples = len(problem.boundary), problem.samples_per_phase
    degree = 2 * k
    weight = problem.mass_kg * GRAVITY_MPS2
    get = lambda name: z[xs.slices[name][0]].reshape(xs.slices[name][1])  # noqa: E731
    rho, dc, dacc, theta_free = get("rho"), get("dc"), get("dacc"), get("theta_free")
    states = problem.boundary_states()
    shift = np.zeros((k, 3))
    shift[0] = origin
    start = states[0].com_derivatives(k) - shift
    com_segments, orientation_segments, samples, offsets = [], [], [], []
    cost = 0.0
    sample_times, starts = problem.sample_times_s(), problem.phase_start_times_s
    zero = _frozen(np.zeros(3))
    for i, phases in enumerate(problem.subhorizon_phase_ranges()):
        t0 = float(starts[phases.start])
        duration = float(sum(problem.phases[j].duration_s for j in phases))
        end = states[i + 1].com_derivatives(k) - shift
        end[0] += dc[i]
        if k > 2:
            end[2] += dacc[i]
        offsets.append((_frozen(dc[i]), _frozen(dacc[i] if k > 2 else np.zeros(3))))
        m_start, m_end = _boundary_maps(k, degree, duration)
        points = m_start @ start + m_end @ end
        points[k] = rho[i]
        com = Bezier(points + origin, duration)
        o_start = np.array([states[i].orientation, states[i].orientation_rate, np.zeros(3)])
        o_end = np.array([states[i + 1].orientation, states[i + 1].orientation_rate, np.zeros(3)])
        mo_start, mo_end = _boundary_maps(3, degree_o, duration)
        o_points = mo_start @ o_start + mo_end @ o_end
        o_points[3 : 3 + theta_free.shape[1] // 3] = theta_free[i].reshape(-1, 3)
        orientation = Bezier(o_points, duration)
        com_segments.append(ComSegment(t0, t0 + duration, com.control_points))
        orientation_segments.append(ComSegment(t0, t0 + duration, orientation.control_points))
        # The sub-horizon's samples at once (its phases' rows in order), then phase by phase.
        times = np.concatenate([sample_times[j] for j in phases])
        theta = [_frozen(orientation.evaluate(times - t0, r)) for r in range(3)]
        l_dot = _frozen(angular_momentum_rate(*theta, problem.inertia_body))
        acc = com.evaluate(times - t0, 2)
        for row, j in zip(range(0, len(times), n_samples), phases):
            rows = slice(row, row + n_samples)
            phase = problem.phases[j]
            cost += float(np.sum(l_dot[rows] ** 2) + np.sum(acc[rows] ** 2))
            edges = phase_edges(phase, problem.friction)
            weights = get(f"f{j}").reshape(n_samples, len(phase.legs), 4)
            forces = _frozen(weight * np.einsum("slg,lgd->sld", weights, edges))
            for s, t in enumerate(times[rows].tolist(), start=row):
                samples.append(Sample(t, j, l_dot[s], zero, MappingProxyType(dict(zip(phase.legs, forces[s - row]))),
                                      (theta[0][s], theta[1][s], theta[2][s])))
        start = end
    return TransitionResult(
        True, FEASIBLE_STATUS, cost, com=tuple(com_segments), samples=tuple(samples),
        orientation_segments=tuple(orientation_segments), waypoint_offsets=tuple(offsets),
        solver_state=solver_state, **common,
    )
