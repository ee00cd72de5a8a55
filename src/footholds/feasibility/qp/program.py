"""A QP's data and a backend's answer, independent of any backend.

The problem form is

    min_z  1/2 z^T P z + q^T z + r    s.t.   A_eq z = b_eq,   G z <= h,   lb <= z <= ub.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..status import Status


@dataclass(frozen=True)
class QuadraticProgram:
    """Sparse QP data; ``r`` is the constant term so that objective values are physical."""

    P: sp.csc_matrix
    q: np.ndarray
    A_eq: sp.csc_matrix
    b_eq: np.ndarray
    G: sp.csc_matrix
    h: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    r: float = 0.0

    @property
    def n_variables(self) -> int:
        return self.q.shape[0]

    def objective(self, z: np.ndarray) -> float:
        """1/2 z'Pz + q'z + r at ``z``."""
        return float(0.5 * z @ (self.P @ z) + self.q @ z + self.r)


@dataclass(frozen=True)
class QPSolution:
    """What a backend returned.

    Attributes:
        status: :attr:`Status.OPTIMAL`, ``INFEASIBLE``, ``MAX_ITERATIONS``, ``TIME_LIMIT``,
            ``INACCURATE``, ``NUMERICAL_ERROR`` or ``NOT_SOLVED`` (a qpsolvers backend that
            found no solution).
        z: Primal solution when status is "optimal", else None.
    """

    status: Status
    z: np.ndarray | None
    solver: str
    solve_time_s: float
    iterations: int | None = None

    @property
    def found(self) -> bool:
        return self.status == Status.OPTIMAL
