"""The nonlinear formulation's solution read back: CoM and orientation curves, forces, offsets."""

from __future__ import annotations

from functools import partial

import numpy as np

from ...validation import frozen_array
from ..model.bezier import Bezier
from ..model.dynamics import GRAVITY_MPS2, angular_momentum_rate, phase_edges
from ..result import ComSegment, DeferredSamples, TransitionResult
from ..status import Status
from .nlp import fixed_boundary_maps


def decode_result(problem, structure, z, origin, common, solver_state, degree_o: int) -> TransitionResult:
    """Physical trajectories, forces and offsets from the NLP solution."""
    xs = structure.layout["x"]
    k, n_samples = len(problem.boundary), problem.samples_per_phase
    degree = 2 * k
    weight = problem.mass_kg * GRAVITY_MPS2
    get = lambda name: z[xs.slices[name][0]].reshape(xs.slices[name][1])
    rho, dc, dacc, theta_free = get("rho"), get("dc"), get("dacc"), get("theta_free")
    states = problem.boundary_states()
    shift = np.zeros((k, 3))
    shift[0] = origin
    start = states[0].com_derivatives(k) - shift
    com_segments, orientation_segments, pending, offsets = [], [], [], []
    cost = 0.0
    sample_times, starts = problem.sample_times_s(), problem.phase_start_times_s
    for i, phases in enumerate(problem.subhorizon_phase_ranges()):
        t0 = float(starts[phases.start])
        duration = float(sum(problem.phases[j].duration_s for j in phases))
        end = states[i + 1].com_derivatives(k) - shift
        end[0] += dc[i]
        if k > 2:
            end[2] += dacc[i]
        offsets.append((frozen_array(dc[i]), frozen_array(dacc[i] if k > 2 else np.zeros(3))))
        m_start, m_end = fixed_boundary_maps(k, degree, duration)
        points = m_start @ start + m_end @ end
        points[k] = rho[i]
        com = Bezier(points + origin, duration)
        o_start = np.array([states[i].orientation, states[i].orientation_rate, np.zeros(3)])
        o_end = np.array([states[i + 1].orientation, states[i + 1].orientation_rate, np.zeros(3)])
        mo_start, mo_end = fixed_boundary_maps(3, degree_o, duration)
        o_points = mo_start @ o_start + mo_end @ o_end
        o_points[3 : 3 + theta_free.shape[1] // 3] = theta_free[i].reshape(-1, 3)
        orientation = Bezier(o_points, duration)
        com_segments.append(ComSegment(t0, t0 + duration, com.control_points))
        orientation_segments.append(ComSegment(t0, t0 + duration, orientation.control_points))
        # The sub-horizon's samples at once (its phases' rows in order), then phase by phase.
        times = np.concatenate([sample_times[j] for j in phases])
        theta = [frozen_array(orientation.evaluate(times - t0, r)) for r in range(3)]
        l_dot = frozen_array(angular_momentum_rate(*theta, problem.inertia_body))
        acc = com.evaluate(times - t0, 2)
        for row, j in zip(range(0, len(times), n_samples), phases):
            rows = slice(row, row + n_samples)
            cost += float(np.sum(l_dot[rows] ** 2) + np.sum(acc[rows] ** 2))
            weights = get(f"f{j}").reshape(n_samples, len(problem.phases[j].legs), 4).copy()
            pending.append((j, times[rows], l_dot[rows], tuple(t[rows] for t in theta), weights))
        start = end
    read = (problem, tuple(pending), weight)  # the samples are made at their first read
    return TransitionResult(
        True,
        Status.OPTIMAL,
        cost,
        com=tuple(com_segments),
        samples=DeferredSamples.packed_by(partial(_packed, *read)),
        orientation_segments=tuple(orientation_segments),
        waypoint_offsets=tuple(offsets),
        solver_state=solver_state,
        **common,
    )


def _forces(problem, j: int, weights: np.ndarray, weight_n: float) -> np.ndarray:
    """(samples, feet, 3) phase ``j``'s forces [N] of its edge ``weights`` (in m |g|)."""
    return frozen_array(weight_n * np.einsum("slg,lgd->sld", weights, phase_edges(problem.phases[j], problem.friction)))


def _packed(problem, pending: tuple, weight_n: float) -> dict:
    """The samples of each phase's (index, times, L_dot, orientation rows, edge weights), packed
    (:func:`~..result.packed_samples`' form)."""
    return {
        "t_s": np.concatenate([times for _, times, *_ in pending]),
        "phase": np.concatenate([np.full(len(times), j) for j, times, *_ in pending]),
        "l_dot": np.concatenate([l_dot for _, _, l_dot, _, _ in pending]),
        "l_dot_ref": np.zeros((sum(len(times) for _, times, *_ in pending), 3)),
        "legs": [problem.phases[j].legs for j, times, *_ in pending for _ in range(len(times))],
        "forces": np.concatenate([_forces(problem, j, w, weight_n).reshape(-1, 3) for j, _, _, _, w in pending]),
        "orientation": np.concatenate([np.stack(theta, axis=1) for _, _, _, theta, _ in pending]),
    }
