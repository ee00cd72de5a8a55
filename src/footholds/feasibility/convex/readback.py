"""A convex QP's solution read back into physical quantities: the CoM curve, forces and L_dot."""

from __future__ import annotations

from functools import partial

import numpy as np

from ...validation import read_only
from ..result import ComSegment, DeferredSamples, TransitionResult
from ..status import Status


def result_from_convex(build, solution, t_offset_s: float = 0.0, phase_offset: int = 0) -> TransitionResult:
    """Read a QP solution back into physical quantities (forces and L_dot in N, N m).

    Times and phase indices are the build's own, shifted by ``t_offset_s`` and
    ``phase_offset`` (a sub-horizon's start within its horizon, see :func:`chain_results`).
    """
    problem = build.problem
    common = dict(
        formulation="convex",
        angular=problem.angular,
        constraints=problem.constraints,
        solver=solution.solver,
        build_time_s=build.build_time_s,
        solve_time_s=solution.solve_time_s,
        iterations=solution.iterations,
        name=problem.name,
        problem=problem,
    )
    if not solution.found:
        return TransitionResult(False, solution.status, None, **common)
    z = solution.z.copy()  # read when the samples are (DeferredSamples)
    z.setflags(write=False)
    points = build.curve.fixed_points + build.origin_w  # the curve is relative to build.origin_w
    points[build.curve.free_index] = z[:3] + build.origin_w
    l_dots, cost = [], 0.0
    for block, ref, (acc_a, acc_b) in zip(build.blocks, build.l_dot_ref, build.acceleration):
        l_dot = block.l_dot_at_samples(z, build.scale_n)
        acc = (acc_a + acc_b[:, None] * z[:3]).ravel()
        error = (l_dot - ref).ravel()
        cost += float(error @ error + acc @ acc)
        l_dots.append(l_dot)
    phases = tuple(zip(build.blocks, build.sample_times_s, build.l_dot_ref, l_dots))
    samples = DeferredSamples.packed_by(partial(_packed, phases, z, build.scale_n, t_offset_s, phase_offset))
    segment = ComSegment(t_offset_s, t_offset_s + problem.duration_s, read_only(points))
    return TransitionResult(True, Status.OPTIMAL, cost, com=(segment,), samples=samples, **common)


def _packed(phases, z: np.ndarray, scale_n: float, t_offset_s: float, phase_offset: int) -> dict:
    """The samples of each phase's (block, sample times, L_dot_ref, L_dot) from the solution z,
    packed (:func:`~..result.packed_samples`' form)."""
    return {
        "t_s": np.concatenate([times + t_offset_s for _, times, _, _ in phases]),
        "phase": np.concatenate([np.full(len(times), j + phase_offset) for j, (_, times, _, _) in enumerate(phases)]),
        "l_dot": np.concatenate([l_dot for *_, l_dot in phases]),
        "l_dot_ref": np.concatenate([ref for _, _, ref, _ in phases]),
        "legs": [block.legs for block, times, _, _ in phases for _ in range(len(times))],
        "forces": np.concatenate([block.forces_at_samples(z, scale_n).reshape(-1, 3) for block, *_ in phases]),
        "orientation": None,
    }
