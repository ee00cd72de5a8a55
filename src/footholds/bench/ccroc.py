"""C-CROC's own library (hpp-bezier-com-traj) as a reference solver for transition problems.

C-CROC (Fernbach et al., 2018; the convex method our formulation extends, paper Sec. IV-A) looks
for one CoM Bezier curve with a single free control point x under the contact wrench cone (CWC)
of every phase, with L_dot = 0. Here a :class:`TransitionProblem` is restated in C-CROC's terms
(:func:`comparable_problem`), turned into its ``ProblemData`` (:func:`to_ccroc`) and solved by
``computeCOMTraj`` (:func:`solve_ccroc`). The verdict, the times and C-CROC's own CoM curve come
back in a :class:`CcrocResult`, whose ``verify()`` re-checks the curve with our LP.

How the conventions are matched (measured on hpp-bezier-com-traj 9.0.2, see tests/integration/test_ccroc.py):

* Friction: C-CROC's four generators per contact are n + (mu_c / sqrt 2)(+-T1 +-T2) with
  T1 = n x e_y (n x e_x when n is along e_y) and T2 = n x T1 (hpp-centroidal-dynamics); ours are
  n + mu (+-t1 +-t2), i.e. |f.t1|, |f.t2| <= mu f.n. So mu_c = sqrt(2) mu gives the same pyramid
  whenever the tangent axes agree up to sign and order (:func:`same_pyramid`): on flat ground
  and for normals in the xz or yz plane. Other normals give a pyramid turned about n: refused.
* Degree: boundary ("position", "velocity") is C-CROC's INIT/END_POS + INIT/END_VEL (degree 4),
  with "acceleration" added INIT/END_ACC (degree 6); the free point is the middle control point,
  as in :class:`~footholds.feasibility.model.bezier.BoundaryCurve`. No other boundary is accepted:
  C-CROC's jerk mode (degree 8) has been seen to return wrong curves, and it rejects the
  nominal crawl landing that our degree-8 formulation accepts.
* Gravity is (0, 0, -9.81) m/s^2 in both.
* L_dot = 0 is our angular="zero"; C-CROC has no upper force bound (max_normal_force_n=None).
* "continuous" (timeStep -1): the cone constraints at the control points of each phase's piece
  of the wrench curve, as ours. C-CROC writes that curve at its exact degree 2n - 3 (the
  t^(2n-2) term of c x c'' vanishes), we write it at 2n - 2, its degree elevation, whose control
  polygon hugs the curve more tightly: ours is slightly less conservative, and next to the
  feasibility boundary C-CROC may reject a foothold that we accept (never the reverse).
* "sampled" (timeStep dt > 0): C-CROC checks each phase at start, start + dt, ..., end (a switch
  time with both phases' cones), ours at samples_per_phase times spanning the closed phase. With
  dt = duration / (samples_per_phase - 1) these are the same times when all phases last equally
  long; otherwise no single dt reproduces ours and the problem is refused.
* What our problem cannot state: C-CROC caps the CoM acceleration at 10 m/s^2 per axis (at the
  control points of c'' in continuous mode; at the samples only when asked) and tightens its
  normalized cone inequalities by 1e-3 (about 1e-4 of the weight). Both are options here
  (``max_acceleration_mps2=None`` and ``cone_margin=0`` remove them).
* Nonzero end velocities are accepted by 9.0.2 (the landing problems below end at rest anyway).

The library's extension module has no RUNPATH, so a plain import cannot find its shared
libraries; :func:`available` preloads them from cmeel's lib directory (what ``python -m cmeel
lib`` prints) before importing. Nothing is loaded when this module is imported.
"""

from __future__ import annotations

import ctypes
import importlib
import importlib.util
import re
import sys
import time
import warnings
from dataclasses import dataclass, field
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

from ..errors import FootholdsError, ProblemError, SolverNotFound
from ..examples import crawl_transition, standing_footholds_w
from ..feasibility.convex.solve import solve_convex
from ..feasibility.model.bezier import BOUNDARY_ORDERS, Bezier
from ..feasibility.model.dynamics import GRAVITY_MPS2, contact_frame
from ..feasibility.model.references import com_curve
from ..feasibility.problem import CONSTRAINT_MODES, BoundaryState, TransitionProblem
from ..feasibility.qp.backends import DEFAULT_SOLVER
from ..feasibility.result import FEASIBLE_STATUS, TransitionResult
from ..feasibility.verify import (
    BOUNDARY_TOLERANCE,
    RELATIVE_TOLERANCE,
    VerificationReport,
    worst_wrench_residual,
)
from ..robot import hyq, robot_defaults
from ..selection.grid import PatchGrid
from ..validation import choice, number

INSTALL = "pip install hpp-bezier-com-traj hpp-centroidal-dynamics ndcurves"
CCROC_MAX_ACCELERATION_MPS2 = 10.0
"""C-CROC's default cap on |c''| per axis [m/s^2]."""
CCROC_CONE_MARGIN = 1e-3
"""C-CROC's default tightening of its (row-normalized) cone inequalities."""
GENERATORS_PER_CONTACT = 4
SUPPORTED_BOUNDARIES = (BOUNDARY_ORDERS[:2], BOUNDARY_ORDERS[:3])
SOLVERS = ("quadprog", "glpk")
_UNCAPPED_MPS2 = 1e9  # C-CROC always writes the cap rows in continuous mode; this makes them inert
_MISSING_LIBRARY = re.compile(r"(\S+\.so[\w.]*): cannot open shared object file")


@dataclass(frozen=True)
class _Library:
    bezier: object  # hpp_bezier_com_traj
    centroidal: object  # hpp_centroidal_dynamics
    curves: object | None  # ndcurves: lets C-CROC hand back its curve (None: rebuilt from x)


def available() -> bool:
    """Whether hpp-bezier-com-traj can be imported (preloading its shared libraries if needed)."""
    try:
        _library()
    except SolverNotFound:
        return False
    return True


@cache
def _library() -> _Library:
    spec = importlib.util.find_spec("hpp_bezier_com_traj")
    if spec is None or spec.origin is None:
        raise SolverNotFound(f"C-CROC's library hpp-bezier-com-traj is not installed: {INSTALL}")
    dirs = _library_dirs(Path(spec.origin))
    loaded: set[str] = set()
    while True:
        try:
            bezier = importlib.import_module("hpp_bezier_com_traj")
            centroidal = importlib.import_module("hpp_centroidal_dynamics")
            break
        except ImportError as error:  # a shared library the loader cannot find: preload it
            _preload(_missing_name(error), dirs, loaded)
    try:
        with warnings.catch_warnings():  # boost.python notes converters registered twice
            warnings.simplefilter("ignore", RuntimeWarning)
            curves = importlib.import_module("ndcurves")
    except ImportError:
        curves = None
    return _Library(bezier, centroidal, curves)


def _library_dirs(extension: Path) -> list[Path]:
    """cmeel's lib directories: the one above the extension's site-packages, then sys.path's."""
    candidates = [extension.parents[2]] + [Path(p) / "cmeel.prefix" / "lib" for p in sys.path if p]
    return list(dict.fromkeys(d for d in candidates if d.is_dir()))


def _missing_name(error: Exception) -> str:
    match = _MISSING_LIBRARY.search(str(error))
    if match is None:
        raise SolverNotFound(f"hpp-bezier-com-traj cannot be imported ({error}); reinstall it: {INSTALL}") from error
    return match.group(1)


def _preload(name: str, dirs: list[Path], loaded: set[str]) -> None:
    """dlopen ``name`` from ``dirs`` with RTLD_GLOBAL, its own missing dependencies first.

    A library already loaded is found by its soname when a later one needs it, which is what
    LD_LIBRARY_PATH would have done had it been set before the process started.
    """
    path = next((d / name for d in dirs if (d / name).is_file()), None)
    if path is None or name in loaded:
        where = [str(d) for d in dirs]
        raise SolverNotFound(f"hpp-bezier-com-traj needs {name}, which cannot be loaded from {where}: {INSTALL}")
    loaded.add(name)
    while True:
        try:
            ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
            return
        except OSError as error:
            _preload(_missing_name(error), dirs, loaded)


def ccroc_friction(friction: float) -> float:
    """C-CROC's coefficient mu_c giving our pyramid |f.t1|, |f.t2| <= mu f.n: sqrt(2) mu."""
    return float(np.sqrt(2.0) * friction)


def ccroc_tangents(normal_w) -> np.ndarray:
    """Rows (T1, T2): the tangent axes of C-CROC's friction pyramid at a contact of normal n."""
    n = np.asarray(normal_w, dtype=float) / np.linalg.norm(normal_w)
    t1 = np.cross(n, [0.0, 1.0, 0.0])
    if np.linalg.norm(t1) < 1e-5:
        t1 = np.cross(n, [1.0, 0.0, 0.0])
    t1 /= np.linalg.norm(t1)
    return np.array([t1, np.cross(n, t1)])


def same_pyramid(normal_w) -> bool:
    """Whether C-CROC's pyramid (with :func:`ccroc_friction`) is ours at this normal."""
    return _same_pyramid(tuple(np.asarray(normal_w, dtype=float).tolist()))


@lru_cache(maxsize=1024)
def _same_pyramid(normal: tuple[float, float, float]) -> bool:
    t1 = contact_frame(normal)[0]
    return bool(np.max(np.abs(ccroc_tangents(normal) @ t1)) > 1.0 - 1e-9)


def ccroc_time_step(problem: TransitionProblem) -> float:
    """C-CROC's timeStep [s] giving our samples: duration / (samples_per_phase - 1), equal phases."""
    steps = np.array([p.duration_s for p in problem.phases]) / (problem.samples_per_phase - 1)
    if np.ptp(steps) > 1e-9 * steps.max():
        durations = [round(p.duration_s, 9) for p in problem.phases]
        raise ProblemError(
            "constraints",
            f'"sampled" cannot be reproduced by C-CROC: it samples every phase with one time step, we '
            f"put samples_per_phase={problem.samples_per_phase} samples in each phase, so the samples "
            f'coincide only when all phases last equally long (here {durations} s); use "continuous"',
        )
    return float(steps[0])


def comparable_problem(problem: TransitionProblem, constraints: str | None = None) -> TransitionProblem:
    """The problem C-CROC solves: angular="zero", no force bound, ``constraints`` (default: the
    problem's). Raises :class:`ProblemError` (a ValueError) for what C-CROC cannot state."""
    mode = problem.constraints if constraints is None else choice(constraints, "constraints", CONSTRAINT_MODES)
    if problem.boundary not in SUPPORTED_BOUNDARIES:
        raise ProblemError(
            "boundary",
            f"C-CROC fixes position and velocity (degree 4) or also acceleration (degree 6) at both "
            f"ends: use {list(SUPPORTED_BOUNDARIES[0])} or {list(SUPPORTED_BOUNDARIES[1])}, "
            f"got {list(problem.boundary)}",
        )
    if problem.n_subhorizons != 1:
        raise ProblemError("waypoints", "C-CROC solves one curve: compare problem.subproblems() one by one")
    for i, phase in enumerate(problem.phases):
        for leg, normal in phase.normals.items():
            if not same_pyramid(normal):
                raise ProblemError(
                    f"phases[{i}].normals.{leg}",
                    f"C-CROC's friction pyramid at normal {np.round(normal, 6).tolist()} is turned about "
                    "the normal relative to ours (they agree on flat ground and for normals in the xz or yz plane)",
                )
    changes = {"angular": "zero", "angular_bound_nm": None, "max_normal_force_n": None, "constraints": mode}
    if all(getattr(problem, name) == value for name, value in changes.items()):
        comparable = problem  # already comparable: no copy to validate again
    else:
        comparable = problem.replace(**changes)
    if mode == "sampled":
        ccroc_time_step(comparable)
    return comparable


@dataclass(frozen=True)
class CcrocProblem:
    """A problem in C-CROC's terms, ready for ``computeCOMTraj(data, phase_durations_s, time_step_s)``.

    Attributes:
        problem: The comparable problem (:func:`comparable_problem`) this is the translation of.
        data: hpp_bezier_com_traj.ProblemData (CWC of each phase, boundary states, flags).
        phase_durations_s: Duration of each phase [s]. time_step_s: -1 (continuous) or dt [s].
        build_time_s: Time to build ``data``, CWC double descriptions (cdd) included [s].
        failed_phase: Index of a phase whose CWC C-CROC could not compute (then ``data`` is
            incomplete), else None.
    """

    problem: TransitionProblem
    data: object
    phase_durations_s: np.ndarray
    time_step_s: float
    build_time_s: float
    failed_phase: int | None = None


def to_ccroc(
    problem: TransitionProblem,
    constraints: str | None = None,
    *,
    max_acceleration_mps2: float | None = CCROC_MAX_ACCELERATION_MPS2,
    cone_margin: float = CCROC_CONE_MARGIN,
    cwc_cache: dict | None = None,
) -> CcrocProblem:
    """Build C-CROC's ProblemData for :func:`comparable_problem` (problem, constraints).

    Args:
        max_acceleration_mps2: C-CROC's cap on |c''| per axis [m/s^2] (also applied at the
            samples in sampled mode); None removes it.
        cone_margin: C-CROC's tightening of its normalized cone inequalities; 0 removes it.
        cwc_cache: A dict shared across calls to reuse the CWC of contact sets seen before (on a
            patch of landings only the landed phase changes); None computes every CWC.
    """
    bezier = _library().bezier
    comparable = comparable_problem(problem, constraints)
    if max_acceleration_mps2 is None:
        cap = _UNCAPPED_MPS2
    else:
        cap = number(max_acceleration_mps2, "max_acceleration", low=0.0, low_open=True)
    margin = number(cone_margin, "cone_margin", low=0.0)
    start = time.perf_counter()
    data = bezier.ProblemData()
    failed = None
    for i, phase in enumerate(comparable.phases):
        normals = [phase.normals[leg] for leg in phase.legs]
        equilibrium = _equilibrium(phase.contact_points_w, normals, comparable.mass_kg, comparable.friction, cwc_cache)
        if equilibrium is None:
            failed = i
            break
        data.addContact(bezier.ContactData(equilibrium))  # copies the CWC
    k = len(comparable.boundary)
    for names, state in ((("c0_", "dc0_", "ddc0_"), comparable.initial), (("c1_", "dc1_", "ddc1_"), comparable.final)):
        for name, value in zip(names, state.com_derivatives(k)):
            setattr(data, name, np.array(value))
    flags = bezier.INIT_POS | bezier.INIT_VEL | bezier.END_VEL | bezier.END_POS
    if k == 3:
        flags |= bezier.INIT_ACC | bezier.END_ACC
    data.constraints_.flag_ = flags
    data.constraints_.maxAcceleration_ = cap
    data.constraints_.constrainAcceleration_ = max_acceleration_mps2 is not None
    data.constraints_.reduce_h_ = margin
    build_time = time.perf_counter() - start
    step = ccroc_time_step(comparable) if comparable.constraints == "sampled" else -1.0
    durations = np.array([p.duration_s for p in comparable.phases])
    durations.setflags(write=False)
    return CcrocProblem(comparable, data, durations, step, build_time, failed)


def _equilibrium(points_w, normals_w, mass_kg: float, friction: float, cwc_cache: dict | None = None):
    """The CWC of contacts as a centroidal_dynamics.Equilibrium (double description), or None."""
    points, normals = np.asarray(points_w, dtype=float), np.asarray(normals_w, dtype=float)
    key = (mass_kg, friction, points.tobytes(), normals.tobytes())
    if cwc_cache is not None and key in cwc_cache:
        return cwc_cache[key]
    centroidal = _library().centroidal
    equilibrium = centroidal.Equilibrium(
        "footholds", mass_kg, GENERATORS_PER_CONTACT, centroidal.SolverLP.SOLVER_LP_QPOASES, True, 0, False
    )  # no cdd retries: they perturb the contacts
    pp = centroidal.EquilibriumAlgorithm.EQUILIBRIUM_ALGORITHM_PP
    if not equilibrium.setNewContacts(points, normals, ccroc_friction(friction), pp):
        return None
    if cwc_cache is not None:
        cwc_cache[key] = equilibrium
    return equilibrium


def ccroc_wrench_cone(points_w, normals_w, friction: float) -> tuple[np.ndarray, np.ndarray]:
    """C-CROC's CWC for contacts (j, 3) and our ``friction``: (H, h) such that an admissible
    gravito-inertial wrench w = -(sum f_i, sum p_i x f_i) satisfies H w <= h."""
    equilibrium = _equilibrium(points_w, normals_w, 1.0, friction)
    if equilibrium is None:
        raise FootholdsError("cdd could not compute the cone of these contacts (C-CROC needs two or more)")
    H, h = equilibrium.getPolytopeInequalities()
    return np.asarray(H), np.asarray(h)


@dataclass(frozen=True)
class CcrocResult:
    """C-CROC's answer to a comparable problem.

    Attributes:
        feasible: computeCOMTraj's success flag. status: "optimal", "infeasible" (no success)
            or "cwc_failed" (cdd could not compute a phase's CWC; nothing was solved).
        solve_time_s: The computeCOMTraj call [s]. build_time_s: ProblemData and CWCs [s].
        constraints, time_step_s, solver: How it was solved.
        free_point: C-CROC's free control point x [m]. com: its CoM curve (from ndcurves, or
            rebuilt from x when ndcurves is absent; ``curve_source`` says which).
        cost: C-CROC's objective value. problem: the comparable problem.
    """

    feasible: bool
    status: str
    solve_time_s: float
    build_time_s: float
    constraints: str
    time_step_s: float
    solver: str
    free_point: np.ndarray | None = None
    com: Bezier | None = None
    curve_source: str | None = None
    cost: float | None = None
    problem: TransitionProblem | None = field(default=None, compare=False, repr=False)

    def com_position(self, times_s, order: int = 0) -> np.ndarray:
        """CoM position (or its order-th derivative) at times [s] on C-CROC's curve, (K, 3)."""
        if self.com is None:
            raise FootholdsError(f"C-CROC returned no curve (status {self.status!r})")
        return self.com.evaluate(np.clip(np.atleast_1d(times_s), 0.0, self.com.duration_s), order)

    def verify(self, dense_per_phase: int = 20) -> VerificationReport:
        """Our independent check of C-CROC's curve, as :func:`footholds.feasibility.verify.verify`.

        At every sample time (and ``dense_per_phase`` times per closed phase) the smallest wrench
        residual that forces in our friction pyramids can reach with L_dot = 0 is found, the worst
        of them (:func:`~footholds.feasibility.verify.worst_wrench_residual`: NNLS witnesses, then
        one LP); the curve's end derivatives must be the boundary states. "continuous" needs both levels, "sampled" the samples.
        """
        problem = self.problem
        tol = RELATIVE_TOLERANCE * problem.mass_kg * GRAVITY_MPS2
        if not self.feasible:
            return VerificationReport(ok=True, checked=False, tolerance_n=tol, reason="nothing to verify: infeasible")
        starts = problem.phase_start_times_s
        dense = [np.linspace(starts[j], starts[j + 1], dense_per_phase) for j in range(len(problem.phases))]
        _, sample_residual = self._worst_residual(problem.sample_times_s())
        dense_count, dense_residual = self._worst_residual(dense)
        boundary = self._boundary_error()
        samples_ok = sample_residual <= tol and boundary <= BOUNDARY_TOLERANCE
        dense_ok = dense_residual <= tol
        ok = samples_ok and (dense_ok or problem.constraints == "sampled")
        reason = "" if ok else ("violations at the samples" if not samples_ok else "violations between the samples")
        return VerificationReport(
            ok,
            True,
            tol,
            max_wrench_residual=sample_residual,
            max_boundary_error=boundary,
            dense_times_checked=dense_count,
            dense_max_wrench_residual=dense_residual,
            dense_ok=dense_ok,
            reason=reason,
        )

    def _worst_residual(self, times_per_phase) -> tuple[int, float]:
        zero = (np.zeros(3), np.zeros(3))
        points = [
            (phase, com, acc, zero)
            for phase, times in zip(self.problem.phases, times_per_phase)
            for com, acc in zip(self.com_position(times), self.com_position(times, 2))
        ]
        return len(points), worst_wrench_residual(self.problem, points)

    def _boundary_error(self) -> float:
        k = len(self.problem.boundary)
        worst = 0.0
        for t, state in ((0.0, self.problem.initial), (self.problem.duration_s, self.problem.final)):
            got = np.array([self.com_position(t, r)[0] for r in range(k)])
            wanted = state.com_derivatives(k)
            worst = max(worst, float(np.max(np.abs(got - wanted) / (1.0 + np.abs(wanted)))))
        return worst


def solve_ccroc(
    problem: TransitionProblem | CcrocProblem, constraints: str | None = None, *, solver: str = "quadprog", **options
) -> CcrocResult:
    """Solve with C-CROC: :func:`to_ccroc` (``constraints`` and ``options``) then computeCOMTraj.

    ``problem`` may also be a :class:`CcrocProblem` already built. ``solver``: "quadprog"
    (C-CROC's default, minimizes its acceleration cost) or "glpk" (an LP: feasibility only).
    """
    choice(solver, "solver", SOLVERS)
    built = problem if isinstance(problem, CcrocProblem) else to_ccroc(problem, constraints, **options)
    bezier = _library().bezier
    solver_type = {"quadprog": bezier.SolverType.SOLVER_QUADPROG, "glpk": bezier.SolverType.SOLVER_GLPK}
    common = {
        "build_time_s": built.build_time_s,
        "constraints": built.problem.constraints,
        "time_step_s": built.time_step_s,
        "solver": solver,
        "problem": built.problem,
    }
    if built.failed_phase is not None:
        return CcrocResult(False, "cwc_failed", 0.0, **common)
    start = time.perf_counter()
    raw = bezier.computeCOMTraj(built.data, built.phase_durations_s, built.time_step_s, solver_type[solver])
    solve_time = time.perf_counter() - start
    if not raw.success:
        return CcrocResult(False, "infeasible", solve_time, **common)
    x = np.array(raw.x[:3], dtype=float)
    x.setflags(write=False)
    curve, source = _returned_curve(raw), "ccroc"
    if curve is None:
        curve, source = com_curve(built.problem).curve(x), "free point"
    return CcrocResult(
        True, FEASIBLE_STATUS, solve_time, free_point=x, com=curve, curve_source=source, cost=float(raw.cost), **common
    )


def _returned_curve(raw) -> Bezier | None:
    """C-CROC's CoM curve as our Bezier (its control points), None without ndcurves."""
    if _library().curves is None:
        return None
    c_of_t = raw.c_of_t
    return Bezier(np.array(c_of_t.waypoints(), dtype=float).T, float(c_of_t.max() - c_of_t.min()))


@dataclass(frozen=True)
class Comparison:
    """Our convex evaluator and C-CROC on the same comparable problems, in order."""

    ours: tuple[TransitionResult, ...]
    ccroc: tuple[CcrocResult, ...]

    @property
    def agreement(self) -> float:
        """Fraction of problems with the same verdict."""
        return float(np.mean([a.feasible == b.feasible for a, b in zip(self.ours, self.ccroc)]))

    @property
    def disagreements(self) -> tuple[int, ...]:
        """Indices of the problems whose verdicts differ."""
        return tuple(i for i, (a, b) in enumerate(zip(self.ours, self.ccroc)) if a.feasible != b.feasible)


def compare(
    problems, constraints: str | None = None, *, solver: str = DEFAULT_SOLVER, share_cwc: bool = True, **ccroc_options
) -> Comparison:
    """Solve each problem's :func:`comparable_problem` with :func:`solve_convex` and C-CROC.

    ``share_cwc`` reuses the CWC of contact sets already seen (see :func:`to_ccroc`).
    """
    cwc_cache = {} if share_cwc else None
    ours, theirs = [], []
    for problem in problems:
        comparable = comparable_problem(problem, constraints)
        ours.append(solve_convex(comparable, solver))
        theirs.append(solve_ccroc(comparable, cwc_cache=cwc_cache, **ccroc_options))
    return Comparison(tuple(ours), tuple(theirs))


def nominal_landing_w(robot, leg: str = "RF", step_m: float | None = None) -> np.ndarray:
    """The swing foot's nominal landing in :func:`footholds.examples.crawl_transition` [m]
    (``step_m`` default: the robot's step, HyQ 0.2)."""

    step_m = robot_defaults(robot).step_length_m if step_m is None else step_m
    return standing_footholds_w(robot)[leg] + np.array([step_m, 0.0, 0.0])


def landing_problem(
    landing_w,
    *,
    robot=None,
    leg: str = "RF",
    step_m: float | None = None,
    constraints: str = "continuous",
    boundary=BOUNDARY_ORDERS[:3],
    **problem_fields,
) -> TransitionProblem:
    """The crawl transition of ``leg`` landing at ``landing_w``, in C-CROC's terms, ending at rest.

    :func:`footholds.examples.crawl_transition` with angular="zero", no force bound and the
    given boundary; its final CoM keeps its position but has zero velocity and acceleration.
    """

    landing = np.asarray(landing_w, dtype=float)
    problem = crawl_transition(
        leg=leg,
        step_m=step_m,
        robot=robot,
        landing_w=landing,
        angular="zero",
        boundary=tuple(boundary),
        max_normal_force_n=None,
        constraints=constraints,
        **problem_fields,
    )
    at_rest = BoundaryState(com=problem.final.com, orientation=problem.final.orientation)
    name = f"{problem.name}, landing ({landing[0]:.3f}, {landing[1]:.3f}) m, at rest"
    return problem.replace(final=at_rest, name=name)


def landing_patch_problems(
    cells: int = 15,
    resolution_m: float = 0.02,
    *,
    robot=None,
    leg: str = "RF",
    step_m: float | None = None,
    **options,
) -> list[TransitionProblem]:
    """:func:`landing_problem` for every cell of a ``cells`` x ``cells`` patch around the nominal
    landing (flat ground, z = 0), in the order of ``PatchGrid(...).xy_w.reshape(-1, 2)``
    (row i along world x, column j along world y). ``step_m``: as for :func:`nominal_landing_w`;
    ``options`` go to :func:`landing_problem`."""

    if robot is None:
        robot = hyq()
    grid = PatchGrid(nominal_landing_w(robot, leg, step_m), cells, resolution_m)
    return [
        landing_problem([x, y, 0.0], robot=robot, leg=leg, step_m=step_m, **options)
        for x, y in grid.xy_w.reshape(-1, 2)
    ]
