"""Results of a feasibility check: the verdict, its diagnostics, the trajectory, the forces."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

from .bezier import Bezier
from .problem import TransitionProblem

FEASIBLE_STATUS = "optimal"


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
    """

    t_s: float
    phase: int
    l_dot: np.ndarray
    l_dot_ref: np.ndarray
    forces: Mapping[str, np.ndarray]


@dataclass(frozen=True)
class TransitionResult:
    """The answer to one transition-feasibility problem.

    ``feasible`` is True only when the solver reported an optimal solution; every other
    status (infeasible, max_iterations, time_limit, inaccurate, numerical_error, ...) is an
    infeasible verdict. ``verify()`` re-checks a feasible result independently.
    """

    feasible: bool
    status: str
    cost: float | None
    formulation: str
    angular: str
    constraints: str
    solver: str
    build_time_s: float
    solve_time_s: float
    com: tuple[ComSegment, ...] = ()
    samples: tuple[Sample, ...] = ()
    iterations: int | None = None
    name: str | None = None
    problem: TransitionProblem | None = field(default=None, compare=False, repr=False)

    def com_position(self, times_s, order: int = 0) -> np.ndarray:
        """CoM position (or its order-th derivative) at times [s], from the segments."""
        times = np.atleast_1d(np.asarray(times_s, dtype=float))
        out = np.empty((len(times), 3))
        for i, t in enumerate(times):
            seg = next((s for s in self.com if t <= s.t_end_s + 1e-12), self.com[-1])
            out[i] = seg.curve().evaluate(np.clip(t - seg.t_start_s, 0.0, None), order)[0]
        return out

    def verify(self, problem: TransitionProblem | None = None, **options):
        """Independent re-check of this result; see :func:`footholds.feasibility.verify.verify`."""
        from .verify import verify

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
        if self.feasible:
            out["com"] = {
                "segments": [
                    {"t_start": s.t_start_s, "t_end": s.t_end_s, "control_points": s.control_points.tolist()}
                    for s in self.com
                ]
            }
            out["samples"] = [
                {
                    "t": s.t_s,
                    "phase": s.phase,
                    "L_dot": s.l_dot.tolist(),
                    "L_dot_ref": s.l_dot_ref.tolist(),
                    "forces": {leg: f.tolist() for leg, f in s.forces.items()},
                }
                for s in self.samples
            ]
        return out

    @classmethod
    def from_dict(cls, data: Mapping, problem: TransitionProblem | None = None) -> TransitionResult:
        """Inverse of :meth:`to_dict` (extra keys such as "verification" are ignored)."""
        segments = tuple(
            ComSegment(float(s["t_start"]), float(s["t_end"]), _frozen(s["control_points"]))
            for s in data.get("com", {}).get("segments", [])
        )
        samples = tuple(
            Sample(
                float(s["t"]), int(s["phase"]), _frozen(s["L_dot"]), _frozen(s["L_dot_ref"]),
                MappingProxyType({leg: _frozen(f) for leg, f in s["forces"].items()}),
            )
            for s in data.get("samples", [])
        )
        return cls(
            feasible=bool(data["feasible"]), status=str(data["status"]), cost=data.get("cost"),
            formulation=data["formulation"], angular=data["angular"], constraints=data["constraints"],
            solver=data["solver"], build_time_s=float(data["build_time_s"]),
            solve_time_s=float(data["solve_time_s"]), com=segments, samples=samples,
            iterations=data.get("iterations"), name=data.get("name"), problem=problem,
        )


def _frozen(values) -> np.ndarray:
    out = np.array(values, dtype=float)
    out.setflags(write=False)
    return out


def result_from_convex(build, solution) -> TransitionResult:
    """Read a QP solution back into physical quantities (forces and L_dot in N, N m)."""
    problem = build.problem
    common = dict(
        formulation="convex", angular=problem.angular, constraints=problem.constraints,
        solver=solution.solver, build_time_s=build.build_time_s, solve_time_s=solution.solve_time_s,
        iterations=solution.iterations, name=problem.name, problem=problem,
    )
    if not solution.found:
        return TransitionResult(False, solution.status, None, **common)
    z = solution.z
    local = build.curve.curve(z[:3])  # relative to build.origin_w; accelerations are the same
    curve = Bezier(local.control_points + build.origin_w, local.duration_s)
    samples, cost = [], 0.0
    phases = zip(build.blocks, build.sample_times_s, build.l_dot_ref, build.acceleration)
    for j, (block, times, ref, (acc_a, acc_b)) in enumerate(phases):
        forces = _frozen(block.forces_at_samples(z, build.scale_n))  # rows below are read-only views
        l_dot = _frozen(block.l_dot_at_samples(z, build.scale_n))
        acc = acc_a + acc_b[:, None] * z[:3]
        cost += float(np.sum((l_dot - ref) ** 2) + np.sum(acc**2))
        for k, t in enumerate(times):
            per_leg = MappingProxyType(dict(zip(block.legs, forces[k])))
            samples.append(Sample(float(t), j, l_dot[k], ref[k], per_leg))
    segment = ComSegment(0.0, problem.duration_s, _frozen(curve.control_points))
    return TransitionResult(True, FEASIBLE_STATUS, cost, com=(segment,), samples=tuple(samples), **common)
