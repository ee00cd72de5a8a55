"""Independent re-check of a feasible result: does the returned trajectory really work?

Nothing here reuses the QP: the CoM curve is evaluated from the result's control points, the
wrench from :func:`dynamics.body_wrench`, L_dot_ref from the problem's orientation design, and
the contact-force existence between samples is an LP per time solved by HiGHS (scipy).

Two levels:
  * at the samples, the returned forces and L_dot are checked directly: wrench residual,
    friction pyramid, normal-force bounds, the L_dot mode (zero / bound), boundary conditions;
  * at dense times (``dense_per_phase`` per phase, closed intervals), an LP finds the smallest
    wrench residual any admissible forces (and L_dot, per mode) can reach.

In "continuous" mode both must pass: the constraints hold for every t. In "sampled" mode only
the samples are promised; the dense figures are reported so the gap between samples is visible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from .convex import l_dot_reference, orientation_reference
from .dynamics import GRAVITY_W, body_wrench, contact_frame, contact_matrix, friction_pyramid_rows
from .problem import TransitionProblem

RELATIVE_TOLERANCE = 1e-5
"""Violations below this fraction of m |g| (about 9 mN for HyQ) count as satisfied."""


@dataclass(frozen=True)
class VerificationReport:
    """What the independent check found. Forces in N, moments in N m, positions in m."""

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
    tol = RELATIVE_TOLERANCE * problem.mass_kg * float(np.linalg.norm(GRAVITY_W))
    if not result.feasible:
        return VerificationReport(ok=True, checked=False, tolerance_n=tol, reason="nothing to verify: infeasible")
    orientation = orientation_reference(problem)
    wrench_res = friction = bound = angular = ref_err = 0.0
    for s in result.samples:
        phase = problem.phases[s.phase]
        com, acc = result.com_position(s.t_s)[0], result.com_position(s.t_s, order=2)[0]
        legs = list(phase.legs)
        if sorted(s.forces) != sorted(legs):
            return VerificationReport(False, True, tol, reason=f"sample at t={s.t_s}: forces for {sorted(s.forces)}, contacts {legs}")
        forces = np.array([s.forces[leg] for leg in legs])
        w = body_wrench(com, acc, s.l_dot, problem.mass_kg)
        wrench_res = max(wrench_res, float(np.max(np.abs(contact_matrix(phase.contact_points_w) @ forces.ravel() - w))))
        for leg, f in zip(legs, forces):
            friction = max(friction, float(np.max(friction_pyramid_rows(phase.normals[leg], problem.friction) @ f)))
            f_n = float(contact_frame(phase.normals[leg])[2] @ f)
            bound = max(bound, -f_n)
            if problem.max_normal_force_n is not None:
                bound = max(bound, f_n - problem.max_normal_force_n)
        ref = l_dot_reference(problem, orientation, [s.t_s])[0]
        ref_err = max(ref_err, float(np.max(np.abs(ref - s.l_dot_ref))))
        angular = max(angular, _angular_violation(problem, s.l_dot, ref))
    boundary = _boundary_error(result, problem)
    samples_ok = max(wrench_res, friction, bound, angular, ref_err) <= tol and boundary <= 1e-6
    dense_times, dense_res = _dense_check(result, problem, orientation, dense_per_phase)
    dense_ok = dense_res <= tol
    ok = samples_ok and (dense_ok or problem.constraints == "sampled")
    reason = "" if ok else ("violations at the samples" if not samples_ok else "violations between the control points")
    return VerificationReport(
        ok, True, tol, wrench_res, friction, bound, angular, ref_err, boundary,
        dense_times, dense_res, dense_ok, reason,
    )


def _angular_violation(problem: TransitionProblem, l_dot, ref) -> float:
    if problem.angular == "zero":
        return float(np.max(np.abs(l_dot)))
    if problem.angular == "bounded":
        return float(np.max(np.abs(l_dot - ref)) - problem.angular_bound_nm)
    return 0.0


def _boundary_error(result, problem: TransitionProblem) -> float:
    """Largest mismatch of the fixed CoM derivatives at t = 0 and t = T (relative to scale)."""
    k = len(problem.boundary)
    start = np.array([result.com_position(0.0, r)[0] for r in range(k)])
    end = np.array([result.com_position(problem.duration_s, r)[0] for r in range(k)])
    wanted = np.concatenate([problem.initial.com_derivatives(k), problem.final.com_derivatives(k)])
    got = np.concatenate([start, end])
    return float(np.max(np.abs(got - wanted) / (1.0 + np.abs(wanted))))


def _dense_check(result, problem: TransitionProblem, orientation, per_phase: int) -> tuple[int, float]:
    """Smallest achievable wrench residual at dense times, worst over all of them."""
    starts = problem.phase_start_times_s
    worst, count = 0.0, 0
    for j, phase in enumerate(problem.phases):
        times = np.linspace(starts[j], starts[j + 1], per_phase)
        com, acc = result.com_position(times), result.com_position(times, order=2)
        refs = l_dot_reference(problem, orientation, times)
        for t_com, t_acc, ref in zip(com, acc, refs):
            worst = max(worst, min_wrench_residual(problem, phase, t_com, t_acc, ref))
            count += 1
    return count, worst


def min_wrench_residual(problem: TransitionProblem, phase, com, com_acc, l_dot_ref) -> float:
    """min_{f, L_dot admissible} ||A f - w(L_dot)||_inf by LP (HiGHS).

    Admissible: friction pyramids, 0 <= f_n <= f_max, and L_dot = 0 ("zero"), free
    ("tracked") or within angular_bound of L_dot_ref ("bounded").
    """
    n_f = 3 * len(phase.legs)
    has_l = problem.angular != "zero"
    n = n_f + (3 if has_l else 0) + 1  # forces, L_dot, residual bound s
    w_no_l = body_wrench(com, com_acc, np.zeros(3), problem.mass_kg)
    a = np.zeros((6, n))
    a[:, :n_f] = contact_matrix(phase.contact_points_w)
    if has_l:
        a[3:, n_f : n_f + 3] = -np.eye(3)  # A f - [0; L_dot] - w_no_l
    rows, rhs = [], []
    ones = np.zeros((6, n))
    ones[:, -1] = 1.0
    rows += [a - ones, -a - ones]
    rhs += [w_no_l, -w_no_l]
    for i, leg in enumerate(phase.legs):
        block = np.zeros((5, n))
        block[:4, 3 * i : 3 * i + 3] = friction_pyramid_rows(phase.normals[leg], problem.friction)
        block[4, 3 * i : 3 * i + 3] = -contact_frame(phase.normals[leg])[2]
        rows.append(block)
        rhs.append(np.zeros(5))
        if problem.max_normal_force_n is not None:
            top = np.zeros((1, n))
            top[0, 3 * i : 3 * i + 3] = contact_frame(phase.normals[leg])[2]
            rows.append(top)
            rhs.append([problem.max_normal_force_n])
    bounds = [(None, None)] * n_f
    if has_l:
        if problem.angular == "bounded":
            b = problem.angular_bound_nm
            bounds += [(r - b, r + b) for r in l_dot_ref]
        else:
            bounds += [(None, None)] * 3
    bounds.append((0.0, None))
    cost = np.zeros(n)
    cost[-1] = 1.0
    lp = linprog(cost, A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), bounds=bounds, method="highs")
    if lp.status != 0:
        return float("inf")
    return float(lp.x[-1])
