"""The closed loop: receding-horizon planning, the whole-body controller and any robot of
:func:`footholds.robot.load` in MuJoCo, every setting derived from the robot unless given."""

from .advisor import Advice, FootholdAdvisor, LegAdvice, RobotState
from .metrics import metrics
from .planner import PlannerSettings, StepPlan, StepPlanner
from .reference import PlanReference
from .simulate import LoopResult, LoopSettings, run_closed_loop

__all__ = [
    "Advice",
    "FootholdAdvisor",
    "LegAdvice",
    "LoopResult",
    "LoopSettings",
    "PlanReference",
    "PlannerSettings",
    "RobotState",
    "StepPlan",
    "StepPlanner",
    "metrics",
    "run_closed_loop",
]
