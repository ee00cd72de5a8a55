"""The knobs of the convex formulation, as one typed object (as :class:`.nonlinear.NonlinearOptions`)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from ...errors import ProblemError
from ...validation import choice, number
from ..qp.backends import DEFAULT_SOLVER
from .build import BuildMethod


@dataclass(frozen=True)
class ConvexOptions:
    """Knobs of the convex formulation.

    Attributes:
        solver: QP backend by name: "auto" (PIQP, Clarabel for what PIQP does not settle;
            the default), "piqp", "clarabel", or any qpsolvers backend ("osqp", "daqp", ...).
        time_limit_s: Wall-clock limit per QP [s]; a later answer is status "time_limit".
            None: no limit.
        build: How the QP's numbers are computed (:class:`BuildMethod`; the same numbers to
            rounding either way): "auto" lets the structure's history decide.
    """

    solver: str = DEFAULT_SOLVER
    time_limit_s: float | None = None
    build: BuildMethod = BuildMethod.AUTO

    def __post_init__(self) -> None:
        if not isinstance(self.solver, str) or not self.solver:
            raise ProblemError(
                "solver", f'must be a solver name such as "auto", "piqp" or "clarabel", got {self.solver!r}'
            )
        if self.time_limit_s is not None:
            object.__setattr__(self, "time_limit_s", number(self.time_limit_s, "time_limit_s", low=0.0, low_open=True))
        object.__setattr__(self, "build", BuildMethod(choice(self.build, "build", tuple(BuildMethod))))

    @classmethod
    def of(cls, options: ConvexOptions | str | None = None, **changes) -> ConvexOptions:
        """``options`` (None: the defaults; a string: the solver's name) with the ``changes``
        that are not None applied."""
        if isinstance(options, str):
            options = cls(solver=options)
        elif options is None:
            options = cls()
        elif not isinstance(options, cls):
            raise ProblemError("options", f"must be ConvexOptions, got {type(options).__name__}")
        changes = {key: value for key, value in changes.items() if value is not None}
        return replace(options, **changes) if changes else options
