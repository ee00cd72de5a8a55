"""Why a convex QP is infeasible: a Farkas certificate, and the constraints it rests on.

The QP's constraints are  A_eq z = b_eq,  G z <= h,  lb <= z <= ub  (:mod:`..qp.program`). They
admit no z exactly when multipliers y (free), u >= 0 (on G) and v_lb, v_ub >= 0 (on the bounds)
exist with

    A_eq^T y + G^T u - v_lb + v_ub = 0,    b_eq^T y + h^T u - lb^T v_lb + ub^T v_ub < 0     (Farkas)

since any feasible z would give 0 = (A_eq^T y + G^T u - v_lb + v_ub)^T z <= that sum < 0. The
certificate is found by an LP (HiGHS, through SciPy): the sum set to -1, and the total weight
of the inequality multipliers as small as it can be, so that a vertex names few constraints.
The inequalities with positive multipliers are the ones the contradiction needs; each is one
contact's friction pyramid or normal-force bound at one node, or an L_dot bound. The SRBD
equalities always take part (they are the dynamics), so they are not named.

A contact's four pyramid rows  (+-t - mu n) . f <= 0  combine into  u^T G_c = a t1 + b t2 - mu s n.
Where the tangential parts cancel (a = b = 0) the certificate only uses  -n . f <= 0: the foot
would have to pull, and the family is "unilateral contact"; otherwise it is "friction".

The way-points are not constraints here: the convex formulation fixes them in the CoM curve's
control points (the right-hand side b_eq), so no multiplier can name them.

:meth:`InfeasibilityCertificate.holds` re-checks a certificate against a QP's data by NumPy alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import scipy.sparse as sp

from ..qp.program import QuadraticProgram
from .build import ConvexBuild

CERTIFICATE_TOLERANCE = 1e-7
"""Relative tolerance of :meth:`InfeasibilityCertificate.holds` (the QP's rows are O(1): forces
and L_dot are scaled by m |g|)."""

NAMED_SHARE = 1e-6
"""Inequalities whose multipliers are a smaller share of the certificate's are not named (the
LP's rounding); the multipliers themselves are kept whole."""

UNILATERAL_TOLERANCE = 1e-6
"""A contact's pyramid multipliers whose tangential parts cancel to within this share of their
sum use only its unilateral row (module doc)."""


class ConstraintFamily(StrEnum):
    """The kinds of inequality a certificate can name."""

    FRICTION = "friction"
    UNILATERAL = "unilateral contact"
    FORCE_BOUND = "normal-force bound"
    ANGULAR_BOUND = "angular bound"


@dataclass(frozen=True)
class CertifiedConstraint:
    """One group of inequalities with positive multipliers in a certificate.

    Attributes:
        phase: The phase's index in the sub-horizon.
        node: The constraint node in the phase (a sample, or a control point with "continuous"
            constraints).
        time_s: The node's time from the sub-horizon's start [s]; None for a control point.
        family: Which constraint (:class:`ConstraintFamily`).
        leg: The contact's foot; None for the angular bound.
        weight: Its share of the certificate's inequality multipliers (the shares of all the
            named constraints sum to 1, up to the unnamed ones below :data:`NAMED_SHARE`).
    """

    phase: int
    node: int
    time_s: float | None
    family: ConstraintFamily
    leg: str | None
    weight: float


@dataclass(frozen=True, eq=False)
class InfeasibilityCertificate:
    """A Farkas certificate of one QP (module doc) and what it names.

    Attributes:
        y: Multipliers of A_eq z = b_eq.
        u: Multipliers of G z <= h (>= 0).
        v_lower: Multipliers of lb <= z (>= 0; zero where lb is infinite).
        v_upper: Multipliers of z <= ub (>= 0; zero where ub is infinite).
        constraints: The named inequalities, heaviest first.
    """

    y: np.ndarray
    u: np.ndarray
    v_lower: np.ndarray
    v_upper: np.ndarray
    constraints: tuple[CertifiedConstraint, ...]

    def residual(self, qp: QuadraticProgram) -> float:
        """|A_eq^T y + G^T u - v_lb + v_ub|_inf: zero for an exact certificate."""
        combination = qp.A_eq.T @ self.y + qp.G.T @ self.u - self.v_lower + self.v_upper
        return float(np.max(np.abs(combination), initial=0.0))

    def bound(self, qp: QuadraticProgram) -> float:
        """b_eq^T y + h^T u - lb^T v_lb + ub^T v_ub: negative for a certificate."""
        lower = np.where(self.v_lower > 0.0, qp.lb, 0.0)
        upper = np.where(self.v_upper > 0.0, qp.ub, 0.0)
        return float(qp.b_eq @ self.y + qp.h @ self.u - lower @ self.v_lower + upper @ self.v_upper)

    def holds(self, qp: QuadraticProgram, tolerance: float = CERTIFICATE_TOLERANCE) -> bool:
        """Whether this certifies ``qp`` infeasible: nonnegative multipliers on the
        inequalities, none on an infinite bound, a residual within ``tolerance`` times the
        multipliers' size, and a negative bound beyond it."""
        inequalities = np.concatenate([self.u, self.v_lower, self.v_upper])
        if inequalities.size and np.min(inequalities) < 0.0:
            return False
        if np.any((self.v_lower > 0.0) & ~np.isfinite(qp.lb)) or np.any((self.v_upper > 0.0) & ~np.isfinite(qp.ub)):
            return False
        size = 1.0 + float(np.sum(np.abs(self.y)) + np.sum(inequalities))
        return self.residual(qp) <= tolerance * size and self.bound(qp) < -tolerance * size

    @property
    def families(self) -> tuple[ConstraintFamily, ...]:
        """The families named, heaviest first."""
        return tuple(dict.fromkeys(c.family for c in self.constraints))

    @property
    def phases(self) -> tuple[int, ...]:
        """The phases named, in order."""
        return tuple(sorted({c.phase for c in self.constraints}))


def infeasibility_certificate(build: ConvexBuild) -> InfeasibilityCertificate | None:
    """The Farkas certificate of ``build``'s QP (module doc), re-checked by
    :meth:`InfeasibilityCertificate.holds`; None when the QP is feasible, or no certificate
    was found that holds (near the feasibility boundary)."""
    qp = build.qp
    n, m_eq, m_in = qp.n_variables, qp.A_eq.shape[0], qp.G.shape[0]
    lower, upper = np.flatnonzero(np.isfinite(qp.lb)), np.flatnonzero(np.isfinite(qp.ub))
    identity = sp.identity(n, format="csc")
    # Columns: y (free), u, v_lb on the finite lower bounds, v_ub on the finite upper bounds.
    stationarity = sp.hstack([qp.A_eq.T, qp.G.T, -identity[:, lower], identity[:, upper]], format="csc")
    gap = np.concatenate([qp.b_eq, qp.h, -qp.lb[lower], qp.ub[upper]])
    a_eq = sp.vstack([stationarity, sp.csr_matrix(gap[None, :])], format="csc")
    b_eq = np.concatenate([np.zeros(n), [-1.0]])
    cost = np.concatenate([np.zeros(m_eq), np.ones(m_in + len(lower) + len(upper))])
    bounds = [(None, None)] * m_eq + [(0.0, None)] * (m_in + len(lower) + len(upper))
    from scipy.optimize import linprog  # scipy.optimize, a heavy import: loaded at the first certificate

    lp = linprog(cost, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if lp.status != 0:  # 2: the LP is infeasible, so the QP is feasible
        return None
    x = lp.x
    u = np.maximum(x[m_eq : m_eq + m_in], 0.0)
    v_lower, v_upper = np.zeros(n), np.zeros(n)
    v_lower[lower] = np.maximum(x[m_eq + m_in : m_eq + m_in + len(lower)], 0.0)
    v_upper[upper] = np.maximum(x[m_eq + m_in + len(lower) :], 0.0)
    named = _named_constraints(build, u, v_lower + v_upper)
    certificate = InfeasibilityCertificate(x[:m_eq], u, v_lower, v_upper, named)
    return certificate if certificate.holds(qp) else None


def _named_constraints(build: ConvexBuild, u: np.ndarray, v: np.ndarray) -> tuple[CertifiedConstraint, ...]:
    """The inequalities with positive multipliers ``u`` (rows of G) and ``v`` (bounds), grouped
    per phase, node, contact and family, heaviest first."""
    problem = build.problem
    per_leg = 4 if problem.max_normal_force_n is None else 5
    total = float(np.sum(u) + np.sum(v))
    weights: dict[tuple, float] = {}

    def add(phase: int, node: int, family: ConstraintFamily, leg: str | None, weight: float) -> None:
        if weight > NAMED_SHARE * total:
            key = (phase, node, family, leg)
            weights[key] = weights.get(key, 0.0) + weight / total

    rows = build.qp.G
    ends = [block.contact_rows.start for block in build.blocks[1:]] + [rows.shape[0]]
    for p, (block, end) in enumerate(zip(build.blocks, ends)):
        start, n_legs = block.contact_rows.start, len(block.legs)
        for node in range(block.n_nodes):
            for i, leg in enumerate(block.legs):
                first = start + (node * n_legs + i) * per_leg
                pyramid = u[first : first + 4]
                if pyramid.sum() > 0.0:
                    tangential = abs(pyramid[0] - pyramid[1]) + abs(pyramid[2] - pyramid[3])
                    unilateral = tangential <= UNILATERAL_TOLERANCE * pyramid.sum()
                    family = ConstraintFamily.UNILATERAL if unilateral else ConstraintFamily.FRICTION
                    add(p, node, family, leg, float(pyramid.sum()))
                if per_leg == 5:
                    add(p, node, ConstraintFamily.FORCE_BOUND, leg, float(u[first + 4]))
        # "continuous" bounded mode: the L_dot bound's rows follow the phase's contact rows.
        bound_rows = u[block.contact_rows.stop : end]
        if bound_rows.size:
            nodes = block.sample_map.shape[0]
            per_sample = bound_rows.reshape(2, nodes, 3).sum(axis=(0, 2))
            for sample in range(nodes):
                add(p, sample, ConstraintFamily.ANGULAR_BOUND, None, float(per_sample[sample]))
        if block.l_dot is not None:  # "sampled" bounded mode: a box on the L_dot variables
            per_node = v[block.l_dot].reshape(block.n_nodes, 3).sum(axis=1)
            for node in range(block.n_nodes):
                add(p, node, ConstraintFamily.ANGULAR_BOUND, None, float(per_node[node]))
    sampled = problem.constraints == "sampled"
    named = [
        CertifiedConstraint(
            phase,
            node,
            _node_time(build, phase, node, sampled or family is ConstraintFamily.ANGULAR_BOUND),
            family,
            leg,
            weight,
        )
        for (phase, node, family, leg), weight in weights.items()
    ]
    return tuple(sorted(named, key=lambda c: -c.weight))


def _node_time(build: ConvexBuild, phase: int, node: int, at_samples: bool) -> float | None:
    """The time [s] from the sub-horizon's start of a node that is a sample, else None."""
    return float(build.sample_times_s[phase][node]) if at_samples else None
