"""The commanded base motion: a velocity that turns with the heading at a constant yaw rate.

From gait time ``t0`` the heading is ``ψ(t) = ψ0 + ω (t − t0)`` and the commanded velocity
turns with it, ``v(t) = R(ω (t − t0)) v0`` (``v0`` world xy at ``t0``), so a command given in
the robot's heading frame stays that command. The base position is its integral,

    b(t) = b0 + [[a, −c], [c, a]] v0,   a = sin(ωτ) / ω,   c = (1 − cos ωτ) / ω,   τ = t − t0,

an arc of radius |v0| / |ω|, and the straight line ``b0 + τ v0`` for ω = 0 (the same numbers
bit for bit: ``a = τ``, ``c = 0``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..validation import MAX_ABS_COORDINATE_M, array, number

MAX_YAW_RATE_RAD_S = 10.0


@dataclass(frozen=True, eq=False)
class BasePath:
    """The base's commanded xy path and heading (module doc).

    Attributes:
        start_xy_w: Base position b0, world xy [m], at ``start_time_s``.
        velocity_w: Commanded velocity v0, world xy [m/s], at ``start_time_s``.
        yaw_rate_rad_s: Commanded yaw rate ω [rad/s] (counter-clockwise seen from above).
        start_time_s: Gait time t0 [s].
        start_yaw_rad: Heading ψ0 [rad] at ``start_time_s``.
    """

    start_xy_w: np.ndarray
    velocity_w: np.ndarray
    yaw_rate_rad_s: float = 0.0
    start_time_s: float = 0.0
    start_yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        start = array(self.start_xy_w, "start_xy_w", (2,), max_abs=MAX_ABS_COORDINATE_M)
        velocity = array(self.velocity_w, "velocity_w", (2,), max_abs=100.0)
        for name, value in (("start_xy_w", start), ("velocity_w", velocity)):
            value.setflags(write=False)
            put(name, value)
        rate = number(self.yaw_rate_rad_s, "yaw_rate_rad_s", low=-MAX_YAW_RATE_RAD_S, high=MAX_YAW_RATE_RAD_S)
        put("yaw_rate_rad_s", rate)
        put("start_time_s", number(self.start_time_s, "start_time_s", low=-1e6, high=1e6))
        put("start_yaw_rad", number(self.start_yaw_rad, "start_yaw_rad", low=-1e3, high=1e3))

    def xy_at(self, t_s: npt.ArrayLike) -> np.ndarray:
        """Base position, world xy [m], at gait time(s) ``t_s`` [s]: shape ``shape(t_s) + (2,)``."""
        tau = np.asarray(t_s, dtype=float) - self.start_time_s
        a, c = _turned_integral(self.yaw_rate_rad_s, tau)
        vx, vy = self.velocity_w
        return self.start_xy_w + np.stack([a * vx - c * vy, c * vx + a * vy], axis=-1)

    def yaw_at(self, t_s: npt.ArrayLike) -> np.ndarray | float:
        """Heading [rad] at gait time(s) ``t_s`` [s] (not wrapped)."""
        return self.start_yaw_rad + self.yaw_rate_rad_s * (np.asarray(t_s, dtype=float) - self.start_time_s)

    def velocity_at(self, t_s: float) -> np.ndarray:
        """Commanded velocity, world xy [m/s], at gait time ``t_s`` [s]."""
        return rotate(self.velocity_w, self.yaw_rate_rad_s * (float(t_s) - self.start_time_s))

    def advanced(self, t_s: float) -> BasePath:
        """The same command from gait time ``t_s`` on: its position, velocity and heading then."""
        return BasePath(
            self.xy_at(t_s), self.velocity_at(t_s), self.yaw_rate_rad_s, float(t_s), float(self.yaw_at(t_s))
        )


def rotate(xy: npt.ArrayLike, angle_rad: float) -> np.ndarray:
    """``xy`` turned by ``angle_rad`` [rad] counter-clockwise (``R(0)`` leaves it bit for bit)."""
    cos, sin = np.cos(angle_rad), np.sin(angle_rad)
    x, y = np.asarray(xy, dtype=float)[..., 0], np.asarray(xy, dtype=float)[..., 1]
    return np.stack([cos * x - sin * y, sin * x + cos * y], axis=-1)


def _turned_integral(rate: float, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``∫_0^τ (cos ωs, sin ωs) ds`` as (a, c), well conditioned for small ωτ (sinc forms)."""
    x = rate * tau
    return tau * np.sinc(x / np.pi), tau * (0.5 * x) * np.sinc(x / (2.0 * np.pi)) ** 2
