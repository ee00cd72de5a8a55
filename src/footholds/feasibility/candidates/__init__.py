"""Many candidate footholds of one leg (a patch): the evaluator and its exact fast paths — the
screen (:mod:`.carried`), the partial relaxation (:mod:`.partial`), wrench space and its cones
(:mod:`.wrench_space`, :mod:`.wrench_cone`)."""

from .evaluator import CandidateEvaluator, CandidateVerdict, EvaluatorStats
from .subhorizon import SubhorizonQP

__all__ = ["CandidateEvaluator", "CandidateVerdict", "EvaluatorStats", "SubhorizonQP"]
