"""The ground-reaction-force QP of the WBC: build (pure), solve (thin), and the fallback.

Over the stance forces f = (f_1 … f_k) (world frame, 3 per stance foot):

    min_f  ‖A f − w_des‖²_W + ε ‖f‖²
    s.t.   G_i f_i <= 0                      friction pyramid about the foot's normal n_i (μ)
           f_min <= n_i·f_i <= f_max          normal-force bounds
           |h_i − J_iᵀ f_i| <= τ_max          joint torques of stance leg i

with ``A`` the contact map about the CoM (:mod:`.wrench`), ``J_i`` the 3×3 block of foot i's
linear Jacobian (LOCAL_WORLD_ALIGNED) on its own leg's joints and ``h_i`` that leg's rows of the
nonlinear effects h(q, v): the stance torque ``τ_i = h_i − J_iᵀ f_i`` is then within the
limits by construction. The feet are the foot-sphere centres: the contact point is one radius
lower, and the moment of the tangential forces about that offset (r × f_t, ~1 N m on HyQ) is
neglected. The variables are scaled, ``z = f / s`` with ``s`` the robot's weight
[N], so that every entry is of order one; the cost is divided by ``s²`` (same minimizer).

:func:`build_force_qp` and :func:`solve_force_qp` build and solve one problem from scratch.
The controller instead keeps a :class:`ForceQpWorkspace`: the matrices of each stance count
allocated once, their constant entries written once, the rest overwritten in place every
control step (the same numbers as :func:`build_force_qp`), and DAQP called through its own
``daqp.solve`` when it is the backend (what qpsolvers would call, without its per-call checks
and conversions).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import daqp
import numpy as np

from ..feasibility.model.dynamics import contact_matrix, friction_pyramid_rows
from ..feasibility.status import Status
from .settings import WbcSettings

ROWS_PER_FOOT = 12
"""4 friction-pyramid faces, 2 normal-force bounds, 6 torque bounds (3 joints, ±)."""

FEASIBILITY_TOL = 1e-5
"""Largest constraint violation [in units of the weight s] accepted from a backend (~0.01 N on HyQ)."""


@dataclass(frozen=True, eq=False)
class ForceProblem:
    """The force QP in scaled variables: ``min ½ zᵀ P z + qᵀ z  s.t.  G z <= h``, ``f = s z``.

    Attributes:
        legs: Stance legs, in the order of the force blocks.
        P, q, G, h: QP data (dense); G has :data:`ROWS_PER_FOOT` rows per foot.
        contact_map_w: A (6, 3k): ``A f`` = (total force, moment about the CoM) [N, N m].
        desired_wrench_w: w_des (6,) [N, N m].
        force_scale_n: s [N].
    """

    legs: tuple[str, ...]
    P: np.ndarray
    q: np.ndarray
    G: np.ndarray
    h: np.ndarray
    contact_map_w: np.ndarray
    desired_wrench_w: np.ndarray
    force_scale_n: float

    def max_violation_n(self, forces_w: np.ndarray) -> float:
        """Largest violation of ``G z <= h`` by ``forces_w`` (k, 3) [N for force rows, N m for torques]."""
        z = np.asarray(forces_w, dtype=float).reshape(-1) / self.force_scale_n
        return float(np.max(self.G @ z - self.h, initial=0.0) * self.force_scale_n)


@dataclass(frozen=True, eq=False)
class ForceSolution:
    """What the force QP returned.

    Attributes:
        status: "optimal", or "not_solved" (the backend found no solution: infeasible or failed),
            or "inaccurate" (it returned a point violating the constraints by more than
            :data:`FEASIBILITY_TOL`).
        forces_w: (k, 3) world-frame forces [N] when optimal, else None.
        solver: Backend name.
        solve_time_s: Wall time of the backend call [s].
    """

    status: str
    forces_w: np.ndarray | None
    solver: str
    solve_time_s: float


def build_force_qp(
    legs: tuple[str, ...],
    feet_rel_com_w: np.ndarray,
    normals_w: np.ndarray,
    leg_jacobians_w: np.ndarray,
    leg_bias_torques_nm: np.ndarray,
    torque_limits_nm: np.ndarray,
    desired_wrench_w: np.ndarray,
    settings: WbcSettings,
    force_scale_n: float,
    frictions=None,
) -> ForceProblem:
    """The force QP (module docstring) for k stance feet.

    Args:
        legs: The k stance legs.
        feet_rel_com_w: Foot positions minus the CoM (k, 3) [m].
        normals_w: Unit terrain normals under the feet (k, 3).
        leg_jacobians_w: J_i (k, 3, 3): rows world x, y, z; columns the leg's HAA, HFE, KFE.
        leg_bias_torques_nm: h_i (k, 3) [N m].
        torque_limits_nm: τ_max per joint (k, 3) [N m], > 0.
        desired_wrench_w: w_des (6,) [N, N m] about the CoM.
        settings: μ, force bounds, W and ε.
        force_scale_n: s [N], > 0.
        frictions: Pyramid coefficient under each foot (k,); None: ``settings.friction`` for all.
    """
    k = len(legs)
    s = float(force_scale_n)
    a = contact_matrix(feet_rel_com_w)
    aw = a.T * settings.wrench_weights  # Aᵀ W
    p = 2.0 * (aw @ a + settings.force_regularization * np.eye(3 * k))
    q = -2.0 * aw @ (np.asarray(desired_wrench_w, dtype=float) / s)
    jt = np.swapaxes(np.asarray(leg_jacobians_w, dtype=float), 1, 2)  # (k, 3 joints, 3 axes)
    blocks = np.empty((k, ROWS_PER_FOOT, 3))
    mus = _foot_frictions(frictions, k, settings)
    for i in range(k):
        blocks[i, :6] = _force_rows(tuple(np.asarray(normals_w[i], dtype=float).tolist()), float(mus[i]))
    blocks[:, 6:9], blocks[:, 9:] = -jt, jt
    g = np.zeros((k, ROWS_PER_FOOT, k, 3))
    g[np.arange(k), :, np.arange(k), :] = blocks  # block diagonal
    bias, limit = np.asarray(leg_bias_torques_nm, dtype=float), np.asarray(torque_limits_nm, dtype=float)
    h = np.zeros((k, ROWS_PER_FOOT))
    h[:, 4], h[:, 5] = -settings.min_normal_force_n, settings.max_normal_force_n
    h[:, 6:9], h[:, 9:] = limit - bias, limit + bias
    return ForceProblem(
        tuple(legs),
        p,
        q,
        g.reshape(ROWS_PER_FOOT * k, 3 * k),
        h.reshape(-1) / s,
        a,
        np.asarray(desired_wrench_w, dtype=float),
        s,
    )


def _foot_frictions(frictions, k: int, settings: WbcSettings) -> np.ndarray:
    """The feet's pyramid coefficients (k,): ``frictions``, else the settings' for every foot."""
    return np.full(k, settings.friction) if frictions is None else np.asarray(frictions, dtype=float)


@lru_cache(maxsize=256)
def _force_rows(normal_w: tuple[float, float, float], friction: float) -> np.ndarray:
    """The 6 rows of a foot's force constraints: pyramid faces (<= 0), −n·f <= −f_min, n·f <= f_max."""
    n = np.array(normal_w)
    rows = np.vstack([friction_pyramid_rows(n, friction), -n, n])
    rows.setflags(write=False)
    return rows


def solve_force_qp(problem: ForceProblem, solver: str) -> ForceSolution:
    """Solve with the named qpsolvers backend; the answer is re-checked against G z <= h."""
    import qpsolvers  # optional backends, imported at first need

    start = time.perf_counter()
    z = qpsolvers.solve_qp(problem.P, problem.q, problem.G, problem.h, solver=solver)
    return _checked(problem, z, solver, time.perf_counter() - start)


def _checked(problem: ForceProblem, z: np.ndarray | None, solver: str, elapsed: float) -> ForceSolution:
    """The solution of a backend's answer ``z`` (None: none found), re-checked against G z <= h."""
    if z is None or not np.isfinite(z).all():
        return ForceSolution(Status.NOT_SOLVED, None, solver, elapsed)
    violation = problem.G @ z - problem.h
    if violation.size and violation.max() > FEASIBILITY_TOL:
        return ForceSolution("inaccurate", None, solver, elapsed)
    return ForceSolution(Status.OPTIMAL, z.reshape(-1, 3) * problem.force_scale_n, solver, elapsed)


class ForceQpWorkspace:
    """The force QP of one controller, set up once (module docstring).

    Args:
        settings: μ, force bounds, W and ε (fixed for the workspace's life).
        force_scale_n: s [N], > 0.
        solver: The qpsolvers backend name; "daqp" is called directly.

    The :class:`ForceProblem` that :meth:`build` returns holds this workspace's buffers for its
    stance count: the next :meth:`build` with as many legs overwrites it.
    """

    def __init__(self, settings: WbcSettings, force_scale_n: float, solver: str) -> None:
        self.settings, self.force_scale_n, self.solver = settings, float(force_scale_n), solver
        self._buffers: dict[int, _ForceQpBuffers] = {}
        self._direct = solver == "daqp"

    def build(
        self,
        legs: tuple[str, ...],
        feet_rel_com_w: np.ndarray,
        normals_w: np.ndarray,
        leg_jacobians_w: np.ndarray,
        leg_bias_torques_nm: np.ndarray,
        torque_limits_nm: np.ndarray,
        desired_wrench_w: np.ndarray,
        frictions=None,
    ) -> ForceProblem:
        """:func:`build_force_qp` of these arguments (same shapes), written into the buffers.

        The same numbers: 2 (Aᵀ W A + ε I) is computed as (Aᵀ 2W) A + 2ε I and −2 Aᵀ W w / s as
        (Aᵀ 2W)(w / −s), equal in floating point (scaling by 2 and negating are exact).
        """
        k, s = len(legs), self.force_scale_n
        buffers = self._buffers.get(k)
        if buffers is None:
            buffers = self._buffers[k] = _ForceQpBuffers(k, self.settings, s)
        a, aw, p = buffers.contact_map, buffers.weighted_transpose, buffers.P
        rel = np.asarray(feet_rel_com_w, dtype=float)
        a.flat[buffers.skew_index] = rel[:, _SKEW_AXES] * _SKEW_SIGNS  # [p_i]x, as contact_matrix
        np.multiply(a.T, buffers.weights_twice, out=aw)  # Aᵀ 2W
        np.matmul(aw, a, out=p)
        p += buffers.regularization_twice
        wrench = np.array(desired_wrench_w, dtype=float)
        q = aw @ (wrench / -s)
        normals, mus = np.asarray(normals_w, dtype=float), _foot_frictions(frictions, k, self.settings)
        ground = normals.tobytes() + mus.tobytes()
        if ground != buffers.ground:
            for i, (normal, mu) in enumerate(zip(normals.tolist(), mus.tolist())):
                buffers.diagonal_blocks[i, :6] = _force_rows(tuple(normal), mu)
            buffers.ground = ground
        jt = np.swapaxes(np.asarray(leg_jacobians_w, dtype=float), 1, 2)  # (k, 3 joints, 3 axes)
        np.negative(jt, out=buffers.diagonal_blocks[:, 6:9])
        buffers.diagonal_blocks[:, 9:] = jt
        h = buffers.h_rows
        np.subtract(torque_limits_nm, leg_bias_torques_nm, out=h[:, 6:9])
        np.add(torque_limits_nm, leg_bias_torques_nm, out=h[:, 9:])
        h[:, 6:] /= s
        return ForceProblem(tuple(legs), p, q, buffers.G, buffers.h, a, wrench, s)

    def solve(self, problem: ForceProblem) -> ForceSolution:
        """:func:`solve_force_qp` of ``problem`` with the workspace's backend (DAQP called as
        qpsolvers calls it: no lower bounds, every row an inequality)."""
        if not self._direct:
            return solve_force_qp(problem, self.solver)
        buffers = self._buffers[len(problem.legs)]
        start = time.perf_counter()
        z, _, exitflag, _ = daqp.solve(problem.P, problem.q, problem.G, problem.h, buffers.lower, buffers.sense.copy())
        elapsed = time.perf_counter() - start
        return _checked(problem, z if exitflag > 0 else None, self.solver, elapsed)


_SKEW_AXES = np.array([2, 1, 2, 0, 1, 0])
_SKEW_SIGNS = np.array([-1.0, 1.0, 1.0, -1.0, -1.0, 1.0])
"""[p]x row by row: row 3 holds (−z, y) in columns (y, z), row 4 (z, −x) in (x, z), row 5 (−y, x) in (x, y)."""
_SKEW_ENTRIES = ((3, 1), (3, 2), (4, 0), (4, 2), (5, 0), (5, 1))


class _ForceQpBuffers:
    """The arrays of the force QP for k stance feet, their constant entries written once.

    ``diagonal_blocks`` is a (k, 12, 3) view of G's diagonal blocks (foot i's 12 rows on its 3
    force axes); ``ground`` the bytes of the normals and frictions its force rows were written for;
    ``skew_index`` the flat indices in A of the entries of the blocks [p_i]x, foot by foot in
    the order of ``_SKEW_AXES``."""

    def __init__(self, k: int, settings: WbcSettings, force_scale_n: float) -> None:
        self.contact_map = np.zeros((6, 3 * k))
        self.contact_map[0, 0::3] = self.contact_map[1, 1::3] = self.contact_map[2, 2::3] = 1.0
        self.skew_index = np.array([[row * 3 * k + 3 * i + col for row, col in _SKEW_ENTRIES] for i in range(k)])
        self.weights_twice = 2.0 * np.asarray(settings.wrench_weights, dtype=float)
        self.weighted_transpose = np.empty((3 * k, 6))
        self.P = np.empty((3 * k, 3 * k))
        self.regularization_twice = 2.0 * (settings.force_regularization * np.eye(3 * k))
        self.G = np.zeros((ROWS_PER_FOOT * k, 3 * k))
        row_bytes, item = self.G.strides
        self.diagonal_blocks = np.lib.stride_tricks.as_strided(
            self.G, shape=(k, ROWS_PER_FOOT, 3), strides=(ROWS_PER_FOOT * row_bytes + 3 * item, row_bytes, item)
        )
        self.ground = b""
        self.h = np.zeros(ROWS_PER_FOOT * k)
        self.h_rows = self.h.reshape(k, ROWS_PER_FOOT)
        self.h_rows[:, 4] = -settings.min_normal_force_n / force_scale_n
        self.h_rows[:, 5] = settings.max_normal_force_n / force_scale_n
        self.lower = np.full(ROWS_PER_FOOT * k, -1e30)
        self.sense = np.zeros(ROWS_PER_FOOT * k, dtype=np.intc)


def gravity_sharing_forces(feet_rel_com_w: np.ndarray, weight_n: float, settings: WbcSettings) -> np.ndarray:
    """Vertical forces (k, 3) [N] that carry the weight with no moment about the CoM, if possible.

    The fallback when the QP fails: the least-norm vertical loads λ with Σ λ = weight and
    Σ λ_i (p_i − c)_xy = 0 (least squares when the CoM is outside the support), clipped to the
    normal-force bounds. It ignores the torque limits and the normals' tilt.
    """
    p = np.asarray(feet_rel_com_w, dtype=float)
    system = np.vstack([np.ones(len(p)), p[:, 0], p[:, 1]])
    loads, *_ = np.linalg.lstsq(system, np.array([weight_n, 0.0, 0.0]), rcond=None)
    loads = np.clip(loads, settings.min_normal_force_n, settings.max_normal_force_n)
    forces = np.zeros((len(p), 3))
    forces[:, 2] = loads
    return forces
