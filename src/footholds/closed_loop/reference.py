"""The references a plan hands the controller: CoM and base orientation at any time.

A plan is a solved horizon (a :class:`~footholds.feasibility.result.TransitionResult`) that
starts at gait time ``t0_s``. The CoM comes from its Bezier segments. The base orientation comes
from the nonlinear formulation's orientation segments when it optimized them; for the convex
formulation it is the designed orientation of each sub-horizon (the quintic between the
way-point orientations that L̇_ref was computed from, :func:`~footholds.feasibility.convex.orientation_reference`).
Beyond the plan's end the last state is held (constant velocity would run away).

:meth:`PlanReference.at` runs at every control step: each piece keeps the control points of its
first two derivatives (``n! / (n − r)! / T^r Δ^r P``) and the exponents of their Bernstein
polynomials, so one evaluation is a few small array operations per curve, with no basis matrix
built or cached (the value is the curves' to rounding).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..control.setpoints import BaseReference
from ..feasibility.model.bezier import Bezier, derivative_matrix
from ..feasibility.model.references import orientation_reference
from ..feasibility.problem import BoundaryState, TransitionProblem
from ..feasibility.result import TransitionResult


@dataclass(frozen=True, eq=False)
class PlanReference:
    """CoM and orientation references of a solved horizon that starts at gait time ``t0_s``."""

    t0_s: float
    com: tuple[tuple[float, float, Bezier], ...]  # (start, end [s, plan time], curve)
    orientation: tuple[tuple[float, float, Bezier], ...]
    _com_pieces: tuple[_PieceDerivatives, ...] = field(init=False, repr=False)
    _orientation_pieces: tuple[_PieceDerivatives, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_com_pieces", tuple(_PieceDerivatives.of(*p) for p in self.com))
        object.__setattr__(self, "_orientation_pieces", tuple(_PieceDerivatives.of(*p) for p in self.orientation))

    @classmethod
    def from_result(cls, result: TransitionResult, problem: TransitionProblem, t0_s: float) -> PlanReference:
        com = tuple((s.t_start_s, s.t_end_s, s.curve()) for s in result.com)
        if result.orientation_segments:
            orientation = tuple((s.t_start_s, s.t_end_s, s.curve()) for s in result.orientation_segments)
        else:
            starts = [s.t_start_s for s in result.com]
            orientation = tuple(
                (t, t + sub.duration_s, orientation_reference(sub)) for t, sub in zip(starts, problem.subproblems())
            )
        return cls(float(t0_s), com, orientation)

    @property
    def end_s(self) -> float:
        """Gait time [s] at which the plan ends."""
        return self.t0_s + self.com[-1][1]

    def at(self, t_s: float) -> BaseReference:
        """The reference at gait time ``t_s`` [s] (held at the plan's ends)."""
        end_s = self.com[-1][1]
        local = min(max(float(t_s) - self.t0_s, 0.0), end_s)
        rows = np.empty((6, 3))  # com_w, com_vel_w, com_acc_w, rpy, rpy_rate, rpy_acc
        rows[:3] = _piece_at(self._com_pieces, local).derivatives(local)
        rows[3:] = _piece_at(self._orientation_pieces, local).derivatives(local)
        if t_s - self.t0_s > end_s + 1e-12:  # held
            rows[1:3] = rows[4:] = 0.0
        return BaseReference.from_rows(rows)

    def boundary_state(self, t_s: float, orders: int) -> BoundaryState:
        """The reference at ``t_s`` as the initial state of the next plan (``orders`` CoM
        derivatives from the curves: position, velocity, acceleration, jerk)."""
        local = float(np.clip(t_s - self.t0_s, 0.0, self.com[-1][1]))
        com = [_evaluate(self.com, local, order) if order < max(orders, 2) else np.zeros(3) for order in range(4)]
        return BoundaryState(
            com=com[0],
            com_vel=com[1],
            com_acc=com[2],
            com_jerk=com[3],
            orientation=_evaluate(self.orientation, local, 0),
            orientation_rate=_evaluate(self.orientation, local, 1),
        )


def _evaluate(pieces, local_s: float, order: int) -> np.ndarray:
    """The piece holding plan time ``local_s`` evaluated there (the last piece at the end)."""
    start, end, curve = next((p for p in pieces if local_s <= p[1] + 1e-12), pieces[-1])
    return curve.evaluate(np.clip(local_s - start, 0.0, end - start), order)[0]


@dataclass(frozen=True, eq=False)
class _PieceDerivatives:
    """One piece of a piecewise Bezier curve, ready to give its value and first two derivatives.

    Attributes:
        start_s, end_s: The piece's plan-time interval [s].
        duration_s: The curve's own duration T [s].
        binomials: (3, n + 1): row r holds C(n − r, i) for i <= n − r, then zeros.
        powers_s, powers_rest: (3, n + 1): the exponents i and n − r − i of s and 1 − s (0 past n − r).
        points: (3, n + 1, 3): row r the control points of the r-th derivative, then zeros.
    """

    start_s: float
    end_s: float
    duration_s: float
    binomials: np.ndarray
    powers_s: np.ndarray
    powers_rest: np.ndarray
    points: np.ndarray

    @classmethod
    def of(cls, start_s: float, end_s: float, curve: Bezier) -> _PieceDerivatives:
        n, points = curve.degree, curve.control_points
        binomials, powers_s, powers_rest = np.zeros((3, n + 1)), np.zeros((3, n + 1)), np.zeros((3, n + 1))
        derivative_points = np.zeros((3, n + 1) + points.shape[1:])
        for order in range(min(3, n + 1)):  # above the degree the derivative is zero
            degree, i = n - order, np.arange(n - order + 1)
            binomials[order, : degree + 1] = [math.comb(degree, k) for k in i]
            powers_s[order, : degree + 1], powers_rest[order, : degree + 1] = i, degree - i
            derivative_points[order, : degree + 1] = derivative_matrix(n, order, curve.duration_s) @ points
        return cls(float(start_s), float(end_s), curve.duration_s, binomials, powers_s, powers_rest, derivative_points)

    def derivatives(self, local_s: float) -> np.ndarray:
        """(3, 3): value, first and second derivative at plan time ``local_s`` (clipped to the piece)."""
        s = min(max(local_s - self.start_s, 0.0), self.end_s - self.start_s) / self.duration_s
        basis = self.binomials * s**self.powers_s * (1.0 - s) ** self.powers_rest
        return (basis[:, None, :] @ self.points)[:, 0]


def _piece_at(pieces: tuple[_PieceDerivatives, ...], local_s: float) -> _PieceDerivatives:
    """The piece holding plan time ``local_s`` (the last one at the end), as :func:`_evaluate`."""
    return next((p for p in pieces if local_s <= p.end_s + 1e-12), pieces[-1])
