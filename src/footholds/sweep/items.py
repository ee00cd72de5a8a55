"""The work items of a sweep: a problem file to check, or one foothold patch to evaluate.

Each item is frozen, validated at construction and has a ``key``: a readable label and a hash
of everything that decides its answer (the settings, and the content of the files it reads).
The key is what a rerun matches against ``results.jsonl`` to skip finished items, so a changed
file or setting is a new item, never a stale answer. Relative and absolute spellings of a path,
or a folder moved elsewhere, give the same key: only a file's name and content enter it (a terrain
description's own bytes, not those of a height map it references; a URDF's own bytes, not its
meshes'). The robot and the stairs' size enter the key only when they are not the defaults (HyQ,
the robot's stairs), so the keys of HyQ sweeps stay those of earlier versions.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..api import FORMULATIONS
from ..errors import ProblemError
from ..feasibility.problem import ANGULAR_MODES
from ..gait import GAITS
from ..io.robots import RobotSource
from ..io.terrain import load_terrain
from ..legs import LEGS
from ..robot import DEFAULT_ROBOT, robot_defaults
from ..selection.dynamic import SELECTION_RULES
from ..selection.grid import PatchGrid
from ..terrain import SCENARIOS
from ..validation import array, choice, number

PROBLEM_SUFFIX = ".json"
STAIRS_FIELDS = ("step_height_m", "tread_m")


@dataclass(frozen=True)
class CheckItem:
    """Decide every problem of one problem file, as ``footholds check FILE`` does.

    Attributes:
        path: The problem file (one JSON object or a list of them).
        formulation: "convex" or "nonlinear" (see :func:`footholds.check`).
        verify: Re-check every feasible result independently (``TransitionResult.verify``).
        robot: The robot of the problems that name none (a :class:`~footholds.io.robots.RobotSource`
            or a name of ``footholds.robot.ROBOTS``; default HyQ).
    """

    path: Path
    formulation: str = "convex"
    verify: bool = True
    robot: RobotSource | str = DEFAULT_ROBOT

    def __post_init__(self):
        object.__setattr__(self, "path", Path(self.path))
        choice(self.formulation, "formulation", FORMULATIONS)
        _flag(self.verify, "verify")
        object.__setattr__(self, "robot", _robot(self.robot))

    def describe(self) -> dict:
        """The item as JSON, as it appears in its line of ``results.jsonl``."""
        return {
            "kind": "check",
            "file": str(self.path),
            "formulation": self.formulation,
            "verify": self.verify,
            **self.robot.to_dict(),
        }

    def key(self) -> str:
        """The resume key (reads the file, and a URDF, to hash them)."""
        identity = {**self.describe(), "file": self.path.name, "sha256": file_sha256(self.path)}
        return _key(_robot_label(self.robot) + self.path.stem, _robot_identity(identity, self.robot))


@dataclass(frozen=True)
class PatchItem:
    """One foothold patch, as ``footholds patch`` evaluates it (see
    :func:`~footholds.selection.pipeline.evaluate_foothold_patch`).

    Attributes:
        leg: The leg whose next foothold is evaluated (LF, RF, LH, RH).
        velocity_w: Commanded base velocity (vx, vy) in the world frame [m/s].
        scenario: A built-in terrain (``footholds.terrain.SCENARIOS``), or None with ``terrain_file``.
        terrain_file: A terrain file (``footholds.io.terrain.load_terrain``) instead of a scenario.
        formulation: Dynamic check, "convex" or "nonlinear".
        gait: "crawl" or "trot".
        angular: Angular mode of the planned problems; "bounded" needs ``angular_bound_nm``.
        angular_bound_nm: Bound on |L_dot - L_dot_ref| [N m] for angular "bounded".
        cells: Cells per side of the patch (odd; default: the robot's, HyQ 15).
        resolution_m: Distance between neighbouring cell centres [m] (default: the robot's, HyQ 0.02).
        start_base_xy: Base position (x, y) at the start of the planned horizon [m].
        rule: Selection rule, "closest" or "cost" (``footholds.selection.dynamic.SELECTION_RULES``).
        robot: The robot (a :class:`~footholds.io.robots.RobotSource` or a name of
            ``footholds.robot.ROBOTS``; default HyQ). Its gait period, f_max and geometric
            thresholds are its own (:func:`footholds.robot.robot_defaults`).
        step_height_m, tread_m: The stairs scenario's step height and tread depth [m]
            (default: the robot's stairs, HyQ 0.08 and 0.30).
    """

    leg: str
    velocity_w: tuple[float, float]
    scenario: str | None = "stairs"
    terrain_file: Path | None = None
    formulation: str = "convex"
    gait: str = "crawl"
    angular: str = "tracked"
    angular_bound_nm: float | None = None
    cells: int | None = None
    resolution_m: float | None = None
    start_base_xy: tuple[float, float] = (0.0, 0.0)
    rule: str = "closest"
    robot: RobotSource | str = DEFAULT_ROBOT
    step_height_m: float | None = None
    tread_m: float | None = None

    def __post_init__(self):
        choice(self.leg, "leg", LEGS)
        object.__setattr__(self, "velocity_w", _pair(self.velocity_w, "velocity_w"))
        object.__setattr__(self, "start_base_xy", _pair(self.start_base_xy, "start_base_xy"))
        if (self.scenario is None) == (self.terrain_file is None):
            raise ProblemError("scenario", "give either a scenario or a terrain_file, not both or neither")
        if self.scenario is not None:
            choice(self.scenario, "scenario", SCENARIOS)
        else:
            object.__setattr__(self, "terrain_file", Path(self.terrain_file))
        choice(self.formulation, "formulation", FORMULATIONS)
        choice(self.gait, "gait", tuple(GAITS))
        choice(self.angular, "angular", ANGULAR_MODES)
        if self.angular_bound_nm is not None:
            object.__setattr__(
                self, "angular_bound_nm", number(self.angular_bound_nm, "angular_bound_nm", low=0.0, low_open=True)
            )
        elif self.angular == "bounded":
            raise ProblemError("angular_bound_nm", 'is required for angular "bounded"')
        object.__setattr__(self, "robot", _robot(self.robot))
        if self.cells is None or self.resolution_m is None:
            defaults = robot_defaults(self.robot.load())
            object.__setattr__(self, "cells", defaults.patch_cells if self.cells is None else self.cells)
            resolution = defaults.patch_resolution_m if self.resolution_m is None else self.resolution_m
            object.__setattr__(self, "resolution_m", resolution)
        grid = PatchGrid(np.zeros(3), self.cells, self.resolution_m)  # the patch's own rules for both
        object.__setattr__(self, "cells", grid.cells)
        object.__setattr__(self, "resolution_m", grid.resolution_m)
        choice(self.rule, "rule", SELECTION_RULES)
        for name in STAIRS_FIELDS:
            if getattr(self, name) is not None:
                if self.scenario != "stairs":
                    raise ProblemError(name, f"applies to the stairs scenario only, not {self.terrain_label!r}")
                object.__setattr__(self, name, number(getattr(self, name), name, low=0.0, low_open=True, high=10.0))

    @property
    def terrain_label(self) -> str:
        return self.scenario if self.scenario is not None else self.terrain_file.stem

    @property
    def stairs_params(self) -> dict:
        """The stairs' step height and tread given for this item (an empty dict: the robot's)."""
        return {name: getattr(self, name) for name in STAIRS_FIELDS if getattr(self, name) is not None}

    def describe(self) -> dict:
        """The item as JSON, as it appears in its line of ``results.jsonl``."""
        return {
            "kind": "patch",
            **self.robot.to_dict(),
            "scenario": self.scenario,
            "terrain_file": None if self.terrain_file is None else str(self.terrain_file),
            "leg": self.leg,
            "velocity_w": list(self.velocity_w),
            "formulation": self.formulation,
            "gait": self.gait,
            "angular": self.angular,
            "angular_bound_nm": self.angular_bound_nm,
            "cells": self.cells,
            "resolution_m": self.resolution_m,
            "start_base_xy": list(self.start_base_xy),
            "rule": self.rule,
            **{name: getattr(self, name) for name in STAIRS_FIELDS},
        }

    def key(self) -> str:
        """The resume key (reads a terrain file and a URDF to hash them)."""
        identity = {k: v for k, v in self.describe().items() if k not in STAIRS_FIELDS or v is not None}
        if self.terrain_file is not None:
            identity["terrain_file"] = self.terrain_file.name
            identity["terrain_sha256"] = file_sha256(self.terrain_file)
        vx, vy = self.velocity_w
        label = f"{_robot_label(self.robot)}{self.terrain_label}_{self.leg}_{vx:g}_{vy:g}_{self.formulation}"
        return _key(label, _robot_identity(identity, self.robot))


SweepItem = CheckItem | PatchItem


def folder_items(
    folder, *, formulation: str = "convex", verify: bool = True, robot: RobotSource | str = DEFAULT_ROBOT
) -> tuple[CheckItem, ...]:
    """One :class:`CheckItem` per ``*.json`` file directly in ``folder``, in name order; ``robot``
    is the robot of the problems that name none.

    Hidden files (a leading ".", e.g. the temporary files of an atomic write) are left out and
    sub-folders are not searched. The files are not parsed here: a bad file is the failing item
    of the sweep, recorded with its message, not a reason to stop the others.
    """
    folder = Path(folder)
    if not folder.exists():
        raise ProblemError(str(folder), "folder not found")
    if not folder.is_dir():
        raise ProblemError(str(folder), "is not a folder; give the folder that holds the problem files")
    files = sorted(
        p for p in folder.iterdir() if p.suffix.lower() == PROBLEM_SUFFIX and not p.name.startswith(".") and p.is_file()
    )
    if not files:
        raise ProblemError(str(folder), f"holds no {PROBLEM_SUFFIX} problem files")
    return tuple(CheckItem(path, formulation, verify, robot) for path in files)


def grid_items(
    legs: Sequence[str],
    velocities: Sequence,
    *,
    scenarios: Sequence[str] = (),
    terrain_files: Sequence = (),
    start_x_m: float | Mapping[str, float] = 0.0,
    stairs: Mapping[str, float] | None = None,
    **settings,
) -> tuple[PatchItem, ...]:
    """The grid terrains × legs × velocities of :class:`PatchItem` s, terrain-major.

    Args:
        legs: Leg names.
        velocities: Each a forward speed vx [m/s] or a pair (vx, vy).
        scenarios: Built-in terrain names; ``terrain_files``: terrain files (each loaded here
            once, so a bad file is an error before the sweep starts). At least one terrain.
        start_x_m: Base x at the start [m], one value or one per scenario name (missing: 0).
        stairs: ``step_height_m`` and ``tread_m`` [m] of the stairs scenario's items (it must be
            one of ``scenarios``; default: the robot's stairs).
        **settings: Any other :class:`PatchItem` field, the same for every item.
    """

    if not legs:
        raise ProblemError("legs", "give at least one leg")
    if not velocities:
        raise ProblemError("velocities", "give at least one velocity")
    if not scenarios and not terrain_files:
        raise ProblemError("scenarios", "give at least one scenario or terrain file")
    stairs = dict(stairs or {})
    if stairs and "stairs" not in scenarios:
        raise ProblemError(next(iter(stairs)), "applies to the stairs scenario, which is not in the grid")
    for name, values in (
        ("legs", legs),
        ("scenarios", scenarios),
        ("terrain_files", terrain_files),
        ("velocities", [tuple(_velocity(v, i)) for i, v in enumerate(velocities)]),
    ):
        _unique(values, name)
    for path in terrain_files:
        if not Path(path).exists():  # a file, or a ROS 2 bag's folder
            raise ProblemError(str(path), "terrain file not found")
        try:
            load_terrain(path)
        except ProblemError as error:  # its fields are the file's, not this function's
            raise ProblemError(str(path), str(error)) from None
    terrains = [{"scenario": name, **(stairs if name == "stairs" else {})} for name in scenarios]
    terrains += [{"scenario": None, "terrain_file": Path(path)} for path in terrain_files]
    items = []
    for terrain in terrains:
        name = terrain["scenario"]
        x = start_x_m.get(name, 0.0) if isinstance(start_x_m, Mapping) else start_x_m
        for leg in legs:
            for i, velocity in enumerate(velocities):
                items.append(PatchItem(leg, _velocity(velocity, i), **terrain, start_base_xy=(x, 0.0), **settings))
    return tuple(items)


def _robot(value) -> RobotSource:
    return value if isinstance(value, RobotSource) else RobotSource(value)


def _robot_label(robot: RobotSource) -> str:
    """The key's prefix: none for HyQ (keys as before robots were named), else the robot's label."""
    return "" if robot.is_default else f"{robot.label}_"


def _robot_identity(identity: dict, robot: RobotSource) -> dict:
    """``identity`` with the robot as the key sees it: left out for HyQ, a URDF by its name,
    content and foot frames."""
    identity = {k: v for k, v in identity.items() if k not in ("robot", "urdf", "foot_frames")}
    if robot.urdf is not None:
        identity.update(
            urdf=robot.urdf.name, urdf_sha256=file_sha256(robot.urdf), foot_frames=robot.to_dict()["foot_frames"]
        )
    elif not robot.is_default:
        identity["robot"] = robot.name
    return identity


def file_sha256(path) -> str:
    """The file's SHA-256, or "unreadable" (evaluating the item then reports why)."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return "unreadable"


def _key(label: str, identity: dict) -> str:
    digest = hashlib.sha256(json.dumps(identity, sort_keys=True, separators=(",", ":")).encode()).hexdigest()
    # The label also names files (OUT/patches/<key>.json): keep it to portable characters.
    return f"{re.sub(r'[^A-Za-z0-9._-]+', '_', label)}-{digest[:12]}"


def _velocity(value, index: int) -> tuple[float, float]:
    if isinstance(value, Iterable) and not isinstance(value, str):
        return _pair(value, f"velocities[{index}]")
    return (number(value, f"velocities[{index}]"), 0.0)


def _pair(value, field: str) -> tuple[float, float]:
    x, y = array(value, field, (2,))
    return (float(x), float(y))


def _flag(value, field: str) -> None:
    if not isinstance(value, bool):
        raise ProblemError(field, f"must be true or false, got {value!r}")


def _unique(values: Iterable, field: str) -> None:
    seen = set()
    for value in values:
        if value in seen:
            raise ProblemError(field, f"{value!r} appears twice")
        seen.add(value)
