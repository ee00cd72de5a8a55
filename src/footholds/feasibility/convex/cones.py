"""The contact-wrench-cone route: the convex QP of a problem with L_dot = 0 and no force bound,
solved in the CoM's free point x and as few forces as possible, exactly.

With L_dot = 0 the QP's cost is in x alone and a node's wrench W_k(x) = E_k x - b_k is affine
in it; the forces only have to exist. Where only some feet stand, they exist exactly when W_k
lies in those feet's contact wrench cone, ``H W <= 0``
(:func:`~..candidates.wrench_cone.cone_facets`), C-CROC's form. A cone costs milliseconds in
Qhull, so one is made per set of feet and kept: the feet of the phase with the fewest (the
"core", the stance feet while a leg swings), which every other phase of a transition stands on
too. Their nodes' rows are in x alone; at the nodes where another foot stands besides them (the
"extra" feet: the swing leg before lift-off and after touch-down), that foot's force is what a
candidate landing changes, so it stays a variable, as in the patch's wrench-space form
(:mod:`..candidates.wrench_space`). Three exact steps, each by DAQP (dense, active set):

1. the relaxation: x with the core nodes' rows only (a few hundred rows in 3 variables);
2. the extra feet's forces at its optimum, node by node: none where the core feet can exert
   the whole wrench, else the least push along the foot's normal, or else along each of its
   edges in turn, that leaves the rest in the core cone (the largest of the facets' lower bounds
   on its size, checked against every facet), else the least-norm forces by DAQP. Where they
   exist, the relaxation's optimum is the problem's;
3. otherwise the whole QP: x and the extra forces, with every node's rows.

The core feet's forces come from the cone's triangulation (each wrench in a simplicial cone of
six edges: one product with its inverse), and every node's wrench residual is checked. The answer
is exact: x is optimal for a relaxation or for the QP itself, and feasible with forces that are
returned. Where a step does not hold (DAQP does not solve, the QP is infeasible, a residual is
too large) the route gives up and PIQP decides on the QP with its forces: infeasible verdicts
stay PIQP's.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property, lru_cache

import daqp
import numpy as np

from ...caches import BoundedCache
from ..candidates.wrench_cone import cone_triangulation
from ..model.dynamics import (
    contact_matrix,
    friction_pyramid_generators,
    friction_pyramid_rows,
    phase_edges,
    skew,
    wrench_generators,
)
from ..qp.program import QPSolution
from ..status import Status

SOLVER = "cwc"
"""The ``solver`` of a result answered by this route (:attr:`TransitionResult.solver`)."""

RESIDUAL_TOLERANCE = 1e-9
"""Largest wrench residual |sum lambda v - W| accepted for a node's forces, in the QP's units
(forces and moments over m |g|)."""

PRIMAL_TOLERANCE = 1e-10
"""DAQP's primal feasibility tolerance on the facet rows (its default, 1e-6, would let the
wrenches leave the cones by that much)."""

_CONES: BoundedCache = BoundedCache(256, "convex.wrench_cones")


@dataclass(frozen=True)
class PhaseCone:
    """The contact wrench cone of some feet, moments about ``reference_w``.

    Attributes:
        legs: The feet, in the order of the generators' columns.
        feet: Each foot's (contact point, normal, friction coefficient): where it stands.
        reference_w: The point moments are taken about [m] (the first foot's contact).
        generators: (6, 4 n_legs) the unit-weight wrenches of the pyramid edges, leg by leg.
        edges: (n_legs, 4, 3) the edges themselves (unit normal force).
        facets: (F, 6) unit normals with ``facets @ w <= 0`` exactly on the cone.
        simplices: (S, 6) generator columns of each simplicial cone of its triangulation.
        inverses: (S, 6, 6) the inverse of each simplex's generator matrix.
    """

    legs: tuple[str, ...]
    feet: tuple
    reference_w: np.ndarray
    generators: np.ndarray
    edges: np.ndarray
    facets: np.ndarray
    simplices: np.ndarray
    inverses: np.ndarray

    def turned(self, origin_w: np.ndarray) -> np.ndarray:
        """T with w_ref = T w_o: a wrench's moment about ``origin_w`` taken about the reference."""
        turn = np.eye(6)
        turn[3:, :3] = skew(np.asarray(origin_w, dtype=float) - self.reference_w)  # [r]x f + m, r = o - ref
        return turn

    def weights(self, wrenches: np.ndarray, tolerance: np.ndarray | None = None) -> np.ndarray:
        """(K, 4 n_legs) edge weights >= 0 exerting each of ``wrenches`` (K, 6, moments about the
        reference) from a simplex holding it; NaN rows where none does. ``tolerance`` (K,): how
        far below zero a weight may be (default :func:`residual_tolerance` of the wrenches)."""
        if tolerance is None:
            tolerance = residual_tolerance(wrenches)
        out, inside = self._weights(wrenches, tolerance)
        out[~inside] = np.nan
        return out

    def _weights(self, wrenches: np.ndarray, tolerance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`weights` without its NaN rows, (K,) whether a simplex holds each wrench)."""
        count = len(wrenches)
        lambdas = (self._stacked_inverses @ wrenches.T).reshape(6, len(self.simplices), count)  # (6, S, K)
        inside = _MIN(lambdas, axis=0) >= -tolerance  # (S, K)
        nodes = np.arange(count)
        chosen = inside.argmax(axis=0)
        out = np.zeros((count, self.generators.shape[1]))
        out[nodes[:, None], self.simplices[chosen]] = np.maximum(lambdas[:, chosen, nodes].T, 0.0)
        return out, inside[chosen, nodes]

    def forces(self, weights: np.ndarray) -> np.ndarray:
        """(K, n_legs, 3) the feet's forces of edge ``weights`` (K, 4 n_legs)."""
        return (weights @ self._edge_map).reshape(len(weights), len(self.legs), 3)

    @cached_property
    def _stacked_inverses(self) -> np.ndarray:
        """(6 S, 6) the inverses' rows, row i of every simplex's before row i + 1's."""
        return np.ascontiguousarray(self.inverses.transpose(1, 0, 2).reshape(-1, 6))

    @cached_property
    def _edge_map(self) -> np.ndarray:
        """(4 n_legs, 3 n_legs) edge weights to forces: each leg's edges, block by block."""
        n = len(self.legs)
        out = np.zeros((4 * n, 3 * n))
        for i, edges in enumerate(self.edges):
            out[4 * i : 4 * i + 4, 3 * i : 3 * i + 3] = edges
        return out


_MAX, _MIN = np.maximum.reduce, np.minimum.reduce  # NumPy's max and min without their Python wrappers


def residual_tolerance(wrenches: np.ndarray) -> np.ndarray:
    """(K,) :data:`RESIDUAL_TOLERANCE` scaled by each wrench's largest entry (at least 1)."""
    return RESIDUAL_TOLERANCE * np.maximum(1.0, _MAX(np.abs(wrenches), axis=1, initial=0.0))


def _feet(phase, legs, friction: float) -> tuple:
    """Where each of ``legs`` stands in ``phase``: (contact point, normal, friction) tuples."""
    return tuple(
        (tuple(phase.contacts[leg].tolist()), tuple(phase.normals[leg].tolist()), phase.friction_of(leg, friction))
        for leg in legs
    )


def _stands_on(phase, core, legs: tuple[str, ...], friction: float) -> bool:
    """Whether ``legs`` stand in ``phase`` where they stand in the phase ``core``: the same points,
    normals and frictions."""
    for leg in legs:
        point, normal = phase.contacts.get(leg), phase.normals.get(leg)
        if point is None:
            return False
        core_point, core_normal = core.contacts[leg], core.normals[leg]
        if point is not core_point and point.tolist() != core_point.tolist():
            return False
        if normal is not core_normal and normal.tolist() != core_normal.tolist():
            return False
        if phase.friction_of(leg, friction) != core.friction_of(leg, friction):
            return False
    return True


def phase_cone(phase, friction: float) -> PhaseCone | None:
    """The kept cone of ``phase``'s feet (``friction`` for the feet without their own), made when
    absent; None where it is not full-dimensional (feet on a line, two feet or fewer) or has no
    triangulation."""
    legs = phase.legs
    normals = np.array([phase.normals[leg] for leg in legs])
    key = (
        legs,
        phase.contact_points_w.tobytes(),
        normals.tobytes(),
        tuple(phase.friction_of(leg, friction) for leg in legs),
    )
    if key not in _CONES:
        _CONES.put(key, _made_cone(phase, friction, _feet(phase, legs, friction)))
    return _CONES[key]


def _made_cone(phase, friction: float, feet: tuple) -> PhaseCone | None:
    reference = np.array(phase.contact_points_w[0], dtype=float)
    edges, generators = phase_edges(phase, friction), wrench_generators(phase, friction, reference)
    try:
        made = cone_triangulation(generators.T)
    except ValueError:
        return None
    if made is None or len(made[1]) == 0:
        return None
    facets, simplices = made
    inverses = np.linalg.inv(generators.T[simplices].transpose(0, 2, 1))  # columns: each simplex's generators
    for array in (reference, generators, edges, facets, simplices, inverses):
        array.setflags(write=False)
    return PhaseCone(phase.legs, feet, reference, generators, edges, facets, simplices, inverses)


def solve_by_cones(build, time_limit_s: float | None = None) -> QPSolution | None:
    """``build``'s QP (:func:`~.build.build_convex`) solved by the route (module doc), as a
    :class:`QPSolution` whose z holds x and forces at every node; None where the route does not
    apply (L_dot not zero, a force bound, a QP with other variables or rows, a phase that does
    not stand on the fewest-feet phase's feet, a cone that is not full-dimensional) or gives up."""
    start = time.perf_counter()
    if not _applies(build):
        return None
    problem, terms, blocks = build.problem, build.x_terms, build.blocks
    core = min(range(len(blocks)), key=lambda j: len(blocks[j].legs))
    cone = phase_cone(problem.phases[core], problem.friction)
    others = (phase for j, phase in enumerate(problem.phases) if j != core)
    if cone is None or any(
        not _stands_on(phase, problem.phases[core], cone.legs, problem.friction) for phase in others
    ):
        return None
    layout = _layout(blocks, cone.legs)
    turn = cone.turned(build.origin_w)
    facets = cone.facets @ turn  # moments about the build's origin
    e, b = terms.a_eq_x.reshape(-1, 6, 3), terms.b_eq.reshape(-1, 6)  # W_k = e_k x - b_k at every node
    p, q = terms.p_x, terms.q[:3]  # the cost is in x alone (_applies)
    x_lower, x_upper = np.maximum(terms.lb[:3], -INFINITY), np.minimum(terms.ub[:3], INFINITY)
    rows, bounds = _facet_rows(facets, e[layout.plain]), _facet_bounds(facets, b[layout.plain])
    relaxed = _daqp(p, q, rows, bounds, x_lower, x_upper)  # the nodes with extra feet left out
    if relaxed is None:
        return None
    x, iterations = relaxed
    extra = _ExtraFeet.of(problem, layout, build.origin_w)
    node_wrenches = e @ x - b
    carried = extra.carried(facets, node_wrenches, residual_tolerance(node_wrenches))
    if carried is None:  # the extra feet cannot carry the relaxation's optimum: x and their forces too
        extra_rows, extra_bounds = extra.rows(facets, e, b, extra.node)
        n = extra_rows.shape[1]
        full_p = np.zeros((n, n))
        full_p[:3, :3] = p
        free = np.full(n - 3, INFINITY)
        solved = _daqp(
            full_p,
            np.r_[q, np.zeros(n - 3)],
            np.vstack([np.c_[rows, np.zeros((len(rows), n - 3))], extra_rows]),
            np.r_[bounds, extra_bounds],
            np.r_[x_lower, -free],
            np.r_[x_upper, free],
        )
        if solved is None:
            return None
        x, carried = solved[0][:3], (solved[0][3:].reshape(-1, 3), solved[1])
        node_wrenches = e @ x - b
    forces, more = carried
    exerted = node_wrenches - extra.wrenches(forces, len(b))  # what the core feet exert
    wrenches = exerted @ turn.T  # about the reference
    tolerance = residual_tolerance(wrenches)
    weights, inside = cone._weights(wrenches, tolerance)
    if not inside.all() or not _exerted(weights, cone.generators, wrenches, tolerance):
        return None
    z = np.zeros(len(terms.q))
    z[:3] = x
    z[layout.core_z] = cone.forces(weights)
    z[layout.extra_z] = forces
    elapsed = time.perf_counter() - start
    status = Status.TIME_LIMIT if time_limit_s is not None and elapsed > time_limit_s else Status.OPTIMAL
    return QPSolution(status, z if status == Status.OPTIMAL else None, SOLVER, elapsed, iterations + more)


@dataclass(frozen=True)
class _Layout:
    """Where a structure's nodes and forces live, for core feet ``legs`` (cached per structure).

    Attributes:
        plain: The nodes where only the core feet stand: a slice where they are consecutive, else
            their indices.
        core_z: (K, n_core, 3) the core feet's force entries of z, node by node.
        slots: (phase, leg, first node, last node + 1) of each extra foot's forces, in order.
        extra_z: (V, 3) their entries of z, in that order.
        extra_node, extra_slot: (V,) the node and the slot of each of those forces.
        alone: (V,) whether it is the only extra foot at its node.
    """

    plain: slice | np.ndarray
    core_z: np.ndarray
    slots: tuple[tuple[int, str, int, int], ...]
    extra_z: np.ndarray
    extra_node: np.ndarray
    extra_slot: np.ndarray
    alone: np.ndarray


_LAYOUTS: BoundedCache = BoundedCache(64, "convex.wrench_cone_layouts")


def _layout(blocks, core_legs: tuple[str, ...]) -> _Layout:
    key = (core_legs, tuple((b.legs, b.n_nodes, b.forces.start) for b in blocks))
    if key in _LAYOUTS:
        return _LAYOUTS[key]
    plain, core_z, slots, extra_z, first = [], [], [], [], 0
    for j, block in enumerate(blocks):
        entries = block.forces.start + np.arange(block.n_nodes * len(block.legs) * 3).reshape(block.n_nodes, -1, 3)
        core_z.append(entries[:, [block.legs.index(leg) for leg in core_legs]])
        others = [i for i, leg in enumerate(block.legs) if leg not in core_legs]
        plain.append(np.full(block.n_nodes, not others))
        for i in others:
            slots.append((j, block.legs[i], first, first + block.n_nodes))
            extra_z.append(entries[:, i])
        first += block.n_nodes
    node = np.array([k for _, _, first, stop in slots for k in range(first, stop)], dtype=int)
    plain = np.flatnonzero(np.concatenate(plain))
    if len(plain) and plain[-1] - plain[0] == len(plain) - 1:
        plain = slice(int(plain[0]), int(plain[-1]) + 1)
    layout = _Layout(
        plain,
        np.concatenate(core_z),
        tuple(slots),
        np.concatenate(extra_z) if extra_z else np.zeros((0, 3), dtype=int),
        node,
        np.repeat(np.arange(len(slots)), [stop - first for _, _, first, stop in slots]).astype(int),
        np.bincount(node)[node] == 1 if len(node) else np.zeros(0, dtype=bool),
    )
    return _LAYOUTS.put(key, layout)


def _applies(build) -> bool:
    """L_dot = 0, no force bound, and a QP in x (z[:3], the only variables in the cost and the
    bounds) and the blocks' forces, whose rows are their dynamics (every equality) and pyramids
    (what the QP's structure decides, kept per structure)."""
    problem, blocks = build.problem, build.blocks
    if problem.angular != "zero" or problem.max_normal_force_n is not None or len(build.x_terms.q) < 3:
        return False
    key = (build.x_terms.shapes, tuple((b.legs, b.n_nodes, b.forces.start, b.l_dot is None) for b in blocks))
    if key not in _APPLIES:
        _APPLIES.put(key, _structure_applies(problem, build.qp, blocks))
    return _APPLIES[key]


_APPLIES: BoundedCache = BoundedCache(64, "convex.wrench_cone_structures")


def _structure_applies(problem, qp, blocks) -> bool:
    g, cost = qp.G.tocsc(copy=False), qp.P.tocsc(copy=False)
    if g.indptr[3] != g.indptr[0] or cost.indptr[3] != cost.nnz or np.any(cost.indices[: cost.nnz] >= 3):
        return False
    if np.any(qp.q[3:]) or qp.lb[3:].max(initial=-np.inf) > -np.inf or qp.ub[3:].min(initial=np.inf) < np.inf:
        return False
    stops = np.cumsum([6 * block.n_nodes for block in blocks]).tolist()
    if stops[-1] != qp.A_eq.shape[0] or any(
        (block.dynamics_rows.start, block.dynamics_rows.stop) != (stop - 6 * block.n_nodes, stop)
        for block, stop in zip(blocks, stops)
    ):  # every equality is a node's dynamics, in block order (the route reads A_eq's rows so)
        return False
    return all(block.legs == phase.legs and block.l_dot is None for block, phase in zip(blocks, problem.phases))


def _facet_rows(facets: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Rows on x of ``facets @ (e_k x - b_k) <= 0`` at every node of ``e`` (K, 6, 3)."""
    return (facets @ e).reshape(-1, 3)


def _facet_bounds(facets: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Their right-hand sides, ``facets @ b_k``."""
    return (b @ facets.T).ravel()


INFINITY = 1e30
"""DAQP's infinite bound."""


def _daqp(p, q, a, upper, lower_z, upper_z) -> tuple[np.ndarray, int] | None:
    """DAQP's minimizer of 1/2 z'Pz + q'z s.t. a z <= upper and lower_z <= z <= upper_z, with its
    iterations; None unless it reports an optimum."""
    bounds_up = np.concatenate([upper_z, upper])
    bounds_low = np.concatenate([lower_z, np.full(len(upper), -INFINITY)])
    z, _, flag, info = daqp.solve(
        np.ascontiguousarray(p),
        np.ascontiguousarray(q, dtype=float),
        np.ascontiguousarray(a),
        bounds_up,
        bounds_low,
        np.zeros(len(bounds_up), dtype=np.int32),
        primal_tol=PRIMAL_TOLERANCE,
    )
    return (np.asarray(z), int(info["iterations"])) if flag == 1 else None


@dataclass(frozen=True)
class _ExtraFeet:
    """The feet standing besides the core feet in the phases that stand on them: their forces,
    one per foot and node (3 variables each, in the QP's units), and the core feet exert what
    remains of each node's wrench.

    Attributes:
        node: (V,) each extra force's node (in block order), slot by slot (:class:`_Layout`).
        alone: (V,) whether it is the only extra foot at its node.
        slot: (V,) its slot (a foot in a phase): the row of the per-slot arrays below.
        arms: (slots, 6, 3) the foot's wrench map [I; [p - o]x], moments about the build's origin o.
        pyramids: (slots, 4, 3) its pyramid rows (G f <= 0).
        pushes: (slots, 5, 3) directions inside its pyramid: the normal and the four edges.
        push_wrenches: (slots, 6, 5) the wrench of a unit push along each.
    """

    node: np.ndarray
    alone: np.ndarray
    slot: np.ndarray
    arms: np.ndarray
    pyramids: np.ndarray
    pushes: np.ndarray
    push_wrenches: np.ndarray

    @classmethod
    def of(cls, problem, layout: _Layout, origin_w: np.ndarray) -> _ExtraFeet:
        points, pyramids, pushes = [], [], []
        for j, leg, _, _ in layout.slots:
            phase = problem.phases[j]
            pyramid, push = _pyramid(tuple(phase.normals[leg].tolist()), phase.friction_of(leg, problem.friction))
            points.append(phase.contacts[leg])
            pyramids.append(pyramid)
            pushes.append(push)
        relative = np.reshape(points, (-1, 3)) - origin_w
        arms = contact_matrix(relative).reshape(6, -1, 3).transpose(1, 0, 2)  # each foot's [I; [p - o]x]
        pushes = np.array(pushes).reshape(-1, 5, 3)
        wrenches = arms @ pushes.transpose(0, 2, 1)
        return cls(layout.extra_node, layout.alone, layout.extra_slot, arms, np.array(pyramids), pushes, wrenches)

    def rows(self, facets: np.ndarray, e: np.ndarray, b: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rows on (x, the forces at the nodes ``at``) of ``facets @ (e_k x - b_k - sum A f) <= 0``
        at each node of ``at`` and of those forces' pyramids, with their bounds; the forces in
        the order of :attr:`node`."""
        at = np.unique(at)
        chosen = np.flatnonzero(np.isin(self.node, at))
        n_f, n_at, count = len(facets), len(at), len(chosen)
        rows = np.zeros((n_at * n_f + 4 * count, 3 + 3 * count))
        rows[: n_at * n_f, :3] = (facets @ e[at]).reshape(-1, 3)
        columns = 3 + 3 * np.arange(count)[:, None] + np.arange(3)  # (count, 3)
        facet_rows = np.searchsorted(at, self.node[chosen])[:, None] * n_f + np.arange(n_f)  # (count, F)
        slots = self.slot[chosen]
        rows[facet_rows[:, :, None], columns[:, None, :]] = -(facets @ self.arms[slots])
        pyramid_rows = n_at * n_f + 4 * np.arange(count)[:, None] + np.arange(4)
        rows[pyramid_rows[:, :, None], columns[:, None, :]] = self.pyramids[slots]
        return rows, np.r_[(b[at] @ facets.T).ravel(), np.zeros(4 * count)]

    def carried(
        self, facets: np.ndarray, wrenches: np.ndarray, tolerances: np.ndarray
    ) -> tuple[np.ndarray, int] | None:
        """(V, 3) forces of the extra feet with which the core feet exert the rest of
        ``wrenches`` (every node's, moments about the origin; ``tolerances``: their
        :func:`residual_tolerance`), and DAQP's iterations; None where there are none.

        Zero where the core feet can exert the whole wrench. Else, where the node has one extra
        foot, the least push along its normal, or else along each of its edges in turn, that
        leaves the rest in the core cone (its size the largest of the lower bounds of the facets
        it climbs, checked against every facet); the nodes left, by DAQP (the least-norm forces).
        """
        forces = np.zeros((len(self.node), 3))
        if not len(self.node):
            return forces, 0
        node_wrenches, tolerance = wrenches[self.node], tolerances[self.node]
        residual = node_wrenches @ facets.T  # (V, F): > 0 where the core cone is left
        open_ = _MAX(residual, axis=1) > tolerance
        tried = np.flatnonzero(open_ & self.alone)
        slots, need = self.slot[tried], residual[tried].T  # (F, T)
        for push in range(5):  # along the normal, else the edges in turn: the first push that fits
            if not len(tried):
                break
            slopes = facets @ self.push_wrenches[slots, :, push].T  # a push a leaves need - a slope
            ratio = np.divide(need, slopes, out=np.zeros(slopes.shape), where=slopes > 0.0)
            low = _MAX(ratio, axis=0, initial=0.0)  # (T,): the least push that meets every facet it climbs
            fits = _MAX(need - slopes * low, axis=0) <= tolerance[tried]  # and every other facet
            every = fits.all()
            fit = slice(None) if every else fits
            forces[tried[fit]] = low[fit, None] * self.pushes[slots[fit], push]
            open_[tried[fit]] = False
            if every:
                break
            tried, slots, need = tried[~fits], slots[~fits], need[:, ~fits]
        if not open_.any():
            return forces, 0
        at = np.unique(self.node[open_])
        rows, bounds = self.rows(facets, np.zeros((len(wrenches), 6, 3)), -wrenches, at)
        free = np.full(rows.shape[1] - 3, INFINITY)
        solved = _daqp(np.eye(len(free)), np.zeros(len(free)), rows[:, 3:], bounds, -free, free)
        if solved is None:
            return None
        forces[np.isin(self.node, at)] = solved[0].reshape(-1, 3)
        return forces, solved[1]

    def wrenches(self, forces: np.ndarray, n_nodes: int) -> np.ndarray:
        """(n_nodes, 6): at every node, the wrench the extra feet's ``forces`` (V, 3) exert."""
        out = np.zeros((n_nodes, 6))
        exerted = (self.arms[self.slot] @ forces[:, :, None])[:, :, 0]
        if self.alone.all():
            out[self.node] = exerted
        else:
            np.add.at(out, self.node, exerted)
        return out


@lru_cache(maxsize=1024)
def _pyramid(normal: tuple[float, float, float], friction: float) -> tuple[np.ndarray, np.ndarray]:
    """A foot's pyramid rows (G f <= 0, (4, 3)) and its pushes (the normal and the edges, (5, 3)),
    read-only."""
    rows = friction_pyramid_rows(normal, friction)
    push = np.vstack([np.asarray(normal, dtype=float), friction_pyramid_generators(normal, friction)])
    rows.setflags(write=False)
    push.setflags(write=False)
    return rows, push


def _exerted(weights: np.ndarray, generators: np.ndarray, wrenches: np.ndarray, tolerance: np.ndarray) -> bool:
    """Whether every row of ``weights`` exerts its wrench to within ``tolerance`` (K,)."""
    return bool((_MAX(np.abs(weights @ generators.T - wrenches), axis=1, initial=0.0) <= tolerance).all())
