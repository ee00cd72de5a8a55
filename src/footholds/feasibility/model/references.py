"""The designed references a transition is judged against: the CoM curve with its free control
point, the base orientation Theta(t) and the angular momentum rate L_dot_ref(t) it asks (paper
Sec. III, eq. 3). Both formulations and the independent re-check read them from here."""

from __future__ import annotations

import numpy as np

from ..problem import TransitionProblem
from .bezier import Bezier, BoundaryCurve, interpolating_curve
from .dynamics import angular_momentum_rate


def com_curve(problem: TransitionProblem, origin_w=None) -> BoundaryCurve:
    """The problem's CoM curve with its one free control point (degree 2 * len(boundary)).

    Positions are relative to ``origin_w`` when given.
    """
    k = len(problem.boundary)
    start, end = problem.initial.com_derivatives(k), problem.final.com_derivatives(k)
    if origin_w is not None:
        start[0] -= origin_w
        end[0] -= origin_w
    return BoundaryCurve.from_boundary(start, end, problem.duration_s)


def orientation_reference(problem: TransitionProblem) -> Bezier:
    """The designed orientation Theta(t): a quintic from the initial to the final orientation.

    Orientation and rate come from the boundary states; the angular acceleration is zero at
    both ends.
    """
    zero = np.zeros(3)
    start = [problem.initial.orientation, problem.initial.orientation_rate, zero]
    end = [problem.final.orientation, problem.final.orientation_rate, zero]
    return interpolating_curve(start, end, problem.duration_s)


def l_dot_reference(problem: TransitionProblem, orientation: Bezier, times_s) -> np.ndarray:
    """L_dot_ref(t) from the designed orientation by paper eq. 3, shape (len(t), 3) [N m]."""
    if np.all(orientation.control_points == orientation.control_points[0]):
        return np.zeros((np.size(times_s), 3))  # a constant orientation: no angular momentum
    theta, theta_dot, theta_ddot = (orientation.evaluate(times_s, order) for order in range(3))
    return angular_momentum_rate(theta, theta_dot, theta_ddot, problem.inertia_body)
