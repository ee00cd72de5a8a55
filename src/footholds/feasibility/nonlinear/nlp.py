"""The NLP of the nonlinear formulation, built once per structure (see :mod:`.solve`).

The structure is what fixes the expression graph: which feet stand in which phase, the phase
durations, the samples, the boundary orders and the angular mode. Every other number (states,
footholds, normals, friction, force limit, mass, inertia, bound) is a CasADi parameter.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import casadi as ca
import numpy as np

from ...caches import BoundedCache
from ...errors import ProblemError
from ..model.bezier import basis_matrix, boundary_maps
from ..model.dynamics import GRAVITY_MPS2, GRAVITY_W, wrench_generators
from ..problem import TransitionProblem
from . import stored
from .lifted import nlp_functions, substitute_terms, wrench_matrix
from .options import NonlinearOptions


@dataclass
class Structure:
    """One built NLP: the IPOPT functions and where everything lives in x and p."""

    layout: dict  # "x" / "p" -> _Packer: where each block lives in the variables / parameters
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    solvers: dict = field(default_factory=dict)  # "convex" / "hover" / "warm" -> casadi Function
    nlp: dict = field(default_factory=dict)  # the SX expressions: x, p, f and g in x, p and y; v, y, inertia; wrench
    oracle: ca.Function | None = None  # (x, p) -> (f, g), as nlpsol is handed it
    ipopt: dict = field(default_factory=dict)  # options shared by every solver, derivatives included
    build_time_s: float = 0.0  # to build it, or to load it
    source: Literal["built", "loaded"] = "built"  # built in this process, or loaded from a stored NLP (.stored)

    def solver(self, start: str) -> ca.Function:
        """IPOPT for a start: "convex" or "hover" (a primal guess: the barrier starts at that
        start's COLD_MU_INIT) or "warm" (a neighbour's primal-dual optimum: it starts (almost)
        on the central path's end)."""
        if start not in self.solvers:
            opts = dict(self.ipopt)
            if start == "warm":
                opts.update(
                    {
                        "ipopt.warm_start_init_point": "yes",
                        "ipopt.mu_init": WARM_MU_INIT,
                        "ipopt.warm_start_bound_push": 1e-9,
                        "ipopt.warm_start_mult_bound_push": 1e-9,
                    }
                )
            else:
                opts["ipopt.mu_init"] = COLD_MU_INIT[start]
            self.solvers[start] = ca.nlpsol(f"footholds_{start}", "ipopt", self.oracle, opts)
        return self.solvers[start]

    def whole_nlp(self) -> dict:
        """x, p and the objective f and constraints g in x and p alone: the lifted terms y
        substituted (costly, and nothing on the solve path needs it). A built structure's only:
        a loaded one has its functions, not the expressions they were made from."""
        if self.source != "built":
            raise ValueError("a structure loaded from a stored NLP has no expressions: build it (build_structure)")
        nlp = self.nlp
        f, g = substitute_terms(nlp["v"], nlp["y"], nlp["inertia"], nlp["f"], nlp["g"])
        wrench = wrench_matrix(nlp["p"], g.shape[0], nlp["x"].shape[0], *nlp["wrench"])  # g's -W(p) x
        return {"x": nlp["x"], "p": nlp["p"], "f": f, "g": g - wrench @ nlp["x"]}


COLD_MU_INIT = {"convex": 1e-4, "hover": 1e-2}
"""IPOPT's initial barrier parameter per start. From the convex solution, a good point, 1e-4
(see build_structure). From the hover guess, far from the optimum, 1e-2: at 1e-4 two of three
trot cycles' NLPs ran out of iterations from it."""

WARM_MU_INIT = 1e-8
"""IPOPT's initial barrier parameter for warm starts. From a neighbouring cell's optimum,
1e-8 takes a stairs patch's cells 3.3 IPOPT iterations on average where 1e-5 took 6.7, to the
same optima (benchmarks/bench_horizon.py, ``footholds patch --formulation nonlinear``)."""

STRUCTURES = BoundedCache(16, "nonlinear.structures")
"""Each structure's built NLP (:class:`Structure`), by its key (see :func:`structure_for`)."""


def orientation_degree(problem: TransitionProblem, options: NonlinearOptions) -> int:
    """The orientation Bezier's degree: the option's, else 7 on three feet or more, 11 on two."""
    if options.orientation_degree is not None:
        if int(options.orientation_degree) != options.orientation_degree or options.orientation_degree < 6:
            raise ProblemError("orientation_degree", f"must be an integer >= 6, got {options.orientation_degree!r}")
        return int(options.orientation_degree)
    return 7 if min(len(p.legs) for p in problem.phases) >= 3 else 11


def _structure_key(problem: TransitionProblem, options: NonlinearOptions) -> tuple:
    phases = tuple((p.legs, p.duration_s) for p in problem.phases)
    return (
        phases,
        problem.subhorizon_phases,
        problem.samples_per_phase,
        len(problem.boundary),
        problem.angular,
        problem.max_normal_force_n is None,
        options,
    )


class _Packer:
    """Lays out named blocks in a flat vector (row-major) and reads them back."""

    def __init__(self) -> None:
        self.slices, self.size = {}, 0

    def add(self, name, shape) -> slice:
        count = int(np.prod(shape))
        self.slices[name] = (slice(self.size, self.size + count), shape)
        self.size += count
        return self.slices[name][0]


def _sym(vector, packer: _Packer, name):
    """The block ``name`` of a CasADi vector as a (rows, cols) matrix (row-major layout)."""
    sl, shape = packer.slices[name]
    rows, cols = (shape[0], 1) if len(shape) == 1 else (shape[0], int(np.prod(shape[1:])))
    return ca.reshape(vector[sl], cols, rows).T


def fixed_boundary_maps(k: int, degree: int, duration_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(M_start, M_end) for k orders fixed at both ends (see :func:`bezier.boundary_maps`)."""
    return boundary_maps(k, k, degree, float(duration_s))


def build_structure(problem: TransitionProblem, options: NonlinearOptions) -> Structure:
    """The NLP of ``problem``'s structure, built now (:func:`structure_for` keeps and reuses it)."""
    start = time.perf_counter()
    k, n_sub, n_samples = len(problem.boundary), problem.n_subhorizons, problem.samples_per_phase
    degree, free = 2 * k, k
    degree_o = orientation_degree(problem, options)
    n_free_o = degree_o + 1 - 6
    xs, ps = _Packer(), _Packer()
    xs.add("rho", (n_sub, 3))
    xs.add("dc", (n_sub, 3))
    xs.add("dacc", (n_sub, 3))
    xs.add("theta_free", (n_sub, n_free_o * 3))
    for j, phase in enumerate(problem.phases):
        xs.add(f"f{j}", (n_samples, 4 * len(phase.legs)))  # weights on the pyramid edges
    ps.add("mass", (1,))
    ps.add("inertia", (3, 3))
    ps.add("start", (k, 3))
    ps.add("desired", (n_sub, k * 3))
    ps.add("orientation", (n_sub + 1, 6))  # Theta, Theta_dot at every boundary state
    ps.add("bound", (1,))
    for j, phase in enumerate(problem.phases):
        ps.add(f"generators{j}", (6, 4 * len(phase.legs)))  # the wrench of each pyramid edge
    ps.add("f_max", (1,))
    x, p = ca.SX.sym("x", xs.size), ca.SX.sym("p", ps.size)
    mass, inertia = p[ps.slices["mass"][0]][0], _sym(p, ps, "inertia")
    g_norm = GRAVITY_MPS2
    weight = mass * g_norm
    rho, dc, dacc = _sym(x, xs, "rho"), _sym(x, xs, "dc"), _sym(x, xs, "dacc")
    theta_free, desired, orient = _sym(x, xs, "theta_free"), _sym(p, ps, "desired"), _sym(p, ps, "orientation")
    gravity = ca.DM(GRAVITY_W)
    cost, eqs, ineqs = 0, [], []
    samples, lifted = [], []  # per sample: v = (Theta, Theta_dot, Theta_ddot) and the symbols of its angular terms
    # The feet's wrench, sum_g lambda_g [v_g; (p - o) x v_g], is W(p) x: each entry a generator
    # (a parameter) at (a dynamics row, an edge weight). It is kept out of g's expression graph
    # (half of it) and applied as one sparse product (lifted.py): (rows, columns, parameters).
    wrench_rows, wrench_cols, wrench_params, eq_rows = [], [], [], 0
    state = _sym(p, ps, "start")  # (k, 3)
    for i, phases in enumerate(problem.subhorizon_phase_ranges()):
        duration = float(sum(problem.phases[j].duration_s for j in phases))
        end = ca.reshape(desired[i, :], 3, k).T
        offset = ca.SX.zeros(k, 3)
        offset[0, :] = dc[i, :]
        if k > 2:
            offset[2, :] = dacc[i, :]
        end = end + offset
        m_start, m_end = fixed_boundary_maps(k, degree, duration)
        points = ca.DM(m_start) @ state + ca.DM(m_end) @ end
        points[free, :] = rho[i, :]
        o_start = ca.vertcat(orient[i, 0:3], orient[i, 3:6], ca.SX.zeros(1, 3))
        o_end = ca.vertcat(orient[i + 1, 0:3], orient[i + 1, 3:6], ca.SX.zeros(1, 3))
        mo_start, mo_end = fixed_boundary_maps(3, degree_o, duration)
        o_points = ca.DM(mo_start) @ o_start + ca.DM(mo_end) @ o_end
        for q in range(n_free_o):
            o_points[3 + q, :] = theta_free[i, 3 * q : 3 * q + 3]
        t0 = problem.phase_start_times_s[phases.start]
        for j in phases:
            phase = problem.phases[j]
            local = np.linspace(problem.phase_start_times_s[j], problem.phase_start_times_s[j + 1], n_samples) - t0
            com = ca.DM(basis_matrix(degree, local, duration)) @ points
            acc = ca.DM(basis_matrix(degree, local, duration, 2)) @ points
            theta = [ca.DM(basis_matrix(degree_o, local, duration, r)) @ o_points for r in range(3)]
            forces = _sym(x, xs, f"f{j}")
            for s in range(n_samples):
                samples.append(ca.vertcat(theta[0][s, :].T, theta[1][s, :].T, theta[2][s, :].T))
                y = ca.SX.sym(f"y{len(samples)}", 6)  # lifted: (R^T L_dot, L_dot) of the sample
                lifted.append(y)
                l_dot_b, l_dot = y[0:3], y[3:6]
                acc_g = acc[s, :].T - gravity
                if problem.max_normal_force_n is not None:  # f.n = sum_g lambda_g
                    f_max = p[ps.slices["f_max"][0]][0]
                    for leg in range(len(phase.legs)):
                        ineqs.append((ca.sum2(forces[s, 4 * leg : 4 * leg + 4]) - f_max / weight, -np.inf, 0.0))
                edges = 4 * len(
                    phase.legs
                )  # the rows' wrench: generators (6, edges) row-major times the sample's weights
                wrench_rows.append(eq_rows + np.repeat(np.arange(6), edges))
                wrench_cols.append(np.tile(xs.slices[f"f{j}"][0].start + s * edges + np.arange(edges), 6))
                wrench_params.append(ps.slices[f"generators{j}"][0].start + np.arange(6 * edges))
                eqs.append(acc_g / g_norm)  # minus the feet's force
                eqs.append(ca.cross(com[s, :].T, acc_g) / g_norm + l_dot / weight)  # minus their moment
                eq_rows += 6
                if problem.angular == "zero":  # R^T L_dot = 0 <=> L_dot = 0
                    eqs.append(l_dot_b / weight)
                    eq_rows += 3
                elif problem.angular == "bounded":
                    bound = p[ps.slices["bound"][0]][0]
                    ineqs.append(((l_dot - bound) / weight, -np.inf, 0.0))
                    ineqs.append(((-l_dot - bound) / weight, -np.inf, 0.0))
                cost += ca.dot(l_dot_b, l_dot_b) + ca.dot(acc[s, :], acc[s, :])  # |R^T L_dot| = |L_dot|
        state = end
    g = ca.vertcat(*eqs, *(e for e, _, _ in ineqs))
    n_eq = int(sum(e.shape[0] for e in eqs))
    lbg = np.concatenate([np.zeros(n_eq)] + [np.full(e.shape[0], lo) for e, lo, _ in ineqs])
    ubg = np.concatenate([np.zeros(n_eq)] + [np.full(e.shape[0], hi) for e, _, hi in ineqs])
    lbx, ubx = np.full(xs.size, -np.inf), np.full(xs.size, np.inf)
    for j in range(len(problem.phases)):
        lbx[xs.slices[f"f{j}"][0]] = 0.0  # inside the friction pyramid
    for name, limit in (("dc", options.max_waypoint_offset_m), ("dacc", options.max_acceleration_offset)):
        lbx[xs.slices[name][0]], ubx[xs.slices[name][0]] = -limit, limit
    if k <= 2:
        lbx[xs.slices["dacc"][0]] = ubx[xs.slices["dacc"][0]] = 0.0  # acceleration not fixed: no offset
    # From the convex solution, already a good start: mu_init 1e-4 (IPOPT's default is 0.1;
    # COLD_MU_INIT) and a barrier that falls as mu^1.8 (default mu^1.5) once it falls
    # superlinearly; the dual step the one that minimizes the dual infeasibility (default: the primal step), and
    # no gradient-based rescaling of the (already scaled) NLP. Over 31 horizons (crawl cycles
    # up and down the stairs, on flat and rough ground, trots) this takes 327 iterations where
    # mu_init 1e-2 alone took 437 (trots: 8-10 instead of 14-25), to the same optima (costs
    # within 1e-6 absolute); at mu_init 1e-6 trots failed, and with the dual step alone a trot
    # ended in a local optimum 0.2% worse (benchmarks/bench_horizon.py for the timings).
    # MUMPS without its own scaling: the NLP is scaled already (forces and moments in m|g|),
    # and the scaling passes cost time with the same iterations and optima.
    # No multipliers of the parameters (calc_lam_p): nothing reads them, and computing them
    # after every solve costs a sizeable part of a warm-started patch cell. Nor the Lagrangian's
    # gradient they come from (no_nlp_grad): the oracle is then not differentiated, and can call
    # the compiled per-sample terms (lifted.py).
    ipopt = {
        "ipopt.print_level": 0,
        "print_time": False,
        "calc_lam_p": False,
        "no_nlp_grad": True,
        "ipopt.sb": "yes",
        "ipopt.tol": options.tolerance,
        "ipopt.max_iter": options.max_iterations,
        "ipopt.mu_superlinear_decrease_power": 1.8,
        "ipopt.alpha_for_y": "min-dual-infeas",
        "ipopt.nlp_scaling_method": "none",
        "ipopt.mumps_scaling": 0,
        "ipopt.mumps_permuting_scaling": 0,
    }
    if options.time_limit_s is not None:
        ipopt["ipopt.max_wall_time"] = float(options.time_limit_s)
    # The NLP with the angular terms as symbols y: IPOPT's functions by the chain rule through
    # each sample's v (lifted.py). At fixed y the Lagrangian is curved in the CoM points and the
    # way-point offsets only (the edge weights enter linearly, the orientation only through y).
    curved = [int(i) for name in ("rho", "dc", "dacc") for i in np.arange(xs.size)[xs.slices[name][0]]]
    v, y = ca.vertcat(*samples), ca.vertcat(*lifted)
    wrench = tuple(np.concatenate(a) for a in (wrench_rows, wrench_cols, wrench_params))
    functions = nlp_functions(x, p, v, y, inertia, cost, g, curved, wrench)
    oracle = functions.pop("oracle")
    ipopt.update(functions)
    structure = Structure(
        dict(x=xs, p=ps),
        lbx,
        ubx,
        lbg,
        ubg,
        nlp={"x": x, "p": p, "f": cost, "g": g, "v": v, "y": y, "inertia": inertia, "wrench": wrench},
        oracle=oracle,
        ipopt=ipopt,
    )
    structure.solver("convex")
    structure.build_time_s = time.perf_counter() - start
    return structure


def clear_structures() -> None:
    """Forget every built NLP (the next solve of each structure builds it again)."""
    STRUCTURES.clear()


def structure_for(problem: TransitionProblem, options: NonlinearOptions) -> Structure:
    """The NLP of ``problem``'s structure, made at its first need and kept (:func:`clear_structures`):
    loaded where a stored NLP of its structure exists, else built and stored (:mod:`.stored`)."""
    key = _structure_key(problem, options)
    return STRUCTURES.get_or_make(key, lambda: _loaded(key) or _built(key, problem, options))


def _loaded(key: tuple) -> Structure | None:
    start = time.perf_counter()
    fields = stored.load(key)
    if fields is None:
        return None
    structure = Structure(**fields, source="loaded")
    structure.solver("convex")
    structure.build_time_s = time.perf_counter() - start
    return structure


def _built(key: tuple, problem: TransitionProblem, options: NonlinearOptions) -> Structure:
    structure = build_structure(problem, options)
    stored.store(key, structure)
    return structure


def parameters(problem: TransitionProblem, structure: Structure, origin: np.ndarray) -> np.ndarray:
    """The numbers of ``problem`` in the parameter layout; positions relative to ``origin``."""
    ps = structure.layout["p"]
    k = len(problem.boundary)
    p = np.zeros(ps.size)

    def put(name, value):
        p[ps.slices[name][0]] = np.asarray(value, dtype=float).ravel()

    states = problem.boundary_states()
    shift = np.zeros((k, 3))
    shift[0] = origin
    put("mass", [problem.mass_kg])
    put("inertia", problem.inertia_body)
    put("start", states[0].com_derivatives(k) - shift)
    put("desired", [s.com_derivatives(k) - shift for s in states[1:]])
    put("orientation", [np.concatenate([s.orientation, s.orientation_rate]) for s in states])
    put("bound", [problem.angular_bound_nm or 0.0])
    for j, phase in enumerate(problem.phases):
        put(f"generators{j}", wrench_generators(phase, problem.friction, origin))
    put("f_max", [problem.max_normal_force_n or 0.0])
    return p
