"""Where the items of a sweep run: in this process, on a local process pool, or on Ray.

An executor is a small strategy, used as a context manager (entering acquires what it runs on,
before the sweep writes anything); ``run(evaluate, items)`` yields ``(index, outcome)`` as items
finish, in any order, for the sweep to stream to disk. Every executor runs the same
``evaluate`` (:func:`~footholds.sweep.evaluate.evaluate_item`, which records a failing item
instead of raising) and keeps only a few items in flight (``IN_FLIGHT_PER_WORKER`` per worker),
so a large sweep holds little in memory and an interruption loses little work.

Ray is optional (``pip install "footholds[ray]"``) and imported only when asked for.
"""

from __future__ import annotations

import multiprocessing
import re
import signal
import socket
import sys
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Protocol, Self

import footholds

from ..errors import ExecutorNotAvailable, ProblemError, WorkerDied
from ..processes import available_cores
from ..validation import choice, number
from .evaluate import Outcome, error_record
from .items import SweepItem

EXECUTORS = ("process", "ray", "serial")
IN_FLIGHT_PER_WORKER = 2
RAY_INSTALL = 'pip install "footholds[ray]"'


Evaluate = Callable[[SweepItem], Outcome]


class Executor(Protocol):
    name: str
    workers: int | None

    def __enter__(self) -> Self: ...

    def __exit__(self, *exc_info) -> None: ...

    def run(self, evaluate: Evaluate, items: Sequence[SweepItem]) -> Iterator[tuple[int, Outcome]]: ...


def make_executor(name: str, workers: int | None = None, ray_address: str | None = None) -> Executor:
    """The executor ``name`` (one of ``EXECUTORS``); ``workers`` processes (default:
    the cores this process may run on; on Ray: the cluster's CPUs). Ray is imported here, so a missing
    installation is reported before any work starts."""
    choice(name, "executor", EXECUTORS)
    if workers is not None:
        workers = number(workers, "workers", low=1, high=4096, integer=True)
    if ray_address is not None and name != "ray":
        raise ProblemError("ray_address", f'applies to the "ray" executor only, not "{name}"')
    if name == "serial":
        return SerialExecutor()
    if name == "process":
        return ProcessExecutor(workers or available_cores())
    return RayExecutor(workers, ray_address)


class SerialExecutor:
    """One item after the other in this process (for debugging, and the reference of the tests)."""

    name = "serial"
    workers = 1

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info) -> None:
        pass

    def run(self, evaluate: Evaluate, items: Sequence[SweepItem]) -> Iterator[tuple[int, Outcome]]:
        for index, item in enumerate(items):
            yield index, evaluate(item)


class ProcessExecutor:
    """A local pool of ``workers`` processes (forked on Linux: they inherit the loaded modules).

    If a worker dies (a segfault in a solver, the OOM killer), the pool breaks and every item in
    flight fails with it; those items are then rerun one at a time on a fresh pool, so only the
    item that kills a worker on its own is recorded as an error. Ctrl-C stops the workers
    (which ignore SIGINT themselves, so that an interruption is never recorded as a failure).
    """

    name = "process"

    def __init__(self, workers: int):
        self.workers = workers

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info) -> None:
        pass  # each run() ends its own pools

    def run(self, evaluate: Evaluate, items: Sequence[SweepItem]) -> Iterator[tuple[int, Outcome]]:
        queue = deque(range(len(items)))
        suspects: deque[int] = deque()  # in flight when a worker died: rerun alone
        while queue or suspects:
            pool, running, broken = self._pool(), {}, False
            try:
                while (queue or suspects or running) and not broken:
                    self._fill(pool, evaluate, items, running, queue, suspects)
                    done, _ = wait(running, return_when=FIRST_COMPLETED)
                    if any(isinstance(f.exception(), BrokenProcessPool) for f in done):
                        broken = True
                        done, _ = wait(running)  # the others fail with it (or had just finished)
                    for future in done:
                        index, alone = running.pop(future)
                        error = future.exception()
                        if isinstance(error, BrokenProcessPool) and not alone:
                            suspects.append(index)
                        elif isinstance(error, BrokenProcessPool):
                            died = WorkerDied(
                                "the worker process died while evaluating this item alone (a crash "
                                "in native code, or out of memory)"
                            )
                            yield index, Outcome(error_record(items[index], died))
                        elif error is not None:  # e.g. a result that cannot be sent back
                            yield index, Outcome(error_record(items[index], error))
                        else:
                            yield index, future.result()
            except BaseException:  # interrupted, or the consumer stopped: stop the workers now
                _stop(pool)
                raise
            pool.shutdown(wait=True)

    def _pool(self):
        context = multiprocessing.get_context("fork") if sys.platform == "linux" else None
        return ProcessPoolExecutor(self.workers, mp_context=context, initializer=_ignore_sigint)

    def _fill(self, pool, evaluate, items, running, queue, suspects) -> None:
        if suspects:
            if not running:
                index = suspects.popleft()
                running[pool.submit(evaluate, items[index])] = (index, True)
            return
        while queue and len(running) < IN_FLIGHT_PER_WORKER * self.workers:
            index = queue.popleft()
            running[pool.submit(evaluate, items[index])] = (index, False)


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop(pool) -> None:
    """Cancel what has not started and end the workers without waiting for their items."""
    pool.shutdown(wait=False, cancel_futures=True)
    # ProcessPoolExecutor has no public way to end busy workers before Python 3.14
    # (terminate_workers); without it, exiting would wait for the items in flight.
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.terminate()


class RayExecutor:
    """Ray tasks, one per item: a local ``ray.init()`` unless ``address`` names a cluster (or
    Ray is already initialized by the caller, e.g. with a ``runtime_env``: it is then used as
    it is and left running). The cluster's workers must be able to import footholds.

    Use it as a context manager: entering starts or joins Ray (before any output is written,
    so a wrong address is a usage error), leaving shuts down what entering started.
    """

    name = "ray"

    def __init__(self, workers: int | None, address: str | None):
        try:
            import ray  # optional (footholds[ray])
        except ImportError:
            raise ExecutorNotAvailable(f'the "ray" executor needs Ray, which is not installed: {RAY_INSTALL}') from None
        self.ray, self.workers, self.address = ray, workers, address
        self._started = False

    def __enter__(self) -> Self:
        ray = self.ray
        if not ray.is_initialized():
            if self.address is not None:
                _check_reachable(self.address)
            local = {} if self.address is not None else {"num_cpus": self.workers}
            try:
                ray.init(address=self.address, include_dashboard=False, **local)
            except (ConnectionError, ValueError, RuntimeError) as error:
                where = f"at {self.address!r}" if self.address else "locally"
                raise ExecutorNotAvailable(f"cannot start or reach Ray {where}: {error}") from None
            self._started = True
        try:
            ray.get(ray.remote(_import_probe()).remote())
        except Exception as error:  # else every item would fail the same way
            self.__exit__()
            cause = _ray_cause(error)
            raise ExecutorNotAvailable(
                f"Ray's workers cannot import footholds ({type(cause).__name__}: {cause}); "
                "install it on every node, or call ray.init(runtime_env=...) before the "
                "sweep"
            ) from None
        return self

    def __exit__(self, *exc_info) -> None:
        if self._started:
            self.ray.shutdown()
            self._started = False

    def run(self, evaluate: Evaluate, items: Sequence[SweepItem]) -> Iterator[tuple[int, Outcome]]:
        ray = self.ray
        if not ray.is_initialized():
            raise RuntimeError("RayExecutor.run needs Ray initialized: use the executor as a context manager")
        remote = ray.remote(_call)
        width = self.workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        queue, running = deque(range(len(items))), {}
        try:
            while queue or running:
                while queue and len(running) < IN_FLIGHT_PER_WORKER * width:
                    index = queue.popleft()
                    running[remote.remote(evaluate, items[index])] = index
                [ready], _ = ray.wait(list(running), num_returns=1)
                index = running.pop(ready)
                try:
                    outcome = ray.get(ready)
                except Exception as error:  # the task's worker died, ran out of memory, ...
                    outcome = Outcome(error_record(items[index], _ray_cause(error)))
                yield index, outcome
        finally:
            for ref in running:
                ray.cancel(ref, force=True)


def _check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast on a HOST:PORT (or ray://HOST:PORT) nobody listens on: ``ray.init`` itself
    retries such an address without end. Other forms ("auto", "local") are left to Ray."""

    match = re.fullmatch(r"(?:ray://)?\[?([^\]/]+?)\]?:(\d+)", address.strip())
    if match is None:
        return
    try:
        socket.create_connection((match[1], int(match[2])), timeout=timeout_s).close()
    except OSError as error:
        raise ExecutorNotAvailable(
            f"cannot reach the Ray cluster at {address!r}: {error}; start it with "
            "`ray start --head` or give its address"
        ) from None


def _import_probe():
    """A task that imports footholds on a worker. Made here, so that Ray ships it by value: a
    module-level function would be looked up in footholds, which is what is being checked."""

    def probe() -> str:
        return footholds.__version__

    return probe


def _ray_cause(error: Exception) -> Exception:
    """The exception inside a Ray task error (Ray wraps it with a coloured task header)."""
    cause = getattr(error, "cause", None)
    return cause if isinstance(cause, Exception) else error


def _call(evaluate: Evaluate, item: SweepItem) -> Outcome:
    return evaluate(item)
