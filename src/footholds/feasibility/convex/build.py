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
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import StrEnum
from functools import cached_property

import numpy as np

from ...caches import BoundedCache
from ...validation import choice, frozen_array, replaced
from ..model.bezier import Bezier, BoundaryCurve
from ..model.dynamics import GRAVITY_MPS2
from ..problem import TransitionProblem
from ..qp.program import QuadraticProgram
from ..qp.sparse import Rows, dense_columns
from .rows import Cost, PhaseBlock, bound_rows, dynamics_rows, phase_contact_rows
from .terms import (
    TRAJECTORY_TERMS,
    TrajectoryTerms,
    compute_trajectory_terms,
    trajectory_key,
)


class BuildMethod(StrEnum):
    """How :func:`build_convex` computes a QP's numbers (the same numbers to rounding either way)."""

    AUTO = "auto"
    """NumPy, or the structure's assembler for a problem whose foothold-free terms are not
    cached and whose structure was met before (see :func:`build_convex`)."""
    NUMPY = "numpy"
    """From the cached (or computed) :func:`.terms.trajectory_terms` and NumPy rows."""
    ASSEMBLED = "assembled"
    """From the structure's CasADi :class:`.assembly.Assembler` (made now if absent)."""


@dataclass(frozen=True)
class XTerms:
    """A QP's vectors and its terms in the CoM's free point x (its first three variables),
    dense, read without its sparse matrices.

    Attributes:
        a_eq_x: (equality rows, 3) A_eq's x columns.
        p_x: (3, 3) P's x block.
        q, b_eq, lb, ub: The QP's vectors (:class:`~..qp.program.QuadraticProgram`).
        shapes: A_eq's shape, G's shape and P's number of entries.
    """

    a_eq_x: np.ndarray
    p_x: np.ndarray
    q: np.ndarray
    b_eq: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    shapes: tuple


@dataclass(frozen=True)
class ConvexBuild:
    """The QP of a problem and everything needed to read its solution back.

    ``method`` says which path computed the numbers: :attr:`BuildMethod.NUMPY` or
    :attr:`BuildMethod.ASSEMBLED`. An assembled build makes its QP's sparse matrices at the
    first read of :attr:`qp` (a solver that needs only the vectors and the terms in x, as the
    contact-wrench-cone route, never pays for them: :attr:`x_terms`).
    """

    problem: TransitionProblem
    made_qp: Callable[[], QuadraticProgram] = field(repr=False, compare=False)
    curve: BoundaryCurve
    orientation: Bezier
    blocks: tuple[PhaseBlock, ...]
    sample_times_s: tuple[np.ndarray, ...]
    l_dot_ref: tuple[np.ndarray, ...]
    scale_n: float
    origin_w: np.ndarray
    acceleration: tuple[tuple[np.ndarray, np.ndarray], ...]
    build_time_s: float
    method: BuildMethod = BuildMethod.NUMPY
    made_x_terms: Callable[[], XTerms] | None = field(default=None, repr=False, compare=False)

    def replace(self, **changes) -> ConvexBuild:
        """A copy with some fields changed that keeps what was made at a first read (the QP,
        :attr:`x_terms`), as ``dataclasses.replace`` would not.

        Raises:
            TypeError: A change names no field.
        """
        return replaced(self, changes)

    @cached_property
    def qp(self) -> QuadraticProgram:
        """The QP (:mod:`..qp.program`'s form), made at its first read."""
        return self.made_qp()

    @cached_property
    def x_terms(self) -> XTerms:
        """The QP's vectors and terms in x (:class:`XTerms`), without its sparse matrices
        where the build can give them so."""
        if self.made_x_terms is not None:
            return self.made_x_terms()
        qp = self.qp
        a_eq, p = qp.A_eq.tocsc(copy=False), qp.P.tocsc(copy=False)
        a_eq_x = dense_columns(a_eq.indptr, a_eq.indices, a_eq.data, a_eq.shape[0], 3)
        p_x = dense_columns(p.indptr, p.indices, p.data, p.shape[0], 3)[:3]
        return XTerms(a_eq_x, p_x, qp.q, qp.b_eq, qp.lb, qp.ub, (a_eq.shape, qp.G.shape, p.nnz))


def build_convex(problem: TransitionProblem, method: BuildMethod | str = BuildMethod.AUTO) -> ConvexBuild:
    """Assemble the QP of the convex formulation (no solver involved).

    The matrices' sparsity patterns depend only on the problem's structure
    (:func:`structure_key`); they are computed once per structure, after which a build only
    computes the values. With ``method="auto"`` those come from NumPy (the trajectory terms
    and the contact rows), or, for a problem whose foothold-free terms are not cached and whose
    structure was met before (a planner's every cycle), from the structure's
    :class:`.assembly.Assembler`: the same numbers to rounding, in one call instead of ~100.
    A structure met once is remembered; met twice, its assembler is made (CasADi's symbolic
    set-up is not paid for a one-off problem). :func:`footholds.clear_caches` forgets that
    history. ``method="numpy"`` or ``"assembled"`` takes that path whatever the history.

    Raises:
        ProblemError: ``method`` is not one of :class:`BuildMethod`.
    """
    start = time.perf_counter()
    if method is not BuildMethod.AUTO:
        method = BuildMethod(choice(method, "method", tuple(BuildMethod)))
    trajectory = trajectory_key(problem)
    terms = TRAJECTORY_TERMS.get(trajectory)
    key = assembly_key(problem)
    if method is BuildMethod.ASSEMBLED:
        assembler = _ASSEMBLERS.get(key) or _ASSEMBLERS.put(key, _make_assembler(problem, terms, trajectory))
        return _assembled_build(problem, assembler, start)
    # Only "auto" builds of problems whose terms are not cached count as meeting the structure
    # (a numpy build by request, or from cached terms, leaves the history as it is).
    counted = method is BuildMethod.AUTO and terms is None
    assembler = _ASSEMBLERS.get(key) if counted else None
    if assembler:
        return _assembled_build(problem, assembler, start)
    if terms is None:
        terms = TRAJECTORY_TERMS.put(trajectory, compute_trajectory_terms(problem))
    build = _numpy_build(problem, terms, start)
    if counted:  # met once: remembered (False); met twice: its assembler is made
        _ASSEMBLERS.put(key, False if assembler is None else _assembler_for(problem, build.blocks, terms))
    return build


def _make_assembler(problem: TransitionProblem, terms: TrajectoryTerms | None, trajectory: bytes):
    """A structure's assembler made from ``problem`` (its patterns from a NumPy build)."""
    if terms is None:
        terms = TRAJECTORY_TERMS.put(trajectory, compute_trajectory_terms(problem))
    return _assembler_for(problem, _numpy_build(problem, terms, 0.0).blocks, terms)


def _assembler_for(problem: TransitionProblem, blocks, terms: TrajectoryTerms):
    # CasADi is a heavy import: made only with the first assembler (a one-off problem never loads it).
    from .assembly import make_assembler

    return make_assembler(problem, blocks, _PATTERNS[structure_key(problem, terms)])


def _numpy_build(problem: TransitionProblem, terms: TrajectoryTerms, start: float) -> ConvexBuild:
    """:func:`build_convex` from the problem's foothold-free ``terms``, by NumPy."""
    scale, origin = terms.scale_n, terms.origin_w
    tracked = problem.angular != "zero"
    continuous = problem.constraints == "continuous"

    blocks, eq, ineq, lower, upper = [], Rows(), Rows(), [], []
    cost = Cost(terms.x_quad, terms.x_lin, terms.constant)
    offset = 3
    for j, (phase, (w0, wx, sample_map), ref) in enumerate(zip(problem.phases, terms.nodes, terms.l_dot_ref)):
        n_nodes, n_legs = w0.shape[0], len(phase.legs)
        forces = slice(offset, offset + 3 * n_legs * n_nodes)
        l_dot = slice(forces.stop, forces.stop + 3 * n_nodes) if tracked else None
        offset = l_dot.stop if tracked else forces.stop
        eq_start, ineq_start = eq.height, ineq.height
        eq.add(*dynamics_rows(phase.contact_points_w - origin, w0, wx, forces, l_dot, scale))
        ineq.add(*phase_contact_rows(problem, phase, n_nodes, forces, scale))
        blocks.append(
            PhaseBlock(
                phase.legs,
                n_nodes,
                forces,
                l_dot,
                sample_map,
                slice(eq_start, eq.height),
                slice(ineq_start, ineq.height),
            )
        )
        if tracked:
            cost.add_tracking(l_dot, *terms.tracking[j])  # computed at the first tracked problem only
            if problem.angular == "bounded":
                bound = problem.angular_bound_nm / scale
                if continuous:
                    ineq.add(*bound_rows(l_dot, sample_map, ref / scale, bound))
                else:  # nodes are the samples: a box on the variables
                    lower.append((l_dot, ref.reshape(-1) / scale - bound))
                    upper.append((l_dot, ref.reshape(-1) / scale + bound))
        else:
            cost.constant += float(np.sum(ref**2))  # L_dot = 0: the tracking term is a constant

    hessian, q = cost.rows(offset)
    key = structure_key(problem, terms)
    patterns = _PATTERNS.get_or_make(
        key, lambda: (eq.pattern(offset), ineq.pattern(offset), hessian.pattern(offset, n_rows=offset))
    )
    a_eq, g, p = (pattern.matrix(rows.values()) for pattern, rows in zip(patterns, (eq, ineq, hessian)))
    lb, ub = np.full(offset, -np.inf), np.full(offset, np.inf)
    for cols, value in lower:
        lb[cols] = value
    for cols, value in upper:
        ub[cols] = value
    qp = QuadraticProgram(p, q, a_eq, eq.right_hand_side(), g, ineq.right_hand_side(), lb, ub, cost.constant)
    return ConvexBuild(
        problem,
        lambda: qp,
        terms.curve,
        terms.orientation,
        tuple(blocks),
        terms.sample_times_s,
        terms.l_dot_ref,
        scale,
        origin,
        terms.acceleration,
        time.perf_counter() - start,
    )


_PATTERNS = BoundedCache(64, "convex.patterns")
"""The sparsity patterns of A_eq, G and P per problem structure."""


_ASSEMBLERS = BoundedCache(64, "convex.assemblers")
"""Per structure met by a build without cached terms: False after the first such build, its
:class:`.assembly.Assembler` from the second (a one-off problem does not pay for its symbolic
set-up)."""


def assembly_key(problem: TransitionProblem) -> tuple:
    """What a structure's :class:`.Assembler` depends on besides the problem's numbers."""
    return (
        problem.angular,
        problem.constraints,
        problem.max_normal_force_n is None,
        len(problem.boundary),
        problem.samples_per_phase,
        tuple(len(phase.legs) for phase in problem.phases),
    )


def clear_assemblers() -> None:
    """Forget every structure's assembler: the next problem of a structure met new is built by
    NumPy, and the one after makes the assembler again."""
    _ASSEMBLERS.clear()


def _assembled_build(problem: TransitionProblem, assembler, start: float) -> ConvexBuild:
    """:func:`build_convex` by the structure's assembler."""
    values = assembler(problem)

    def made_qp() -> QuadraticProgram:
        a_eq, g, p = assembler.matrices(values)
        return QuadraticProgram(
            p, values["q"], a_eq, values["b_eq"], g, values["h"], values["lb"], values["ub"], float(values["r"][0])
        )

    k, duration = len(problem.boundary), problem.duration_s
    curve = BoundaryCurve(_frozen_rows(values["curve"]), k, duration)
    orientation = Bezier._trusted(_frozen_rows(values["orientation"]), duration)  # from a valid problem
    l_dot_ref, acc_a, acc_b = _frozen_rows(values["l_dot_ref"]), _frozen_rows(values["acc_a"]), values["acc_b"]
    acc_b.setflags(write=False)
    phases = assembler.phase_samples
    blocks = tuple(
        block if block.legs == phase.legs else replace(block, legs=phase.legs)
        for block, phase in zip(assembler.blocks, problem.phases)
    )
    return ConvexBuild(
        problem,
        made_qp,
        curve,
        orientation,
        blocks,
        tuple(problem.sample_times_s()),
        tuple(l_dot_ref[i:j] for i, j in phases),
        problem.mass_kg * GRAVITY_MPS2,
        frozen_array(problem.initial.com),
        tuple((acc_a[i:j], acc_b[i:j]) for i, j in phases),
        time.perf_counter() - start,
        BuildMethod.ASSEMBLED,
        lambda: XTerms(
            *assembler.x_columns(values), values["q"], values["b_eq"], values["lb"], values["ub"], assembler.shapes
        ),
    )


def _frozen_rows(column_major: np.ndarray) -> np.ndarray:
    """A (rows, 3) matrix from CasADi's column-major values, read-only."""
    matrix = column_major.reshape(3, -1).T
    matrix.setflags(write=False)
    return matrix


def structure_key(problem: TransitionProblem, terms: TrajectoryTerms) -> tuple:
    """What the QP's sparsity pattern depends on: the modes, the force bound's presence, the
    samples, and per phase the number of feet and of constraint nodes."""
    return (
        problem.angular,
        problem.constraints,
        problem.max_normal_force_n is None,
        problem.samples_per_phase,
        tuple(len(phase.legs) for phase in problem.phases),
        tuple(w0.shape[0] for w0, _, _ in terms.nodes),
    )
