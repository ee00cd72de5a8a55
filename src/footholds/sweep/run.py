"""Run a sweep: evaluate the items, stream one line per finished item, resume, summarize.

``OUT/results.jsonl`` gets one JSON object per finished item, appended and flushed as it
finishes, so a killed sweep loses only the items in flight. A rerun reads the file first and
skips every item whose key it holds. A last line without its newline is a write the
interruption cut short: it is dropped and that item evaluated again. Lines of items that are
not in this sweep are kept and not counted. One sweep at a time writes to a folder: a second
one is refused while the first holds the lock of ``OUT/.sweep.lock``, which goes with the
process: a killed sweep leaves no lock behind.
"""

from __future__ import annotations

import errno
import json
import os
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from ..errors import ProblemError
from ..io.files import json_safe, write_bytes_atomic, write_json_atomic
from .evaluate import evaluate_item, verdicts
from .executors import make_executor
from .items import CheckItem, PatchItem

RESULTS_FILE = "results.jsonl"
SUMMARY_FILE = "summary.json"
DETAILS_FOLDERS = {"check": "checks", "patch": "patches"}
STATUSES = ("ok", "error")


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep found (``OUT/summary.json``); counts are over all items of the sweep,
    those resumed from an earlier run included, except ``evaluated``.

    Attributes:
        items: Items in the sweep.
        evaluated: Items evaluated by this run.
        skipped: Items already in ``results.jsonl`` (resumed), not evaluated again.
        errors: Items whose evaluation failed (``"status": "error"``).
        feasible, infeasible: Verdicts: one per problem of each checked file, one per patch
            (feasible when a foothold was selected, i.e. some cell is safe and feasible).
        wall_time_s: Wall time of this run [s].
        complete: Every item has its line (False after an interruption: rerun to resume).
        failures: (key, message) of each failed item.
    """

    items: int
    evaluated: int
    skipped: int
    errors: int
    feasible: int
    infeasible: int
    wall_time_s: float
    executor: str
    workers: int | None
    complete: bool
    failures: tuple[tuple[str, str], ...] = ()

    def to_dict(self) -> dict:
        return {
            "items": self.items,
            "evaluated": self.evaluated,
            "skipped": self.skipped,
            "errors": self.errors,
            "feasible": self.feasible,
            "infeasible": self.infeasible,
            "wall_time_s": self.wall_time_s,
            "executor": self.executor,
            "workers": self.workers,
            "complete": self.complete,
            "failures": [{"key": key, "error": message} for key, message in self.failures],
        }


def run_sweep(
    items: Iterable[CheckItem | PatchItem],
    out_dir,
    *,
    executor: str = "process",
    workers: int | None = None,
    ray_address: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    save_details: bool = False,
    retry_errors: bool = False,
) -> SweepSummary:
    """Evaluate ``items`` into ``out_dir``, skipping those an earlier run finished.

    Everything is validated before any output is written (items, executor, the folder and an
    existing ``results.jsonl``; Ray is started or reached), so bad input leaves nothing behind.
    A failing item is recorded with its message and the others go on.

    Args:
        items: :class:`CheckItem` s and :class:`PatchItem` s (see :func:`folder_items`,
            :func:`grid_items`); no two with the same key.
        out_dir: Output folder (created): ``results.jsonl``, ``summary.json`` (written
            atomically at the end, or when interrupted), and with ``save_details`` the full
            result of each item evaluated by this run, ``checks/<key>.json`` (as
            ``footholds check -o``) or ``patches/<key>.json`` (as ``patch.json``).
        executor: "process" (a local process pool, default), "ray" or "serial".
        workers: Processes or Ray tasks at a time (default: the cores this process may run on; Ray: the
            cluster's CPUs).
        ray_address: A Ray cluster to join (default: start Ray locally).
        progress: Called with (0, to evaluate) before the first item of this run, then with
            (finished, to evaluate) after each (the items resumed are not counted).
        retry_errors: Evaluate again the items recorded as errors (their lines are replaced).

    Raises:
        ProblemError: A bad argument, an unreadable earlier run, or another sweep writing to
            ``out_dir`` (see :func:`_folder_lock`).
    """
    start = time.perf_counter()
    items = tuple(items)
    if not items:
        raise ProblemError("items", "the sweep has no items")
    for i, item in enumerate(items):
        if not isinstance(item, (CheckItem, PatchItem)):
            raise ProblemError(f"items[{i}]", f"must be a CheckItem or a PatchItem, got {type(item).__name__}")
    keys = [item.key() for item in items]
    if len(set(keys)) < len(keys):
        twice = next(k for k in keys if keys.count(k) > 1)
        raise ProblemError("items", f"two items are the same ({twice}): give each item once")
    strategy = make_executor(executor, workers, ray_address)
    out = _output_folder(out_dir)
    results_path = out / RESULTS_FILE
    _read_results(results_path)  # an unreadable earlier run is an error before anything is written
    with strategy:
        out.mkdir(parents=True, exist_ok=True)
        with _folder_lock(out):
            summary = _run_locked(items, keys, out, strategy, progress, save_details, retry_errors, start)
    return summary


def _run_locked(
    items, keys, out: Path, strategy, progress, save_details: bool, retry_errors: bool, start: float
) -> SweepSummary:
    """The sweep proper, with the folder locked: what an earlier run finished is read here,
    under the lock, so that it is what is really there."""
    results_path = out / RESULTS_FILE
    lines, records, cut = _read_results(results_path)
    wanted = set(keys)
    retried = {k for k, r in records.items() if k in wanted and retry_errors and r["status"] == "error"}
    done = {k: r for k, r in records.items() if k in wanted and k not in retried}
    todo = [i for i, key in enumerate(keys) if key not in done]
    if cut or retried:  # drop the cut-short line and the errors to retry, then append
        kept = [line for line, key in lines if key not in retried]
        write_bytes_atomic(results_path, "".join(line + "\n" for line in kept).encode("utf-8"))
    evaluated = 0
    if progress is not None:
        progress(0, len(todo))
    try:
        with open(results_path, "a", encoding="utf-8") as log:
            evaluate = partial(evaluate_item, details=save_details)
            for finished, (j, outcome) in enumerate(strategy.run(evaluate, [items[i] for i in todo]), 1):
                key = keys[todo[j]]
                record = {"key": key, **outcome.record}
                if outcome.details is not None:  # before the line: a line means its file exists
                    folder = out / DETAILS_FOLDERS[record["kind"]]
                    folder.mkdir(exist_ok=True)
                    write_json_atomic(folder / f"{key}.json", outcome.details)
                log.write(json.dumps(json_safe(record), allow_nan=False) + "\n")
                log.flush()
                done[key] = record
                evaluated += 1
                if progress is not None:
                    progress(finished, len(todo))
    finally:
        summary = _summarize(keys, done, evaluated, len(items) - len(todo), time.perf_counter() - start, strategy)
        write_json_atomic(out / SUMMARY_FILE, summary.to_dict())
    return summary


@contextmanager
def _folder_lock(folder: Path) -> Iterator[None]:
    """Hold the exclusive lock of ``folder`` or refuse: another sweep is writing there.

    A POSIX record lock on ``folder/.sweep.lock``: it belongs to this process (the workers it
    forks do not inherit it) and is released when the process ends, however it ends, so a
    killed sweep leaves no lock behind (the empty file stays). Such locks do not exclude the
    process that holds them, so this process's own sweeps are also kept in a set. (Where
    fcntl does not exist, only the set guards.)
    """
    key = str(folder.resolve())
    try:
        import fcntl  # POSIX only
    except ImportError:  # not POSIX
        fcntl = None
    fd = os.open(folder / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644) if fcntl is not None else None
    try:
        busy = key in _SWEEPING
        if fd is not None and not busy:
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as error:
                if error.errno not in (errno.EACCES, errno.EAGAIN):
                    raise
                busy = True
        if busy:
            raise ProblemError(
                str(folder),
                "another sweep is writing to this folder; wait for it to finish or choose another output folder",
            )
        _SWEEPING.add(key)
        try:
            yield
        finally:
            _SWEEPING.discard(key)
    finally:
        if fd is not None:
            os.close(fd)


LOCK_FILE = ".sweep.lock"
_SWEEPING: set[str] = set()
"""The output folders this process's sweeps are writing to."""


def read_results(out_dir) -> dict[str, dict]:
    """The records of ``out_dir/results.jsonl`` by key (empty if there is none yet)."""
    return _read_results(Path(out_dir) / RESULTS_FILE)[1]


def _read_results(path: Path) -> tuple[list[tuple[str, str]], dict[str, dict], bool]:
    """(line, key) of each complete line, the records by key, and whether a cut-short last
    line was found. Any other unreadable line is an error: the file is not ours to rewrite."""
    if not path.exists():
        return [], {}, False
    if not path.is_file():
        raise ProblemError(str(path), "is not a file; remove it or choose another output folder")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ProblemError(str(path), f"cannot read the results of the earlier run: {error}") from None
    *complete, tail = text.split("\n")
    lines, records = [], {}
    for number, line in enumerate(complete, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            record = None
        if not (isinstance(record, dict) and isinstance(record.get("key"), str) and record.get("status") in STATUSES):
            raise ProblemError(
                f"{path}:{number}",
                "is not a sweep result line; repair it or delete the file (or the folder) to start the sweep over",
            )
        lines.append((line, record["key"]))
        records[record["key"]] = record
    return lines, records, bool(tail)


def _output_folder(out_dir) -> Path:
    """``out_dir`` as a Path, after checking it is (or can be made) a writable folder."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ProblemError(str(out), "exists and is not a folder")
    existing = next(p for p in (out, *out.parents) if p.exists()) if not out.exists() else out
    if not existing.is_dir():
        raise ProblemError(str(out), f"cannot create the folder: {str(existing)!r} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ProblemError(str(out), f"cannot write: no permission in {str(existing)!r}")
    return out


def _summarize(keys, records: dict, evaluated: int, skipped: int, wall_time_s: float, strategy) -> SweepSummary:
    mine = [records[k] for k in keys if k in records]
    feasible = sum(verdicts(r)[0] for r in mine)
    infeasible = sum(verdicts(r)[1] for r in mine)
    failures = tuple((r["key"], str(r.get("error", ""))) for r in mine if r["status"] == "error")
    return SweepSummary(
        items=len(keys),
        evaluated=evaluated,
        skipped=skipped,
        errors=len(failures),
        feasible=feasible,
        infeasible=infeasible,
        wall_time_s=wall_time_s,
        executor=strategy.name,
        workers=strategy.workers,
        complete=len(mine) == len(keys),
        failures=failures,
    )
