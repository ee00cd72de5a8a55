"""The convex QP's numbers from one CasADi function per problem structure.

:func:`.build.build_convex` assembles a QP from NumPy pieces: the foothold-free terms (CoM
curve, wrench and L_dot_ref at the samples, :func:`.terms.trajectory_terms`), then the
contact rows, placed by structural patterns. That path is the reference, and a foothold
patch shares its terms between candidates. A problem met new, as a planner meets one every
cycle, pays for its ~100 small NumPy calls, a large part of what PIQP takes to solve the QP.

:class:`Assembler` evaluates the same numbers in one call. The QP's residuals are written
once in CasADi symbols, with the problem's numbers as parameters:

    r_eq(z)   = (w(x) + [0; s l] - A s f) / s          (SRBD wrench balance, per sample)
    r_in(z)   = [pyramid; n^T] f - [0; f_max / s]     (each contact, each sample)
    cost(z)   = sum ||s l - L_dot_ref||^2 + ||c''||^2

CasADi differentiates them into A_eq, G and P, and the values are read in the CSC order of
the patterns :func:`.build.build_convex` found for the structure, so both paths give QPs of
the same pattern. CasADi's virtual machine evaluates it (compiling it to machine code would be
faster per call, but a compiler run per structure is not worth that; docs/design/convex-assembly.md).
With "continuous" constraints the nodes are the control points of each phase's piece of the
wrench curve (:func:`.dynamics.wrench_curve`, restricted by de Casteljau at the phase's
symbolic start and end), L_dot at the samples is its node values through the phase's
``sample_map``, and the "bounded" mode's bound is rows on those samples instead of a box.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from math import comb, factorial

import casadi as ca
import numpy as np
import scipy.sparse as sp

from ..model import symbolic
from ..model.bezier import boundary_maps, elevation_matrix, product_weights
from ..model.dynamics import GRAVITY_MPS2, GRAVITY_W
from ..problem import TransitionProblem
from ..qp.sparse import Pattern, dense_columns

OUTPUTS = ("a_eq", "b_eq", "g", "h", "p", "q", "r", "lb", "ub", "curve", "orientation", "l_dot_ref", "acc_a", "acc_b")
"""The function's outputs: the QP's values (A_eq, G, P in the patterns' CSC order), then what
reading a solution back needs: the CoM curve's fixed control points (relative to the initial
CoM, zero at the free index), the designed orientation's control points, L_dot_ref [N m] and
c''(t_k) = acc_a[k] + acc_b[k] x at the samples."""


@dataclass(frozen=True, eq=False)
class Assembler:
    """One structure's QP numbers as a function of one problem's numbers.

    Attributes:
        function: CasADi function of the parameter vector (:meth:`parameters`) to
            :data:`OUTPUTS`.
        patterns: CSC patterns of A_eq, G and P (the structure's, from build_convex).
        blocks: The phases' blocks of build_convex (where each phase's variables and rows
            live; the same for every problem of the structure, up to the feet's names).
    """

    function: ca.Function
    patterns: tuple[Pattern, Pattern, Pattern]
    blocks: tuple

    @cached_property
    def phase_samples(self) -> tuple[tuple[int, int], ...]:
        """Each phase's rows (start, stop) among the samples."""
        stops = np.cumsum([block.sample_map.shape[0] for block in self.blocks]).tolist()
        return tuple(zip([0] + stops[:-1], stops))

    def __post_init__(self) -> None:
        buffer, evaluate = self.function.buffer()
        outputs = tuple(np.empty(self.function.nnz_out(i)) for i in range(self.function.n_out()))
        for i, out in enumerate(outputs):
            buffer.set_res(i, memoryview(out))
        for name, value in (("_buffer", buffer), ("_evaluate", evaluate), ("_outputs", outputs), ("_last", {})):
            object.__setattr__(self, name, value)

    @staticmethod
    def parameters(problem: TransitionProblem) -> np.ndarray:
        """The problem's numbers in the function's order (see :func:`_symbols`)."""
        k = len(problem.boundary)
        initial, final = problem.initial, problem.final
        scale = problem.mass_kg * GRAVITY_MPS2
        f_max = 0.0 if problem.max_normal_force_n is None else problem.max_normal_force_n / scale
        bound = problem.angular_bound_nm / scale if problem.angular == "bounded" else 0.0
        numbers: list[float] = []  # gathered as Python floats: a NumPy call per part costs more
        for state in (initial, final):
            for row in (state.com, state.com_vel, state.com_acc, state.com_jerk)[:k]:
                numbers += row.tolist()
        for vector in (initial.orientation, initial.orientation_rate, final.orientation, final.orientation_rate):
            numbers += vector.tolist()
        numbers += [p.duration_s for p in problem.phases]
        numbers += [problem.mass_kg, f_max, bound]  # the friction is per contact: frictions{j}
        numbers += np.asarray(problem.inertia_body, dtype=float).T.ravel().tolist()  # column-major
        for phase in problem.phases:
            legs = phase.legs
            for leg in legs:
                numbers += phase.contacts[leg].tolist()
            for leg in legs:
                numbers += phase.normals[leg].tolist()
            numbers += problem.contact_frictions(phase)
        return np.array(numbers, dtype=float)

    def __call__(self, problem: TransitionProblem) -> dict[str, np.ndarray]:
        """The values for ``problem`` (fresh arrays, keyed by :data:`OUTPUTS`)."""
        parameters = self.parameters(problem)
        self._buffer.set_arg(0, memoryview(parameters))
        self._evaluate()
        return {name: out.copy() for name, out in zip(OUTPUTS, self._outputs)}

    def x_columns(self, values: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """A_eq's x columns (equality rows, 3) and P's x block (3, 3), dense, from the values
        (without the sparse matrices)."""
        a_eq, p = self.patterns[0], self.patterns[2]
        a_eq_x = dense_columns(a_eq.indptr, a_eq.indices, values["a_eq"], a_eq.shape[0], 3)
        return a_eq_x, dense_columns(p.indptr, p.indices, values["p"], p.shape[0], 3)[:3]

    @cached_property
    def shapes(self) -> tuple:
        """A_eq's shape, G's shape and P's number of entries."""
        return (self.patterns[0].shape, self.patterns[1].shape, len(self.patterns[2].indices))

    def matrices(self, values: dict[str, np.ndarray]) -> tuple[sp.csc_matrix, sp.csc_matrix, sp.csc_matrix]:
        """A_eq, G and P from the values (already in CSC order). A matrix whose values equal the
        last call's is that call's matrix again (G and P often repeat along a horizon: the
        same normals, the same durations); QPs share their matrices read-only."""
        out = []
        for name, pattern in zip(("a_eq", "g", "p"), self.patterns):
            last = self._last.get(name)
            if last is None or not np.array_equal(last[0], values[name]):
                last = self._last[name] = (
                    values[name],
                    sp.csc_matrix((values[name], pattern.indices, pattern.indptr), shape=pattern.shape),
                )
            out.append(last[1])
        return tuple(out)


def make_assembler(problem: TransitionProblem, blocks, patterns: tuple[Pattern, Pattern, Pattern]) -> Assembler:
    """The assembler of ``problem``'s structure; ``blocks`` and ``patterns`` are those of its
    build_convex (where each phase's variables live, and the matrices' patterns)."""
    p, named = _symbols(problem)
    n = int(patterns[0].shape[1])
    z = ca.SX.sym("z", n)
    values = _expressions(problem, named, z, blocks)
    g_eq, g_in, cost = values.pop("r_eq"), values.pop("r_in"), values.pop("cost")
    hessian, gradient = ca.hessian(cost, z)
    outputs = {
        "a_eq": pattern_nonzeros(ca.jacobian(g_eq, z), patterns[0]),
        "b_eq": -_at(g_eq, z),
        "g": pattern_nonzeros(ca.jacobian(g_in, z), patterns[1]),
        "h": -_at(g_in, z),
        "p": pattern_nonzeros(hessian, patterns[2]),
        "q": _at(gradient, z),
        "r": _at(cost, z),
        **values,
    }
    function = ca.Function(
        "convex_assembly",
        [p],
        [ca.vec(outputs[name]) for name in OUTPUTS],
        ["parameters"],
        list(OUTPUTS),
        {"cse": True},
    )
    return Assembler(function, tuple(patterns), tuple(blocks))


def _at(expression, z) -> ca.SX:
    """``expression`` at z = 0."""
    return ca.substitute(expression, z, ca.DM.zeros(z.shape[0]))


def pattern_nonzeros(matrix: ca.SX, pattern: Pattern) -> ca.SX:
    """The entries of ``matrix`` at ``pattern``'s entries, in CSC order (zero where the
    expression is structurally zero); the matrix must have no entry outside the pattern."""
    sparsity = ca.Sparsity(pattern.shape[0], pattern.shape[1], pattern.indptr.tolist(), pattern.indices.tolist())
    if not matrix.sparsity().is_subset(sparsity):
        raise ValueError("the symbolic matrix has entries outside build_convex's pattern")
    return ca.project(matrix, sparsity).nz[:]


def _symbols(problem: TransitionProblem):
    """The parameter vector and its named parts, in :meth:`Assembler.parameters`' order."""
    k, n_phases = len(problem.boundary), len(problem.phases)
    sizes = [
        ("start", 3 * k),
        ("end", 3 * k),
        ("theta0", 3),
        ("theta_dot0", 3),
        ("theta1", 3),
        ("theta_dot1", 3),
        ("durations", n_phases),
        ("scalars", 3),
        ("inertia", 9),
    ]
    for j, phase in enumerate(problem.phases):
        n_legs = len(phase.legs)
        sizes += [(f"contacts{j}", 3 * n_legs), (f"normals{j}", 3 * n_legs), (f"frictions{j}", n_legs)]
    p = ca.SX.sym("p", sum(size for _, size in sizes))
    named, at = {}, 0
    for name, size in sizes:
        named[name] = p[at : at + size]
        at += size
    named["start"] = ca.reshape(named["start"], 3, k).T  # rows: derivatives (row-major packing)
    named["end"] = ca.reshape(named["end"], 3, k).T
    named["inertia"] = ca.reshape(named["inertia"], 3, 3)
    return p, named


def _expressions(problem: TransitionProblem, named: dict, z: ca.SX, blocks) -> dict:
    """The residuals, the cost and the read-back terms as expressions of the parameters and z."""
    k, samples = len(problem.boundary), problem.samples_per_phase
    mass, f_max, bound = (named["scalars"][i] for i in range(3))
    scale = mass * GRAVITY_MPS2
    durations = named["durations"]
    total = ca.sum1(durations)
    origin = named["start"][0, :]
    start = ca.vertcat(named["start"][0, :] - origin, named["start"][1:, :])
    end = ca.vertcat(named["end"][0, :] - origin, named["end"][1:, :])
    com_points = _boundary_points(start, end, 2 * k, total)  # the free row (index k) is zero
    selector = ca.DM.zeros(2 * k + 1, 1)
    selector[k] = 1.0
    zeros = ca.DM.zeros(1, 3)
    orientation_points = _boundary_points(
        ca.vertcat(named["theta0"].T, named["theta_dot0"].T, zeros),
        ca.vertcat(named["theta1"].T, named["theta_dot1"].T, zeros),
        5,
        total,
    )
    # the samples' s = t / T, phase by phase (samples_per_phase per phase, both ends included)
    fractions = ca.DM(np.linspace(0.0, 1.0, samples))
    phase_starts = ca.cumsum(ca.vertcat(0, durations[:-1]))
    s = ca.vertcat(*[(phase_starts[j] + durations[j] * fractions) / total for j in range(len(problem.phases))])
    a, b = _evaluate(com_points, s, total, 0), _evaluate(selector, s, total, 0)
    acc_a, acc_b = _evaluate(com_points, s, total, 2), _evaluate(selector, s, total, 2)
    theta = ca.horzcat(*[_evaluate(orientation_points, s, total, order) for order in range(3)])  # (N, 9)
    l_dot_ref = symbolic.orientation_functions()[0].map(s.shape[0])(theta.T, named["inertia"])[3:6, :].T
    x = z[0:3].T
    acc_g = acc_a - ca.repmat(ca.DM(GRAVITY_W).T, s.shape[0], 1)  # c'' - g at x = 0
    linear = mass * (acc_g + acc_b @ x)
    # m c x (c'' - g) = m [a x (A - g) + (B a - b (A - g)) x x], affine in x
    angular = mass * (
        ca.cross(a, acc_g, 2)
        + ca.cross(ca.repmat(acc_b, 1, 3) * a - ca.repmat(b, 1, 3) * acc_g, ca.repmat(x, s.shape[0], 1), 2)
    )
    continuous = problem.constraints == "continuous"
    if continuous:  # the nodes: each phase's piece of the wrench curve
        wrench = _wrench_curve(com_points, k, total, mass)
        ends = ca.cumsum(durations) / total
    eq, ineq, cost = [], [], ca.sumsqr(acc_a + acc_b @ x)
    first_sample = 0
    for j, (phase, block) in enumerate(zip(problem.phases, blocks)):
        n_legs = len(phase.legs)
        contacts = ca.reshape(named[f"contacts{j}"], 3, n_legs).T - ca.repmat(origin, n_legs, 1)
        normals = ca.reshape(named[f"normals{j}"], 3, n_legs).T
        frames = [_contact_frame(normals[leg, :]) for leg in range(n_legs)]
        frictions = named[f"frictions{j}"]
        sample_rows = slice(first_sample, first_sample + samples)
        if continuous:
            nodes = _restricted(wrench, phase_starts[j] / total, ends[j])
            node_linear = [nodes[i, 0:3] + x @ ca.reshape(nodes[i, 6:15], 3, 3) for i in range(block.n_nodes)]
            node_angular = [nodes[i, 3:6] + x @ ca.reshape(nodes[i, 15:24], 3, 3) for i in range(block.n_nodes)]
        else:  # the nodes are the samples
            node_linear = [linear[first_sample + i, :] for i in range(samples)]
            node_angular = [angular[first_sample + i, :] for i in range(samples)]
        for i in range(block.n_nodes):
            scaled = ca.reshape(z[block.forces][3 * n_legs * i : 3 * n_legs * (i + 1)], 3, n_legs).T  # rows: feet
            forces = scale * scaled
            moment = ca.sum1(ca.cross(contacts, forces, 2))
            if block.l_dot is not None:
                moment = moment - scale * z[block.l_dot][3 * i : 3 * i + 3].T
            eq += [(node_linear[i] - ca.sum1(forces)).T / scale, (node_angular[i] - moment).T / scale]
            for leg, frame in enumerate(frames):
                ineq.append(_contact_rows(frame, normals[leg, :], frictions[leg], scaled[leg, :], f_max, problem))
        if block.l_dot is not None:  # L_dot at the samples (its node values through sample_map)
            at_samples = ca.reshape(z[block.l_dot], 3, block.n_nodes).T
            if continuous:
                at_samples = ca.DM(block.sample_map) @ at_samples
            cost += ca.sumsqr(scale * at_samples - l_dot_ref[sample_rows, :])
            if continuous and problem.angular == "bounded":  # |L_dot - ref| <= bound at the samples
                offsets = ca.vec((at_samples - l_dot_ref[sample_rows, :] / scale).T)  # sample by sample
                ineq += [offsets - bound, -offsets - bound]
        first_sample += samples
    if problem.angular == "zero":
        cost += ca.sumsqr(l_dot_ref)
    n = z.shape[0]
    lb, ub = ca.SX(ca.DM.ones(n) * -ca.inf), ca.SX(ca.DM.ones(n) * ca.inf)
    if problem.angular == "bounded" and not continuous:  # a box on the L_dot variables (nodes: the samples)
        centres = ca.vec(l_dot_ref.T) / scale  # sample by sample, axis by axis
        columns = np.concatenate([np.arange(block.l_dot.start, block.l_dot.stop) for block in blocks])
        for i, column in enumerate(columns.tolist()):
            lb[column], ub[column] = centres[i] - bound, centres[i] + bound
    return {
        "r_eq": ca.vertcat(*eq),
        "r_in": ca.vertcat(*ineq),
        "cost": cost,
        "lb": lb,
        "ub": ub,
        "curve": com_points,
        "orientation": orientation_points,
        "l_dot_ref": l_dot_ref,
        "acc_a": acc_a,
        "acc_b": acc_b,
    }


def _wrench_curve(com_points, k: int, duration, mass):
    """:func:`.dynamics.wrench_curve` in symbols: the control points (2n - 1 rows, n = 2k) of
    w0 (columns 0-5) and of wx (columns 6-23, its 6 x 3 rows one after the other), w = w0 + wx x."""
    n = 2 * k
    selector = np.zeros(n + 1)
    selector[k] = 1.0  # b: the free point's weight
    second = n * (n - 1) / duration**2
    acc = second * (com_points[2:, :] - 2 * com_points[1:-1, :] + com_points[:-2, :])  # A, degree n - 2
    acc_b = (selector[2:] - 2.0 * selector[1:-1] + selector[:-2]).tolist()  # B / second, degree n - 2
    acc_g = acc - ca.repmat(ca.DM(GRAVITY_W).T, n - 1, 1)
    weights = product_weights(n, n - 2)
    elevate = ca.DM(elevation_matrix(n - 2, 2 * n - 2))
    rows = []
    lin_g, lin_b = elevate @ acc_g, elevate @ ca.DM(acc_b)
    for m in range(2 * n - 1):
        cross_aa, b_skew_a, b_skew_acc = ca.SX.zeros(1, 3), ca.SX.zeros(3, 3), ca.SX.zeros(3, 3)
        for i in range(max(0, m - (n - 2)), min(n, m) + 1):
            w = weights[m, i, m - i]
            cross_aa += w * ca.cross(com_points[i, :], acc_g[m - i, :], 2)
            if acc_b[m - i] != 0.0:
                b_skew_a += (w * acc_b[m - i] * second) * ca.skew(com_points[i, :])
            if selector[i] != 0.0:
                b_skew_acc += (w * selector[i]) * ca.skew(acc_g[m - i, :])
        wx_linear = (second * lin_b[m]) * ca.DM.eye(3)
        wx_angular = b_skew_a - b_skew_acc
        rows.append(mass * ca.horzcat(lin_g[m, :], cross_aa, _rows_flat(wx_linear), _rows_flat(wx_angular)))
    return ca.vertcat(*rows)


def _rows_flat(matrix):
    """A 3 x 3 matrix's rows one after the other, as one row."""
    return ca.horzcat(*[matrix[r, :] for r in range(3)])


def _restricted(points, s_start, s_end):
    """The control points of the Bezier ``points`` on [s_start, s_end] (normalized times), by
    de Casteljau as :func:`.bezier.restriction_matrix`: the part on [0, s_end], then its part
    from s_start / s_end."""
    return _split(_split(points, s_end)[0], s_start / s_end)[1]


def _split(points, s):
    """de Casteljau subdivision of symbolic control points (rows) at s: (left, right)."""
    n = points.shape[0] - 1
    left, right, work = [points[0, :]], [points[n, :]], points
    for _ in range(n):
        work = (1 - s) * work[:-1, :] + s * work[1:, :]
        left.append(work[0, :])
        right.append(work[work.shape[0] - 1, :])
    return ca.vertcat(*left), ca.vertcat(*right[::-1])


def _contact_rows(frame, normal, friction, force, f_max, problem: TransitionProblem):
    """One contact's rows of r_in, in :func:`.convex.contact_rows`' order."""
    t1, t2, n = frame
    rows = [t1 - friction * n, -t1 - friction * n, t2 - friction * n, -t2 - friction * n]
    values = [ca.dot(row, force) for row in rows]
    if problem.max_normal_force_n is not None:
        values.append(ca.dot(normal, force) - f_max)
    return ca.vertcat(*values)


def _contact_frame(normal):
    """:func:`.dynamics.contact_frame` in symbols (its helper axis chosen by ``if_else``)."""
    n = normal / ca.norm_2(normal)
    helper = ca.if_else(ca.fabs(n[0]) < 0.9, ca.DM([[1.0, 0.0, 0.0]]), ca.DM([[0.0, 1.0, 0.0]]))
    t1 = helper - n * ca.dot(helper, n)
    t1 = t1 / ca.norm_2(t1)
    return t1, ca.cross(n, t1), n


def _boundary_points(start, end, degree: int, duration):
    """Control points fixed by boundary derivatives (rows of ``start``, ``end``) over a
    symbolic duration: :func:`.bezier.boundary_maps` is linear in derivative r times T^r."""
    m_start, m_end = boundary_maps(start.shape[0], end.shape[0], degree, 1.0)
    powers_start = ca.vertcat(*[duration**r for r in range(start.shape[0])])
    powers_end = ca.vertcat(*[duration**r for r in range(end.shape[0])])
    scaled_start = start * ca.repmat(powers_start, 1, start.shape[1])
    scaled_end = end * ca.repmat(powers_end, 1, end.shape[1])
    return ca.mtimes(ca.DM(m_start), scaled_start) + ca.mtimes(ca.DM(m_end), scaled_end)


def _evaluate(points, s, duration, order: int):
    """The order-th time derivative of the Bezier with these control points at the times
    s * T (``s`` a column): one row per time."""
    degree = points.shape[0] - 1
    differences = points
    for _ in range(order):
        differences = differences[1:, :] - differences[:-1, :]
    n = degree - order
    basis = ca.horzcat(*[comb(n, i) * s**i * (1 - s) ** (n - i) for i in range(n + 1)])
    return (basis @ differences) * (factorial(degree) / factorial(n)) / duration**order
