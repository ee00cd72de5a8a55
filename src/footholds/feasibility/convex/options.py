"""The knobs of the convex formulation, as one typed object (as :class:`.nonlinear.NonlinearOptions`)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from ...errors import ProblemError
from ...validation import choice, number
from ..problem import TransitionProblem
from ..qp.backends import DEFAULT_SOLVER, PIQP_DEFAULT_REGULARIZATION, PIQP_REGULARIZATION_FLOOR
from .build import BuildMethod


@dataclass(frozen=True)
class ConvexOptions:
    """Knobs of the convex formulation.

    Attributes:
        solver: QP backend by name: "auto" (the default: with L_dot = 0 and no force bound the
            contact-wrench-cone route, :mod:`.cones`, result solver "cwc"; else, and where that
            route gives up, PIQP within 60 iterations, Clarabel for what PIQP does not settle),
            "piqp", "clarabel", or any qpsolvers backend ("osqp", "daqp", ...).
        time_limit_s: Wall-clock limit per QP [s]; a later answer is status "time_limit".
            None: no limit.
        build: How the QP's numbers are computed (:class:`BuildMethod`; the same numbers to
            rounding either way): "auto" lets the structure's history decide.
        piqp_regularization: The lower limit of PIQP's proximal regularization; None: by the
            sub-horizon (:meth:`regularization_for`): 1e-8
            (:data:`~footholds.feasibility.qp.backends.PIQP_REGULARIZATION_FLOOR`) where a phase
            stands on two feet or fewer (a trot's, a pace's: forces far from unique), which
            settles those QPs in ~7 PIQP iterations where PIQP's own 1e-10 ran out of its 60
            and left them to Clarabel, at the same verdicts and costs to ~3e-9; PIQP's own
            elsewhere (:func:`~footholds.feasibility.qp.backends.piqp_solver`). The nonlinear
            formulation's convex start keeps PIQP's own everywhere: from its optimum a trot's NLP
            reached a better local optimum.
        reuse: Answer a sub-horizon met before with the same numbers (its problem's
            :func:`~footholds.feasibility.problem.numbers_key`) and the same options from the
            earlier answer, kept in the bounded cache ``"convex.solutions"``
            (:func:`footholds.cache_info`): the same verdict, cost, trajectory, solver and
            iterations, with that call's times (no solve). Only optimal and infeasible answers are
            kept. A receding-horizon planner's step meets the same sub-horizons several times
            (the cycle, the chosen foothold's check, the reference); the planner's options set it.
    """

    solver: str = DEFAULT_SOLVER
    time_limit_s: float | None = None
    build: BuildMethod = BuildMethod.AUTO
    piqp_regularization: float | None = None
    reuse: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.solver, str) or not self.solver:
            raise ProblemError(
                "solver", f'must be a solver name such as "auto", "piqp" or "clarabel", got {self.solver!r}'
            )
        if self.time_limit_s is not None:
            object.__setattr__(self, "time_limit_s", number(self.time_limit_s, "time_limit_s", low=0.0, low_open=True))
        object.__setattr__(self, "build", BuildMethod(choice(self.build, "build", tuple(BuildMethod))))
        if self.piqp_regularization is not None:
            value = number(self.piqp_regularization, "piqp_regularization", low=0.0, low_open=True, high=1.0)
            object.__setattr__(self, "piqp_regularization", value)
        if not isinstance(self.reuse, bool):
            raise ProblemError("reuse", f"must be True or False, got {self.reuse!r}")

    def regularization_for(self, problem: TransitionProblem) -> float:
        """PIQP's regularization floor for the QP of ``problem`` (one sub-horizon):
        ``piqp_regularization`` if set, else the floor where a phase stands on two feet or
        fewer and PIQP's own elsewhere (see the attribute)."""
        if self.piqp_regularization is not None:
            return self.piqp_regularization
        two_feet = any(len(phase.legs) <= 2 for phase in problem.phases)
        return PIQP_REGULARIZATION_FLOOR if two_feet else PIQP_DEFAULT_REGULARIZATION

    @classmethod
    def of(cls, options: ConvexOptions | str | None = None, **changes) -> ConvexOptions:
        """``options`` (None: the defaults; a string: the solver's name) with the ``changes``
        that are not None applied."""
        if isinstance(options, str):
            options = cls(solver=options)
        elif options is None:
            options = DEFAULTS
        elif not isinstance(options, cls):
            raise ProblemError("options", f"must be ConvexOptions, got {type(options).__name__}")
        changes = {key: value for key, value in changes.items() if value is not None}
        return replace(options, **changes) if changes else options


DEFAULTS = ConvexOptions()
"""The default options (:meth:`ConvexOptions.of` of None)."""
