"""The foothold-free part of a convex QP (paper Sec. IV-A): the CoM curve's affine wrench at the
constraint nodes, the acceleration cost and the L_dot tracking cost.

They depend only on the timing, the boundary states, mass and inertia and the modes, so every
candidate of a foothold patch shares them (:func:`trajectory_terms` caches them per trajectory).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from ...caches import BoundedCache
from ...validation import frozen_array
from ..model.bezier import Bezier, BoundaryCurve, bernstein_basis
from ..model.dynamics import GRAVITY_MPS2, wrench_at, wrench_curve
from ..model.references import com_curve, l_dot_reference, orientation_reference
from ..problem import TransitionProblem
from ..qp.sparse import entries_of


@lru_cache(maxsize=32)
def _identity(n: int) -> np.ndarray:
    eye = np.eye(n)
    eye.setflags(write=False)
    return eye


@lru_cache(maxsize=32)
def _sample_map(degree: int, samples: int) -> np.ndarray:
    """A phase's node values (the control points of a degree ``degree`` piece) to its
    ``samples`` evenly spaced values, both ends included: the Bernstein basis at i / (samples - 1)."""
    basis = bernstein_basis(degree, np.arange(samples) / (samples - 1))
    basis.setflags(write=False)
    return basis


@dataclass(frozen=True)
class TrajectoryTerms:
    """The part of the QP that does not depend on the footholds.

    It depends only on the timing, the boundary states, mass and inertia and the modes, so all
    candidates of a foothold patch share it (:func:`trajectory_terms` caches it).

    Attributes:
        curve: The CoM curve, positions relative to ``origin_w`` (the initial CoM).
        nodes: Per phase (w0, wx, sample_map): the wrench w = w0 + wx x at the constraint
            nodes (without L_dot) and the map from node values to sample values.
        x_quad, x_lin, constant: sum_k ||c''_k||^2 = x_quad |x|^2 + 2 x_lin.x + constant.
        acceleration: Per phase (A, B) with c''(t_k) = A_k + B_k x at the samples.
        constraints: The problem's: "sampled" (the nodes are the samples) or "continuous".
    """

    curve: BoundaryCurve
    orientation: Bezier
    sample_times_s: tuple[np.ndarray, ...]
    l_dot_ref: tuple[np.ndarray, ...]
    nodes: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...]
    x_quad: float
    x_lin: np.ndarray
    constant: float
    origin_w: np.ndarray
    scale_n: float
    acceleration: tuple[tuple[np.ndarray, np.ndarray], ...]
    constraints: str

    @cached_property
    def tracking(self) -> tuple[tuple[np.ndarray, np.ndarray, float, tuple], ...]:
        """Per phase (hessian, linear, constant, entries) of ||L_dot - L_dot_ref||^2 at the
        samples in the scaled L_dot node variables; ``entries`` is the hessian's structural
        pattern. Computed at the first use: only the tracked and bounded modes have L_dot
        variables (a problem with L_dot = 0 never pays for it)."""
        scale, out = self.scale_n, []
        for (_, _, sample_map), ref in zip(self.nodes, self.l_dot_ref):
            if self.constraints == "sampled":  # the nodes are the samples: m = I
                hessian, linear = 2.0 * scale**2 * np.eye(ref.size), -2.0 * scale * ref.reshape(-1)
                entries = _diagonal_entries(ref.size)
            else:
                m = np.kron(sample_map, np.eye(3))  # L_dot at the samples = scale * m @ l
                hessian, linear = 2.0 * scale**2 * (m.T @ m), -2.0 * scale * (m.T @ ref.reshape(-1))
                entries = entries_of(np.kron(sample_map.T @ sample_map, np.eye(3)) != 0.0)  # structural: the basis
            hessian.setflags(write=False)  # shared by every problem with the same trajectory
            linear.setflags(write=False)
            out.append((hessian, linear, float(np.sum(ref**2)), entries))
        return tuple(out)


TRAJECTORY_TERMS = BoundedCache(64, "convex.trajectory_terms")
"""Each trajectory's :class:`TrajectoryTerms`, by :func:`trajectory_key`."""


def trajectory_terms(problem: TransitionProblem) -> TrajectoryTerms:
    """The foothold-independent terms of ``problem``, computed once per distinct trajectory."""
    return TRAJECTORY_TERMS.get_or_make(trajectory_key(problem), lambda: compute_trajectory_terms(problem))


def trajectory_key(problem: TransitionProblem) -> bytes:
    """What the terms depend on: timing, boundary states, mass, inertia, samples and modes."""
    numbers = [problem.mass_kg, *(p.duration_s for p in problem.phases)]
    arrays = [problem.inertia_body] + [
        getattr(s, f)
        for s in (problem.initial, problem.final)
        for f in ("com", "com_vel", "com_acc", "com_jerk", "orientation", "orientation_rate")
    ]
    text = f"{problem.boundary}|{problem.samples_per_phase}|{problem.constraints}".encode()
    return text + np.array(numbers).tobytes() + b"".join(a.tobytes() for a in arrays)


def compute_trajectory_terms(problem: TransitionProblem) -> TrajectoryTerms:
    """The terms of ``problem`` computed now (:func:`trajectory_terms` caches them)."""
    scale = problem.mass_kg * GRAVITY_MPS2
    origin = frozen_array(problem.initial.com)
    curve = com_curve(problem, origin)
    orientation = orientation_reference(problem)
    times = problem.sample_times_s()
    starts = problem.phase_start_times_s
    all_times = np.concatenate(times)
    bounds = np.cumsum([0] + [len(t) for t in times]).tolist()

    def per_phase(values):  # rows of the samples of each phase
        return [values[a:b] for a, b in zip(bounds[:-1], bounds[1:])]

    refs = per_phase(l_dot_reference(problem, orientation, all_times))
    nodes = []
    if problem.constraints == "continuous":  # the nodes: each phase's piece of the wrench curve
        w0_curve, wx_curve = wrench_curve(curve, problem.mass_kg)
        for j in range(len(problem.phases)):
            t0, t1 = starts[j], starts[j + 1]
            w0 = w0_curve.restrict(t0, t1).control_points
            wx = wx_curve.restrict(t0, t1).control_points
            nodes.append((w0, wx, _sample_map(w0.shape[0] - 1, len(times[j]))))
    else:  # the nodes are the samples
        w0, wx = wrench_at(curve, problem.mass_kg, all_times)
        nodes = [(a, b, _identity(len(t))) for a, b, t in zip(per_phase(w0), per_phase(wx), times)]
    acc_a, acc_b = curve.affine(all_times, order=2)
    acceleration = tuple(zip(per_phase(acc_a), per_phase(acc_b)))
    shared = [*times, *refs, *(a for node in nodes for a in node)]
    for array in shared + [a for pair in acceleration for a in pair]:
        array.setflags(write=False)  # shared by every problem with the same trajectory
    return TrajectoryTerms(
        curve,
        orientation,
        tuple(times),
        tuple(refs),
        tuple(nodes),
        float(acc_b @ acc_b),
        acc_b @ acc_a,
        float(np.sum(acc_a**2)),
        origin,
        scale,
        acceleration,
        problem.constraints,
    )


@lru_cache(maxsize=32)
def _diagonal_entries(n: int) -> tuple[np.ndarray, np.ndarray]:
    return entries_of(np.eye(n, dtype=bool))
