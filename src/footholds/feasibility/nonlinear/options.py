"""The knobs of the nonlinear formulation (paper Sec. IV-B), as one typed object."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NonlinearOptions:
    """Knobs of the nonlinear formulation.

    Attributes:
        orientation_degree: Degree of each sub-horizon's orientation Bezier; its first and
            last three control points are fixed, the other degree - 5 are free (>= 6).
            None (default): 7 when every phase has three feet or more (a crawl: fast), 11 when
            a phase stands on two (a trot: degree 7 cannot roll and pitch the body within a
            two-foot phase and bring it back; 11 can, at about twice the cost per iteration).
        max_waypoint_offset_m: Box on each component of the way-point position offsets dc
            [m]; keeps the enhanced states near the desired ones (the footholds were chosen
            for them).
        max_acceleration_offset: Box on the acceleration offsets ddc [m/s^2].
        tolerance: IPOPT's convergence tolerance.
        max_iterations: IPOPT's iteration limit (reported as status "max_iterations").
        time_limit_s: Wall-clock limit per solve (status "time_limit"); None = none.
    """

    orientation_degree: int | None = None
    max_waypoint_offset_m: float = 0.15
    max_acceleration_offset: float = 5.0
    tolerance: float = 1e-7
    max_iterations: int = 300
    time_limit_s: float | None = None


STARTS = ("convex", "hover")
"""Where IPOPT starts without a warm start: the convex solution of the same problem, or a hover
guess (see :func:`.guess.initial_guess`)."""
