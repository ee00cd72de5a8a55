"""Results as the JSON rows ``footholds check`` writes (and a sweep's check items record)."""

from __future__ import annotations

from collections.abc import Sequence

from ..feasibility.result import TransitionResult
from ..feasibility.verify import verify_all


def result_rows(results: Sequence[TransitionResult], verify: bool = True, workers: int | None = None) -> list[dict]:
    """Each result's :meth:`~TransitionResult.to_dict`, a feasible one's with its independent
    re-check under "verification" when ``verify`` (the re-checks shared among ``workers``
    processes: :func:`~footholds.feasibility.verify.verify_all`)."""
    rows = [result.to_dict() for result in results]
    if verify:
        for row, report in zip(rows, verify_all(results, workers)):
            if report is not None:
                row["verification"] = report.to_dict()
    return rows
