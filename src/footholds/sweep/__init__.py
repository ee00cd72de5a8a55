"""Sweeps: many problem files or foothold patches, on a local process pool or a Ray cluster.

At the edge of the pipeline, beside the command line: it reads and writes files and runs
processes, the blocks it calls do neither.

* :mod:`.items`: the work items (:class:`CheckItem`: a problem file to check;
  :class:`PatchItem`: one patch) and their builders :func:`folder_items` (a folder of problem
  files) and :func:`grid_items` (terrains × legs × velocities);
* :mod:`.evaluate`: :func:`evaluate_item`, the one function every executor runs;
* :mod:`.executors`: "process" (default), "ray" (``pip install "footholds[ray]"``), "serial";
* :mod:`.run`: :func:`run_sweep`, which streams ``OUT/results.jsonl``, resumes an interrupted
  sweep and writes ``OUT/summary.json``.

Example::

    from footholds.sweep import grid_items, run_sweep

    items = grid_items(["RF", "LF"], [0.05, 0.1], scenarios=["flat", "stairs"], cells=7)
    summary = run_sweep(items, "sweep_out", executor="process", workers=2)
"""

from .evaluate import Outcome, evaluate_item
from .executors import EXECUTORS, ExecutorNotAvailable, WorkerDied, make_executor
from .items import CheckItem, PatchItem, SweepItem, folder_items, grid_items
from .run import RESULTS_FILE, SUMMARY_FILE, SweepSummary, read_results, run_sweep

__all__ = [
    "EXECUTORS",
    "RESULTS_FILE",
    "SUMMARY_FILE",
    "CheckItem",
    "ExecutorNotAvailable",
    "Outcome",
    "PatchItem",
    "SweepItem",
    "SweepSummary",
    "WorkerDied",
    "evaluate_item",
    "folder_items",
    "grid_items",
    "make_executor",
    "read_results",
    "run_sweep",
]
