"""The closed loop: receding-horizon planning, the whole-body controller and any robot of
:func:`footholds.robot.load` in MuJoCo, every setting derived from the robot unless given."""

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
