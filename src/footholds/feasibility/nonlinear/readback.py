"""The nonlinear formulation's solution read back: CoM and orientation curves, forces, offsets."""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

from ...validation import frozen_array
from ..model.bezier import Bezier
from ..model.dynamics import GRAVITY_MPS2, angular_momentum_rate, phase_edges
from ..result import ComSegment, Sample, TransitionResult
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
    com_segments, orientation_segments, samples, offsets = [], [], [], []
    cost = 0.0
    sample_times, starts = problem.sample_times_s(), problem.phase_start_times_s
    zero = frozen_array(np.zeros(3))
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
            phase = problem.phases[j]
            cost += float(np.sum(l_dot[rows] ** 2) + np.sum(acc[rows] ** 2))
            edges = phase_edges(phase, problem.friction)
            weights = get(f"f{j}").reshape(n_samples, len(phase.legs), 4)
            forces = frozen_array(weight * np.einsum("slg,lgd->sld", weights, edges))
            for s, t in enumerate(times[rows].tolist(), start=row):
                samples.append(
                    Sample(
                        t,
                        j,
                        l_dot[s],
                        zero,
                        MappingProxyType(dict(zip(phase.legs, forces[s - row]))),
                        (theta[0][s], theta[1][s], theta[2][s]),
                    )
                )
        start = end
    return TransitionResult(
        True,
        Status.OPTIMAL,
        cost,
        com=tuple(com_segments),
        samples=tuple(samples),
        orientation_segments=tuple(orientation_segments),
        waypoint_offsets=tuple(offsets),
        solver_state=solver_state,
        **common,
    )
