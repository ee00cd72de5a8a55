"""The closed loop: receding-horizon planning, the whole-body controller and HyQ in MuJoCo."""

from .metrics import metrics
from .planner import PlannerSettings, StepPlan, StepPlanner
from .reference import PlanReference
from .simulate import LoopResult, LoopSettings, run_closed_loop

__all__ = [
    "LoopResult",
    "LoopSettings",
    "PlanReference",
    "PlannerSettings",
    "StepPlan",
    "StepPlanner",
    "metrics",
    "run_closed_loop",
]
