"""Gains and limits of the whole-body controller: one typed object, every knob explained.

Gains of the base task are accelerations per unit error (the desired wrench multiplies them by
the mass or the inertia), so they read as natural frequencies: ``kp = ω_n²``, ``kd = 2 ζ ω_n``.
The defaults are critically damped (ζ = 1).

The defaults are HyQ's. :meth:`WbcSettings.for_robot` derives another robot's from them by the
robot's own leg length ``L`` (``s = L / 0.696``, :func:`footholds.robot.robot_defaults`), mass
``m``, leg inertias and URDF torque limits, never by its name:

* **base gains** (accelerations): Froude similarity, ``ω_n ∝ √(g / L)``: ``kp / s``, ``kd / √s``
  (ζ kept);
* **normal-force bounds**: the largest ``1000 N × f_max / 1500 N`` with f_max of
  :func:`~footholds.robot.robot_defaults` (the planner's bound, HyQ 1500 N); the least
  ``10 N × m / 86.774 kg`` (the same share of the weight);
* **torque limit**: the largest of the URDF's joint effort limits (each joint's own applies too);
* **wrench weights**: the moment weights ``× 1 / s²`` (they stand for a lever arm ∝ L);
* **swing-leg joint gains**: per joint j, by the leg's joint-space inertia ``I_j`` at standing
  (:meth:`~footholds.control.rigid_body.RigidBodyModel.standing_joint_inertias_kg_m2`) over HyQ's
  ``I_j^HyQ`` = (0.3068, 0.2295, 0.02618) kg m², with the Froude frequency:
  ``kp_j × (I_j / I_j^HyQ) / s``, ``kd_j × (I_j / I_j^HyQ) / √s``. The damping ratio
  ``kd / (2 √(kp I))`` is HyQ's, the natural frequency ``× 1 / √s`` and ``kd dt / I`` (the
  explicit-discretization margin, bound 2) ``× 1 / √s``: HyQ's 0.61 for the shank at 500 Hz
  becomes 0.89 on Solo-12 (s = 0.47), the smallest robot of :data:`footholds.robot.ROBOTS`;
* **swing velocity damping** λ [m] ``× s`` (the Jacobian's entries are lengths).

Every derived number is rounded to 4 significant digits, so HyQ's are exactly the defaults.
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass, fields

import numpy as np

from ..errors import ProblemError, SolverNotFound
from ..robot.defaults import HYQ_MASS_KG, HYQ_MAX_NORMAL_FORCE_N, robot_defaults
from ..robot.model import RobotModel
from ..validation import array, number
from .rigid_body import RigidBodyModel

_QP_SOLVER_PREFERENCE = ("daqp", "piqp", "proxqp", "clarabel", "osqp")

HYQ_JOINT_INERTIAS_KG_M2 = (0.30679825, 0.22947246, 0.02618499)
"""HyQ's joint-space leg inertias (HAA, HFE, KFE) [kg m²] at standing, mean over its legs
(:meth:`~footholds.control.rigid_body.RigidBodyModel.standing_joint_inertias_kg_m2`)."""

_SIGNIFICANT_DIGITS = 4


@dataclass(frozen=True, eq=False)
class WbcSettings:
    """Gains and limits of :class:`~footholds.control.wbc.WholeBodyController` (defaults for HyQ, 87 kg).

    Attributes:
        kp_com: CoM position gain per world axis [1/s²]. Default (100, 100, 144): ω_n = 10 rad/s
            horizontally (a 3 cm error asks 3 m/s², about 260 N on HyQ, well inside the friction
            cones of four or three feet), 12 rad/s vertically (stiffer height, the weight is there
            to push against).
        kd_com: CoM velocity gain [1/s]. Default (20, 20, 24): critically damped.
        kp_rot: Orientation gain about the base axes (x roll, y pitch, z yaw) [1/s²]. Default
            (144, 144, 64): ω_n = 12 rad/s for roll/pitch (a 0.05 rad error asks ~30 N m roll,
            ~80 N m pitch), 8 rad/s for yaw (yaw moments need friction, the scarcest resource).
        kd_rot: Angular-velocity gain about the base axes [1/s]. Default (24, 24, 16): critically damped.
        friction: μ of the friction pyramid ``|f·t_i| <= μ f·n`` (its faces, not the cone: to be
            inside a cone of coefficient μ_c use μ <= μ_c / √2). Default 0.6.
        min_normal_force_n: Least normal force of a stance foot [N] (keeps it loaded; 10).
        max_normal_force_n: Largest normal force of a stance foot [N] (1000).
        max_torque_nm: Joint torque limit [N m] (150, HyQ's actuators); the robot's own per-joint
            limit applies too if lower.
        wrench_weights: Weights W of the wrench error (force x, y, z [1/N²]; moment x, y, z
            [1/(N m)²]). Default (1, 1, 1, 10, 10, 10): 1 N m of moment error costs as much as ~3 N
            of force error, the ratio of a lever arm of ~0.3 m (the feet about the CoM).
        force_regularization: ε of ``ε ‖f‖²`` [1/N²]; picks the most even distribution among the
            force sets that give the same wrench (1e-3: biases the wrench by ~1e-4 of its size).
        swing_kp: Swing-leg joint stiffness (HAA, HFE, KFE) [N m/rad]. Default (300, 300, 300): a
            0.1 rad error gives 30 N m; with HyQ's standing leg inertias (0.31, 0.23, 0.026 kg m²
            about HAA, HFE, KFE) ω_n ≈ 31, 36, 107 rad/s.
        swing_kd: Swing-leg joint damping [N m s/rad]. Default (8, 8, 8): ζ ≈ 0.42, 0.48, 1.4;
            ``kd dt / I`` = 0.3 for the shank at 1 kHz (0.6 at 500 Hz), well below the
            explicit-discretization bound 2.

    :meth:`for_robot` derives all of them for another robot (module docstring).
        swing_velocity_damping_m: Damping λ [m] of the least-squares inverse of the leg Jacobian
            that maps the foot velocity to joint velocities; only matters near a stretched leg.
        qp_solver: qpsolvers backend for the force QP, or None for the first installed of
            daqp, piqp, proxqp, clarabel, osqp (daqp, dense active set, is fastest at 12 variables).
    """

    kp_com: np.ndarray = (100.0, 100.0, 144.0)  # type: ignore[assignment]
    kd_com: np.ndarray = (20.0, 20.0, 24.0)  # type: ignore[assignment]
    kp_rot: np.ndarray = (144.0, 144.0, 64.0)  # type: ignore[assignment]
    kd_rot: np.ndarray = (24.0, 24.0, 16.0)  # type: ignore[assignment]
    friction: float = 0.6
    min_normal_force_n: float = 10.0
    max_normal_force_n: float = 1000.0
    max_torque_nm: float = 150.0
    wrench_weights: np.ndarray = (1.0, 1.0, 1.0, 10.0, 10.0, 10.0)  # type: ignore[assignment]
    force_regularization: float = 1e-3
    swing_kp: np.ndarray = (300.0, 300.0, 300.0)  # type: ignore[assignment]
    swing_kd: np.ndarray = (8.0, 8.0, 8.0)  # type: ignore[assignment]
    swing_velocity_damping_m: float = 1e-2
    qp_solver: str | None = None

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)
        for name in ("kp_com", "kd_com", "kp_rot", "kd_rot", "swing_kp", "swing_kd", "wrench_weights"):
            shape = (6,) if name == "wrench_weights" else (3,)
            value = array(getattr(self, name), f"WbcSettings.{name}", shape, max_abs=1e9)
            if np.any(value < 0.0):
                raise ProblemError(f"WbcSettings.{name}", f"must be >= 0, got {value.tolist()}")
            put(name, value)
        if np.all(self.wrench_weights == 0.0):
            raise ProblemError("WbcSettings.wrench_weights", "must not all be zero (nothing to track)")
        put("friction", number(self.friction, "WbcSettings.friction", low=0.0, low_open=True, high=10.0))
        put("min_normal_force_n", number(self.min_normal_force_n, "WbcSettings.min_normal_force_n", low=0.0, high=1e6))
        put(
            "max_normal_force_n",
            number(
                self.max_normal_force_n,
                "WbcSettings.max_normal_force_n",
                low=self.min_normal_force_n,
                low_open=True,
                high=1e7,
            ),
        )
        put("max_torque_nm", number(self.max_torque_nm, "WbcSettings.max_torque_nm", low=0.0, low_open=True, high=1e6))
        put(
            "force_regularization",
            number(
                self.force_regularization,
                "WbcSettings.force_regularization",
                low=0.0,
                low_open=True,
                high=1e3,
            ),
        )
        put(
            "swing_velocity_damping_m",
            number(
                self.swing_velocity_damping_m,
                "WbcSettings.swing_velocity_damping_m",
                low=0.0,
                high=1.0,
            ),
        )
        if self.qp_solver is not None and not isinstance(self.qp_solver, str):
            raise ProblemError("WbcSettings.qp_solver", f"must be a solver name or None, got {self.qp_solver!r}")

    @classmethod
    def for_robot(cls, robot: RobotModel, **overrides) -> WbcSettings:
        """The defaults derived for ``robot`` by the rules of the module docstring (HyQ: the
        defaults themselves); ``overrides`` set any field directly.

        Reads the leg inertias from the URDF with pinocchio (``robot.urdf_path`` must be set).
        """
        if not isinstance(robot, RobotModel):
            raise ProblemError("robot", f"must be a RobotModel (footholds.robot.load), got {type(robot).__name__}")
        unknown = sorted(set(overrides) - {f.name for f in fields(cls)})
        if unknown:
            raise ProblemError("overrides", f"unknown WbcSettings fields {unknown}")
        base, defaults = cls(), robot_defaults(robot)
        s = defaults.length_scale
        inertia_ratio = RigidBodyModel(robot).standing_joint_inertias_kg_m2() / np.array(HYQ_JOINT_INERTIAS_KG_M2)
        moments = base.wrench_weights[3:] / s**2
        derived = {
            "kp_com": base.kp_com / s,
            "kd_com": base.kd_com / math.sqrt(s),
            "kp_rot": base.kp_rot / s,
            "kd_rot": base.kd_rot / math.sqrt(s),
            "min_normal_force_n": base.min_normal_force_n * robot.mass_kg / HYQ_MASS_KG,
            "max_normal_force_n": base.max_normal_force_n * defaults.max_normal_force_n / HYQ_MAX_NORMAL_FORCE_N,
            "max_torque_nm": max(float(np.max(leg.torque_limit_nm)) for leg in robot.legs.values()),
            "wrench_weights": np.concatenate([base.wrench_weights[:3], moments]),
            "swing_kp": base.swing_kp * inertia_ratio / s,
            "swing_kd": base.swing_kd * inertia_ratio / math.sqrt(s),
            "swing_velocity_damping_m": base.swing_velocity_damping_m * s,
        }
        rounded = {name: _significant(value) for name, value in derived.items()}
        return cls(**{**rounded, **overrides})


def _significant(value, digits: int = _SIGNIFICANT_DIGITS):
    """``value`` (a number or an array) rounded to ``digits`` significant digits."""
    values = np.atleast_1d(np.asarray(value, dtype=float))
    out = np.array([float(f"{v:.{digits}g}") for v in values])
    return float(out[0]) if np.ndim(value) == 0 else out


def resolve_qp_solver(name: str | None) -> str:
    """The qpsolvers backend to use: ``name`` if installed, or the preferred installed one for None.

    DAQP, the first preference (a dependency), is found without importing qpsolvers (~0.5 s
    with every backend it wraps): the force QP calls it directly.

    Raises:
        SolverNotFound: qpsolvers, or the named backend, or every preferred backend is missing.
    """
    if name in (None, _QP_SOLVER_PREFERENCE[0]) and importlib.util.find_spec(_QP_SOLVER_PREFERENCE[0]) is not None:
        return _QP_SOLVER_PREFERENCE[0]
    try:
        import qpsolvers  # optional backends, imported at first need
    except ImportError:
        raise SolverNotFound("the force QP needs qpsolvers: pip install qpsolvers daqp") from None
    installed = list(qpsolvers.available_solvers)
    if name is None:
        for candidate in _QP_SOLVER_PREFERENCE:
            if candidate in installed:
                return candidate
        raise SolverNotFound(f"no QP backend for the force QP among {installed}: pip install daqp")
    if name not in installed:
        raise SolverNotFound(f"QP solver {name!r} is not installed (installed: {installed}): pip install {name}")
    return name
