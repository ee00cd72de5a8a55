"""Horizon planning: turns a gait, a terrain and a velocity command into a TransitionProblem.

Paper Sec. III-A (sub-horizons chained at way-points) and Sec. V (nominal footholds over one
gait cycle, user-defined desired states).
"""

from .horizon import (
    FootholdEvent,
    PlanSetup,
    plan_problem,
    plan_setup,
    support_centre,
    swinging_legs,
)
from .path import BasePath, CommandSchedule

__all__ = [
    "BasePath",
    "CommandSchedule",
    "FootholdEvent",
    "PlanSetup",
    "plan_problem",
    "plan_setup",
    "support_centre",
    "swinging_legs",
]
