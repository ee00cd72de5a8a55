"""Simulation block: HyQ in MuJoCo on the terrain scenarios, at 1 kHz, torque-driven.

:func:`build_model` turns the planner's URDF robot and a terrain into a ``mujoco.MjModel``
(:mod:`.model`, with the terrain geometry from :mod:`.terrain_geometry`); :class:`HyqSim`
steps it with joint torques and reads :class:`SimState` in the planner's conventions
(:mod:`.simulator`). Every 12-vector is in ``JOINT_NAMES`` order (LF, RF, LH, RH; HAA, HFE, KFE).
``import footholds.sim`` does not import MuJoCo; building a model or a simulator does (and says
how to install it if it is missing).
"""

from .model import (
    FOOT_FRAMES,
    JOINT_NAMES,
    CollisionShapes,
    SimulatorError,
    build_model,
    build_spec,
    prepare_urdf,
)
from .simulator import HyqSim, SimState, rpy_from_matrix
from .terrain_geometry import (
    GroundBox,
    GroundHeightField,
    GroundPlane,
    terrain_geometry,
)

__all__ = [
    "FOOT_FRAMES",
    "JOINT_NAMES",
    "CollisionShapes",
    "GroundBox",
    "GroundHeightField",
    "GroundPlane",
    "HyqSim",
    "SimState",
    "SimulatorError",
    "build_model",
    "build_spec",
    "prepare_urdf",
    "rpy_from_matrix",
    "terrain_geometry",
]
