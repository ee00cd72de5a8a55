"""Independent re-check of a feasible result: does the returned trajectory really work?

Nothing here reuses the optimization: the CoM curve is evaluated from the result's control
points, the wrench from :func:`dynamics.body_wrench`, L_dot_ref from the problem's orientation
design (convex) or L_dot from the returned orientation by paper eq. 3 (nonlinear), and the
contact-force existence between samples is shown by forces found by NNLS, or an LP solved by
HiGHS (scipy).

Two levels:
  * at the samples, the returned forces and L_dot are checked directly: wrench residual,
    friction pyramid, normal-force bounds, the L_dot mode, the boundary and way-point states
    of every sub-horizon (which also gives continuity at the junctions);
  * at dense times (``dense_per_phase`` per phase, closed intervals), the smallest wrench
    residual any admissible forces (and L_dot, per mode) can reach, the worst of them
    (:func:`worst_wrench_residual`): times where non-negative edge weights (NNLS's, or least
    squares on the edges of an earlier time's) reach the wrench (to 1e-9 m |g|) are settled by
    them, the rest by one LP over all of them.

In "continuous" mode both must pass: the constraints hold for every t. In "sampled" mode only
the samples are promised; the dense figures are reported so the gap between samples is visible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..processes import map_in_processes
from .model.dynamics import (
    GRAVITY_MPS2,
    angular_momentum_rate,
    body_wrench,
    contact_frame,
    contact_matrix,
    friction_pyramid_rows,
    wrench_generators,
)
from .model.references import l_dot_reference, orientation_reference
from .problem import Phase, TransitionProblem

RELATIVE_TOLERANCE = 1e-5
"""Violations below this fraction of m |g| (about 9 mN for HyQ) count as satisfied."""

BOUNDARY_TOLERANCE = 1e-6
"""Relative mismatch allowed between a curve's end derivatives and the state it must reach."""


@dataclass(frozen=True)
class VerificationReport:
    """What the independent check found. Forces in N, moments in N m, positions in m.

    ``max_l_dot_ref_error_nm`` compares the returned L_dot_ref with the one recomputed from
    the orientation design (convex), or the returned L_dot with L_dot(Theta) recomputed from
    the returned orientation samples (nonlinear).
    """

    ok: bool
    checked: bool
    tolerance_n: float
    max_wrench_residual: float = 0.0
    max_friction_violation_n: float = 0.0
    max_force_bound_violation_n: float = 0.0
    max_angular_violation_nm: float = 0.0
    max_l_dot_ref_error_nm: float = 0.0
    max_boundary_error: float = 0.0
    dense_times_checked: int = 0
    dense_max_wrench_residual: float = 0.0
    dense_ok: bool = True
    reason: str = ""

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def verify(result, problem: TransitionProblem | None, dense_per_phase: int = 20) -> VerificationReport:
    """Re-check ``result`` against ``problem``; infeasible results have nothing to check."""
    if problem is None:
        raise ValueError("verify needs the problem the result answers")
    tol = RELATIVE_TOLERANCE * problem.mass_kg * GRAVITY_MPS2
    if not result.feasible:
        return VerificationReport(ok=True, checked=False, tolerance_n=tol, reason="nothing to verify: infeasible")
    if len(result.com) != problem.n_subhorizons:
        return VerificationReport(
            False, True, tol, reason=f"{len(result.com)} CoM segments for {problem.n_subhorizons} sub-horizons"
        )
    context = _Context(result, problem)
    wrench_res = friction = bound = angular = ref_err = 0.0
    coms, accs, refs = _at_samples(result, context)
    phase_of = np.array([s.phase for s in result.samples], dtype=int)
    pyramids: dict = {}  # (normal, friction) -> (pyramid rows, unit normal): the feet share a few
    for j in np.unique(phase_of):  # the samples of one phase share its contacts: checked together
        phase, members = problem.phases[j], np.flatnonzero(phase_of == j)
        group, legs = [result.samples[k] for k in members], list(phase.legs)
        wrong = next((s for s in group if sorted(s.forces) != sorted(legs)), None)
        if wrong is not None:
            return VerificationReport(
                False, True, tol, reason=f"sample at t={wrong.t_s}: forces for {sorted(wrong.forces)}, contacts {legs}"
            )
        forces = np.array([[s.forces[leg] for leg in legs] for s in group])  # (samples, legs, 3)
        l_dot = np.array([s.l_dot for s in group])
        l_dot_ref = np.array([s.l_dot_ref for s in group])
        w = body_wrench(coms[members], accs[members], l_dot, problem.mass_kg)
        total = forces.reshape(len(group), -1) @ contact_matrix(phase.contact_points_w).T
        wrench_res = max(wrench_res, float(np.max(np.abs(total - w))))
        rows, normals = _pyramids(pyramids, [phase.normals[leg] for leg in legs], problem.contact_frictions(phase))
        friction = max(friction, float(np.max(np.einsum("sld,lkd->slk", forces, rows))))
        f_n = np.einsum("sld,ld->sl", forces, normals)
        bound = max(bound, float(np.max(-f_n)))
        if problem.max_normal_force_n is not None:
            bound = max(bound, float(np.max(f_n - problem.max_normal_force_n)))
        if context.nonlinear:
            if any(s.orientation is None for s in group):
                return VerificationReport(False, True, tol, reason=f"a sample of phase {j} has no orientation")
            theta, theta_dot, theta_ddot = (np.array([s.orientation[r] for s in group]) for r in range(3))
            model = angular_momentum_rate(theta, theta_dot, theta_ddot, problem.inertia_body)
            ref_err = max(ref_err, float(np.max(np.abs(model - l_dot))))
        else:
            ref_err = max(ref_err, float(np.max(np.abs(refs[members] - l_dot_ref))))
        angular = max(angular, context.angular_violation(l_dot, l_dot_ref))
    boundary = _boundary_error(result, problem, context)
    samples_ok = max(wrench_res, friction, bound, angular, ref_err) <= tol and boundary <= BOUNDARY_TOLERANCE
    dense_times, dense_res = _dense_check(result, problem, context, dense_per_phase)
    dense_ok = dense_res <= tol
    ok = samples_ok and (dense_ok or problem.constraints == "sampled")
    reason = "" if ok else ("violations at the samples" if not samples_ok else "violations between the control points")
    return VerificationReport(
        ok,
        True,
        tol,
        wrench_res,
        friction,
        bound,
        angular,
        ref_err,
        boundary,
        dense_times,
        dense_res,
        dense_ok,
        reason,
    )


def _pyramids(known: dict, normals, frictions) -> tuple[np.ndarray, np.ndarray]:
    """Each foot's friction-pyramid rows (feet, 4, 3) and unit normal (feet, 3), the ones of a
    (normal, friction) seen before taken from ``known`` (and the new ones added to it)."""
    out = []
    for normal, mu in zip(normals, frictions):
        key = (normal.tobytes(), float(mu))
        if key not in known:
            known[key] = (friction_pyramid_rows(normal, mu), contact_frame(normal)[2])
        out.append(known[key])
    return np.array([rows for rows, _ in out]), np.array([n for _, n in out])


def verify_all(results, workers: int | None = None) -> list[VerificationReport | None]:
    """Each feasible result's :func:`verify` report against its own problem (None for an
    infeasible one), shared among ``workers`` processes (None: every available core) for lists
    long enough to pay for it (:data:`VERIFY_MIN_SHARE` feasible results per process); the
    same reports (:func:`footholds.processes.map_in_processes`)."""
    feasible = [i for i, result in enumerate(results) if result.feasible]
    reports = map_in_processes(lambda i: verify(results[i], results[i].problem), feasible, workers, VERIFY_MIN_SHARE)
    out: list[VerificationReport | None] = [None] * len(results)
    for i, report in zip(feasible, reports):
        out[i] = report
    return out


VERIFY_MIN_SHARE = 16
"""Feasible results from which a process of their own pays (:func:`verify_all`): a
verification takes milliseconds, forking a process and sending reports back about as long as
a few."""


def _at_samples(result, context: _Context):
    """CoM, CoM acceleration and (convex) L_dot_ref at every sample, from the curves and the
    problem's orientation design, evaluated one sub-horizon at a time."""
    samples = result.samples
    times = np.array([s.t_s for s in samples])
    pieces = np.array([context.subhorizon_of_phase[s.phase] for s in samples], dtype=int)
    coms, accs, refs = (np.zeros((len(samples), 3)) for _ in range(3))
    for i in np.unique(pieces):
        here = pieces == i
        coms[here] = result.com_position(times[here], segment=i)
        accs[here] = result.com_position(times[here], 2, segment=i)
        if not context.nonlinear:
            refs[here] = context.l_dot_ref(i, times[here])
    return coms, accs, refs


class _Context:
    """What the checks need to know about the horizon and the formulation."""

    def __init__(self, result, problem: TransitionProblem):
        self.problem = problem
        self.nonlinear = result.formulation == "nonlinear"
        self.subproblems = problem.subproblems()
        self.t_start = problem.phase_start_times_s[[r.start for r in problem.subhorizon_phase_ranges()]]
        self.subhorizon_of_phase = {j: i for i, r in enumerate(problem.subhorizon_phase_ranges()) for j in r}
        self.orientations = [orientation_reference(p) for p in self.subproblems]
        self.orientation_segments = result.orientation_segments
        self.states = _reached_states(result, problem)

    def l_dot_ref(self, i: int, times_s) -> np.ndarray:
        """The convex formulation's L_dot_ref at times of sub-horizon i, (len(times), 3)."""
        times = np.atleast_1d(np.asarray(times_s, dtype=float))
        return l_dot_reference(self.subproblems[i], self.orientations[i], times - self.t_start[i])

    def angular_violation(self, l_dot, l_dot_ref) -> float:
        """By how much L_dot leaves what the angular mode allows (<= 0: inside)."""
        p = self.problem
        if p.angular == "zero":
            return float(np.max(np.abs(l_dot)))
        if p.angular == "bounded":
            centre = np.zeros(3) if self.nonlinear else l_dot_ref
            return float(np.max(np.abs(l_dot - centre)) - p.angular_bound_nm)
        return 0.0

    def l_dot_intervals(self, i: int, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Bounds (low, high), each (len(times), 3), on L_dot at dense times of sub-horizon i, or
        None when L_dot is free."""
        p = self.problem
        if self.nonlinear:
            if not self.orientation_segments:
                return None
            seg = self.orientation_segments[i]
            curve, local = seg.curve(), times_s - seg.t_start_s
            value = angular_momentum_rate(*(curve.evaluate(local, order) for order in range(3)), p.inertia_body)
            return value, value
        if p.angular == "zero":
            zero = np.zeros((len(times_s), 3))
            return zero, zero
        if p.angular == "bounded":
            ref = self.l_dot_ref(i, times_s)
            return ref - p.angular_bound_nm, ref + p.angular_bound_nm
        return None


def _reached_states(result, problem: TransitionProblem) -> list[np.ndarray]:
    """The CoM derivatives each sub-horizon must start and end at: (n + 1) arrays (k, 3).

    The convex formulation reaches the desired states; the nonlinear one may move the
    way-point and final positions and accelerations by the returned offsets (enhanced states).
    """
    k = len(problem.boundary)
    states = [s.com_derivatives(k).copy() for s in problem.boundary_states()]
    for state, (d_com, d_acc) in zip(states[1:], result.waypoint_offsets):
        state[0] += d_com
        if k > 2:
            state[2] += d_acc
    return states


def _boundary_error(result, problem: TransitionProblem, context: _Context) -> float:
    """Largest relative mismatch of a sub-horizon's fixed end derivatives (and so continuity)."""
    k = len(problem.boundary)
    worst = 0.0
    for i, seg in enumerate(result.com):
        curve = seg.curve()
        ends = np.array([curve.evaluate([0.0, curve.duration_s], r) for r in range(k)])  # (k, 2, 3)
        start, end = ends[:, 0], ends[:, 1]
        for got, wanted in ((start, context.states[i]), (end, context.states[i + 1])):
            worst = max(worst, float(np.max(np.abs(got - wanted) / (1.0 + np.abs(wanted)))))
    return worst


def _dense_check(result, problem: TransitionProblem, context: _Context, per_phase: int) -> tuple[int, float]:
    """Smallest achievable wrench residual at dense times, worst over all of them."""
    if per_phase <= 0 or (context.nonlinear and not context.orientation_segments):
        return 0, 0.0
    starts = problem.phase_start_times_s
    groups = []
    for j, phase in enumerate(problem.phases):
        i = context.subhorizon_of_phase[j]
        times = np.linspace(starts[j], starts[j + 1], per_phase)
        coms, accs = result.com_position(times, segment=i), result.com_position(times, 2, segment=i)
        groups.append(_PhasePoints(phase, coms, accs, context.l_dot_intervals(i, times)))
    return per_phase * len(groups), _worst_of_groups(problem, groups)


@dataclass(frozen=True, eq=False)
class _PhasePoints:
    """Points of one phase for :func:`worst_wrench_residual`: CoM positions and accelerations
    (P, 3) and the L_dot bounds (low, high), each (P, 3), or None where L_dot is free."""

    phase: Phase
    coms: np.ndarray
    accs: np.ndarray
    l_dot_bounds: tuple[np.ndarray, np.ndarray] | None

    def point(self, k: int) -> tuple:
        """Point k as a ``(phase, com, com_acc, l_dot_bounds)`` tuple."""
        bounds = None if self.l_dot_bounds is None else (self.l_dot_bounds[0][k], self.l_dot_bounds[1][k])
        return self.phase, self.coms[k], self.accs[k], bounds


def min_wrench_residual(problem: TransitionProblem, phase, com, com_acc, l_dot_bounds=None) -> float:
    """min_{f, L_dot admissible} ||A f - w(L_dot)||_inf by LP (HiGHS).

    Admissible: friction pyramids, 0 <= f_n <= f_max, and L_dot within ``l_dot_bounds``
    (low, high) — equal bounds fix it — or free when None.
    """
    return _lp_worst_residual(problem, [(phase, com, com_acc, l_dot_bounds)])


WITNESS_TOLERANCE = 1e-9
"""A witness (forces found by NNLS on the pyramid edges) whose wrench residual is within this
fraction of m |g| settles its time without the LP (the LP's own tolerances are coarser)."""


def worst_wrench_residual(problem: TransitionProblem, points) -> float:
    """max over ``points`` of :func:`min_wrench_residual`: witnesses, then one LP; 0 for no points.

    ``points``: ``(phase, com, com_acc, l_dot_bounds)`` tuples. Each point has its own forces and
    L_dot, and all share one residual bound s: the least s for which every point's residual
    reaches s is the largest of the points' least residuals, as the points are independent. One
    LP instead of one per point (a result's dense check has dozens) costs a fraction of the time.

    A point whose L_dot is free or fixed is first tried with a witness: non-negative weights on
    its feet's pyramid edges, within f_max, whose wrench residual is at most
    :data:`WITNESS_TOLERANCE` m |g|. Such a point counts with that residual and leaves the LP
    (a feasible trajectory's every point, as a rule). The weights of a phase's points are found
    together (:func:`_witness_residuals`).
    """
    groups: dict = {}  # the points by (phase, L_dot free), in order
    for phase, com, acc, bounds in points:
        groups.setdefault((id(phase), bounds is None), (phase, []))[1].append((com, acc, bounds))
    stacked = []
    for (_, free), (phase, members) in groups.items():
        coms, accs = (np.array([m[r] for m in members], dtype=float) for r in (0, 1))
        bounds = None if free else tuple(np.array([m[2][r] for m in members], dtype=float) for r in (0, 1))
        stacked.append(_PhasePoints(phase, coms, accs, bounds))
    return _worst_of_groups(problem, stacked)


def _worst_of_groups(problem: TransitionProblem, groups: list[_PhasePoints]) -> float:
    """:func:`worst_wrench_residual` of the points of ``groups``: witnesses for the points whose
    L_dot is free or fixed (a phase's together), then one LP for the rest."""
    witnessed, rest = 0.0, []
    tolerance_n = WITNESS_TOLERANCE * problem.mass_kg * GRAVITY_MPS2
    for group in groups:
        free, bounds = group.l_dot_bounds is None, group.l_dot_bounds
        fixed = np.ones(len(group.coms), dtype=bool) if free else np.all(bounds[0] == bounds[1], axis=1)
        rest += [group.point(k) for k in np.flatnonzero(~fixed)]  # L_dot within an interval: the LP's
        indices = np.flatnonzero(fixed)
        if not indices.size:
            continue
        l_dots = np.zeros((indices.size, 3)) if free else bounds[0][indices]
        targets = body_wrench(group.coms[indices], group.accs[indices], l_dots, problem.mass_kg)
        # The wrench of unit weights on the phase's pyramid edges, about the origin.
        generators = wrench_generators(group.phase, problem.friction, np.zeros(3))
        residuals = _witness_residuals(problem, generators, group.phase, targets, free, tolerance_n)
        found = residuals <= tolerance_n  # False where NaN (no witness)
        witnessed = max(witnessed, float(np.max(residuals, where=found, initial=0.0)))
        rest += [group.point(k) for k in indices[~found]]
    return max(witnessed, _lp_worst_residual(problem, rest)) if rest else witnessed


WITNESS_ROUNDS = 8
"""How many supports :func:`_witness_residuals` tries on all of a phase's open points before it
takes the rest one by one."""


def _witness_residuals(
    problem: TransitionProblem, generators, phase, targets, l_dot_free: bool, tolerance_n: float
) -> np.ndarray:
    """The wrench residual of non-negative weights on the phase's pyramid edges (``generators``,
    (6, 4 n_legs)) for each wrench of ``targets`` (P, 6) (with its fixed L_dot; the moment rows
    dropped where L_dot is free: it absorbs them), (P,); NaN where the weights found exceed
    f_max. ``tolerance_n``: the residual [N] at which weights shared with an earlier point are kept.

    The weights come from NNLS (scipy), a point at a time, except that the support of each NNLS
    solution (its positive weights) is tried on all the open points at once: least squares on
    those edges, negative weights set to zero. Nearby points share a simplicial cone of edges,
    so a few supports serve most points. Any weights found are non-negative, and their residual
    is computed from them: each residual is that of a witness, whichever way it was found; a point
    whose residual passes no tolerance goes to the LP, which is exact.
    """
    from scipy.optimize import nnls  # scipy.optimize, a heavy import: loaded at the first dense re-check

    if l_dot_free:
        targets, generators = targets[:, :3], generators[:3]
    weights = np.zeros((len(targets), generators.shape[1]))
    done = np.zeros(len(targets), dtype=bool)
    for round_ in range(len(targets)):  # each round settles one point at least
        if done.all():
            break
        first = int(np.argmin(done))  # the first open point
        weights[first], _ = nnls(generators, targets[first])
        done[first] = True
        support = weights[first] > 0.0
        open_ = np.flatnonzero(~done)
        if round_ >= WITNESS_ROUNDS or not support.any() or not open_.size:
            continue
        tried = np.zeros((open_.size, generators.shape[1]))
        tried[:, support] = np.maximum(_least_squares(generators[:, support], targets[open_].T).T, 0.0)
        reached = np.max(np.abs(tried @ generators.T - targets[open_]), axis=1) <= tolerance_n
        weights[open_[reached]], done[open_[reached]] = tried[reached], True
    residuals = np.max(np.abs(weights @ generators.T - targets), axis=1)
    if problem.max_normal_force_n is not None:  # a foot's normal force: its edges' weights
        normal_n = weights.reshape(len(targets), len(phase.legs), -1).sum(axis=2)
        residuals[np.max(normal_n, axis=1) > problem.max_normal_force_n] = np.nan
    return residuals


def _lp_worst_residual(problem: TransitionProblem, points) -> float:
    """:func:`worst_wrench_residual` of ``points`` by the LP alone."""
    blocks, rhs, bounds, rows_of = [], [], [], {}
    for phase, com, com_acc, l_dot_bounds in points:
        if id(phase) not in rows_of:  # a phase's rows are the same at every point of it
            rows_of[id(phase)] = _residual_rows(problem, phase)
        block, right = rows_of[id(phase)]
        w_no_l = body_wrench(com, com_acc, np.zeros(3), problem.mass_kg)
        blocks.append(block)
        rhs += [w_no_l, -w_no_l, right]
        bounds += [(None, None)] * (3 * len(phase.legs))
        if l_dot_bounds is None:
            bounds += [(None, None)] * 3
        else:
            bounds += [(float(lo), float(hi)) for lo, hi in zip(*l_dot_bounds)]
    bounds.append((0.0, None))
    # The shared bound's column: -1 on the residual rows (the first 12 of each point's block).
    s_column = np.concatenate([np.r_[-np.ones(12), np.zeros(b.shape[0] - 12)] for b in blocks])
    a_ub = sp.hstack([sp.block_diag(blocks, format="csr"), sp.csr_matrix(s_column[:, None])], format="csr")
    cost = np.zeros(a_ub.shape[1])
    cost[-1] = 1.0
    from scipy.optimize import linprog  # scipy.optimize, a heavy import: loaded at the first dense re-check

    lp = linprog(cost, A_ub=a_ub, b_ub=np.concatenate(rhs), bounds=bounds, method="highs")
    if lp.status != 0:
        return float("inf")
    return float(lp.x[-1])


def _residual_rows(problem: TransitionProblem, phase) -> tuple[np.ndarray, np.ndarray]:
    """A phase's rows in one point's variables (forces, L_dot), without the shared bound s:
    first the 12 residual rows ``±(A f - [0; L_dot])`` (<= ``±w`` + s, w the point's wrench
    without L_dot), then per leg its friction pyramid, its unilateral contact and, with f_max,
    its normal-force bound; and the right-hand side of the rows after the residual ones."""
    n_f = 3 * len(phase.legs)
    a = np.zeros((6, n_f + 3))
    a[:, :n_f] = contact_matrix(phase.contact_points_w)
    a[3:, n_f:] = -np.eye(3)  # A f - [0; L_dot] - w_no_l
    rows, rhs = [a, -a], []
    for i, leg in enumerate(phase.legs):
        normal = contact_frame(phase.normals[leg])[2]
        block = np.zeros((5, n_f + 3))
        block[:4, 3 * i : 3 * i + 3] = friction_pyramid_rows(
            phase.normals[leg], phase.friction_of(leg, problem.friction)
        )
        block[4, 3 * i : 3 * i + 3] = -normal
        rows.append(block)
        rhs.append(np.zeros(5))
        if problem.max_normal_force_n is not None:
            top = np.zeros((1, n_f + 3))
            top[0, 3 * i : 3 * i + 3] = normal
            rows.append(top)
            rhs.append([problem.max_normal_force_n])
    return np.vstack(rows), np.concatenate(rhs)


def _least_squares(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """argmin_x |a x - b| for a's few independent columns (an NNLS support), by the normal
    equations (about 0.7 of ``lstsq``'s time on these small systems); ``lstsq`` where they are
    singular. (A witness's residual is computed from its weights, so round-off here costs at
    most a round of :func:`_witness_residuals`, never a wrong verdict.)"""
    try:
        return np.linalg.solve(a.T @ a, a.T @ b)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(a, b, rcond=None)[0]
