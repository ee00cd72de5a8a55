"""Periodic gait schedules: contact switches, contact phases and sub-horizons.

Implements the time-horizon description of Clemente et al. (ICRA 2022), Sec. III-A: a horizon
is described by its *contact switches* (a foot makes or breaks contact), the contact-switch
horizon (CSH) is the number of non-simultaneous switches in it, and the horizon is partitioned
into *sub-horizons* holding at most two switches each (the lift-off and the touch-down of the
same leg(s)), chained at way-points.

Time convention: gait phase ``phi = t_s / period_s mod 1``; a leg swings on the half-open
interval ``[lift_off, touch_down)`` and is in stance elsewhere.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

from ..errors import ProblemError
from ..legs import LEGS

SWITCH_TOLERANCE_S = 1e-9  # [s] events closer than this are one (simultaneous) switch


def _finite(value: object, name: str) -> float:
    """``value`` as a float, or ProblemError(name) if it is not a finite real number."""
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float, np.integer, np.floating))
        or not math.isfinite(value)
    ):
        raise ProblemError(name, f"must be a finite number, got {value!r}")
    return float(value)


def _legs(value: object, name: str) -> frozenset[str]:
    legs = frozenset(value)  # type: ignore[arg-type]
    if not legs <= set(LEGS):
        raise ProblemError(name, f"unknown legs {sorted(legs - set(LEGS))}; allowed: {list(LEGS)}")
    return legs


@dataclass(frozen=True)
class ContactSwitch:
    """Legs breaking (``lift_off``) and making (``touch_down``) contact at ``time_s`` [s].

    Events within ``SWITCH_TOLERANCE_S`` are one switch: the paper's CSH counts
    non-simultaneous switches only (Sec. III-A).
    """

    time_s: float
    lift_off: frozenset[str]
    touch_down: frozenset[str]

    def __post_init__(self) -> None:
        object.__setattr__(self, "time_s", _finite(self.time_s, "time_s"))
        object.__setattr__(self, "lift_off", _legs(self.lift_off, "lift_off"))
        object.__setattr__(self, "touch_down", _legs(self.touch_down, "touch_down"))
        if not (self.lift_off or self.touch_down):
            raise ProblemError("lift_off", "a switch needs at least one lift-off or touch-down")
        if self.lift_off & self.touch_down:
            raise ProblemError("touch_down", "a leg cannot lift off and touch down at once")


@dataclass(frozen=True)
class ContactPhase:
    """Interval ``[t_start_s, t_end_s]`` [s] during which the ``stance`` legs are in contact."""

    t_start_s: float
    t_end_s: float
    stance: frozenset[str]

    def __post_init__(self) -> None:
        object.__setattr__(self, "t_start_s", _finite(self.t_start_s, "t_start_s"))
        object.__setattr__(self, "t_end_s", _finite(self.t_end_s, "t_end_s"))
        if not self.t_end_s > self.t_start_s:
            raise ProblemError("t_end_s", f"must exceed t_start_s={self.t_start_s}")
        object.__setattr__(self, "stance", _legs(self.stance, "stance"))

    @property
    def duration_s(self) -> float:
        return self.t_end_s - self.t_start_s


@dataclass(frozen=True)
class SubHorizon:
    """One sub-horizon of Sec. III-A: its phases tile ``[t_start_s, t_end_s]`` exactly.

    ``switches`` lie in ``[t_start_s, t_end_s]``; a switch sits on a bound only when the cut was
    placed at a simultaneous switch, which is then split into its touch-down part (ending this
    sub-horizon) and its lift-off part (starting the next one).
    """

    t_start_s: float
    t_end_s: float
    phases: tuple[ContactPhase, ...]
    switches: tuple[ContactSwitch, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "phases", tuple(self.phases))
        object.__setattr__(self, "switches", tuple(self.switches))
        edges = [self.t_start_s] + [p.t_end_s for p in self.phases]
        starts = [p.t_start_s for p in self.phases] + [self.t_end_s]
        if not self.phases or edges != starts:
            raise ProblemError("phases", "phases must be contiguous and tile [t_start_s, t_end_s]")
        tol = SWITCH_TOLERANCE_S
        if any(not self.t_start_s - tol <= s.time_s <= self.t_end_s + tol for s in self.switches):
            raise ProblemError("switches", "every switch must lie in [t_start_s, t_end_s]")


@dataclass(frozen=True)
class Gait:
    """Periodic gait: each leg lifts off at phase ``lift_off_phase[leg]`` and swings for
    ``(1 - duty_factor) * period_s`` seconds, then stays in stance until the next cycle.

    Attributes:
        name: Label of the gait.
        period_s: Cycle duration [s], > 0.
        duty_factor: Stance fraction of the cycle, in (0, 1).
        lift_off_phase: Read-only map leg -> lift-off phase in [0, 1), for all of ``LEGS``.
    """

    name: str
    period_s: float
    duty_factor: float
    lift_off_phase: Mapping[str, float] = field(hash=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ProblemError("name", "must be a non-empty string")
        object.__setattr__(self, "period_s", _finite(self.period_s, "period_s"))
        object.__setattr__(self, "duty_factor", _finite(self.duty_factor, "duty_factor"))
        if not self.period_s > 0.0:
            raise ProblemError("period_s", f"must be > 0, got {self.period_s}")
        if not 0.0 < self.duty_factor < 1.0:
            raise ProblemError("duty_factor", f"must be in (0, 1), got {self.duty_factor}")
        if min(self.duty_factor, 1.0 - self.duty_factor) * self.period_s <= 10 * SWITCH_TOLERANCE_S:
            raise ProblemError("duty_factor", "stance and swing must each last > 1e-8 s")
        phases = dict(self.lift_off_phase)
        allowed = f"allowed legs: {list(LEGS)}"
        if extra := set(phases) - set(LEGS):
            raise ProblemError("lift_off_phase", f"unknown legs {sorted(extra)}; {allowed}")
        for leg in LEGS:
            if leg not in phases:
                raise ProblemError(f"lift_off_phase.{leg}", f"missing; every one of the {allowed}")
            phases[leg] = _finite(phases[leg], f"lift_off_phase.{leg}")
            if not 0.0 <= phases[leg] < 1.0:
                raise ProblemError(f"lift_off_phase.{leg}", f"must be in [0, 1), got {phases[leg]}")
        proxy = MappingProxyType({leg: phases[leg] for leg in LEGS})
        object.__setattr__(self, "lift_off_phase", proxy)

    @property
    def swing_duration_s(self) -> float:
        return (1.0 - self.duty_factor) * self.period_s

    @cached_property  # (the gait is frozen: computed once, from its switches)
    def swings_pairs(self) -> bool:
        """Whether legs lift off together (a trot's diagonals, a pace's sides), not one at a time."""
        return any(len(switch.lift_off) > 1 for switch in self.switches(0.0, self.period_s))

    @cached_property
    def swings_sides(self) -> bool:
        """Whether legs of one side lift off together (a pace), so that a side's two feet carry
        the robot alone: the support line then runs along the body, beside the CoM."""
        return any(
            len(switch.lift_off) > 1 and len({leg[0] for leg in switch.lift_off}) == 1
            for switch in self.switches(0.0, self.period_s)
        )

    def in_stance(self, leg: str, t_s: npt.ArrayLike) -> bool | np.ndarray:
        """True where ``leg`` is in stance at ``t_s`` [s]; swing is ``[lift_off, touch_down)``."""
        if leg not in self.lift_off_phase:
            raise ProblemError("leg", f"unknown leg {leg!r}; allowed: {list(LEGS)}")
        t = np.asarray(t_s, dtype=float)
        phase_since_lift_off = np.mod(t / self.period_s - self.lift_off_phase[leg], 1.0)
        stance = phase_since_lift_off >= 1.0 - self.duty_factor
        return bool(stance) if stance.ndim == 0 else stance

    def stance_legs(self, t_s: float) -> frozenset[str]:
        """Legs in stance at the instant ``t_s`` [s]."""
        return frozenset(leg for leg in LEGS if self.in_stance(leg, float(t_s)))

    def switches(self, t_start_s: float, horizon_s: float) -> tuple[ContactSwitch, ...]:
        """Contact switches strictly inside the open interval (t_start_s, t_start_s + horizon_s).

        A switch within ``SWITCH_TOLERANCE_S`` of either bound is NOT inside the horizon: it is
        the state the horizon starts from or ends in. Events of several legs within the
        tolerance are grouped into one switch (Sec. III-A, non-simultaneous switches).
        """
        t_end_s = _check_horizon(t_start_s, horizon_s)
        tol, period_s = SWITCH_TOLERANCE_S, self.period_s
        events: list[tuple[float, str, bool]] = []  # (time [s], leg, is_lift_off)
        for leg, lift_off in self.lift_off_phase.items():
            touch_down = lift_off + 1.0 - self.duty_factor  # may exceed 1: next cycle
            for offset, is_lift_off in ((lift_off, True), (touch_down, False)):
                k = np.arange(math.floor(t_start_s / period_s - offset) - 1, math.ceil(t_end_s / period_s - offset) + 2)
                times = (k + offset) * period_s
                inside = times[(times > t_start_s + tol) & (times < t_end_s - tol)]
                events += [(float(t), leg, is_lift_off) for t in inside]
        events.sort()
        groups: list[list[tuple[float, str, bool]]] = []
        for event in events:
            if groups and event[0] - groups[-1][0][0] <= tol:
                groups[-1].append(event)
            else:
                groups.append([event])
        return tuple(
            ContactSwitch(
                time_s=g[0][0],
                lift_off=frozenset(leg for _, leg, lo in g if lo),
                touch_down=frozenset(leg for _, leg, lo in g if not lo),
            )
            for g in groups
        )

    def csh(self, t_start_s: float, horizon_s: float) -> int:
        """Contact-switch horizon (Sec. III-A): number of non-simultaneous switches inside."""
        return len(self.switches(t_start_s, horizon_s))

    def phases(self, t_start_s: float, horizon_s: float) -> tuple[ContactPhase, ...]:
        """Contact phases between consecutive switches, tiling [t_start_s, t_start_s + horizon_s].

        The first phase's stance set is read from the schedule at its midpoint; later ones
        follow by applying each switch (stance - lift_off | touch_down).
        """
        t_end_s = _check_horizon(t_start_s, horizon_s)
        switches = self.switches(t_start_s, horizon_s)
        edges = [t_start_s] + [s.time_s for s in switches] + [t_end_s]
        stance = self.stance_legs(0.5 * (edges[0] + edges[1]))
        phases = [ContactPhase(edges[0], edges[1], stance)]
        for switch, t_a, t_b in zip(switches, edges[1:], edges[2:]):
            # Invariant of a periodic schedule: only stance legs lift off, only swing legs land.
            assert switch.lift_off <= stance and not switch.touch_down & stance, switch
            stance = (stance - switch.lift_off) | switch.touch_down
            phases.append(ContactPhase(t_a, t_b, stance))
        return tuple(phases)

    def subhorizons(self, t_start_s: float, horizon_s: float) -> tuple[SubHorizon, ...]:
        """Partition the horizon into sub-horizons (Sec. III-A), chained at way-points.

        Rule: walk the switches in time order, tracking the legs that lifted off inside the
        current sub-horizon (plus, for the first one, the legs already swinging at t_start_s).
        Right after a switch's touch-downs, if something was tracked and every tracked leg is
        back in stance, the sub-horizon closes and a cut (way-point) is placed:
          * at the switch time if the same switch also has lift-offs (simultaneous switch; its
            touch-down part ends this sub-horizon, its lift-off part starts the next one);
          * otherwise at the midpoint of the phase up to the next switch (all legs are down
            then, by construction);
          * no cut if no switch follows: the sub-horizon runs to the end of the horizon.
        The tail after the last cut is the last sub-horizon. Phases are split at the cuts.
        For gaits whose swings never overlap (crawl, trot with duty >= 0.5) each sub-horizon
        holds at most two switches; overlapping swings (flying trot) give longer ones.
        """
        phases, switches = self.phases(t_start_s, horizon_s), self.switches(t_start_s, horizon_s)
        t_end_s = phases[-1].t_end_s
        tracked = set(LEGS) - phases[0].stance
        has_tracked = bool(tracked)
        cuts: list[float] = []
        groups: list[list[ContactSwitch]] = [[]]
        for k, switch in enumerate(switches):
            tracked -= switch.touch_down
            if switch.touch_down and has_tracked and not tracked:
                if switch.lift_off:
                    groups[-1].append(ContactSwitch(switch.time_s, frozenset(), switch.touch_down))
                    groups.append([ContactSwitch(switch.time_s, switch.lift_off, frozenset())])
                    cuts.append(switch.time_s)
                else:
                    groups[-1].append(switch)
                    if k + 1 < len(switches):
                        cuts.append(0.5 * (switch.time_s + switches[k + 1].time_s))
                        groups.append([])
                has_tracked = bool(switch.lift_off)
            else:
                groups[-1].append(switch)
                has_tracked = has_tracked or bool(switch.lift_off)
            tracked |= switch.lift_off
        pieces: list[ContactPhase] = []
        for phase in phases:
            edges = [phase.t_start_s, *(c for c in cuts if phase.t_start_s < c < phase.t_end_s), phase.t_end_s]
            pieces += [ContactPhase(a, b, phase.stance) for a, b in zip(edges, edges[1:])]
        bounds = [t_start_s, *cuts, t_end_s]
        result, i = [], 0
        for t_a, t_b, group in zip(bounds, bounds[1:], groups):
            j = i
            while pieces[j].t_end_s != t_b:
                j += 1
            result.append(SubHorizon(t_a, t_b, tuple(pieces[i : j + 1]), tuple(group)))
            i = j + 1
        return tuple(result)

    def cycle_subhorizons(self, t_start_s: float = 0.0) -> tuple[SubHorizon, ...]:
        """Sub-horizons of one gait cycle starting at ``t_start_s`` [s]."""
        return self.subhorizons(t_start_s, self.period_s)


def _check_horizon(t_start_s: float, horizon_s: float) -> float:
    t_start_s, horizon_s = _finite(t_start_s, "t_start_s"), _finite(horizon_s, "horizon_s")
    if not horizon_s > 2 * SWITCH_TOLERANCE_S:
        raise ProblemError("horizon_s", f"must be > {2 * SWITCH_TOLERANCE_S} s, got {horizon_s}")
    return t_start_s + horizon_s


def crawl(period_s: float = 4.0, duty_factor: float = 0.9) -> Gait:
    """Statically stable crawl LH -> LF -> RH -> RF, one leg swinging at a time.

    The defaults (0.4 s swings, 0.6 s four-stance phases) leave a one-free-point degree-8
    CoM curve enough time to move between support triangles with L_dot = 0; with 0.2 s
    four-stance phases (period 2 s, duty 0.85) the zero-L_dot transitions are infeasible.

    Lift-off phases LH d, LF 0.25 + d, RH 0.5 + d, RF 0.75 + d with d = (duty_factor - 0.75) / 2,
    so each swing is centred in its quarter cycle and a cycle from t = 0 starts and ends in the
    middle of a four-stance phase.
    """
    duty_factor = _finite(duty_factor, "duty_factor")
    if not 0.75 < duty_factor < 1.0:
        raise ProblemError(
            "duty_factor", f"a crawl needs duty_factor in (0.75, 1) so that one leg at most swings, got {duty_factor}"
        )
    d = (duty_factor - 0.75) / 2.0
    return Gait("crawl", period_s, duty_factor, {"LH": d, "LF": 0.25 + d, "RH": 0.5 + d, "RF": 0.75 + d})


def trot(period_s: float = 0.6, duty_factor: float = 0.6) -> Gait:
    """Trot: diagonal pairs LF+RH lift off at d, RF+LH at 0.5 + d.

    d = (duty_factor - 0.5) / 2 for duty_factor >= 0.5 (swings centred in each half cycle);
    d = 0 for a flying trot (duty_factor < 0.5).
    """
    duty_factor = _finite(duty_factor, "duty_factor")
    d = max(duty_factor - 0.5, 0.0) / 2.0
    return Gait("trot", period_s, duty_factor, {"LF": d, "RH": d, "RF": 0.5 + d, "LH": 0.5 + d})


def pace(period_s: float = 0.6, duty_factor: float = 0.6) -> Gait:
    """Pace: lateral pairs LF+LH lift off at d, RF+RH at 0.5 + d (d as for :func:`trot`).

    The support line of each half cycle runs along the body, on one side: the CoM must sway
    sideways over it (or the base roll) at every step.
    """
    duty_factor = _finite(duty_factor, "duty_factor")
    d = max(duty_factor - 0.5, 0.0) / 2.0
    return Gait("pace", period_s, duty_factor, {"LF": d, "LH": d, "RF": 0.5 + d, "RH": 0.5 + d})


GAITS: Mapping[str, Callable[..., Gait]] = MappingProxyType({"crawl": crawl, "trot": trot, "pace": pace})


def gait_by_name(name: str, **kwargs: float) -> Gait:
    """Built-in gait ``name`` (one of ``GAITS``) built with keyword arguments ``kwargs``."""
    if name not in GAITS:
        raise ProblemError("name", f"unknown gait {name!r}; allowed: {sorted(GAITS)}")
    return GAITS[name](**kwargs)
