"""The convex formulation (paper Sec. IV-A): one QP per transition, build then solve.

Decision variables: the free CoM control point x (3), the contact forces at every constraint
node, and, for the "tracked"/"bounded" angular modes, L_dot at every node. With the CoM curve
c(t) = a(t) + b(t) x the wrench is affine in x (C-CROC), so

    min   sum_k ||L_dot_k - L_dot_ref,k||^2 + ||c''_k||^2
    s.t.  w_k(x) + [0; L_dot_k] = A_k f_k                 (SRBD, paper eq. 1)
          |f.t1|, |f.t2| <= mu f.n,  0 <= f.n <= f_max    (each contact, its own frame)
          |L_dot_k - L_dot_ref,k| <= angular_bound         ("bounded" only)

is a QP. Constraint nodes are the sample times ("sampled", the paper) or the Bezier control
points of each phase's piece of the wrench and force curves ("continuous": by the convex hull
property the constraints then hold for every t in the phase, as in C-CROC). The cost always
sums over the samples (samples_per_phase per phase, both ends included).

Forces and L_dot are scaled by m |g| inside the QP so that every row is O(1), and moments are
taken about the initial CoM (not the world origin) so that the QP's numbers, and so the
solver's path, do not depend on where the problem sits in the world.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from .bezier import Bezier, BoundaryCurve, bernstein_basis, interpolating_curve
from .cache import BoundedCache
from .dynamics import (
    GRAVITY_MPS2,
    angular_momentum_rate,
    contact_matrix,
    friction_pyramid_rows,
    wrench_at,
    wrench_curve,
)
from .problem import TransitionProblem
from .solvers import DEFAULT_SOLVER, QPSolution, QuadraticProgram, solve_qp
from .sparse import Placement, Rows, entries_of


@lru_cache(maxsize=32)
def _identity(n: int) -> np.ndarray:
    eye = np.eye(n)
    eye.setflags(write=False)
    return eye


@dataclass(frozen=True)
class PhaseBlock:
    """Where one phase's variables live in the QP vector z.

    Attributes:
        legs: Feet in contact, in the order of the force variables.
        n_nodes: Constraint nodes (samples, or wrench control points).
        forces: Slice of z holding the scaled forces, reshaped (n_nodes, n_legs, 3).
        l_dot: Slice holding scaled L_dot, reshaped (n_nodes, 3); None in "zero" mode.
        sample_map: (n_samples, n_nodes): values at the samples = sample_map @ node values.
        dynamics_rows: Rows of A_eq holding this phase's dynamics, 6 per node.
        contact_rows: Rows of G holding its contacts' friction (and force bound) rows, node
            by node, contact by contact.
    """

    legs: tuple[str, ...]
    n_nodes: int
    forces: slice
    l_dot: slice | None
    sample_map: np.ndarray
    dynamics_rows: slice
    contact_rows: slice

    def forces_at_samples(self, z: np.ndarray, scale_n: float) -> np.ndarray:
        """Contact forces [N] at the samples, (n_samples, n_legs, 3)."""
        forces = z[self.forces].reshape(self.n_nodes, -1)
        return scale_n * (self.sample_map @ forces).reshape(-1, len(self.legs), 3)

    def l_dot_at_samples(self, z: np.ndarray, scale_n: float) -> np.ndarray:
        """L_dot [N m] at the samples, (n_samples, 3); zeros in "zero" mode."""
        if self.l_dot is None:
            return np.zeros((self.sample_map.shape[0], 3))
        return scale_n * (self.sample_map @ z[self.l_dot].reshape(self.n_nodes, 3))


@dataclass(frozen=True)
class ConvexBuild:
    """The QP of a problem and everything needed to read its solution back."""

    problem: TransitionProblem
    qp: QuadraticProgram
    curve: BoundaryCurve
    orientation: Bezier
    blocks: tuple[PhaseBlock, ...]
    sample_times_s: tuple[np.ndarray, ...]
    l_dot_ref: tuple[np.ndarray, ...]
    scale_n: float
    origin_w: np.ndarray
    acceleration: tuple[tuple[np.ndarray, np.ndarray], ...]
    build_time_s: float


def com_curve(problem: TransitionProblem, origin_w=None) -> BoundaryCurve:
    """The problem's CoM curve with its one free control point (degree 2 * len(boundary)).

    Positions are relative to ``origin_w`` when given.
    """
    k = len(problem.boundary)
    start, end = problem.initial.com_derivatives(k), problem.final.com_derivatives(k)
    if origin_w is not None:
        start[0] -= origin_w
        end[0] -= origin_w
    return BoundaryCurve.from_boundary(start, end, problem.duration_s)


def orientation_reference(problem: TransitionProblem) -> Bezier:
    """The designed orientation Theta(t): a quintic from the initial to the final orientation.

    Orientation and rate come from the boundary states; the angular acceleration is zero at
    both ends.
    """
    zero = np.zeros(3)
    start = [problem.initial.orientation, problem.initial.orientation_rate, zero]
    end = [problem.final.orientation, problem.final.orientation_rate, zero]
    return interpolating_curve(start, end, problem.duration_s)


def l_dot_reference(problem: TransitionProblem, orientation: Bezier, times_s) -> np.ndarray:
    """L_dot_ref(t) from the designed orientation by paper eq. 3, shape (len(t), 3) [N m]."""
    if np.all(orientation.control_points == orientation.control_points[0]):
        return np.zeros((np.size(times_s), 3))  # a constant orientation: no angular momentum
    theta, theta_dot, theta_ddot = (orientation.evaluate(times_s, order) for order in range(3))
    return angular_momentum_rate(theta, theta_dot, theta_ddot, problem.inertia_body)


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
        tracking: Per phase (hessian, linear, constant, entries) of ||L_dot - L_dot_ref||^2 at
            the samples in the scaled L_dot node variables (for the tracked/bounded modes);
            ``entries`` is the hessian's structural pattern.
        acceleration: Per phase (A, B) with c''(t_k) = A_k + B_k x at the samples.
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
    tracking: tuple[tuple[np.ndarray, np.ndarray, float], ...]
    acceleration: tuple[tuple[np.ndarray, np.ndarray], ...]


_TERMS_CACHE = BoundedCache(64)


def trajectory_terms(problem: TransitionProblem) -> TrajectoryTerms:
    """The foothold-independent terms of ``problem``, computed once per distinct trajectory."""
    return _TERMS_CACHE.get_or_make(_trajectory_key(problem), lambda: _compute_trajectory_terms(problem))


def _trajectory_key(problem: TransitionProblem) -> bytes:
    numbers = [problem.mass_kg, *(p.duration_s for p in problem.phases)]
    arrays = [problem.inertia_body] + [getattr(s, f) for s in (problem.initial, problem.final)
                                      for f in ("com", "com_vel", "com_acc", "com_jerk", "orientation", "orientation_rate")]
    text = f"{problem.boundary}|{problem.samples_per_phase}|{problem.constraints}".encode()
    return text + np.array(numbers).tobytes() + b"".join(a.tobytes() for a in arrays)


def _compute_trajectory_terms(problem: TransitionProblem) -> TrajectoryTerms:
    scale = problem.mass_kg * GRAVITY_MPS2
    origin = _frozen(problem.initial.com)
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
            nodes.append((w0, wx, bernstein_basis(w0.shape[0] - 1, (times[j] - t0) / (t1 - t0))))
    else:  # the nodes are the samples
        w0, wx = wrench_at(curve, problem.mass_kg, all_times)
        nodes = [(a, b, _identity(len(t))) for a, b, t in zip(per_phase(w0), per_phase(wx), times)]
    acc_a, acc_b = curve.affine(all_times, order=2)
    acceleration = tuple(zip(per_phase(acc_a), per_phase(acc_b)))
    tracking = []
    for (_, _, sample_map), ref in zip(nodes, refs):
        if problem.constraints == "sampled":  # the nodes are the samples: m = I
            hessian, linear = 2.0 * scale**2 * np.eye(ref.size), -2.0 * scale * ref.reshape(-1)
            entries = _diagonal_entries(ref.size)
        else:
            m = np.kron(sample_map, np.eye(3))  # L_dot at the samples = scale * m @ l
            hessian, linear = 2.0 * scale**2 * (m.T @ m), -2.0 * scale * (m.T @ ref.reshape(-1))
            entries = entries_of(np.kron(sample_map.T @ sample_map, np.eye(3)) != 0.0)  # structural: the basis
        tracking.append((hessian, linear, float(np.sum(ref**2)), entries))
    shared = [*times, *refs, *(a for node in nodes for a in node), *(t[i] for t in tracking for i in (0, 1))]
    for array in shared + [a for pair in acceleration for a in pair]:
        array.setflags(write=False)  # shared by every problem with the same trajectory
    return TrajectoryTerms(
        curve, orientation, tuple(times), tuple(refs), tuple(nodes), float(acc_b @ acc_b),
        acc_b @ acc_a, float(np.sum(acc_a**2)), origin, scale, tuple(tracking), acceleration,
    )


def build_convex(problem: TransitionProblem) -> ConvexBuild:
    """Assemble the QP of the convex formulation (no solver involved).

    The matrices' sparsity patterns depend only on the problem's structure
    (:func:`_structure_key`); they are computed once per structure, after which a build only
    computes the values. Those come from NumPy (:func:`trajectory_terms` and the contact
    rows), or, for a problem whose foothold-free terms are not cached and whose structure
    was met before (a planner's every cycle), from the structure's :class:`.Assembler`: the
    same numbers to rounding, in one call instead of ~100.
    """
    start = time.perf_counter()
    trajectory = _trajectory_key(problem)
    terms = _TERMS_CACHE.get(trajectory)
    key = None if terms is not None else assembly_key(problem)
    assembler = _ASSEMBLERS.get(key) if key is not None else None
    if assembler:
        return _assembled_build(problem, assembler, start)
    if terms is None:
        terms = _TERMS_CACHE.put(trajectory, _compute_trajectory_terms(problem))
    build = _numpy_build(problem, terms, start)
    if key is not None and assembler is None:  # met once: remembered
        _ASSEMBLERS.put(key, False)
    elif key is not None:  # met twice: its assembler is made (CasADi is imported then)
        from .assembly import make_assembler

        _ASSEMBLERS.put(key, make_assembler(problem, build.blocks, _PATTERNS[_structure_key(problem, terms)]))
    return build


def _numpy_build(problem: TransitionProblem, terms: TrajectoryTerms, start: float) -> ConvexBuild:
    """:func:`build_convex` from the problem's foothold-free ``terms``, by NumPy."""
    scale, origin = terms.scale_n, terms.origin_w
    tracked = problem.angular != "zero"
    continuous = problem.constraints == "continuous"

    blocks, eq, ineq, lower, upper = [], Rows(), Rows(), [], []
    cost = _Cost(terms.x_quad, terms.x_lin, terms.constant)
    offset = 3
    for phase, (w0, wx, sample_map), ref, tracking in zip(problem.phases, terms.nodes, terms.l_dot_ref, terms.tracking):
        n_nodes, n_legs = w0.shape[0], len(phase.legs)
        forces = slice(offset, offset + 3 * n_legs * n_nodes)
        l_dot = slice(forces.stop, forces.stop + 3 * n_nodes) if tracked else None
        offset = l_dot.stop if tracked else forces.stop
        eq_start, ineq_start = eq.height, ineq.height
        eq.add(*_dynamics_rows(phase.contact_points_w - origin, w0, wx, forces, l_dot, scale))
        ineq.add(*_contact_rows(problem, phase, n_nodes, forces, scale))
        blocks.append(PhaseBlock(phase.legs, n_nodes, forces, l_dot, sample_map,
                                 slice(eq_start, eq.height), slice(ineq_start, ineq.height)))
        if tracked:
            cost.add_tracking(l_dot, *tracking)
            if problem.angular == "bounded":
                bound = problem.angular_bound_nm / scale
                if continuous:
                    ineq.add(*_bound_rows(l_dot, sample_map, ref / scale, bound))
                else:  # nodes are the samples: a box on the variables
                    lower.append((l_dot, ref.reshape(-1) / scale - bound))
                    upper.append((l_dot, ref.reshape(-1) / scale + bound))
        else:
            cost.constant += float(np.sum(ref**2))  # L_dot = 0: the tracking term is a constant

    hessian, q = cost.rows(offset)
    key = _structure_key(problem, terms)
    patterns = _PATTERNS.get_or_make(
        key, lambda: (eq.pattern(offset), ineq.pattern(offset), hessian.pattern(offset, n_rows=offset)))
    a_eq, g, p = (pattern.matrix(rows.values()) for pattern, rows in zip(patterns, (eq, ineq, hessian)))
    lb, ub = np.full(offset, -np.inf), np.full(offset, np.inf)
    for cols, value in lower:
        lb[cols] = value
    for cols, value in upper:
        ub[cols] = value
    qp = QuadraticProgram(p, q, a_eq, eq.right_hand_side(), g, ineq.right_hand_side(), lb, ub, cost.constant)
    return ConvexBuild(
        problem, qp, terms.curve, terms.orientation, tuple(blocks), terms.sample_times_s,
        terms.l_dot_ref, scale, origin, terms.acceleration, time.perf_counter() - start,
    )


_PATTERNS = BoundedCache(64)
"""The sparsity patterns of A_eq, G and P per problem structure."""

_ASSEMBLERS = BoundedCache(64)
"""Per structure met by a build without cached terms: False after the first such build, its
:class:`.Assembler` from the second (a one-off problem does not pay its ~0.2 s of symbolic
set-up)."""


def assembly_key(problem: TransitionProblem) -> tuple | None:
    """What a structure's :class:`.Assembler` depends on besides the problem's numbers; None
    where there is none (continuous constraints)."""
    if problem.constraints != "sampled":
        return None
    return (problem.angular, problem.max_normal_force_n is None, len(problem.boundary), problem.samples_per_phase,
            tuple(len(phase.legs) for phase in problem.phases))


def clear_assemblers() -> None:
    """Forget every structure's assembler: the next problem of a structure met new is built by
    NumPy, and the one after makes the assembler again."""
    _ASSEMBLERS.clear()


def _assembled_build(problem: TransitionProblem, assembler, start: float) -> ConvexBuild:
    """:func:`build_convex` by the structure's assembler."""
    values = assembler(problem)
    a_eq, g, p = assembler.matrices(values)
    qp = QuadraticProgram(p, values["q"], a_eq, values["b_eq"], g, values["h"], values["lb"], values["ub"],
                          float(values["r"][0]))
    k, duration = len(problem.boundary), problem.duration_s
    curve = BoundaryCurve(_frozen_rows(values["curve"]), k, duration)
    orientation = Bezier(_frozen_rows(values["orientation"]), duration)
    l_dot_ref, acc_a, acc_b = _frozen_rows(values["l_dot_ref"]), _frozen_rows(values["acc_a"]), values["acc_b"]
    acc_b.setflags(write=False)
    phases = assembler.phase_samples
    blocks = tuple(block if block.legs == phase.legs else replace(block, legs=phase.legs)
                   for block, phase in zip(assembler.blocks, problem.phases))
    return ConvexBuild(
        problem, qp, curve, orientation, blocks, tuple(problem.sample_times_s()),
        tuple(l_dot_ref[i:j] for i, j in phases), problem.mass_kg * GRAVITY_MPS2, _frozen(problem.initial.com),
        tuple((acc_a[i:j], acc_b[i:j]) for i, j in phases), time.perf_counter() - start,
    )


def _frozen_rows(column_major: np.ndarray) -> np.ndarray:
    """A (rows, 3) matrix from CasADi's column-major values, read-only."""
    matrix = column_major.reshape(3, -1).T
    matrix.setflags(write=False)
    return matrix


def _frozen(vector) -> np.ndarray:
    array = np.array(vector, dtype=float)
    array.setflags(write=False)
    return array


def _structure_key(problem: TransitionProblem, terms: TrajectoryTerms) -> tuple:
    """What the QP's sparsity pattern depends on: the modes, the force bound's presence, the
    samples, and per phase the number of feet and of constraint nodes."""
    return (
        problem.angular, problem.constraints, problem.max_normal_force_n is None, problem.samples_per_phase,
        tuple(len(phase.legs) for phase in problem.phases), tuple(w0.shape[0] for w0, _, _ in terms.nodes),
    )


def _dynamics_rows(points, w0, wx, forces: slice, l_dot: slice | None, scale: float):
    """Rows of  wx x / s + [0; l] - A f = -w0 / s  at every node (scaled by s = m |g|)."""
    n_nodes = w0.shape[0]
    placements = [
        Placement(wx.reshape(6 * n_nodes, 3) / scale, 1, 0, 0),
        Placement(-contact_matrix(points), n_nodes, 0, forces.start, _contact_matrix_entries(len(points))),
    ]
    if l_dot is not None:
        placements.append(Placement(_L_DOT_SELECT, n_nodes, 0, l_dot.start, _L_DOT_ENTRIES))
    return placements, -w0.reshape(-1) / scale


_L_DOT_SELECT = np.vstack([np.zeros((3, 3)), np.eye(3)])
_L_DOT_ENTRIES = entries_of(_L_DOT_SELECT != 0.0)


@lru_cache(maxsize=8)
def _contact_matrix_entries(n_legs: int) -> tuple[np.ndarray, np.ndarray]:
    """Structural nonzeros of A = [I ... I; [p]x ... [p]x]: the identities and off-diagonals."""
    return entries_of(contact_matrix(np.ones((n_legs, 3))) != 0.0)


@lru_cache(maxsize=32)
def _diagonal_entries(n: int) -> tuple[np.ndarray, np.ndarray]:
    return entries_of(np.eye(n, dtype=bool))


def _contact_rows(problem: TransitionProblem, phase, n_nodes: int, forces: slice, scale: float):
    """Friction pyramid and f.n <= f_max of every contact at every node (G f <= h).

    f.n >= 0 needs no row of its own: the two rows |f.t1| <= mu f.n add up to it.
    """
    normals = tuple(tuple(phase.normals[leg].tolist()) for leg in phase.legs)
    node, rhs, entries = _contact_node_block(normals, problem.friction, scaled_force_bound(problem, scale))
    return [Placement(node, n_nodes, 0, forces.start, entries)], np.concatenate([rhs] * n_nodes)


def scaled_force_bound(problem: TransitionProblem, scale: float) -> float | None:
    """The normal-force bound in the QP's scaled units (None: unbounded)."""
    return None if problem.max_normal_force_n is None else problem.max_normal_force_n / scale


def contact_rows(normal_w, friction: float, f_max_scaled: float | None) -> np.ndarray:
    """One contact's rows of G: its friction pyramid, then f.n <= f_max when bounded."""
    rows = friction_pyramid_rows(normal_w, friction)
    return rows if f_max_scaled is None else np.vstack([rows, np.asarray(normal_w, float)[None, :]])


@lru_cache(maxsize=256)
def _contact_node_block(normals: tuple, friction: float, f_max_scaled: float | None):
    """The rows of one node, block-diagonal over the contacts: (G, h, structural entries)."""
    per_leg = 4 if f_max_scaled is None else 5
    n_legs = len(normals)
    node = np.zeros((per_leg * n_legs, 3 * n_legs))
    rhs = np.zeros(per_leg * n_legs)
    for i, normal in enumerate(normals):
        if f_max_scaled is not None:
            rhs[per_leg * i + 4] = f_max_scaled
        node[per_leg * i : per_leg * (i + 1), 3 * i : 3 * i + 3] = contact_rows(normal, friction, f_max_scaled)
    for array in (node, rhs):
        array.setflags(write=False)
    return node, rhs, _block_diagonal_entries(n_legs, per_leg, 3)


@lru_cache(maxsize=32)
def _block_diagonal_entries(n_blocks: int, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    return entries_of(np.kron(np.eye(n_blocks, dtype=bool), np.ones((rows, cols), dtype=bool)))


def _bound_rows(l_dot: slice, sample_map, ref_scaled, bound: float):
    """|sample_map @ l - ref| <= bound per axis at the samples (scaled units)."""
    m = np.kron(sample_map, np.eye(3))
    centre = ref_scaled.reshape(-1)
    return [Placement(np.vstack([m, -m]), 1, 0, l_dot.start)], np.concatenate([bound + centre, bound - centre])


class _Cost:
    """Accumulates 1/2 z'Pz + q'z + r = sum ||L_dot - ref||^2 + ||c''||^2 over the samples."""

    def __init__(self, x_quad: float, x_lin: np.ndarray, constant: float) -> None:
        """Start from sum ||c''||^2 = x_quad |x|^2 + 2 x_lin.x + constant."""
        self.x_quad, self.x_lin, self.constant = x_quad, x_lin, constant
        self.blocks = []

    def add_tracking(self, l_dot: slice, hessian: np.ndarray, linear: np.ndarray, constant: float, entries) -> None:
        """||L_dot - L_dot_ref||^2 at the samples, in the scaled variables l of ``l_dot``."""
        self.blocks.append((l_dot, hessian, linear, entries))
        self.constant += constant

    def rows(self, n: int) -> tuple[Rows, np.ndarray]:
        """P as placements (n x n) and q."""
        q = np.zeros(n)
        q[:3] = 2.0 * self.x_lin
        placements = [Placement(np.array([[2.0 * self.x_quad]]), 3, 0, 0)]
        for cols, hessian, linear, entries in self.blocks:
            placements.append(Placement(hessian, 1, cols.start, cols.start, entries))
            q[cols] = linear
        hessian = Rows()
        hessian.add(placements, np.zeros(0))
        return hessian, q


def solve_subhorizons(problem: TransitionProblem, solver: str = DEFAULT_SOLVER,
                      time_limit_s: float | None = None) -> list[tuple[ConvexBuild, QPSolution]]:
    """Each sub-horizon's QP built and solved, in order, up to the first infeasible one.

    A horizon of several sub-horizons is, with its way-points fixed, a chain of independent
    problems (continuity X0 = Xf holds by construction), so each is solved on its own.
    """
    parts = []
    for sub in problem.subproblems():
        build = build_convex(sub)
        parts.append((build, solve_qp(build.qp, solver, time_limit_s)))
        if not parts[-1][1].found:
            break
    return parts


def solve_convex(problem: TransitionProblem, solver: str = DEFAULT_SOLVER, time_limit_s: float | None = None):
    """Build and solve the convex formulation; returns a :class:`TransitionResult`.

    The sub-horizons are solved in order (:func:`solve_subhorizons`) and the first infeasible
    one ends the evaluation (its index is in ``failed_subhorizon``).
    """
    from .result import chain_results, result_from_convex, subhorizon_offsets

    solved = solve_subhorizons(problem, solver, time_limit_s)
    parts = [result_from_convex(build, solution, *offsets) for (build, solution), offsets in zip(solved, subhorizon_offsets(problem))]
    return parts[0] if problem.n_subhorizons == 1 else chain_results(problem, parts)
