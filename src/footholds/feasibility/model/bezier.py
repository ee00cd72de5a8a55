"""Bezier curves: evaluation, derivatives, products, subdivision and the one-free-point form.

A Bezier curve of degree n on the local time interval [0, T] is

    c(t) = sum_i B_i^n(t / T) P_i,    B_i^n(s) = C(n, i) s^i (1 - s)^(n - i).

Its r-th time derivative is again a Bezier curve, of degree n - r, with control points
n! / (n - r)! / T^r * Delta^r P_i (forward differences). Everything here is linear in the
control points, so each operation is also available as a matrix acting on them; that is what
lets the feasibility problems stay linear in the one free control point (C-CROC, Fernbach et
al. 2020; paper Sec. IV-A).

Control points may carry any trailing shape: ``(n + 1,)`` for a scalar curve, ``(n + 1, 3)``
for a point curve, ``(n + 1, 6, 3)`` for a curve of matrices (an affine map of the free point).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from math import comb, factorial

import numpy as np

from ...caches import BoundedCache

BOUNDARY_ORDERS = ("position", "velocity", "acceleration", "jerk")
"""The CoM derivatives a boundary condition may fix, in order (derivative 0 to 3)."""


def bernstein_basis(degree: int, s: np.ndarray) -> np.ndarray:
    """Bernstein polynomials B_i^n(s) for i = 0..n, shape ``(len(s), n + 1)``."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    i = np.arange(degree + 1)
    return _binomials(degree) * s[:, None] ** i * (1.0 - s[:, None]) ** (degree - i)


@lru_cache(maxsize=64)
def _binomials(degree: int) -> np.ndarray:
    out = np.array([comb(degree, k) for k in range(degree + 1)], dtype=float)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _difference_matrix(degree: int, order: int) -> np.ndarray:
    """Matrix of the r-th forward difference: (n - r + 1, n + 1), read-only."""
    d = np.eye(degree + 1)
    for _ in range(order):
        d = d[1:] - d[:-1]
    d.setflags(write=False)
    return d


def derivative_matrix(degree: int, order: int, duration_s: float) -> np.ndarray:
    """Matrix D with (control points of the order-th time derivative) = D @ P."""
    if order > degree:
        return np.zeros((1, degree + 1))
    scale = factorial(degree) / factorial(degree - order) / duration_s**order
    return scale * _difference_matrix(degree, order)


def basis_matrix(degree: int, times_s: np.ndarray, duration_s: float, order: int = 0) -> np.ndarray:
    """Matrix M with c^(order)(t_k) = (M @ P)[k], shape ``(len(times), n + 1)``, read-only.

    Remembered for the last few hundred (degree, times, duration, order): a receding-horizon
    planner evaluates curves of the same timing over and over.
    """
    times = np.ascontiguousarray(times_s, dtype=float)
    key = (degree, order, float(duration_s), times.tobytes())
    m = _BASIS_CACHE.get(key)
    if m is None:
        s = times / duration_s
        if order > degree:
            m = np.zeros((np.size(s), degree + 1))
        else:
            m = bernstein_basis(degree - order, s) @ derivative_matrix(degree, order, duration_s)
        m.setflags(write=False)
        _BASIS_CACHE.put(key, m)
    return m


_BASIS_CACHE = BoundedCache(512, "bezier.bases")


@lru_cache(maxsize=64)
def elevation_matrix(degree: int, target_degree: int) -> np.ndarray:
    """Matrix E with (control points of the same curve at target_degree) = E @ P."""
    e = np.eye(degree + 1)
    for n in range(degree, target_degree):
        i = np.arange(1, n + 1)[:, None] / (n + 1)  # alpha_i = i / (n + 1)
        step = np.zeros((n + 2, n + 1))
        step[0, 0] = step[-1, -1] = 1.0
        rows = np.arange(1, n + 1)
        step[rows, rows - 1] = i[:, 0]
        step[rows, rows] = 1.0 - i[:, 0]
        e = step @ e
    e.setflags(write=False)
    return e


@lru_cache(maxsize=256)
def restriction_matrix(degree: int, s_start: float, s_end: float) -> np.ndarray:
    """Matrix S with (control points of the curve restricted to [s0, s1]) = S @ P.

    The restriction, re-parametrized over its own [0, 1], is the same polynomial: this is
    subdivision (de Casteljau) applied to the identity. ``s`` are normalized times in [0, 1].
    """
    points = np.eye(degree + 1)
    left = _split(points, s_end)[0]  # the curve on [0, s1]
    if s_end > 0.0:
        points = _split(left, s_start / s_end)[1]
    else:
        points = left
    points.setflags(write=False)
    return points


def _split(points: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """de Casteljau subdivision at s: control points of the left and right pieces."""
    n = points.shape[0] - 1
    left, right = [points[0]], [points[-1]]
    work = points.copy()
    for _ in range(n):
        work = (1.0 - s) * work[:-1] + s * work[1:]
        left.append(work[0])
        right.append(work[-1])
    return np.array(left), np.array(right[::-1])


@lru_cache(maxsize=64)
def product_weights(degree_f: int, degree_g: int) -> np.ndarray:
    """Tensor W[k, i, j] with (f * g)_k = sum_ij W[k, i, j] f_i g_j (any bilinear product)."""
    n, m = degree_f, degree_g
    w = np.zeros((n + m + 1, n + 1, m + 1))
    for i in range(n + 1):
        for j in range(m + 1):
            w[i + j, i, j] = comb(n, i) * comb(m, j) / comb(n + m, i + j)
    w.setflags(write=False)
    return w


def _apply(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """matrix @ points over the first axis, whatever the value shape of the points."""
    return (matrix @ points.reshape(points.shape[0], -1)).reshape((matrix.shape[0],) + points.shape[1:])


@dataclass(frozen=True)
class Bezier:
    """A Bezier curve on the local time interval [0, duration_s].

    Attributes:
        control_points: Shape ``(degree + 1, *value_shape)``.
        duration_s: Length of the time interval [s].
    """

    control_points: np.ndarray
    duration_s: float

    def __post_init__(self) -> None:
        points = np.array(self.control_points, dtype=float)
        if points.ndim < 1 or points.shape[0] < 1:
            raise ValueError("a Bezier curve needs at least one control point")
        if not np.all(np.isfinite(points)):
            raise ValueError("Bezier control points must be finite")
        if not (np.isfinite(self.duration_s) and self.duration_s > 0.0):
            raise ValueError(f"Bezier duration must be positive and finite, got {self.duration_s}")
        points.setflags(write=False)
        object.__setattr__(self, "control_points", points)
        object.__setattr__(self, "duration_s", float(self.duration_s))

    @property
    def degree(self) -> int:
        return self.control_points.shape[0] - 1

    def evaluate(self, times_s, order: int = 0) -> np.ndarray:
        """The order-th derivative at local times (vectorized): shape ``(len(t), *value_shape)``."""
        m = basis_matrix(self.degree, np.atleast_1d(times_s), self.duration_s, order)
        return _apply(m, self.control_points)

    @classmethod
    def _trusted(cls, control_points: np.ndarray, duration_s: float) -> Bezier:
        """A curve from points computed from valid data (a valid curve, a validated problem):
        no validation, no copy."""
        curve = object.__new__(cls)
        control_points.setflags(write=False)
        object.__setattr__(curve, "control_points", control_points)
        object.__setattr__(curve, "duration_s", float(duration_s))
        return curve

    def derivative(self, order: int = 1) -> Bezier:
        d = derivative_matrix(self.degree, order, self.duration_s)
        return Bezier._trusted(_apply(d, self.control_points), self.duration_s)

    def elevate(self, target_degree: int) -> Bezier:
        e = elevation_matrix(self.degree, target_degree)
        return Bezier._trusted(_apply(e, self.control_points), self.duration_s)

    def restrict(self, t_start_s: float, t_end_s: float) -> Bezier:
        """The same curve on [t_start, t_end], as a Bezier over its own local time."""
        s = restriction_matrix(self.degree, t_start_s / self.duration_s, t_end_s / self.duration_s)
        return Bezier(_apply(s, self.control_points), t_end_s - t_start_s)

    def split(self, t_s: float) -> tuple[Bezier, Bezier]:
        return self.restrict(0.0, t_s), self.restrict(t_s, self.duration_s)


@dataclass(frozen=True)
class BoundaryCurve:
    """A CoM Bezier curve fixed by boundary derivatives, with exactly one free control point.

    Fixing derivatives 0..k0-1 at the start and 0..k1-1 at the end fixes the first k0 and the
    last k1 control points; with degree n = k0 + k1 the point P_k0 stays free:

        c(t) = a(t) + b(t) x,    c''(t) = A(t) + B(t) x,

    with a, A vector curves and b, B scalar curves (paper Sec. IV-A, C-CROC). Four
    derivatives at both ends give the paper's degree 8; position + velocity give degree 4.

    Attributes:
        fixed_points: ``(n + 1, d)`` control points with zeros at ``free_index``.
        free_index: Index of the free control point.
        duration_s: Duration of the curve [s].
    """

    fixed_points: np.ndarray
    free_index: int
    duration_s: float

    @classmethod
    def from_boundary(cls, start_derivatives, end_derivatives, duration_s: float) -> BoundaryCurve:
        """Build from ``start_derivatives`` (k0, d) and ``end_derivatives`` (k1, d).

        Row r of each holds the r-th time derivative (position, velocity, acceleration, jerk...).
        """
        start = np.atleast_2d(np.asarray(start_derivatives, dtype=float))
        end = np.atleast_2d(np.asarray(end_derivatives, dtype=float))
        k0 = start.shape[0]
        points = _boundary_points(start, end, duration_s, degree=k0 + end.shape[0])
        points[k0] = 0.0
        points.setflags(write=False)
        return cls(points, k0, float(duration_s))

    @property
    def degree(self) -> int:
        return self.fixed_points.shape[0] - 1

    @property
    def free_selector(self) -> np.ndarray:
        """Scalar control points of b(t): the unit vector of the free index."""
        e = np.zeros(self.degree + 1)
        e[self.free_index] = 1.0
        return e

    def curve(self, free_point) -> Bezier:
        """The CoM curve for a value of the free control point."""
        points = np.array(self.fixed_points)
        points[self.free_index] = free_point
        return Bezier(points, self.duration_s)

    def affine(self, times_s, order: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """``(a, b)`` with c^(order)(t_k) = a[k] + b[k] * x: shapes (K, d) and (K,)."""
        m = basis_matrix(self.degree, np.atleast_1d(times_s), self.duration_s, order)
        return m @ self.fixed_points, m[:, self.free_index]

    def affine_curves(self, order: int = 0) -> tuple[Bezier, Bezier]:
        """The curves a^(order) (vector) and b^(order) (scalar) as Bezier curves."""
        a = Bezier(self.fixed_points, self.duration_s).derivative(order)
        b = Bezier(self.free_selector, self.duration_s).derivative(order)
        return a, b


def interpolating_curve(start_derivatives, end_derivatives, duration_s: float) -> Bezier:
    """The unique Bezier of degree k0 + k1 - 1 with the given boundary derivatives (no free point).

    E.g. orientation, rate and acceleration at both ends give a quintic.
    """
    start = np.atleast_2d(np.asarray(start_derivatives, dtype=float))
    end = np.atleast_2d(np.asarray(end_derivatives, dtype=float))
    degree = start.shape[0] + end.shape[0] - 1
    return Bezier(_boundary_points(start, end, duration_s, degree), duration_s)


def _boundary_points(start: np.ndarray, end: np.ndarray, duration_s: float, degree: int) -> np.ndarray:
    """Control points fixed by derivatives 0..k0-1 at t = 0 and 0..k1-1 at t = T (rows of
    ``start`` and ``end``); points that no condition fixes are zero. See :func:`boundary_maps`."""
    m_start, m_end = boundary_maps(start.shape[0], end.shape[0], degree, float(duration_s))
    return m_start @ start + m_end @ end


@lru_cache(maxsize=256)
def boundary_maps(k_start: int, k_end: int, degree: int, duration_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Matrices (M_start, M_end), (degree + 1, k): control points = M_start S + M_end E.

    The map from boundary derivatives to control points is linear, so it is computed once per
    (orders, degree, duration) from unit inputs and cached.
    """
    m_start = _solve_points(np.eye(k_start), np.zeros((k_end, k_start)), duration_s, degree)
    m_end = _solve_points(np.zeros((k_start, k_end)), np.eye(k_end), duration_s, degree)
    for m in (m_start, m_end):
        m.setflags(write=False)
    return m_start, m_end


def _solve_points(start: np.ndarray, end: np.ndarray, duration_s: float, degree: int) -> np.ndarray:
    """Inverts c^(r)(0) = n!/(n-r)!/T^r sum_i (-1)^(r-i) C(r,i) P_i for P_r, and
    c^(r)(T) = n!/(n-r)!/T^r sum_i (-1)^(r-i) C(r,i) P_(n-r+i) for P_(n-r)."""
    n = degree
    points = np.zeros((n + 1, start.shape[1]))
    for r in range(start.shape[0]):
        scaled = start[r] * duration_s**r * factorial(n - r) / factorial(n)
        known = sum((-1) ** (r - i) * comb(r, i) * points[i] for i in range(r))
        points[r] = scaled - known
    for r in range(end.shape[0]):
        scaled = end[r] * duration_s**r * factorial(n - r) / factorial(n)
        known = sum((-1) ** (r - i) * comb(r, i) * points[n - r + i] for i in range(1, r + 1))
        points[n - r] = (-1) ** r * (scaled - known)
    return points
