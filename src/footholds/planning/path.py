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

from ..errors import ProblemError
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

    def yaw_rate_at(self, t_s: float) -> float:
        """Commanded yaw rate [rad/s] at gait time ``t_s`` [s] (constant)."""
        return self.yaw_rate_rad_s

    def advanced(self, t_s: float, xy_w: npt.ArrayLike | None = None) -> BasePath:
        """The same command from gait time ``t_s`` on: its velocity and heading then, from its
        position then (or from ``xy_w`` [m])."""
        start = self.xy_at(t_s) if xy_w is None else xy_w
        return BasePath(start, self.velocity_at(t_s), self.yaw_rate_rad_s, float(t_s), float(self.yaw_at(t_s)))


Command = tuple[float, float, float, float]
"""A command from a gait time on: (t [s], forward vx [m/s], lateral vy [m/s] in the heading
frame, yaw rate [rad/s])."""


@dataclass(frozen=True, eq=False)
class CommandSchedule:
    """Commands that change at given times (velocity steps, a turn that starts and stops).

    Segment k is the :class:`BasePath` of command k from its time on: its velocity is command
    k's heading-frame velocity turned to the heading then, and it starts where segment k − 1
    is at that time, so position and heading are continuous and the velocity steps. Before the
    first command's time the first segment extends backwards.

    Attributes:
        segments: One :class:`BasePath` per command, by start time.
    """

    segments: tuple[BasePath, ...]

    @classmethod
    def of(cls, commands, start_xy_w: npt.ArrayLike = (0.0, 0.0), start_yaw_rad: float = 0.0) -> CommandSchedule:
        """The schedule of ``commands`` (:data:`Command` rows by increasing time) from
        ``start_xy_w`` [m] and heading ``start_yaw_rad`` [rad] at the first command's time."""
        count = len(commands) if isinstance(commands, (list, tuple, np.ndarray)) else 0
        if count == 0:
            raise ProblemError("commands", f"must be rows of (t [s], vx, vy [m/s], yaw rate [rad/s]), got {commands!r}")
        rows = array(commands, "commands", (count, 4), max_abs=1e6)
        if np.any(np.diff(rows[:, 0]) <= 0.0):
            raise ProblemError("commands", f"times must increase, got {rows[:, 0].tolist()}")
        segments: list[BasePath] = []
        xy, yaw = np.asarray(start_xy_w, dtype=float), float(start_yaw_rad)
        for t_s, vx, vy, rate in rows:
            if segments:
                xy, yaw = segments[-1].xy_at(t_s), float(segments[-1].yaw_at(t_s))
            segments.append(BasePath(xy, rotate((vx, vy), yaw), rate, t_s, yaw))
        return cls(tuple(segments))

    def _at(self, t_s: float) -> BasePath:
        starts = [segment.start_time_s for segment in self.segments]
        return self.segments[max(int(np.searchsorted(starts, float(t_s), side="right")) - 1, 0)]

    def xy_at(self, t_s: npt.ArrayLike) -> np.ndarray:
        """Base position, world xy [m], at gait time(s) ``t_s`` [s]."""
        times = np.asarray(t_s, dtype=float)
        return np.array([self._at(t).xy_at(t) for t in times.ravel()]).reshape(times.shape + (2,))

    def yaw_at(self, t_s: npt.ArrayLike) -> np.ndarray | float:
        """Heading [rad] at gait time(s) ``t_s`` [s]."""
        times = np.asarray(t_s, dtype=float)
        yaws = np.array([self._at(t).yaw_at(t) for t in times.ravel()]).reshape(times.shape)
        return float(yaws) if times.ndim == 0 else yaws

    def velocity_at(self, t_s: float) -> np.ndarray:
        """Commanded velocity, world xy [m/s], at gait time ``t_s`` [s]."""
        return self._at(t_s).velocity_at(t_s)

    def yaw_rate_at(self, t_s: float) -> float:
        """Commanded yaw rate [rad/s] at gait time ``t_s`` [s]."""
        return self._at(t_s).yaw_rate_rad_s

    def advanced(self, t_s: float, xy_w: npt.ArrayLike | None = None) -> CommandSchedule:
        """The commands from gait time ``t_s`` on, from their position then (or ``xy_w`` [m])."""
        offset = np.zeros(2) if xy_w is None else np.asarray(xy_w, dtype=float) - self.xy_at(t_s)
        first = self._at(t_s).advanced(t_s, self.xy_at(t_s) + offset)
        later = [
            BasePath(s.start_xy_w + offset, s.velocity_w, s.yaw_rate_rad_s, s.start_time_s, s.start_yaw_rad)
            for s in self.segments
            if s.start_time_s > t_s
        ]
        return CommandSchedule((first, *later))


def rotate(xy: npt.ArrayLike, angle_rad: float) -> np.ndarray:
    """``xy`` turned by ``angle_rad`` [rad] counter-clockwise (``R(0)`` leaves it bit for bit)."""
    cos, sin = np.cos(angle_rad), np.sin(angle_rad)
    x, y = np.asarray(xy, dtype=float)[..., 0], np.asarray(xy, dtype=float)[..., 1]
    return np.stack([cos * x - sin * y, sin * x + cos * y], axis=-1)


def _turned_integral(rate: float, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``∫_0^τ (cos ωs, sin ωs) ds`` as (a, c), well conditioned for small ωτ (sinc forms)."""
    x = rate * tau
    return tau * np.sinc(x / np.pi), tau * (0.5 * x) * np.sinc(x / (2.0 * np.pi)) ** 2
