"""Horizon planning: turns a gait, a terrain and a velocity command into a TransitionProblem.

Paper Sec. III-A (sub-horizons chained at way-points) and Sec. V (nominal footholds over one
gait cycle, user-defined desired states).
"""

from .horizon import (
    FootholdEvent,
    PlanSetup,
    ground_pyramid_friction,
    plan_problem,
    plan_setup,
    stance_phase,
    support_centre,
    swinging_legs,
)
from .path import BasePath, CommandSchedule

__all__ = [
    "BasePath",
    "CommandSchedule",
    "FootholdEvent",
    "PlanSetup",
    "ground_pyramid_friction",
    "plan_problem",
    "plan_setup",
    "stance_phase",
    "support_centre",
    "swinging_legs",
]
