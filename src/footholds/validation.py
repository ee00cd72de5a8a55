"""Small validators shared by the problem, robot and gait data: each names the field it checks."""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import fields
from numbers import Real

import numpy as np

from .errors import ProblemError

MAX_ABS_COORDINATE_M = 1.0e4
"""Coordinates beyond 10 km are almost surely a unit mistake (mm instead of m)."""


def number(value, field: str, *, low=None, high=None, low_open=False, integer=False) -> float:
    """A finite real (or int) within [low, high] (``low_open``: (low, high])."""
    if isinstance(value, bool) or not isinstance(value, Real):
        kind = "an integer" if integer else "a number"
        raise ProblemError(field, f"must be {kind}, got {type(value).__name__} {value!r}")
    try:
        as_float = float(value)
    except OverflowError:
        raise ProblemError(field, f"is too large: {_short(value)}") from None
    if not math.isfinite(as_float):
        raise ProblemError(field, f"must be finite, got {value!r}")
    if integer and int(as_float) != value:
        raise ProblemError(field, f"must be an integer, got {value!r}")
    value = int(as_float) if integer else as_float
    if low is not None and (value <= low if low_open else value < low):
        bound = f"> {low}" if low_open else f">= {low}"
        raise ProblemError(field, f"must be {bound}, got {value!r}")
    if high is not None and value > high:
        raise ProblemError(field, f"must be <= {high}, got {value!r}")
    return value


def array(value, field: str, shape: tuple[int, ...], *, max_abs: float | None = None) -> np.ndarray:
    """A finite float array of the given shape, returned as a read-only copy."""
    try:
        out = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        expected = "x".join(map(str, shape))
        raise ProblemError(field, f"must be a {expected} array of finite numbers, got {_short(value)}") from None
    if out.shape != shape or (not isinstance(value, np.ndarray) and _has_bools(value)):
        expected = "x".join(map(str, shape))
        what = f"a list of {shape[0]} numbers" if len(shape) == 1 else f"a {expected} array"
        raise ProblemError(field, f"must be {what}, got {value!r}")
    if out.size <= SMALL_ARRAY:  # Python floats: for a few numbers, cheaper than NumPy's reductions
        values = out.ravel().tolist()
        finite = all(map(math.isfinite, values))
        too_large = finite and max_abs is not None and max(map(abs, values), default=0.0) > max_abs
    else:
        finite = bool(np.isfinite(out).all())
        too_large = finite and max_abs is not None and out.size > 0 and float(np.abs(out).max()) > max_abs
    if not finite:
        raise ProblemError(field, f"must contain finite numbers only, got {value!r}")
    if too_large:
        raise ProblemError(field, f"values must be within +-{max_abs:g}, got {value!r}")
    out.setflags(write=False)
    return out


SMALL_ARRAY = 16
"""Arrays of at most this many numbers are checked in Python floats by :func:`array`."""


def frozen_array(values) -> np.ndarray:
    """A read-only float copy of ``values`` (no validation: for numbers the library made)."""
    out = np.array(values, dtype=float)
    out.setflags(write=False)
    return out


def read_only(array: np.ndarray) -> np.ndarray:
    """``array`` (a new one, owned by the caller) made read-only in place, and returned."""
    array.setflags(write=False)
    return array


def replaced(instance, changes: dict):
    """A copy of the frozen dataclass ``instance`` with ``changes`` to its fields, made from its
    attributes: what its cached properties made stays, and nothing is checked again
    (``dataclasses.replace`` runs ``__init__`` anew).

    Raises:
        TypeError: A change names no field.
    """
    unknown = sorted(set(changes) - {f.name for f in fields(instance)})
    if unknown:
        raise TypeError(f"{type(instance).__name__} has no field {unknown[0]!r}")
    out = object.__new__(type(instance))
    out.__dict__.update(instance.__dict__)
    out.__dict__.update(changes)
    return out


def _short(value, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _has_bools(value) -> bool:
    if isinstance(value, bool | np.bool_):
        return True
    if isinstance(value, list | tuple):
        return any(_has_bools(v) for v in value)
    return False


def choice(value, field: str, allowed) -> str:
    if not isinstance(value, str) or value not in allowed:
        options = ", ".join(f'"{a}"' for a in allowed)
        raise ProblemError(field, f"must be one of {options}, got {value!r}")
    return value


def symmetric_positive_definite(value, field: str) -> np.ndarray:
    matrix = array(value, field, (3, 3))
    if not np.allclose(matrix, matrix.T, rtol=1e-6, atol=1e-9):
        raise ProblemError(field, "must be symmetric")
    if np.min(np.linalg.eigvalsh(matrix)) <= 0.0:
        raise ProblemError(field, "must be positive definite (all eigenvalues > 0)")
    return matrix


@contextmanager
def field_prefix(prefix: str):
    """Re-raise ProblemErrors from nested data with the enclosing field path in front."""
    try:
        yield
    except ProblemError as error:
        inner = error.field
        if not prefix or not inner:
            joined = prefix or inner
        else:
            joined = f"{prefix}{'' if inner.startswith('[') else '.'}{inner}"
        raise ProblemError(joined, error.reason) from None
