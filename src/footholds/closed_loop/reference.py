"""The references a plan hands the controller: CoM and base orientation at any time.

A plan is a solved horizon (a :class:`~footholds.feasibility.result.TransitionResult`) that
starts at gait time ``t0_s``. The CoM comes from its Bezier segments. The base orientation comes
from the nonlinear formulation's orientation segments when it optimized them; for the convex
formulation it is the designed orientation of each sub-horizon (the quintic between the
way-point orientations that L̇_ref was computed from, :func:`~footholds.feasibility.convex.orientation_reference`).
Beyond the plan's end the last state is held (constant velocity would run away).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control.setpoints import BaseReference
from ..feasibility.model.bezier import Bezier
from ..feasibility.model.references import orientation_reference
from ..feasibility.problem import BoundaryState, TransitionProblem
from ..feasibility.result import TransitionResult


@dataclass(frozen=True, eq=False)
class PlanReference:
    """CoM and orientation references of a solved horizon that starts at gait time ``t0_s``."""

    t0_s: float
    com: tuple[tuple[float, float, Bezier], ...]  # (start, end [s, plan time], curve)
    orientation: tuple[tuple[float, float, Bezier], ...]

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
        local = float(np.clip(t_s - self.t0_s, 0.0, self.com[-1][1]))
        held = t_s - self.t0_s > self.com[-1][1] + 1e-12
        com = [_evaluate(self.com, local, order) for order in range(3)]
        rpy = [_evaluate(self.orientation, local, order) for order in range(3)]
        if held:
            com[1:], rpy[1:] = [np.zeros(3)] * 2, [np.zeros(3)] * 2
        return BaseReference(*com, *rpy)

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
