"""QP data, backends behind one interface (a registry by name), and sparse assembly helpers."""

from .backends import BACKENDS, DEFAULT_SOLVER, available_solvers, solve_qp
from .program import QPSolution, QuadraticProgram

__all__ = ["BACKENDS", "DEFAULT_SOLVER", "QPSolution", "QuadraticProgram", "available_solvers", "solve_qp"]
