"""Evaluate one sweep item: the one function every executor runs (serial, processes, Ray).

It never raises for a failing item (a sweep continues past a failing cell): the
failure becomes a record with ``"status": "error"`` and its message. It touches no output file
either — on a Ray cluster it may run on another machine — and returns what the driver writes.
"""

from __future__ import annotations

import time
import traceback
from typing import NamedTuple

from ..api import check
from ..errors import FootholdsError
from ..io.problems import load_problems
from ..io.results import result_rows
from ..io.terrain import load_terrain
from ..robot import robot_defaults
from ..selection.pipeline import evaluate_foothold_patch
from .items import CheckItem, PatchItem, SweepItem


class Outcome(NamedTuple):
    """What evaluating an item gives: its ``results.jsonl`` record, and the full result for
    ``OUT/checks`` or ``OUT/patches`` when details were asked for (else None)."""

    record: dict
    details: dict | list | None = None


def evaluate_item(item: SweepItem, details: bool = False) -> Outcome:
    """The record of ``item`` (its description, ``status`` "ok" or "error", the answer or the
    error message, and ``time_s``, the item's wall time [s])."""
    start = time.perf_counter()
    try:
        if isinstance(item, CheckItem):
            fields, full = check_item(item)
        elif isinstance(item, PatchItem):
            fields, full = _patch(item)
        else:
            raise TypeError(f"not a sweep item: {type(item).__name__}")
        record = {**item.describe(), "status": "ok", **fields}
    except Exception as error:  # any failure of this item is its answer; the others go on
        record, full = error_record(item, error), None
    record["time_s"] = time.perf_counter() - start
    return Outcome(record, full if details else None)


def error_record(item: SweepItem, error: BaseException) -> dict:
    """The record of an item that failed with ``error``: a library error's message as it is
    (it names the field), anything else by type and message, with the traceback (a bug)."""

    text = str(error).strip()
    record = {**item.describe(), "status": "error", "error_type": type(error).__name__}
    if isinstance(error, FootholdsError):
        record["error"] = text
    else:
        record["error"] = f"{type(error).__name__}: {text.splitlines()[0]}" if text else type(error).__name__
        if error.__traceback__ is not None:
            record["traceback"] = "".join(traceback.format_exception(error))
    return record


def verdicts(record: dict) -> tuple[int, int]:
    """(feasible, infeasible) verdicts in a record: one per problem of a checked file, one per
    patch (feasible when a foothold was selected: some cell is safe and dynamically feasible)."""
    if record.get("status") != "ok":
        return (0, 0)
    if record["kind"] == "check":
        feasible = sum(1 for p in record["problems"] if p["feasible"])
        return (feasible, len(record["problems"]) - feasible)
    return (1, 0) if record["feasible"] else (0, 1)


BULKY_RESULT_KEYS = ("com", "samples", "orientation", "waypoint_offsets")
"""Result fields left out of a check line (the trajectory); ``--save-details`` keeps them."""
PATCH_LINE_KEYS = ("touch_down_time_s", "nominal", "selected", "subhorizons", "dynamic_time_s")
"""patch.json fields a patch line repeats; the maps (cells, masks, cost) it reduces to counts."""


def check_item(item: CheckItem) -> tuple[dict, list]:
    """As ``footholds check FILE``: every problem decided, feasible ones verified."""

    # one process: the sweep's parallelism is over items
    results = check(load_problems(item.path, item.robot.for_problems()), item.formulation, workers=1)
    full = result_rows(results, verify=item.verify, workers=1)
    problems = [{k: v for k, v in entry.items() if k not in BULKY_RESULT_KEYS} for entry in full]
    return {"problems": problems}, full


def _patch(item: PatchItem) -> tuple[dict, dict]:
    """As ``footholds patch``, one process (the sweep's parallelism is over items)."""

    robot = item.robot.load()
    defaults = robot_defaults(robot)
    if item.terrain_file is not None:
        terrain = load_terrain(item.terrain_file)
    else:
        terrain = defaults.scenario(item.scenario, **item.stairs_params)
    result = evaluate_foothold_patch(
        robot,
        defaults.gait(item.gait),
        terrain,
        item.leg,
        formulation=item.formulation,
        cells=item.cells,
        resolution_m=item.resolution_m,
        velocity_w=item.velocity_w,
        start_base_xy=item.start_base_xy,
        rule=item.rule,
        workers=1,
        angular=item.angular,
        angular_bound_nm=item.angular_bound_nm,
    )
    full = result.to_dict()
    safe, dynamics = result.geometry.safe, result.dynamics
    fields = {key: full[key] for key in PATCH_LINE_KEYS}  # as in patch.json
    fields.update(
        {
            "feasible": full["selected"] is not None,
            "cells_total": int(safe.size),
            "cells_safe": int(safe.sum()),
            "cells_evaluated": int(dynamics.evaluated.sum()),
            "cells_safe_and_feasible": int((safe & dynamics.feasible).sum()),
        }
    )
    return fields, {**full, "settings": item.describe()}
