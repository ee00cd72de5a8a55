"""One sub-horizon's QP for many candidate footholds of one leg: the candidate's entries located
in the sparse data once, rewritten per candidate, and the steps that settle candidates without
their own QP (see :mod:`.evaluator` for the whole story).

A :class:`SubhorizonQP` exposes what it settled and how (:attr:`SubhorizonQP.settled`,
:attr:`SubhorizonQP.relaxation`, :attr:`SubhorizonQP.relaxation_infeasible`, :attr:`SubhorizonQP.anchored`,
:attr:`SubhorizonQP.wrench_space_ready`, :attr:`SubhorizonQP.forces_qp_ready`) so that tests and benchmarks can see which path ran.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property
from types import MappingProxyType

import numpy as np

from ..convex.build import build_convex
from ..convex.rows import contact_rows, scaled_force_bound
from ..convex.terms import trajectory_terms
from ..problem import TransitionProblem
from ..qp.backends import PIQP_REGULARIZATION_FLOOR, piqp_solver, piqp_status, solve_qp
from ..qp.program import QuadraticProgram
from ..qp.sparse import data_positions
from ..status import SettledBy, Status
from .carried import TouchedPhase, carried_in_all, carrying_in_all
from .partial import PartialRelaxation, dropped_wrenches, partial_relaxation
from .wrench_space import WrenchSpaceSolver, wrench_space_qp

_SKEW_ENTRIES = (np.array([0, 0, 1, 1, 2, 2]), np.array([1, 2, 0, 2, 0, 1]))
"""The off-diagonal (row, column) entries of a 3x3 cross-product matrix."""


_ARM_COMPONENT, _ARM_SIGN = np.array([2, 1, 2, 0, 1, 0]), np.array([1.0, -1.0, -1.0, 1.0, 1.0, -1.0])
"""-[d]x at _SKEW_ENTRIES is d[_ARM_COMPONENT] * _ARM_SIGN."""


class UpdatableQP:
    """A QP whose candidate entries are rewritten in place and re-solved by a PIQP solver set
    up once for it (numeric refactorization only)."""

    def __init__(self, qp: QuadraticProgram, eq_positions: np.ndarray, g_positions: np.ndarray) -> None:
        self.qp, self.eq_positions, self.g_positions = qp, eq_positions, g_positions
        self.solver = piqp_solver(qp, REGULARIZATION)
        self.a_eq, self.g = qp.A_eq.copy(), qp.G.copy()  # their data is rewritten per candidate

    def solve(self, arm: np.ndarray, rows: np.ndarray) -> tuple[Status, int]:
        """(status, iterations) with the candidate's moment arms and contact rows written in."""
        self.a_eq.data[self.eq_positions], self.g.data[self.g_positions] = arm, rows
        self.solver.update(A=self.a_eq, G=self.g)
        return piqp_status(self.solver.solve()), int(self.solver.result.info.iter)

    @property
    def cost(self) -> float:
        """The objective of the last optimal solve (the constant r included)."""
        return float(self.solver.result.info.primal_obj + self.qp.r)


class SubhorizonQP:
    """One sub-horizon's QP with the positions of the candidate's entries in its data.

    Attributes:
        qp: The sub-horizon's QP with the nominal foothold.
        build: Its build (the QP and what reads a solution back: the same for every candidate
            but the foothold's entries).
        n_nodes: Constraint nodes where the leg stands on the foothold (the touched nodes).
        origin_w: The sub-horizon's initial CoM, about which the QP's moments are taken [m].

    ``keep_solutions``: keep each candidate's optimum where a step finds it (the screen's
    relaxation with the forces that carry it, the QP with its forces), for :meth:`solution`; the
    wrench-space form, which finds none, is then not used.
    """

    def __init__(
        self,
        problem: TransitionProblem,
        leg: str,
        nominal_w: np.ndarray,
        eliminate: bool = True,
        keep_solutions: bool = False,
    ) -> None:
        trajectory_terms(problem)  # cached first: every candidate shares them, and the build uses them
        build = build_convex(problem)
        self.build, self._solutions = build, {} if keep_solutions else None
        self.qp, self.origin_w, self._blocks = build.qp, build.origin_w, build.blocks
        self.friction = problem.friction  # the leg's on the foothold: see below
        self.f_max_scaled = scaled_force_bound(problem, build.scale_n)
        self.nominal_w = nominal_w
        eq_rows, eq_cols, g_rows, g_cols, normals, touched = [], [], [], [], [], []
        self._touched_blocks, self._settled = [], {}
        self._screened, self._anchored = None, False  # see screen
        for j, (phase, block) in enumerate(zip(problem.phases, build.blocks)):
            if not phase.stands_on(leg, nominal_w):
                continue
            touched.append(j)
            normals.append(phase.normals[leg])
            self.friction = phase.friction_of(leg, problem.friction)  # the ground's under the foothold
            i, n_legs = block.legs.index(leg), len(block.legs)
            per_leg = (block.contact_rows.stop - block.contact_rows.start) // (block.n_nodes * n_legs)
            self._touched_blocks.append((j, block, i, per_leg))
            for k in range(block.n_nodes):
                col0 = block.forces.start + 3 * (k * n_legs + i)
                eq_rows.append(block.dynamics_rows.start + 6 * k + 3 + _SKEW_ENTRIES[0])
                eq_cols.append(col0 + _SKEW_ENTRIES[1])
                rows, cols = np.indices((per_leg, 3)).reshape(2, -1)
                g_rows.append(block.contact_rows.start + per_leg * (k * n_legs + i) + rows)
                g_cols.append(col0 + cols)
        self.n_nodes = len(eq_rows)
        if not normals:
            return
        self.nominal_normal_w = normals[0]
        self._rows_by_normal = {}  # see contact_rows_on
        self._nominal_rows = self.contact_rows_on(None)[1]
        self._entries = [np.concatenate(e) for e in (eq_rows, eq_cols, g_rows, g_cols)]
        # The wrench-space QP finds no forces to read back: not used where solutions are kept.
        self._wrench_space = (problem, build, leg, touched) if eliminate and not keep_solutions else None

    @cached_property
    def wrench_space(self) -> WrenchSpaceSolver | None:
        """The sub-horizon in wrench space, set up at first need (the screen may settle every
        cell); None where that form does not apply or was not asked for."""
        if self._wrench_space is None:
            return None
        problem, build, leg, touched = self._wrench_space
        reduced = wrench_space_qp(
            problem, build, leg, touched, self.nominal_w - self.origin_w, self._nominal_rows, self.f_max_scaled
        )
        return None if reduced is None else WrenchSpaceSolver(reduced)

    @cached_property
    def _positions(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the candidate's entries sit in the QP's A_eq and G data."""
        eq_rows, eq_cols, g_rows, g_cols = self._entries
        return data_positions(self.qp.A_eq, eq_rows, eq_cols), data_positions(self.qp.G, g_rows, g_cols)

    @cached_property
    def full(self) -> UpdatableQP:
        """The QP with its forces (set up at first need: the wrench-space QP may settle all)."""
        return UpdatableQP(self.qp, *self._positions)

    @cached_property
    def _nominal(self):
        """The nominal foothold's QP solved (a QPSolution)."""
        return solve_qp(self.qp, piqp_regularization=REGULARIZATION)

    @cached_property
    def partial(self) -> PartialQP | None:
        """The partial relaxation (:mod:`.partial`) without the touched phases on more feet than
        the touched phase on fewest, set up at first need; None where it drops nothing or does
        not apply, or the nominal QP is not solved (its forces start the certificate)."""
        feet = {j: len(block.legs) for j, block, _, _ in self._touched_blocks}
        dropped = [j for j, count in feet.items() if count > min(feet.values())]
        relaxation = partial_relaxation(self.qp, self._blocks, dropped)
        if relaxation is None or not self._nominal.found:
            return None
        (eq_kept, eq_positions), (g_kept, g_positions) = relaxation.kept(*self._positions)
        phases = self._touched_phases(self._nominal.z, self.qp.A_eq, self.qp.G, dropped)
        return PartialQP(relaxation, UpdatableQP(relaxation.qp, eq_positions, g_positions), eq_kept, g_kept, phases)

    def contact_rows_on(self, normal_w) -> tuple[np.ndarray, np.ndarray]:
        """The leg's contact rows on the unit normal ``normal_w`` (None: the nominal foothold's):
        (one node's (per_leg, 3), every touched node's flattened), computed once per normal."""
        key = _key(normal_w)
        if key not in self._rows_by_normal:
            one = contact_rows(
                self.nominal_normal_w if normal_w is None else normal_w, self.friction, self.f_max_scaled
            )
            self._rows_by_normal[key] = (one, np.tile(one.ravel(), self.n_nodes))
        return self._rows_by_normal[key]

    @cached_property
    def _relaxed(self):
        """The relaxation's QP (without the touched nodes' dynamics rows) and its solution."""
        dropped = np.zeros(self.qp.A_eq.shape[0], dtype=bool)
        for _, block, _, _ in self._touched_blocks:
            dropped[block.dynamics_rows] = True
        relaxed_qp = replace(self.qp, A_eq=self.qp.A_eq[~dropped].tocsc(), b_eq=self.qp.b_eq[~dropped])
        return relaxed_qp, solve_qp(relaxed_qp, piqp_regularization=REGULARIZATION)

    @property
    def relaxation_infeasible(self) -> bool:
        """Whether the relaxation without the touched nodes' dynamics rows is infeasible (a
        solver's settled verdict, not trouble): it is a relaxation of every candidate's QP (a
        candidate changes only those rows and its own contact rows, which zero forces satisfy
        once the rows are gone), so then no candidate is feasible here. One QP, shared with
        :attr:`relaxation`."""
        return self._relaxed[1].status == Status.INFEASIBLE

    @cached_property
    def relaxation(self) -> tuple[float, tuple[TouchedPhase, ...] | None] | None:
        """(the optimal cost of the relaxation: the QP without the touched nodes' dynamics rows,
        the same for every candidate; the nominal optimum's touched phases when that optimum
        has this cost, else None), or None when either QP is not solved."""
        relaxed_qp, relaxed = self._relaxed
        nominal = self._nominal
        if not (nominal.found and relaxed.found):
            return None
        cost = relaxed_qp.objective(relaxed.z)
        if not self._is_relaxed_cost(self.qp.objective(nominal.z), cost):
            return cost, None
        return cost, self._touched_phases(nominal.z, self.qp.A_eq, self.qp.G)

    @staticmethod
    def _is_relaxed_cost(cost: float, relaxed_cost: float) -> bool:
        return abs(cost - relaxed_cost) <= RELAXATION_RTOL * max(1.0, abs(relaxed_cost))

    def _touched_phases(self, z: np.ndarray, a_eq, g, phases: list[int] | None = None) -> tuple[TouchedPhase, ...]:
        """The touched phases (those of index in ``phases``; None: all) at the optimum ``z`` of
        the QP with constraint matrices ``a_eq``, ``g`` (the nominal's, or a candidate's)."""
        touched = []
        for j, block, leg_index, per_leg in self._touched_blocks:
            if phases is not None and j not in phases:
                continue
            n_legs = len(block.legs)
            rows, cols = slice(block.contact_rows.start, block.contact_rows.start + per_leg * n_legs), block.forces
            first_node = slice(cols.start, cols.start + 3 * n_legs)
            a = -a_eq[block.dynamics_rows.start : block.dynamics_rows.start + 6, first_node].toarray()
            first_rows = g[rows, first_node].toarray()
            feet = np.array([first_rows[per_leg * k : per_leg * (k + 1), 3 * k : 3 * k + 3] for k in range(n_legs)])
            touched.append(
                TouchedPhase(
                    a,
                    leg_index,
                    z[cols].reshape(block.n_nodes, n_legs, 3),
                    feet,
                    self.qp.h[rows.start : rows.start + per_leg].copy(),
                )
            )
        return tuple(touched)

    @property
    def settled(self) -> Mapping[tuple[bytes, bytes], tuple[Status, float, int, SettledBy]]:
        """The candidates settled ahead of :meth:`solve` (by :meth:`screen` and :meth:`settle`),
        by :func:`candidate_key`: (status, cost, iterations, what settled it); read-only."""
        return MappingProxyType(self._settled)

    @property
    def anchored(self) -> bool:
        """Whether the screen found its anchor (the nominal optimum, or a candidate's with the
        relaxation's cost) and settled the screened candidates it carries."""
        return self._anchored

    @property
    def forces_qp_ready(self) -> bool:
        """Whether the QP with its forces (:attr:`full`) has been set up (it is at first need)."""
        return "full" in vars(self)

    @property
    def wrench_space_ready(self) -> bool:
        """Whether the wrench-space form (:attr:`wrench_space`) has been set up (it is at first need)."""
        return "wrench_space" in vars(self)

    def screen(self, footholds_w: np.ndarray, normals_w: list) -> None:
        """Settle at once every candidate (row of ``footholds_w`` (M, 3), float, with its unit
        normal or None) whose feet carry the relaxation's optimum at the touched nodes
        (:mod:`.carried`): its :meth:`solve` then returns the relaxation's cost without a QP.

        The forces that carry it come from an *anchor*: the nominal optimum when it is the
        relaxation's, else the first candidate whose QP :meth:`solve` finds with the
        relaxation's cost, which then settles the candidates screened here that are still open."""
        if self.n_nodes == 0 or len(footholds_w) == 0 or self.relaxation is None:
            return
        keys = [candidate_key(foothold, normal) for foothold, normal in zip(footholds_w, normals_w)]
        self._screened = (footholds_w, self._leg_rows_of(normals_w), keys)
        _, phases = self.relaxation
        if phases is not None:
            self._settle(self.nominal_w, phases, self._nominal.z)

    def _settle(self, anchor_w: np.ndarray, phases: tuple[TouchedPhase, ...], anchor_z: np.ndarray) -> None:
        """Settle the screened candidates still open whose feet carry the anchor's forces (the
        ``phases`` of the relaxation's optimum ``anchor_z`` with the leg on ``anchor_w``).

        A settled candidate's optimum is ``anchor_z`` with the touched nodes' forces replaced by
        those that carry it: its QP's rows hold there, and its cost, which forces do not enter,
        is the relaxation's."""
        self._anchored = True
        footholds, leg_rows, keys = self._screened
        open_ = np.array([key not in self._settled for key in keys])
        ok, forces = carrying_in_all(phases, footholds[open_] - anchor_w, leg_rows[open_])
        cost, _ = self.relaxation
        for row, index in zip(np.flatnonzero(ok), np.flatnonzero(open_)[ok]):
            self._settled[keys[index]] = (Status.OPTIMAL, cost, 0, SettledBy.RELAXATION)
            if self._solutions is not None:
                z = np.array(anchor_z, dtype=float)
                for (_, block, _, _), carried_forces in zip(self._touched_blocks, forces):
                    z[block.forces] = carried_forces[row].ravel()
                self._solutions[keys[index]] = z

    def settle(self, footholds_w: np.ndarray, normals_w: list) -> np.ndarray:
        """Solve the partial relaxation (:mod:`.partial`) of every candidate still open (rows
        of ``footholds_w`` with their unit normals or None) and settle it where the dropped
        phases' feet carry its optimum, or where it is infeasible (then so is the candidate).
        Exact; a no-op where the partial relaxation or the candidates do not apply (the
        wrench-space form answers instead). Returns which candidates it settled infeasible."""
        infeasible = np.zeros(len(footholds_w), dtype=bool)
        keys = [candidate_key(foothold, normal) for foothold, normal in zip(footholds_w, normals_w)]
        open_ = [index for index, key in enumerate(keys) if key not in self._settled]
        if self.n_nodes == 0 or not open_ or self.wrench_space is not None or self.partial is None:
            return infeasible
        partial, found, points = self.partial, [], []
        for index in open_:
            arm, rows = self._candidate_entries(footholds_w[index], normals_w[index])
            status, iterations = partial.solver.solve(arm[partial.eq_kept], rows[partial.g_kept])
            if status == Status.INFEASIBLE:
                self._settled[keys[index]] = (Status.INFEASIBLE, float("nan"), iterations, SettledBy.PARTIAL)
                infeasible[index] = True
            elif status == Status.OPTIMAL:
                found.append((index, partial.solver.cost, iterations))
                points.append(np.array(partial.solver.solver.result.x))
        if not found:
            return infeasible
        chosen = [index for index, _, _ in found]
        z = np.zeros((len(found), self.qp.n_variables))
        z[:, partial.relaxation.columns] = points
        offsets, leg_rows = footholds_w[chosen] - self.nominal_w, self._leg_rows_of([normals_w[i] for i in chosen])
        ok = carried_in_all(
            partial.phases,
            offsets,
            leg_rows,
            [dropped_wrenches(self.qp, block, z) for block in partial.relaxation.dropped],
        )
        for (index, cost, iterations), proven in zip(found, ok):
            if proven:
                self._settled[keys[index]] = (Status.OPTIMAL, cost, iterations, SettledBy.PARTIAL)
        return infeasible

    def _leg_rows_of(self, normals_w: list) -> np.ndarray:
        """The leg's rows on each of ``normals_w`` (unit normals or None), (M, per_leg, 3)."""
        return np.array([self.contact_rows_on(normal)[0] for normal in normals_w])

    def _candidate_entries(self, foothold_w: np.ndarray, normal_w: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """The candidate's moment arms -[p - o]x (as in -A f) and contact rows, node by node."""
        arm = np.tile((foothold_w - self.origin_w)[_ARM_COMPONENT] * _ARM_SIGN, self.n_nodes)
        return arm, self.contact_rows_on(normal_w)[1]

    def solve(self, foothold_w: np.ndarray, normal_w: np.ndarray | None) -> tuple[Status, float, int, SettledBy]:
        """(status, cost, iterations, settled_by) with the leg's foothold at ``foothold_w`` and
        the terrain normal ``normal_w`` there (None: the nominal foothold's)."""
        settled = self._settled.get(candidate_key(foothold_w, normal_w))
        if settled is not None:
            return settled
        arm, rows = self._candidate_entries(foothold_w, normal_w)
        iterations = 0
        if self.wrench_space is not None:
            status, cost, iterations, step = self.wrench_space.solve(foothold_w - self.origin_w, rows)
            if status in (Status.OPTIMAL, Status.INFEASIBLE):
                return status, cost, iterations, step
        status, count = self.full.solve(arm, rows)
        iterations += count
        if (
            status == Status.OPTIMAL
            and not self._anchored
            and self._screened is not None
            and self._is_relaxed_cost(self.full.cost, self.relaxation[0])
        ):
            z = np.array(self.full.solver.result.x)
            self._settle(foothold_w, self._touched_phases(z, self.full.a_eq, self.full.g), z)
        key = candidate_key(foothold_w, normal_w)
        if status not in (Status.OPTIMAL, Status.INFEASIBLE):  # as solver "auto": clarabel settles the rest
            fallback = solve_qp(replace(self.qp, A_eq=self.full.a_eq.copy(), G=self.full.g.copy()), "clarabel")
            status, iterations = fallback.status, iterations + (fallback.iterations or 0)
            if fallback.found:
                if self._solutions is not None:
                    self._solutions[key] = fallback.z
                return status, self.qp.objective(fallback.z), iterations, SettledBy.QP
        if status == Status.OPTIMAL and self._solutions is not None:
            self._solutions[key] = np.array(self.full.solver.result.x)
        return status, self.full.cost if status == Status.OPTIMAL else float("nan"), iterations, SettledBy.QP

    def solution(self, foothold_w: np.ndarray, normal_w: np.ndarray | None) -> np.ndarray | None:
        """The candidate's optimum z (of :attr:`qp`'s variables, with the candidate's entries)
        where ``keep_solutions`` kept it: settled by the screen's relaxation or solved by the QP
        with its forces; None otherwise (not asked for, not feasible, or settled by a step that
        finds no trajectory: the partial relaxation, the wrench-space QP)."""
        return None if self._solutions is None else self._solutions.get(candidate_key(foothold_w, normal_w))


@dataclass(frozen=True, eq=False)
class PartialQP:
    """A sub-horizon's partial relaxation with its solver: which of the candidate's entries
    it keeps, and the nominal optimum's dropped phases (the certificate starts from their forces)."""

    relaxation: PartialRelaxation
    solver: UpdatableQP
    eq_kept: np.ndarray
    g_kept: np.ndarray
    phases: tuple[TouchedPhase, ...]


def _key(normal_w) -> bytes:
    return b"" if normal_w is None else np.asarray(normal_w, dtype=float).tobytes()


def candidate_key(foothold_w: np.ndarray, normal_w) -> tuple[bytes, bytes]:
    """A candidate's key among a sub-horizon's settled answers (a float foothold, a unit normal or None)."""
    return foothold_w.tobytes(), _key(normal_w)


def candidate_array(footholds_w, normals_w) -> tuple[np.ndarray, list]:
    """Candidates as (M, 3) floats with their unit normals (None each: the nominal's)."""
    footholds = np.asarray(footholds_w, dtype=float).reshape(-1, 3)
    return footholds, [None] * len(footholds) if normals_w is None else [unit_normal(n) for n in normals_w]


def unit_normal(normal_w) -> np.ndarray | None:
    return None if normal_w is None else np.asarray(normal_w, dtype=float) / np.linalg.norm(normal_w)


RELAXATION_RTOL = 1e-7
"""The nominal optimum is the relaxation's when their costs agree to this (relative; both are
solved to ~1e-9)."""


REGULARIZATION = PIQP_REGULARIZATION_FLOOR
"""PIQP's proximal regularization stops here for the candidates' QPs (its default: 1e-10). On a
trot's two-foot phases (forces far from unique) the factorization with smaller ones loses the
converged point, and most of the sub-horizon QPs ran to max_iter before Clarabel settled them;
with the floor every QP converges in a few iterations, at the same costs (to 3e-9 of Clarabel's,
trots and crawls; docs/design/convex-assembly.md). Only verdicts and costs come from here. The
straightforward path floors only the sub-horizons with a phase on two feet or fewer
(:meth:`~..convex.options.ConvexOptions.regularization_for`), and the NLP's convex start keeps
PIQP's default (from PIQP's regularized optimum a trot's NLP can reach a worse local optimum)."""
