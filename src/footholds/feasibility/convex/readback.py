"""A convex QP's solution read back into physical quantities: the CoM curve, forces and L_dot."""

from __future__ import annotations

from types import MappingProxyType

from ...validation import read_only
from ..result import ComSegment, Sample, TransitionResult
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
    z = solution.z
    points = build.curve.fixed_points + build.origin_w  # the curve is relative to build.origin_w
    points[build.curve.free_index] = z[:3] + build.origin_w
    samples, cost = [], 0.0
    phases = zip(build.blocks, build.sample_times_s, build.l_dot_ref, build.acceleration)
    for j, (block, times, ref, (acc_a, acc_b)) in enumerate(phases):
        forces = read_only(block.forces_at_samples(z, build.scale_n))  # rows below are read-only views
        l_dot = read_only(block.l_dot_at_samples(z, build.scale_n))
        acc = (acc_a + acc_b[:, None] * z[:3]).ravel()
        error = (l_dot - ref).ravel()
        cost += float(error @ error + acc @ acc)
        legs = block.legs
        samples += [
            Sample(t, j + phase_offset, l, r, MappingProxyType(dict(zip(legs, f))))
            for t, l, r, f in zip((times + t_offset_s).tolist(), l_dot, ref, forces)
        ]
    segment = ComSegment(t_offset_s, t_offset_s + problem.duration_s, read_only(points))
    return TransitionResult(True, Status.OPTIMAL, cost, com=(segment,), samples=tuple(samples), **common)
