"""Typed, frozen, validated description of one transition-feasibility problem (paper Sec. III).

A problem is a sequence of contact phases (fixed footholds, a duration each), the CoM and base
orientation at both ends, the robot's mass and inertia, the friction coefficient and force
limit, and how the problem is posed (which boundary derivatives are fixed, the angular mode,
the constraint mode). The JSON form is in :mod:`footholds.io`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from functools import cached_property
from itertools import accumulate
from types import MappingProxyType

import numpy as np

from ..errors import ProblemError
from ..legs import LEGS
from ..validation import (
    MAX_ABS_COORDINATE_M,
    array,
    choice,
    field_prefix,
    number,
    symmetric_positive_definite,
)
from .model.bezier import BOUNDARY_ORDERS
from .status import AngularMode, ConstraintMode

ANGULAR_MODES = tuple(AngularMode)
CONSTRAINT_MODES = tuple(ConstraintMode)
MAX_PHASE_DURATION_S = 100.0
MIN_PHASE_DURATION_S = 1e-3
MAX_SAMPLES_PER_PHASE = 1000


def _vector3(value, name: str) -> np.ndarray:
    return array(value, name, (3,), max_abs=MAX_ABS_COORDINATE_M)


@dataclass(frozen=True)
class Phase:
    """One contact phase: which feet touch the ground, where, and for how long.

    Attributes:
        duration_s: Phase duration [s].
        contacts: Foot name -> contact point in the world frame [m].
        normals: Foot name -> unit terrain normal in the world frame (default +z).
        frictions: Foot name -> pyramid friction coefficient of the ground under that foot
            (default: the problem's ``friction``): a friction layer read per contact.
    """

    duration_s: float
    contacts: Mapping[str, np.ndarray]
    normals: Mapping[str, np.ndarray] = field(default_factory=dict)
    frictions: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        duration = number(self.duration_s, "duration", low=0.0, low_open=True)
        if not MIN_PHASE_DURATION_S <= duration <= MAX_PHASE_DURATION_S:
            raise ProblemError(
                "duration",
                f"must be within [{MIN_PHASE_DURATION_S}, {MAX_PHASE_DURATION_S}] s, got {duration}",
            )
        if not isinstance(self.contacts, Mapping) or not self.contacts:
            raise ProblemError("contacts", f"a phase needs at least one contact among {list(LEGS)}")
        contacts, normals = {}, {}
        for leg in sorted(self.contacts, key=_leg_order):
            _check_leg(leg, "contacts")
            contacts[leg] = _vector3(self.contacts[leg], f"contacts.{leg}")
        if not isinstance(self.normals, Mapping):
            raise ProblemError("normals", "must map foot names to normal vectors")
        for leg, normal in self.normals.items():
            _check_leg(leg, "normals")
            if leg not in contacts:
                raise ProblemError(f"normals.{leg}", f"{leg} has no contact in this phase")
            normals[leg] = _unit_normal(normal, f"normals.{leg}")
        for leg in contacts:
            normals.setdefault(leg, np.array([0.0, 0.0, 1.0]))
            normals[leg].setflags(write=False)
        object.__setattr__(self, "duration_s", duration)
        object.__setattr__(self, "contacts", MappingProxyType(contacts))
        object.__setattr__(self, "normals", MappingProxyType({k: normals[k] for k in contacts}))
        object.__setattr__(self, "frictions", MappingProxyType(_contact_frictions(self.frictions, contacts)))

    def with_contact(self, leg: str, point_w, normal_w=None, friction=None) -> Phase:
        """A copy with ``leg`` (one of its feet) standing on ``point_w`` [m], on terrain of normal
        ``normal_w`` and pyramid coefficient ``friction`` there (default: the foot's own). Only
        the new values are validated: the phase's others were when it was made."""
        if leg not in self.contacts:
            raise ProblemError("leg", f"{leg!r} has no contact in this phase; its feet are {list(self.contacts)}")
        moved = object.__new__(Phase)
        object.__setattr__(moved, "duration_s", self.duration_s)
        object.__setattr__(
            moved, "contacts", MappingProxyType({**self.contacts, leg: _vector3(point_w, f"contacts.{leg}")})
        )
        normals = self.normals
        if normal_w is not None:
            normal = _unit_normal(normal_w, f"normals.{leg}")
            normal.setflags(write=False)
            normals = MappingProxyType({**normals, leg: normal})
        object.__setattr__(moved, "normals", normals)
        frictions = self.frictions
        if friction is not None:
            frictions = MappingProxyType(_contact_frictions({**frictions, leg: friction}, self.contacts))
        object.__setattr__(moved, "frictions", frictions)
        return moved

    def stands_on(self, leg: str, point_w) -> bool:
        """Whether ``leg`` touches the ground at ``point_w`` [m] in this phase: each coordinate
        within 1e-9 m plus 1e-5 of its value (``np.allclose(contact, point_w, atol=1e-9)``), in
        Python floats."""
        point = np.asarray(point_w, dtype=float).tolist()
        if not isinstance(point, list) or len(point) != 3:
            raise ProblemError("point_w", f"must be a point (x, y, z) [m], got {point_w!r}")
        contact = self.contacts.get(leg)
        return contact is not None and all(abs(c - q) <= 1e-9 + 1e-5 * abs(q) for c, q in zip(contact.tolist(), point))

    def friction_of(self, leg: str, default: float) -> float:
        """The pyramid coefficient under ``leg``: its own, else ``default`` (the problem's)."""
        return self.frictions.get(leg, default)

    @property
    def legs(self) -> tuple[str, ...]:
        return tuple(self.contacts)

    @property
    def contact_points_w(self) -> np.ndarray:
        return np.array([self.contacts[leg] for leg in self.legs])

    def __eq__(self, other) -> bool:
        return isinstance(other, Phase) and _state_key(self) == _state_key(other)

    __hash__ = None


def _unit_normal(normal, name: str) -> np.ndarray:
    """``normal`` as a unit 3-vector (nonzero; scaled to unit length only where it is not)."""
    n = array(normal, name, (3,))
    norm = math.hypot(*n.tolist())  # (huge components do not overflow: hypot scales them)
    if norm < 1e-9:
        raise ProblemError(name, "must be a nonzero vector (the terrain normal)")
    # Normalize only what is not unit already, so JSON round trips are exact.
    if abs(norm - 1.0) >= 1e-12:
        scale = float(np.max(np.abs(n)))  # scaled first: huge components must not overflow
        n = (n / scale) / np.linalg.norm(n / scale)
    return n


def _contact_frictions(frictions, contacts) -> dict[str, float]:
    if not isinstance(frictions, Mapping):
        raise ProblemError("frictions", "must map foot names to friction coefficients")
    out = {}
    for leg in sorted(frictions, key=_leg_order):
        _check_leg(leg, "frictions")
        if leg not in contacts:
            raise ProblemError(f"frictions.{leg}", f"{leg} has no contact in this phase")
        out[leg] = number(frictions[leg], f"frictions.{leg}", low=0.0, low_open=True, high=100.0)
    return out


def _leg_order(leg) -> int:
    return LEGS.index(leg) if leg in LEGS else len(LEGS)


def _check_leg(leg, where: str) -> None:
    if leg not in LEGS:
        raise ProblemError(f"{where}.{leg}", f"unknown leg {leg!r}; allowed legs are {list(LEGS)}")


@dataclass(frozen=True)
class BoundaryState:
    """CoM and base-orientation state at one end of the horizon (world frame).

    Attributes:
        com: CoM position [m]. com_vel [m/s], com_acc [m/s^2], com_jerk [m/s^3].
        orientation: ZYX Euler angles (roll, pitch, yaw) [rad]; orientation_rate [rad/s].
    """

    com: np.ndarray
    com_vel: np.ndarray = field(default_factory=lambda: np.zeros(3))
    com_acc: np.ndarray = field(default_factory=lambda: np.zeros(3))
    com_jerk: np.ndarray = field(default_factory=lambda: np.zeros(3))
    orientation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    orientation_rate: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        for name in _BOUNDARY_FIELDS:
            object.__setattr__(self, name, _vector3(getattr(self, name), name))

    def com_derivatives(self, count: int) -> np.ndarray:
        """Rows position, velocity, acceleration, jerk: the first ``count``."""
        return np.array([self.com, self.com_vel, self.com_acc, self.com_jerk][:count])

    def __eq__(self, other) -> bool:
        return isinstance(other, BoundaryState) and _state_key(self) == _state_key(other)

    __hash__ = None


_BOUNDARY_FIELDS = tuple(f.name for f in fields(BoundaryState))


@dataclass(frozen=True)
class TransitionProblem:
    """A transition-feasibility problem over consecutive contact phases (one CoM curve).

    Attributes:
        phases: The contact phases, in time order; time starts at 0 with the first phase.
        initial, final: Boundary states at t = 0 and t = T.
        mass_kg: Robot mass [kg]. inertia_body: inertia about the CoM, body frame [kg m^2].
        friction: Pyramid coefficient: |f_t1|, |f_t2| <= friction * f_n per contact (where
            a phase gives a contact its own, :attr:`Phase.frictions`, that one).
        max_normal_force_n: Upper bound on f_n [N]; None = unbounded.
        boundary: CoM derivatives fixed at both ends (a prefix of position..jerk); the CoM
            Bezier has degree 2 * len(boundary) with one free control point.
        angular: "zero" (L_dot = 0, C-CROC), "tracked" (L_dot free, tracking L_dot_ref from a
            designed orientation curve; the paper) or "bounded" (tracked with
            |L_dot - L_dot_ref| <= angular_bound_nm per axis).
        constraints: "sampled" (at samples_per_phase times per phase, both ends included; the
            paper) or "continuous" (for every t, through the Bezier control points).
        samples_per_phase: Samples per phase for the constraints ("sampled") and the cost.
        robot: Name of the robot the mass and inertia came from. name: a label.
        waypoints: Desired states at the junctions of consecutive sub-horizons (paper Sec.
            III-A, Fig. 2): one per interior junction. Empty: one curve over all phases.
        subhorizon_phases: How many consecutive phases each sub-horizon spans (sums to the
            number of phases); default one sub-horizon holding every phase.
    """

    phases: tuple[Phase, ...]
    initial: BoundaryState
    final: BoundaryState
    mass_kg: float
    inertia_body: np.ndarray
    friction: float
    max_normal_force_n: float | None = None
    boundary: tuple[str, ...] = BOUNDARY_ORDERS
    angular: AngularMode = AngularMode.TRACKED
    angular_bound_nm: float | None = None
    constraints: ConstraintMode = ConstraintMode.SAMPLED
    samples_per_phase: int = 10
    robot: str = "hyq"
    name: str | None = None
    waypoints: tuple[BoundaryState, ...] = ()
    subhorizon_phases: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        phases = tuple(self.phases)
        if not phases:
            raise ProblemError("phases", "must be a non-empty list of contact phases")
        for i, phase in enumerate(phases):
            if not isinstance(phase, Phase):
                raise ProblemError(f"phases[{i}]", "must be a Phase")
        for end in ("initial", "final"):
            if not isinstance(getattr(self, end), BoundaryState):
                raise ProblemError(end, "must be a BoundaryState")
        object.__setattr__(self, "phases", phases)
        object.__setattr__(self, "mass_kg", number(self.mass_kg, "mass", low=0.0, low_open=True, high=1e5))
        object.__setattr__(self, "inertia_body", symmetric_positive_definite(self.inertia_body, "inertia"))
        object.__setattr__(self, "friction", number(self.friction, "friction", low=0.0, low_open=True, high=100.0))
        if self.max_normal_force_n is not None:
            f_max = number(self.max_normal_force_n, "max_normal_force", low=0.0, low_open=True)
            object.__setattr__(self, "max_normal_force_n", f_max)
        object.__setattr__(self, "boundary", _boundary_orders(self.boundary))
        object.__setattr__(self, "angular", AngularMode(choice(self.angular, "angular", ANGULAR_MODES)))
        object.__setattr__(
            self, "constraints", ConstraintMode(choice(self.constraints, "constraints", CONSTRAINT_MODES))
        )
        if self.angular == "bounded" and self.angular_bound_nm is None:
            raise ProblemError("angular_bound", 'is required when angular is "bounded" [N m]')
        if self.angular_bound_nm is not None:
            bound = number(self.angular_bound_nm, "angular_bound", low=0.0)
            object.__setattr__(self, "angular_bound_nm", bound)
        samples = number(self.samples_per_phase, "samples_per_phase", low=2, high=MAX_SAMPLES_PER_PHASE, integer=True)
        object.__setattr__(self, "samples_per_phase", samples)
        if not isinstance(self.robot, str):
            raise ProblemError("robot", "must be a robot name")
        if self.name is not None and not isinstance(self.name, str):
            raise ProblemError("name", "must be a string")
        self._check_subhorizons()

    def _check_subhorizons(self) -> None:
        waypoints = tuple(self.waypoints)
        for i, w in enumerate(waypoints):
            if not isinstance(w, BoundaryState):
                raise ProblemError(f"waypoints[{i}]", "must be a BoundaryState")
        counts = self.subhorizon_phases
        if counts is None:
            counts = (len(self.phases),) if not waypoints else None
            if counts is None:
                raise ProblemError(
                    "subhorizon_phases", "is required with waypoints: how many phases each sub-horizon spans"
                )
        if isinstance(counts, (str, bytes)) or not isinstance(counts, (list, tuple)) or not counts:
            raise ProblemError("subhorizon_phases", "must be a non-empty list of phase counts")
        counts = tuple(number(c, f"subhorizon_phases[{i}]", low=1, integer=True) for i, c in enumerate(counts))
        if sum(counts) != len(self.phases):
            raise ProblemError(
                "subhorizon_phases", f"must add up to the number of phases ({len(self.phases)}), got {list(counts)}"
            )
        if len(waypoints) != len(counts) - 1:
            raise ProblemError(
                "waypoints",
                f"needs one state per junction between sub-horizons: {len(counts) - 1} for "
                f"{len(counts)} sub-horizons, got {len(waypoints)}",
            )
        object.__setattr__(self, "waypoints", waypoints)
        object.__setattr__(self, "subhorizon_phases", counts)

    @property
    def n_subhorizons(self) -> int:
        return len(self.subhorizon_phases)

    def boundary_states(self) -> tuple[BoundaryState, ...]:
        """initial, the way-points, final: the ends of the sub-horizons in order."""
        return (self.initial, *self.waypoints, self.final)

    def subhorizon_phase_ranges(self) -> list[range]:
        """The phase indices of each sub-horizon."""
        return [range(e - n, e) for n, e in zip(self.subhorizon_phases, accumulate(self.subhorizon_phases))]

    def subhorizon_slice(self, first: int, stop: int) -> TransitionProblem:
        """The horizon made of sub-horizons ``first`` .. ``stop - 1``, from state ``first``."""
        if not 0 <= first < stop <= self.n_subhorizons:
            raise ProblemError("subhorizons", f"need 0 <= first < stop <= {self.n_subhorizons}, got {first}, {stop}")
        ranges = self.subhorizon_phase_ranges()
        states = self.boundary_states()
        return replace(
            self,
            phases=self.phases[ranges[first].start : ranges[stop - 1].stop],
            initial=states[first],
            final=states[stop],
            waypoints=states[first + 1 : stop],
            subhorizon_phases=self.subhorizon_phases[first:stop],
        )

    def subproblems(self) -> list[TransitionProblem]:
        """One single-curve problem per sub-horizon, from its start to its end state.

        With the way-points fixed (the convex formulation) the sub-horizons are independent
        problems and continuity X0 = Xf holds by construction.
        """
        if self.n_subhorizons == 1:
            return [self]
        states = self.boundary_states()
        return [
            self._derived(
                phases=tuple(self.phases[j] for j in phases),
                initial=states[i],
                final=states[i + 1],
                waypoints=(),
                subhorizon_phases=(len(phases),),
            )
            for i, phases in enumerate(self.subhorizon_phase_ranges())
        ]

    def with_foothold(self, leg: str, nominal_w, candidate_w, normal_w=None, friction=None) -> TransitionProblem:
        """A copy with ``leg`` standing on ``candidate_w`` [m] wherever it stood on ``nominal_w``
        (with terrain normal ``normal_w`` and pyramid coefficient ``friction`` there; default:
        the normal and the coefficient it had)."""
        nominal = _vector3(nominal_w, "nominal").tolist()
        phases = [
            phase.with_contact(leg, candidate_w, normal_w, friction) if phase.stands_on(leg, nominal) else phase
            for phase in self.phases
        ]
        return self._derived(phases=tuple(phases))

    def with_phases(self, phases) -> TransitionProblem:
        """A copy with ``phases`` in place of the problem's: the same feet for the same
        durations, only contact points, normals and frictions may differ (each Phase validated
        them). The problem's other checks hold by construction and are not run again."""
        phases = tuple(phases)
        if len(phases) != len(self.phases) or any(
            not isinstance(new, Phase) or new.legs != old.legs or new.duration_s != old.duration_s
            for new, old in zip(phases, self.phases)
        ):
            raise ProblemError("phases", "must be Phases with the feet and durations of the problem's phases")
        return self._derived(phases=phases)

    def _derived(self, **changes) -> TransitionProblem:
        """A copy with fields changed to values that are valid by construction (validated parts
        of this problem, one sub-horizon's worth): no second validation, which a receding-horizon
        planner would otherwise pay on every solve."""
        derived = object.__new__(TransitionProblem)
        for f in fields(self):
            object.__setattr__(derived, f.name, changes.pop(f.name, getattr(self, f.name)))
        if changes:
            raise TypeError(f"not fields of TransitionProblem: {sorted(changes)}")
        return derived

    @property
    def duration_s(self) -> float:
        return float(sum(p.duration_s for p in self.phases))

    def contact_frictions(self, phase: Phase) -> tuple[float, ...]:
        """The pyramid coefficient of each contact of ``phase`` (``phase.legs`` order)."""
        return tuple(phase.friction_of(leg, self.friction) for leg in phase.legs)

    @cached_property
    def phase_start_times_s(self) -> np.ndarray:
        """Start time of each phase, and the end of the horizon last: (n_phases + 1,), read-only
        (computed once: the solvers read it many times)."""
        starts = np.array([0.0, *accumulate(p.duration_s for p in self.phases)])  # np.cumsum's sums
        starts.setflags(write=False)
        return starts

    @property
    def curve_degree(self) -> int:
        return 2 * len(self.boundary)

    def sample_times_s(self) -> list[np.ndarray]:
        """Per phase, ``samples_per_phase`` times spanning the closed phase interval (read-only)."""
        return list(self._sample_times_s)

    @cached_property
    def _sample_times_s(self) -> tuple[np.ndarray, ...]:
        # np.linspace(starts[:-1], starts[1:], n, axis=1), number for number, in Python floats
        starts, n = self.phase_start_times_s.tolist(), self.samples_per_phase
        rows = []
        for start, end in zip(starts[:-1], starts[1:]):
            step = (end - start) / (n - 1)
            rows.append([start + k * step for k in range(n - 1)] + [end])
        grid = np.array(rows)  # row i: phase i
        grid.setflags(write=False)
        return tuple(grid)

    def replace(self, **changes) -> TransitionProblem:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def translated(self, offset_w) -> TransitionProblem:
        """The same problem with every position moved by ``offset_w`` [m]."""
        offset = np.asarray(offset_w, dtype=float)
        phases = tuple(
            Phase(p.duration_s, {k: v + offset for k, v in p.contacts.items()}, dict(p.normals), dict(p.frictions))
            for p in self.phases
        )
        return replace(
            self,
            phases=phases,
            initial=replace(self.initial, com=self.initial.com + offset),
            final=replace(self.final, com=self.final.com + offset),
            waypoints=tuple(replace(w, com=w.com + offset) for w in self.waypoints),
        )

    def __eq__(self, other) -> bool:
        return isinstance(other, TransitionProblem) and _state_key(self) == _state_key(other)

    __hash__ = None


def _boundary_orders(value) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, (list, tuple)) or not value:
        raise ProblemError("boundary", f"must be a non-empty list drawn from {list(BOUNDARY_ORDERS)}")
    with field_prefix("boundary"):
        for item in value:
            choice(item, f"[{list(value).index(item)}]", BOUNDARY_ORDERS)
    count = len(set(value))
    if count != len(value) or set(value) != set(BOUNDARY_ORDERS[:count]):
        raise ProblemError(
            "boundary",
            f"must fix consecutive derivatives from position up, e.g. {list(BOUNDARY_ORDERS[:2])} "
            f"(degree 4) or {list(BOUNDARY_ORDERS)} (degree 8); got {list(value)}",
        )
    return BOUNDARY_ORDERS[:count]


def numbers_key(problem: TransitionProblem) -> tuple:
    """Every number and mode of ``problem`` as one hashable key (arrays by their bytes), its
    ``name`` left out: two problems with equal keys pose the same QP and NLP. A cheaper sibling
    of ``==`` (~2x), which compares arrays by value (there -0.0 equals 0.0; here it does not,
    which can only make a key miss)."""
    return tuple(_numbers(getattr(problem, name)) for name in _FIELD_NAMES[TransitionProblem] if name != "name")


def _numbers(value):
    kind = type(value)
    if kind is np.ndarray:
        return value.shape, value.tobytes()
    if kind is tuple:
        return tuple(map(_numbers, value))
    names = _FIELD_NAMES.get(kind)
    if names is not None:
        return (kind.__name__, *(_numbers(getattr(value, name)) for name in names))
    if kind is MappingProxyType or isinstance(value, Mapping):
        return tuple((key, _numbers(item)) for key, item in value.items())
    return value


def _state_key(obj):
    """Comparable snapshot of a frozen dataclass holding numpy arrays."""

    def key(v):
        if isinstance(v, np.ndarray):
            return ("array", v.shape, tuple(v.ravel().tolist()))
        if isinstance(v, Mapping):
            return ("map", tuple((k, key(x)) for k, x in v.items()))
        if isinstance(v, tuple):
            return ("tuple", tuple(key(x) for x in v))
        if hasattr(v, "__dataclass_fields__"):
            return _state_key(v)
        return v

    return tuple((f.name, key(getattr(obj, f.name))) for f in fields(obj))


_FIELD_NAMES = {kind: tuple(f.name for f in fields(kind)) for kind in (TransitionProblem, Phase, BoundaryState)}
"""The fields of the problem's dataclasses, in order (for :func:`numbers_key`)."""
