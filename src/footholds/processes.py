"""A list's work shared among this process and forked ones, in contiguous shares.

:func:`map_in_processes` computes ``[function(item) for item in items]`` with the items split
into contiguous runs, one per process: this process computes the first while forked children
compute the others and send their values back (pickled). A fork inherits everything this
process has built (QP assemblers, NLP structures, compiled functions), and contiguous runs keep
neighbouring items together, so each process meets them as the one-by-one loop would. Values
are computed by the same code on the same machine, so they are those of the loop.

Forking is Linux's (as the patch pipeline's workers); elsewhere, and where the shares would be
too small to pay for a fork and the transfer of their values, the loop runs here alone.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np


def available_cores() -> int:
    """The CPU cores this process may run on (its affinity where the platform tells it)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def process_count(workers: int | None, items: int, min_share: int) -> int:
    """The processes :func:`map_in_processes` uses for ``items`` items: ``workers`` (None: every
    available core), at most one per ``min_share`` items, and one where forking is not
    available (not Linux, or in a daemonic process, such as a ``multiprocessing.Pool``'s worker,
    which may have no children)."""
    if items < 2 * max(1, min_share) or sys.platform != "linux" or multiprocessing.current_process().daemon:
        return 1
    wanted = available_cores() if workers is None else int(workers)
    return max(1, min(wanted, items // max(1, min_share)))


def map_in_processes(
    function: Callable[[Any], Any],
    items: Sequence,
    workers: int | None = None,
    min_share: int = 1,
    *,
    outgoing: Callable[[Any], Any] | None = None,
    incoming: Callable[[Any, Any], Any] | None = None,
) -> list:
    """``[function(item) for item in items]``, the items split into contiguous shares among
    :func:`process_count` processes (module doc). An exception raised for an item in a child
    is raised here (as a RuntimeError naming it when it cannot be sent back).

    ``outgoing(value)`` is what a child sends for a value, and ``incoming(sent, item)`` the
    value made here of what was sent for ``item`` (default: the value itself): a value can
    leave out what this process has already (the item it was computed from)."""
    count = process_count(workers, len(items), min_share)
    if count == 1:
        return [function(item) for item in items]
    edges = np.linspace(0, len(items), count + 1).astype(int)
    shares = [range(a, b) for a, b in zip(edges[:-1], edges[1:])]
    context = multiprocessing.get_context("fork")
    children = []
    try:
        for share in shares[1:]:
            receive, send = context.Pipe(duplex=False)
            args = (function, items, share, outgoing or _same, send)
            child = context.Process(target=_compute_share, args=args, daemon=True)
            child.start()
            send.close()
            children.append((child, receive))
        values = [function(items[i]) for i in shares[0]]
        for (child, receive), share in zip(children, shares[1:]):
            try:
                kind, payload = receive.recv()
            except EOFError:
                child.join()
                kind, payload = "error", RuntimeError(f"a worker process died (exit code {child.exitcode})")
            if kind == "error":
                raise payload
            values += payload if incoming is None else [incoming(v, items[i]) for v, i in zip(payload, share)]
        return values
    finally:
        for child, receive in children:
            receive.close()
            if child.is_alive():
                child.terminate()
            child.join()


def _same(value):
    return value


def _compute_share(function, items, share: range, outgoing, connection) -> None:
    """A forked child: compute ``share``'s values and send them back (or the exception)."""
    try:
        connection.send(("ok", [outgoing(function(items[i])) for i in share]))
    except BaseException as error:  # raised by the parent
        try:
            connection.send(("error", error))
        except Exception:  # an exception that does not pickle
            connection.send(("error", RuntimeError(f"a worker process failed: {type(error).__name__}: {error}")))
    finally:
        connection.close()


__all__ = ["available_cores", "map_in_processes", "process_count"]
