"""Results of a feasibility check: the verdict, its diagnostics, the trajectory, the forces."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from functools import partial
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from ..validation import frozen_array, read_only, replaced
from .model.bezier import Bezier
from .problem import TransitionProblem
from .status import Status, status_of
from .verify import verify

FEASIBLE_STATUS = Status.OPTIMAL
"""The one status that is a feasible verdict."""


class ComSegment(NamedTuple):
    """One Bezier piece of the CoM trajectory; times from the start of the first phase [s]."""

    t_start_s: float
    t_end_s: float
    control_points: np.ndarray

    def curve(self) -> Bezier:
        return Bezier(self.control_points, self.t_end_s - self.t_start_s)


class Sample(NamedTuple):
    """Solution values at one sample time of one phase (world frame).

    Attributes:
        t_s: Time [s]. phase: Index of the phase the sample belongs to (a time on a phase
            boundary appears once per phase). l_dot, l_dot_ref: [N m].
        forces: Contact force of each foot in contact [N].
        orientation: (theta, theta_dot, theta_ddot) of the base, ZYX Euler angles [rad,
            rad/s, rad/s^2], when the formulation optimizes it (nonlinear); else None.
    """

    t_s: float
    phase: int
    l_dot: np.ndarray
    l_dot_ref: np.ndarray
    forces: Mapping[str, np.ndarray]
    orientation: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


class DeferredSamples:
    """Samples made at their first read (:attr:`TransitionResult.samples`) by ``make()``. A
    result reads its samples back from its solution only when they are asked for: a planner
    that needs the verdict and the cost does not pay for ~30 sample objects.

    ``pack()``, where given, returns them packed for pickling (:meth:`packed`) without making
    them."""

    __slots__ = ("_made", "_make", "_pack")

    def __init__(self, make: Callable[[], tuple[Sample, ...]], pack: Callable[[], dict] | None = None) -> None:
        self._make, self._pack, self._made = make, pack, None

    @classmethod
    def packed_by(cls, pack: Callable[[], dict]) -> DeferredSamples:
        """Samples that ``pack()`` gives packed (:func:`packed_samples`' form), made from it at
        their first read."""
        return cls(lambda: _unpacked_samples(pack()), pack)

    def samples(self) -> tuple[Sample, ...]:
        """The samples, made at the first call (copies of a result share them)."""
        if self._made is None:
            self._made, self._make, self._pack = tuple(self._make()), None, None
        return self._made

    def packed(self) -> dict:
        """The samples as a few arrays (:meth:`TransitionResult.__reduce__`'s form), by
        ``pack()`` while they are not made."""
        return self._pack() if self._pack is not None else packed_samples(self.samples())


class _SamplesField:
    """The descriptor of :attr:`TransitionResult.samples`: it holds a tuple of samples, or a
    :class:`DeferredSamples` that becomes that tuple at the first read."""

    def __set_name__(self, owner, name: str) -> None:
        self._name = name

    def __get__(self, instance, owner=None):
        if instance is None:
            return ()  # the field's default
        value = instance.__dict__[self._name]
        if isinstance(value, DeferredSamples):
            value = instance.__dict__[self._name] = value.samples()
        return value

    def __set__(self, instance, value) -> None:
        instance.__dict__[self._name] = value


@dataclass(frozen=True)
class TransitionResult:
    """The answer to one transition-feasibility problem.

    ``feasible`` is True only when the solver reported an optimal solution; every other
    status (infeasible, max_iterations, time_limit, inaccurate, numerical_error, ...) is an
    infeasible verdict. ``verify()`` re-checks a feasible result independently.

    ``samples`` may be given as :class:`DeferredSamples`: they are made at their first read
    (both formulations' are), and are a tuple of :class:`Sample` from then on.
    """

    feasible: bool
    status: Status | str
    cost: float | None
    formulation: str
    angular: str
    constraints: str
    solver: str
    build_time_s: float
    solve_time_s: float
    com: tuple[ComSegment, ...] = ()
    samples: tuple[Sample, ...] = _SamplesField()  # type: ignore[assignment]  # default ()
    iterations: int | None = None
    name: str | None = None
    problem: TransitionProblem | None = field(default=None, compare=False, repr=False)
    failed_subhorizon: int | None = None
    orientation_segments: tuple[ComSegment, ...] = ()
    waypoint_offsets: tuple[tuple[np.ndarray, np.ndarray], ...] = ()
    solver_state: object = field(default=None, compare=False, repr=False)  # for warm starts

    def __reduce__(self):
        """Pickled with its samples packed into a few arrays (a result's bulk: pickled one by
        one, their small arrays cost most of the time); loads as an equal result, whose samples
        are unpacked at their first read (:class:`DeferredSamples`)."""
        values = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "samples"}
        values["samples"] = _packed_of(self)
        return _result_from_pickle, (values,)

    def replace(self, **changes) -> TransitionResult:
        """A copy with some fields changed, as ``dataclasses.replace`` makes it, without reading
        the samples (deferred ones stay deferred).

        Raises:
            TypeError: A change names no field.
        """
        return replaced(self, changes)

    def com_position(self, times_s, order: int = 0, segment: int | None = None) -> np.ndarray:
        """CoM position (or its order-th derivative) at times [s], from the segments.

        ``segment`` picks the piece to evaluate (e.g. on a junction); by default the first
        piece whose interval holds the time.
        """
        times = np.atleast_1d(np.asarray(times_s, dtype=float))
        if segment is None:
            ends = np.array([s.t_end_s for s in self.com]) + 1e-12
            pieces = np.minimum(np.searchsorted(ends, times), len(self.com) - 1)
        else:
            pieces = np.full(len(times), segment)
        out = np.empty((len(times), 3))
        for piece in np.unique(pieces):
            seg, here = self.com[piece], pieces == piece
            out[here] = seg.curve().evaluate(np.clip(times[here] - seg.t_start_s, 0.0, None), order)
        return out

    def verify(self, problem: TransitionProblem | None = None, **options):
        """Independent re-check of this result; see :func:`footholds.feasibility.verify.verify`."""
        return verify(self, problem or self.problem, **options)

    def to_dict(self) -> dict:
        out = {
            "feasible": self.feasible,
            "status": self.status,
            "cost": self.cost,
            "formulation": self.formulation,
            "angular": self.angular,
            "constraints": self.constraints,
            "solver": self.solver,
            "build_time_s": self.build_time_s,
            "solve_time_s": self.solve_time_s,
            "iterations": self.iterations,
        }
        if self.name is not None:
            out["name"] = self.name
        if self.failed_subhorizon is not None:
            out["failed_subhorizon"] = self.failed_subhorizon
        if self.feasible:
            out["com"] = {"segments": [_segment_to_dict(s) for s in self.com]}
            if self.orientation_segments:
                out["orientation"] = {"segments": [_segment_to_dict(s) for s in self.orientation_segments]}
            if self.waypoint_offsets:
                out["waypoint_offsets"] = [{"com": c.tolist(), "com_acc": a.tolist()} for c, a in self.waypoint_offsets]
            out["samples"] = [_sample_to_dict(s) for s in self.samples]
        return out

    @classmethod
    def from_dict(cls, data: Mapping, problem: TransitionProblem | None = None) -> TransitionResult:
        """Inverse of :meth:`to_dict` (extra keys such as "verification" are ignored)."""

        def segments(key):
            return tuple(
                ComSegment(float(s["t_start"]), float(s["t_end"]), frozen_array(s["control_points"]))
                for s in data.get(key, {}).get("segments", [])
            )

        samples = tuple(_sample_from_dict(s) for s in data.get("samples", []))
        offsets = tuple((frozen_array(w["com"]), frozen_array(w["com_acc"])) for w in data.get("waypoint_offsets", []))
        return cls(
            feasible=bool(data["feasible"]),
            status=status_of(str(data["status"])),
            cost=data.get("cost"),
            formulation=data["formulation"],
            angular=data["angular"],
            constraints=data["constraints"],
            solver=data["solver"],
            build_time_s=float(data["build_time_s"]),
            solve_time_s=float(data["solve_time_s"]),
            com=segments("com"),
            samples=samples,
            iterations=data.get("iterations"),
            name=data.get("name"),
            problem=problem,
            failed_subhorizon=data.get("failed_subhorizon"),
            orientation_segments=segments("orientation"),
            waypoint_offsets=offsets,
        )


def _segment_to_dict(segment: ComSegment) -> dict:
    return {"t_start": segment.t_start_s, "t_end": segment.t_end_s, "control_points": segment.control_points.tolist()}


def _sample_to_dict(s: Sample) -> dict:
    out = {
        "t": s.t_s,
        "phase": s.phase,
        "L_dot": s.l_dot.tolist(),
        "L_dot_ref": s.l_dot_ref.tolist(),
        "forces": {leg: f.tolist() for leg, f in s.forces.items()},
    }
    if s.orientation is not None:
        theta, rate, acc = s.orientation
        out["orientation"] = {"theta": theta.tolist(), "theta_dot": rate.tolist(), "theta_ddot": acc.tolist()}
    return out


def _sample_from_dict(s: Mapping) -> Sample:
    orientation = None
    if "orientation" in s:
        o = s["orientation"]
        orientation = (frozen_array(o["theta"]), frozen_array(o["theta_dot"]), frozen_array(o["theta_ddot"]))
    return Sample(
        float(s["t"]),
        int(s["phase"]),
        frozen_array(s["L_dot"]),
        frozen_array(s["L_dot_ref"]),
        MappingProxyType({leg: frozen_array(f) for leg, f in s["forces"].items()}),
        orientation,
    )


def packed_samples(samples: tuple[Sample, ...]) -> dict:
    """``samples`` as a few arrays (:meth:`TransitionResult.__reduce__`'s form): ``t_s`` (N,),
    ``phase`` (N,), ``l_dot`` and ``l_dot_ref`` (N, 3), ``legs`` (each sample's feet), ``forces``
    (their forces in order, (sum of feet, 3)), ``orientation`` ((N, 3, 3) or None); or
    ``{"samples": samples}`` where only some are oriented."""
    oriented = [s.orientation is not None for s in samples]
    if any(oriented) and not all(oriented):  # not met in practice: kept as they are
        return {"samples": samples}
    forces = [f for s in samples for f in s.forces.values()]
    return {
        "t_s": np.array([s.t_s for s in samples], dtype=float),
        "phase": np.array([s.phase for s in samples], dtype=int),
        "l_dot": np.array([s.l_dot for s in samples], dtype=float).reshape(-1, 3),
        "l_dot_ref": np.array([s.l_dot_ref for s in samples], dtype=float).reshape(-1, 3),
        "legs": [tuple(s.forces) for s in samples],
        "forces": np.array(forces, dtype=float).reshape(-1, 3),
        "orientation": np.array([s.orientation for s in samples], dtype=float) if samples and all(oriented) else None,
    }


def _packed_of(result: TransitionResult) -> dict:
    """``result``'s samples packed (:func:`packed_samples`), deferred ones without being made
    where they can be."""
    stored = result.__dict__["samples"]
    return stored.packed() if isinstance(stored, DeferredSamples) else packed_samples(stored)


def _joined_packs(parts: list[TransitionResult]) -> dict:
    """The packed samples (:func:`packed_samples`) of ``parts`` in order, each packed without
    being made where it can be."""
    packs = [_packed_of(part) for part in parts]
    oriented = {pack.get("orientation") is not None for pack in packs}
    if any("samples" in pack for pack in packs) or len(oriented) > 1:
        return packed_samples(tuple(sample for part in parts for sample in part.samples))
    out = {
        key: np.concatenate([pack[key] for pack in packs]) for key in ("t_s", "phase", "l_dot", "l_dot_ref", "forces")
    }
    out["legs"] = [legs for pack in packs for legs in pack["legs"]]
    out["orientation"] = np.concatenate([pack["orientation"] for pack in packs]) if oriented == {True} else None
    return out


def _unpacked_samples(packed: dict) -> tuple[Sample, ...]:
    """The samples of :func:`packed_samples`, their arrays read-only views of the packed ones."""
    if "samples" in packed:
        return packed["samples"]
    arrays = {
        key: read_only(packed[key])
        for key in ("l_dot", "l_dot_ref", "forces", "orientation")
        if packed[key] is not None
    }
    samples, start = [], 0
    for i, legs in enumerate(packed["legs"]):
        forces = arrays["forces"][start : start + len(legs)]
        start += len(legs)
        orientation = tuple(arrays["orientation"][i]) if "orientation" in arrays else None
        samples.append(
            Sample(
                float(packed["t_s"][i]),
                int(packed["phase"][i]),
                arrays["l_dot"][i],
                arrays["l_dot_ref"][i],
                MappingProxyType(dict(zip(legs, forces))),
                orientation,
            )
        )
    return tuple(samples)


def _result_from_pickle(values: dict) -> TransitionResult:
    return TransitionResult(**{**values, "samples": DeferredSamples(partial(_unpacked_samples, values["samples"]))})


def chain_results(problem: TransitionProblem, parts: list[TransitionResult]) -> TransitionResult:
    """One result for a horizon from the results of its sub-horizons (in order), whose times
    and phase indices are already the horizon's (:func:`subhorizon_offsets`); the verdict is
    feasible only if every sub-horizon is.
    """
    first = parts[0]
    common = dict(
        formulation=first.formulation,
        angular=first.angular,
        constraints=first.constraints,
        solver=first.solver,
        build_time_s=sum(p.build_time_s for p in parts),
        solve_time_s=sum(p.solve_time_s for p in parts),
        iterations=sum(p.iterations or 0 for p in parts),
        name=problem.name,
        problem=problem,
    )
    failed = next((i for i, p in enumerate(parts) if not p.feasible), None)
    if failed is not None or len(parts) < problem.n_subhorizons:
        status = parts[failed].status if failed is not None else Status.NOT_EVALUATED
        return TransitionResult(False, status, None, failed_subhorizon=failed, **common)
    segments = tuple(segment for part in parts for segment in part.com)
    samples = DeferredSamples.packed_by(partial(_joined_packs, parts))
    cost = float(sum(p.cost for p in parts))
    return TransitionResult(True, Status.OPTIMAL, cost, com=segments, samples=samples, **common)


def subhorizon_offsets(problem: TransitionProblem) -> list[tuple[float, int]]:
    """(start time [s], first phase index) of each sub-horizon within ``problem``."""
    starts = problem.phase_start_times_s
    return [(float(starts[phases.start]), phases.start) for phases in problem.subhorizon_phase_ranges()]
