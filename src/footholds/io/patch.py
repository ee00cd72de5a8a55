"""patch.json's ``settings``: what ``footholds patch`` evaluated, and evaluating it again.

``footholds patch`` evaluates through :func:`evaluate_from_settings`, so a folder's settings,
with its robot and terrain (:class:`~footholds.io.robots.RobotSource`,
:func:`~footholds.io.terrain.load_terrain` or the scenario), give the same patch again: the
viewer solves a folder's cells for their trajectories that way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from ..errors import ProblemError
from ..robot import RobotModel, robot_defaults
from ..selection.pipeline import FootholdPatch, evaluate_foothold_patch
from ..terrain import Terrain

PATCH_KEYS = ("leg", "cells", "masks", "safe", "evaluated", "feasible", "cost", "nominal", "selected")
"""The fields of patch.json that tell its cells' story (``reasons``, ``normals``, ``frictions``
and ``infeasibility`` are optional: older files lack them)."""


def missing_patch_keys(data, keys=PATCH_KEYS) -> list[str]:
    """The ``keys`` a patch.json's ``data`` lacks (all of them when it is not an object)."""
    return list(keys) if not isinstance(data, Mapping) else [key for key in keys if key not in data]


EVALUATION_KEYS = (
    "gait",
    "leg",
    "formulation",
    "angular",
    "angular_bound",
    "cells",
    "resolution_m",
    "velocity",
    "start_base_xy",
    "rule",
    "all_cells",
)
"""The settings an evaluation reads (patch.json ``settings``; docs/file-formats.md)."""


def evaluate_from_settings(
    settings: Mapping,
    robot: RobotModel,
    terrain: Terrain,
    *,
    search: str = "full",
    workers: int = 1,
    progress: Callable[[int, int], None] | None = None,
) -> FootholdPatch:
    """The patch ``settings`` describe (:data:`EVALUATION_KEYS`) on ``robot`` and ``terrain``,
    searched by ``search`` (patch.json's top-level ``search``).

    Raises:
        ProblemError: (field ``settings``) a key is missing.
    """
    missing = [key for key in EVALUATION_KEYS if key not in settings]
    if missing:
        raise ProblemError("settings", f"lacks {missing}: not the settings of a footholds patch")
    return evaluate_foothold_patch(
        robot,
        robot_defaults(robot).gait(settings["gait"]),
        terrain,
        settings["leg"],
        formulation=settings["formulation"],
        cells=settings["cells"],
        resolution_m=settings["resolution_m"],
        velocity_w=tuple(settings["velocity"]),
        start_base_xy=tuple(settings["start_base_xy"]),
        evaluate_all=bool(settings["all_cells"]),
        rule=settings["rule"],
        search=search,
        progress=progress,
        workers=workers,
        angular=settings["angular"],
        angular_bound_nm=settings["angular_bound"],
    )
