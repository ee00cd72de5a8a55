"""A map over work that does not pickle (robots, terrains, problems), in forked processes: the
workers inherit the work and the function, and only indices and results cross between them."""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Iterator

_FUNCTION: Callable | None = None
_ITEMS: list = []
"""The map in progress, inherited by the forked workers."""


def forked_map(function: Callable, items: Iterable, workers: int) -> Iterator:
    """``function(item)`` for each of ``items``, in order, in up to ``workers`` processes forked
    from this one (in this one for a single worker or item). Results must pickle."""
    global _FUNCTION, _ITEMS
    work = list(items)
    if workers <= 1 or len(work) <= 1:
        yield from map(function, work)
        return
    _FUNCTION, _ITEMS = function, work
    try:
        with multiprocessing.get_context("fork").Pool(min(workers, len(work))) as pool:
            yield from pool.imap(_call, range(len(work)), chunksize=1)
    finally:
        _FUNCTION, _ITEMS = None, []


def _call(index: int):
    return _FUNCTION(_ITEMS[index])
