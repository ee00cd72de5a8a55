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

import numpy as np

from ...errors import ProblemError
from ..model.dynamics import GRAVITY_MPS2
from ..problem import TransitionProblem
from ..result import TransitionResult
from ..status import Status
from .guess import initial_guess
from .nlp import Structure, orientation_degree, parameters, structure_for
from .options import STARTS, NonlinearOptions
from .readback import decode_result

_IPOPT_STATUS = {
    "Solve_Succeeded": Status.OPTIMAL,
    "Solved_To_Acceptable_Level": Status.ACCEPTABLE,
    "Infeasible_Problem_Detected": Status.INFEASIBLE,
    "Maximum_Iterations_Exceeded": Status.MAX_ITERATIONS,
    "Maximum_CpuTime_Exceeded": Status.TIME_LIMIT,
    "Maximum_WallTime_Exceeded": Status.TIME_LIMIT,
    "Restoration_Failed": Status.RESTORATION_FAILED,
    "Error_In_Step_Computation": Status.NUMERICAL_ERROR,
    "Invalid_Number_Detected": Status.NUMERICAL_ERROR,
}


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
            problem; default) or "hover" (see :func:`.guess.initial_guess`).
    """
    options = options or NonlinearOptions()
    run = _run(problem, options, getattr(warm_start, "solver_state", None), start)
    common = dict(
        formulation="nonlinear",
        angular=problem.angular,
        constraints=problem.constraints,
        solver="ipopt",
        build_time_s=run.build_time_s,
        solve_time_s=run.solve_time_s,
        iterations=run.iterations,
        name=problem.name,
        problem=problem,
    )
    if run.status != Status.OPTIMAL:
        return TransitionResult(False, run.status, None, **common)
    return decode_result(
        problem, run.structure, run.state.x, run.origin, common, run.state, orientation_degree(problem, options)
    )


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
    :func:`footholds.selection.dynamic.confirm_selection`).
    """
    run = _run(problem, options or NonlinearOptions(), getattr(warm_start, "solver_state", None), "convex")
    feasible = run.status == Status.OPTIMAL
    return NonlinearVerdict(
        feasible,
        run.cost if feasible else float("nan"),
        run.status,
        run.iterations,
        run.solve_time_s,
        run.state if feasible else None,
    )


@dataclass(frozen=True)
class _Run:
    """One IPOPT call and what its callers read from it."""

    status: str
    cost: float
    iterations: int
    state: NonlinearSolverState | None
    structure: Structure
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
        raise ProblemError(
            "constraints",
            'the nonlinear formulation supports "sampled" only: '
            "L_dot(Theta) is not a polynomial, so constraints cannot be made to hold for every t",
        )
    guess = []

    def guess_for(structure: Structure, origin: np.ndarray) -> tuple[np.ndarray, str]:
        """(x0, the start it is) from ``start`` for ``problem`` as given (its convex start keeps
        the force limit), computed once: the NLPs with and without the limit share the
        variables' layout."""
        if not guess:
            guess.append(initial_guess(problem, structure, origin, orientation_degree(problem, options), start))
        return guess[0]

    if problem.max_normal_force_n is None:
        return _run_structure(problem, options, state, guess_for)
    shortcut = replace(options, max_iterations=min(options.max_iterations, RELAXED_MAX_ITERATIONS))
    relaxed = _run_structure(problem._derived(max_normal_force_n=None), shortcut, state, guess_for)
    if relaxed.status == Status.OPTIMAL and _max_normal_force(problem, relaxed) <= problem.max_normal_force_n:
        return relaxed
    full = _run_structure(problem, options, state, guess_for)
    return replace(
        full,
        build_time_s=full.build_time_s + relaxed.build_time_s + relaxed.solve_time_s,
        iterations=full.iterations + relaxed.iterations,
    )


RELAXED_MAX_ITERATIONS = 50
"""IPOPT's iteration limit for the NLP without the normal-force limit (see :func:`_run`).
Over 35 horizons (crawl cycles up and down the stairs and on rough ground, trots on flat
ground and on the stairs) it converged in at most 45 iterations, or ran out of 300 (a stairs
trot from the convex start, which the NLP with the limit then solved in 15). Over 144 more (the
nine robots' crawls and trots on stepping stones, stairs, flat and rough ground, two starts
each) it converged in at most 38 where its optimum was kept; it ran out of 80 on two of HyQ's
flat trots (the NLP with the limit then took 13) and took 67 on an ANYmal crawl on stepping
stones whose optimum broke the limit (then 50): 50 keeps every answer and cuts those."""


def _max_normal_force(problem: TransitionProblem, run: _Run) -> float:
    """The largest normal force [N] of a solution: f.n = m |g| sum_g lambda_g per foot."""
    xs = run.structure.layout["x"]
    weights = [run.state.x[xs.slices[f"f{j}"][0]].reshape(-1, 4).sum(axis=1) for j in range(len(problem.phases))]
    return float(np.max(np.concatenate(weights))) * problem.mass_kg * GRAVITY_MPS2


def _run_structure(
    problem: TransitionProblem, options: NonlinearOptions, state: NonlinearSolverState | None, guess_for
) -> _Run:
    """Build (or reuse) the NLP of ``problem``'s structure and solve it, warm from ``state``
    when it is of the same structure, else from ``guess_for(structure, origin)`` (x0 and
    which start it is, which sets IPOPT's initial barrier)."""
    t_begin = time.perf_counter()
    structure = structure_for(problem, options)
    origin = np.array(problem.initial.com)
    args = dict(
        p=parameters(problem, structure, origin),
        lbx=structure.lbx,
        ubx=structure.ubx,
        lbg=structure.lbg,
        ubg=structure.ubg,
    )
    warm = state is not None and state.x.shape == structure.lbx.shape and state.lam_g.shape == structure.lbg.shape
    if warm:
        args.update(x0=state.x, lam_x0=state.lam_x, lam_g0=state.lam_g)
        start = "warm"
    else:
        args["x0"], start = guess_for(structure, origin)
    solver = structure.solver(start)
    build = time.perf_counter() - t_begin
    solve_start = time.perf_counter()
    out = solver(**args)
    solve = time.perf_counter() - solve_start
    stats = solver.stats()
    status = _IPOPT_STATUS.get(stats["return_status"], Status.SOLVER_ERROR)
    z = np.array(out["x"]).ravel()
    if status == Status.OPTIMAL and not np.all(np.isfinite(z)):
        status = Status.NUMERICAL_ERROR
    state = None
    if status == Status.OPTIMAL:
        state = NonlinearSolverState(z, np.array(out["lam_x"]).ravel(), np.array(out["lam_g"]).ravel())
    return _Run(status, float(out["f"]), int(stats["iter_count"]), state, structure, origin, build, solve)
