"""Simulation block: a quadruped in MuJoCo on the terrain scenarios, at 1 kHz, torque-driven.

:func:`build_model` turns the planner's URDF robot and a terrain into a ``mujoco.MjModel``
(:mod:`.model`, with primitive collision shapes from :mod:`.shapes` and the terrain geometry
from :mod:`.terrain_geometry`); :class:`QuadrupedSim` (alias :data:`HyqSim`) steps it with
joint torques and reads :class:`SimState` in the planner's conventions (:mod:`.simulator`).
Every 12-vector is in :func:`joint_names` order (LF, RF, LH, RH; HAA, HFE, KFE; HyQ's are
:data:`JOINT_NAMES`). ``import footholds.sim`` does not import MuJoCo; building a model or a
simulator does (and says how to install it if it is missing).
"""

from .model import (
    FOOT_FRAMES,
    JOINT_NAMES,
    SimulatorError,
    build_model,
    build_spec,
    joint_names,
    prepare_urdf,
)
from .shapes import CollisionShapes, trunk_box
from .simulator import HyqSim, QuadrupedSim, SimState, rpy_from_matrix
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
    "QuadrupedSim",
    "SimState",
    "SimulatorError",
    "build_model",
    "build_spec",
    "joint_names",
    "prepare_urdf",
    "rpy_from_matrix",
    "terrain_geometry",
    "trunk_box",
]
