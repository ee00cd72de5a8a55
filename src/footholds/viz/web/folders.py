"""What ``footholds view DIR`` shows: a patch folder (``footholds patch --out``) or a simulate folder
(``footholds simulate --out``), read and checked, with the robot and terrain its settings name."""

from __future__ import annotations

import enum
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ...errors import FootholdsError, ProblemError
from ...io.patch import PATCH_KEYS, evaluate_from_settings, missing_patch_keys
from ...io.problems import read_json
from ...io.robots import RobotSource
from ...io.terrain import load_terrain
from ...io.trajectories import TRAJECTORIES_FILE, load_cell_trajectories
from ...robot import RobotModel, robot_defaults
from ...selection.trajectories import CellTrajectories, cell_trajectories
from ...terrain import Terrain

VIEWED_KEYS = (*PATCH_KEYS, "settings")
"""The fields of patch.json the viewer reads (its settings rebuild the robot and terrain)."""
LOG_KEYS = ("t_s", "com", "rpy", "feet_w")
"""The series of log.npz a replay needs at least (older logs lack the base pose and the joints,
which are then rebuilt from these; see :mod:`.replay`)."""


class FolderKind(enum.StrEnum):
    """What a folder holds."""

    PATCH = "patch"  # patch.json (+ patch.png, trajectories.npz)
    SIMULATE = "simulate"  # log.npz + metrics.json


@dataclass(frozen=True, eq=False)
class PatchFolder:
    """A ``footholds patch --out`` folder.

    Attributes:
        path: The folder.
        patch: patch.json, as read (the patch.json contract).
        trajectories: trajectories.npz (``footholds patch --trajectories``), or those
            :func:`solve_trajectories` solved; None without either.
        note: Why there are no trajectories, or "" with them.
    """

    path: Path
    patch: Mapping
    trajectories: CellTrajectories | None
    note: str = ""

    kind = FolderKind.PATCH

    @property
    def settings(self) -> Mapping:
        return self.patch["settings"]


@dataclass(frozen=True, eq=False)
class SimulateFolder:
    """A ``footholds simulate --out`` folder: its log (read-only arrays) and metrics.json's settings."""

    path: Path
    log: Mapping[str, np.ndarray]
    settings: Mapping

    kind = FolderKind.SIMULATE


def read_folder(folder) -> PatchFolder | SimulateFolder:
    """The patch or simulate folder at ``folder``.

    Raises:
        ProblemError: (field ``DIR``) the folder is missing, is neither kind, or its files are
            malformed; the message names the file and what the viewer needs.
    """
    path = Path(folder)
    if not path.exists():
        raise ProblemError("DIR", f"{str(path)!r} does not exist: give a footholds patch or simulate --out folder")
    if not path.is_dir():
        raise ProblemError("DIR", f"{str(path)!r} is not a folder: give a footholds patch or simulate --out folder")
    if (path / "patch.json").is_file():
        return _patch_folder(path)
    if (path / "log.npz").is_file():
        return _simulate_folder(path)
    raise ProblemError(
        "DIR",
        f"{str(path)!r} is neither a patch folder (no patch.json, from footholds patch --out) nor a simulate "
        "folder (no log.npz, from footholds simulate --out)",
    )


def folder_robot(settings: Mapping) -> RobotModel:
    """The robot a folder's settings name (``robot``, or ``urdf`` with ``foot_frames``)."""
    try:
        return RobotSource.from_dict(settings).load()
    except FootholdsError as error:
        raise ProblemError("DIR", f"the folder's robot cannot be loaded: {error}") from None


def folder_terrain(settings: Mapping, robot: RobotModel) -> tuple[Terrain | None, str]:
    """The terrain a folder's settings name, rebuilt as the subcommand built it, and a note:
    the built-in ``scenario`` scaled to ``robot`` (with the stairs' ``step_height_m``, ``tread_m``),
    or ``terrain_file`` (a path as given to the subcommand). A terrain file that cannot be read
    gives None and says why: the viewer shows the rest."""
    name, file = settings.get("scenario"), settings.get("terrain_file")
    if file:
        try:
            return load_terrain(file), ""
        except FootholdsError as error:
            return None, f"terrain file not shown: {error} (run footholds view from where the folder was written)"
    if name is None:
        return None, "no terrain named in the settings"
    params = {key: settings[key] for key in ("step_height_m", "tread_m") if settings.get(key) is not None}
    try:
        return robot_defaults(robot).scenario(name, **params), ""
    except FootholdsError as error:
        return None, f"terrain not shown: {error}"


def solve_trajectories(folder: PatchFolder, robot: RobotModel, terrain: Terrain) -> PatchFolder:
    """``folder`` with each feasible cell's trajectory, when it has no trajectories.npz: its
    patch evaluated again from patch.json's settings
    (:func:`~footholds.io.patch.evaluate_from_settings`) and, if that gives patch.json's feasible
    map, every feasible cell solved in full (:func:`~footholds.selection.trajectories.cell_trajectories`,
    ~10 ms a convex cell). Otherwise (another terrain file, another version) the folder comes
    back without trajectories and its note says why."""
    if folder.trajectories is not None:
        return folder
    patch = folder.patch
    try:
        again = evaluate_from_settings(folder.settings, robot, terrain, search=patch.get("search", "full"))
    except FootholdsError as error:
        return replace(folder, note=f"the cells are shown without trajectories: {error}")
    if again.dynamics.formulation == "none" or not np.array_equal(again.dynamics.feasible, patch["feasible"]):
        return replace(
            folder,
            note="the cells are shown without trajectories: evaluated again from patch.json's settings, the "
            "patch does not give the file's feasible cells (another terrain file or version?); write them "
            "with footholds patch --trajectories",
        )
    return replace(folder, trajectories=cell_trajectories(again), note="")


def _patch_folder(path: Path) -> PatchFolder:
    file = path / "patch.json"
    patch = read_json(file)
    if missing := missing_patch_keys(patch, VIEWED_KEYS):
        raise ProblemError("DIR", f"{str(file)!r} is not a patch.json: it lacks {missing}")
    shape = np.shape(patch["cells"])
    if len(shape) != 3 or shape[2] != 3 or np.shape(patch["safe"]) != shape[:2]:
        raise ProblemError("DIR", f"{str(file)!r}: cells must be (rows, columns, 3) and safe (rows, columns)")
    trajectories, note = None, ""
    if (path / TRAJECTORIES_FILE).is_file():
        trajectories = load_cell_trajectories(path / TRAJECTORIES_FILE)
    else:
        note = (
            f"no {TRAJECTORIES_FILE} in this folder (written without footholds patch --trajectories): the "
            "cells are shown without their CoM trajectories and forces"
        )
    return PatchFolder(path, patch, trajectories, note)


def _simulate_folder(path: Path) -> SimulateFolder:
    file = path / "log.npz"
    try:
        with np.load(file, allow_pickle=False) as data:
            log = {name: data[name] for name in data.files}
    except (OSError, EOFError, ValueError, zipfile.BadZipFile) as error:
        raise ProblemError("DIR", f"{str(file)!r} cannot be read as an .npz: {error or type(error).__name__}") from None
    missing = [key for key in LOG_KEYS if key not in log]
    if missing:
        raise ProblemError("DIR", f"{str(file)!r} is not a footholds simulate log: it lacks {missing}")
    if len(log["t_s"]) < 1:
        raise ProblemError("DIR", f"{str(file)!r} has no rows")
    for value in log.values():
        value.setflags(write=False)
    metrics = path / "metrics.json"
    settings = read_json(metrics).get("settings", {}) if metrics.is_file() else {}
    return SimulateFolder(path, MappingProxyType(log), MappingProxyType(dict(settings)))
