"""Swing-foot trajectories: lift-off → selected foothold, with clearance over the terrain on the way.

The curve is C² and has zero velocity and acceleration at both ends. With the normalized time
``τ = t / T`` and the quintic smoothstep ``s(u) = 10u³ − 15u⁴ + 6u⁵`` (``s(0) = 0, s(1) = 1``,
``s' = s'' = 0`` at both ends):

* the horizontal position moves on the window ``τ ∈ [φ, 1 − φ]`` (``φ = xy_margin_fraction``):
  ``p_xy(t) = p0_xy + s(u) (p1_xy − p0_xy)`` with ``u = (τ − φ) / (1 − 2φ)`` clipped to [0, 1], so
  the foot leaves the ground and lands nearly vertically;
* the height rises from ``z0`` to the apex over the first half and descends to ``z1`` over the
  second: ``z = z0 + s(2τ) (z_apex − z0)`` for ``τ ≤ ½``, ``z = z_apex + s(2τ − 1) (z1 − z_apex)``
  after. ``z`` is monotone on each half, so the foot is never below ``min(z0, z1)``.

The apex is ``z_apex = max(z0, z1, H + r) + clearance`` where ``H`` is the highest terrain
height sampled along the straight segment between the two points (every
``terrain_sample_step_m``) and ``r`` the foot radius: the apex clears both ends and the
terrain under the path by the clearance. Away from the apex the clearance over an obstacle is
smaller; it is full only at the apex — keep footholds away from edges (the geometric checks do).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..terrain import Terrain
from ..terrain.base import PATH_SAMPLE_STEP_M, path_terrain_max_m
from ..validation import MAX_ABS_COORDINATE_M, array, number
from .setpoints import SwingTarget

DEFAULT_XY_MARGIN_FRACTION = 0.1
"""Fraction of the swing at each end during which the foot moves only vertically (start/end of
the horizontal motion); larger lifts and lands more vertically at the price of a faster
horizontal motion (peak speed ∝ 1 / (1 − 2φ))."""


def _smoothstep(u):
    """Quintic s(u) and its first two derivatives in u, for u in [0, 1] (an array or a float)."""
    u2 = u * u
    return (
        u2 * u * (10.0 - 15.0 * u + 6.0 * u2),
        30.0 * u2 * (1.0 - 2.0 * u + u2),
        60.0 * u * (1.0 - 3.0 * u + 2.0 * u2),
    )


@dataclass(frozen=True, eq=False)
class SwingCurve:
    """One swing-foot trajectory (see the module docstring for the formulas).

    Attributes:
        lift_off_w: Start point (foot centre), world frame [m].
        touch_down_w: End point (foot centre), world frame [m].
        duration_s: Swing duration T [s], > 0.
        apex_z_m: Height of the apex [m], >= both end heights.
        xy_margin_fraction: φ in [0, 0.45]: the horizontal motion runs on ``[φ T, (1 − φ) T]``.
    """

    lift_off_w: np.ndarray
    touch_down_w: np.ndarray
    duration_s: float
    apex_z_m: float
    xy_margin_fraction: float = DEFAULT_XY_MARGIN_FRACTION
    _ends: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        put("lift_off_w", array(self.lift_off_w, "lift_off_w", (3,), max_abs=MAX_ABS_COORDINATE_M))
        put("touch_down_w", array(self.touch_down_w, "touch_down_w", (3,), max_abs=MAX_ABS_COORDINATE_M))
        put("duration_s", number(self.duration_s, "duration_s", low=0.0, low_open=True, high=1e3))
        put("apex_z_m", number(self.apex_z_m, "apex_z_m", low=-MAX_ABS_COORDINATE_M, high=MAX_ABS_COORDINATE_M))
        put("xy_margin_fraction", number(self.xy_margin_fraction, "xy_margin_fraction", low=0.0, high=0.45))
        put("_ends", (tuple(self.lift_off_w.tolist()), tuple(self.touch_down_w.tolist())))
        highest_end_m = max(self.lift_off_w[2], self.touch_down_w[2])
        if self.apex_z_m < highest_end_m:
            raise ProblemError(
                "apex_z_m", f"must be >= the higher end point {highest_end_m:g} m, got {self.apex_z_m:g}"
            )

    def at(self, t_s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position [m], velocity [m/s], acceleration [m/s²]) at time ``t_s`` [s], world frame.

        ``t_s`` is a scalar or an array; the results have shape ``t.shape + (3,)``. Times
        outside [0, T] give the end points at rest.
        """
        if np.ndim(t_s) == 0:
            pos, vel, acc = self._rows_at(float(t_s))
            return pos, vel, acc
        t = np.asarray(t_s, dtype=float)
        big_t, phi = self.duration_s, self.xy_margin_fraction
        tau = np.clip(t / big_t, 0.0, 1.0)
        p0, p1 = self.lift_off_w, self.touch_down_w
        pos, vel, acc = (np.empty(t.shape + (3,)) for _ in range(3))

        window_s = (1.0 - 2.0 * phi) * big_t
        s, ds, dds = _smoothstep(np.clip((tau - phi) / (1.0 - 2.0 * phi), 0.0, 1.0))
        delta_xy = p1[:2] - p0[:2]
        pos[..., :2] = p0[:2] + s[..., None] * delta_xy
        vel[..., :2] = (ds / window_s)[..., None] * delta_xy
        acc[..., :2] = (dds / window_s**2)[..., None] * delta_xy

        half_s = 0.5 * big_t
        rising = tau <= 0.5
        s, ds, dds = _smoothstep(np.where(rising, 2.0 * tau, 2.0 * tau - 1.0))
        start = np.where(rising, p0[2], self.apex_z_m)
        rise_m = np.where(rising, self.apex_z_m - p0[2], p1[2] - self.apex_z_m)
        pos[..., 2] = start + s * rise_m
        vel[..., 2] = ds / half_s * rise_m
        acc[..., 2] = dds / half_s**2 * rise_m

        outside = (t < 0.0) | (t > big_t)
        vel[outside] = 0.0
        acc[outside] = 0.0
        return pos, vel, acc

    def target(self, t_s: float, *, acceleration: bool = True) -> SwingTarget:
        """The :class:`SwingTarget` at time ``t_s`` [s]: position, velocity and, unless
        ``acceleration`` is False, acceleration (the leg-inertia feed-forward)."""
        rows = self._rows_at(float(t_s))
        return SwingTarget.from_rows(rows if acceleration else rows[:2])

    def _rows_at(self, t_s: float) -> np.ndarray:
        """:meth:`at` of one time in Python floats (the same operations, one array made):
        (3, 3), rows position, velocity, acceleration."""
        big_t, phi = self.duration_s, self.xy_margin_fraction
        tau = min(max(t_s / big_t, 0.0), 1.0)
        (x0, y0, z0), (x1, y1, z1) = self._ends
        window_s = (1.0 - 2.0 * phi) * big_t
        s, ds, dds = _smoothstep(min(max((tau - phi) / (1.0 - 2.0 * phi), 0.0), 1.0))
        dx, dy = x1 - x0, y1 - y0
        speed, rate = ds / window_s, dds / window_s**2

        half_s = 0.5 * big_t
        rising = tau <= 0.5
        sz, dsz, ddsz = _smoothstep(2.0 * tau if rising else 2.0 * tau - 1.0)
        start = z0 if rising else self.apex_z_m
        rise_m = self.apex_z_m - z0 if rising else z1 - self.apex_z_m
        if t_s < 0.0 or t_s > big_t:
            return np.array([[x0 + s * dx, y0 + s * dy, start + sz * rise_m], [0.0] * 3, [0.0] * 3])
        return np.array(
            [
                [x0 + s * dx, y0 + s * dy, start + sz * rise_m],
                [speed * dx, speed * dy, dsz / half_s * rise_m],
                [rate * dx, rate * dy, ddsz / half_s**2 * rise_m],
            ]
        )


def swing_trajectory(
    lift_off_w,
    touch_down_w,
    duration_s: float,
    clearance_m: float,
    terrain: Terrain | None = None,
    *,
    foot_radius_m: float = 0.0,
    terrain_sample_step_m: float = PATH_SAMPLE_STEP_M,
    xy_margin_fraction: float = DEFAULT_XY_MARGIN_FRACTION,
) -> SwingCurve:
    """The swing curve from ``lift_off_w`` to ``touch_down_w`` [m] (foot centres, world frame).

    Args:
        lift_off_w, touch_down_w: End points [m].
        duration_s: Swing duration [s], > 0.
        clearance_m: Apex height above the higher end point and above the terrain under the path
            [m], >= 0.
        terrain: If given, its heights along the straight segment between the points raise the
            apex to ``max height + foot_radius_m + clearance_m`` when that is higher.
        foot_radius_m: Radius of the foot sphere [m]; the terrain clearance is counted from the
            sphere's lowest point (the end points are sphere centres).
        terrain_sample_step_m: Spacing of the terrain samples along the path [m], > 0.
        xy_margin_fraction: See :data:`DEFAULT_XY_MARGIN_FRACTION`.
    """
    start = array(lift_off_w, "lift_off_w", (3,), max_abs=MAX_ABS_COORDINATE_M)
    end = array(touch_down_w, "touch_down_w", (3,), max_abs=MAX_ABS_COORDINATE_M)
    clearance_m = number(clearance_m, "clearance_m", low=0.0, high=10.0)
    foot_radius_m = number(foot_radius_m, "foot_radius_m", low=0.0, high=1.0)
    step_m = number(terrain_sample_step_m, "terrain_sample_step_m", low=0.0, low_open=True, high=10.0)
    highest_m = max(start[2], end[2])
    if terrain is not None:
        highest_m = max(highest_m, path_terrain_max_m(terrain, start, end, step_m) + foot_radius_m)
    return SwingCurve(start, end, duration_s, highest_m + clearance_m, xy_margin_fraction)
