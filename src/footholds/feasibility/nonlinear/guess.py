"""Where IPOPT starts the nonlinear formulation: the convex solution of the same problem, or a
hover guess (paper Sec. IV-B: the NLP is warm-started from the convex one)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..convex.options import ConvexOptions
from ..convex.solve import solve_subhorizons
from ..model.dynamics import GRAVITY_MPS2, contact_frame
from ..model.references import orientation_reference
from ..problem import TransitionProblem
from ..qp.backends import PIQP_DEFAULT_REGULARIZATION
from .nlp import Structure

CONVEX_START = ConvexOptions(piqp_regularization=PIQP_DEFAULT_REGULARIZATION)
"""The convex solve that starts IPOPT: PIQP's own regularization (1e-10) on every sub-horizon,
also a trot's, which the convex formulation floors by default (from the floored optimum a trot's
NLP reached a worse local optimum in one of three cycles;
:class:`~footholds.feasibility.convex.options.ConvexOptions`)."""


def initial_guess(
    problem: TransitionProblem, structure: Structure, origin: np.ndarray, degree_o: int, start: str
) -> tuple[np.ndarray, str]:
    """(x0, the start it is) from the convex formulation (L_dot tracked, way-points fixed) of
    the same problem (``start="convex"``), or a hover guess (``"hover"``, also the fallback
    when the convex problem is infeasible): the weight shared evenly by the feet, the CoM's free
    point midway between the ends. The orientation starts on the designed quintic either way."""
    xs = structure.layout["x"]
    x0 = np.zeros(xs.size)
    tracked = replace(problem, angular="tracked", constraints="sampled")
    parts = solve_subhorizons(tracked, options=CONVEX_START) if start == "convex" else []
    convex = len(parts) == problem.n_subhorizons and all(solution.found for _, solution in parts)
    weight = problem.mass_kg * GRAVITY_MPS2
    rho = x0[xs.slices["rho"][0]].reshape(-1, 3)  # views into x0
    theta_free = x0[xs.slices["theta_free"][0]].reshape(problem.n_subhorizons, -1)
    states = problem.boundary_states()
    for i, (sub, phases) in enumerate(zip(problem.subproblems(), problem.subhorizon_phase_ranges())):
        theta_free[i] = orientation_reference(sub).elevate(degree_o).control_points[3 : degree_o - 2].ravel()
        if not convex:  # the weight shared evenly, straight up the normals; a straight-line CoM
            rho[i] = 0.5 * (states[i].com + states[i + 1].com) - origin
            for j in phases:
                x0[xs.slices[f"f{j}"][0]] = 0.25 / len(problem.phases[j].legs)
            continue
        build, solution = parts[i]
        rho[i] = solution.z[:3] + build.origin_w - origin  # the QP's x is the free point about its origin
        for j, block in zip(phases, build.blocks):
            forces = block.forces_at_samples(solution.z, build.scale_n) / weight  # (sample, leg, 3)
            frames = np.array([contact_frame(problem.phases[j].normals[leg]) for leg in block.legs])
            mu = problem.contact_frictions(problem.phases[j])
            x0[xs.slices[f"f{j}"][0]] = _edge_weights(forces, frames, mu).ravel()  # (sample, leg, edge)
    return x0, "convex" if convex else "hover"


def _edge_weights(forces, frames, frictions) -> np.ndarray:
    """lambda >= 0 (as far as possible) with sum_g lambda_g v_g = force, v_g the pyramid edges;
    ``forces`` (..., n_legs, 3), each leg's contact frame (n_legs, 3, 3) (rows t1, t2, n) and
    pyramid coefficient (n_legs,) -> (..., n_legs, 4).

    The edges n + mu (+-t1 +-t2) leave one direction free, (1, -1, -1, 1); it is used to
    push the smallest weight up. Forces outside the pyramid give clipped (approximate) weights.
    """
    local = np.einsum("...ld,lkd->...lk", forces, frames)  # (f.t1, f.t2, f.n) per leg
    mu = np.asarray(frictions, dtype=float)
    a, b, c = local[..., 0] / mu, local[..., 1] / mu, local[..., 2]
    base = 0.25 * np.stack([c + a + b, c + a - b, c - a + b, c - a - b], axis=-1)
    shift = 0.5 * (np.minimum(base[..., 1], base[..., 2]) - np.minimum(base[..., 0], base[..., 3]))
    return np.maximum(base + shift[..., None] * np.array([1.0, -1.0, -1.0, 1.0]), 1e-9)
