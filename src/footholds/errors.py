"""The library's exceptions: one base class, messages that say what was wrong and how to fix it."""

from __future__ import annotations


class FootholdsError(Exception):
    """Base class of every error the library raises on purpose."""


class ProblemError(FootholdsError, ValueError):
    """An input (problem file, API argument, terrain) is malformed.

    Attributes:
        field: Dotted path of the offending field, e.g. ``"phases[1].contacts.RF"``.
        reason: What was wrong and what is allowed.
    """

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}" if field else reason)


class OffMapError(ProblemError):
    """A point queried on a height map lies outside it (``field`` "x" or "y")."""


class SolverNotFound(FootholdsError):
    """A solver was requested by name but its Python package is not installed."""


class RobotModelError(FootholdsError):
    """A robot description (URDF, parameters) cannot be turned into a robot model."""


class SimulatorError(FootholdsError):
    """The simulator cannot be built or run as asked (missing MuJoCo, a URDF it cannot use...)."""


class ExecutorNotAvailable(FootholdsError):
    """A sweep executor was asked for whose optional dependency is not installed."""


class WorkerDied(FootholdsError):
    """A sweep's worker process ended while evaluating an item (a crash in native code, or killed)."""
