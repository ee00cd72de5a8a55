"""A list's work shared with forked processes (footholds.processes): the loop's values in its
order, each share computed elsewhere, exceptions raised here, and no process for small lists."""

from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys

import pytest

from footholds.processes import available_cores, map_in_processes, process_count
from helpers import SRC_DIR

LINUX = sys.platform == "linux"
forking = pytest.mark.skipif(not LINUX, reason="forking is Linux's")


def test_the_values_are_the_loop_s_in_its_order_whatever_the_processes():
    items = list(range(23))
    for workers in (1, 2, 3, None):
        assert map_in_processes(lambda i: i * i, items, workers) == [i * i for i in items]


@forking
def test_each_contiguous_share_is_computed_by_a_process_of_its_own():
    pids = map_in_processes(lambda _: os.getpid(), range(10), workers=2)
    assert pids[:5] == [os.getpid()] * 5  # this process takes the first share
    assert len(set(pids[5:])) == 1 and pids[5] != os.getpid()


@forking
def test_a_child_sends_what_outgoing_makes_and_incoming_makes_the_value_here():
    values = map_in_processes(lambda i: i, range(4), 2, outgoing=lambda v: -v, incoming=lambda sent, item: (sent, item))
    assert values == [0, 1, (-2, 2), (-3, 3)]  # this process's share is its own values


def test_the_process_count_keeps_every_share_at_least_min_share():
    assert process_count(4, 10, 5) == (2 if LINUX else 1)
    assert process_count(4, 9, 5) == 1
    assert process_count(1, 100, 1) == 1
    assert process_count(None, 10**6, 1) == (available_cores() if LINUX else 1)
    assert available_cores() >= 1


@forking
def test_an_exception_raised_in_a_child_is_raised_here():
    def fail_late(i):
        if i == 9:
            raise ValueError(f"item {i}")
        return i

    with pytest.raises(ValueError, match="item 9"):
        map_in_processes(fail_late, range(10), workers=2)


@forking
def test_an_exception_that_does_not_pickle_is_named_in_a_runtime_error():
    class Local(Exception):  # a local class does not pickle
        pass

    def fail_in_the_child(i):
        if i >= 1:
            raise Local("no answer")
        return i

    with pytest.raises(RuntimeError, match="Local: no answer"):
        map_in_processes(fail_in_the_child, [0, 1], workers=2)


@forking
def test_a_child_that_dies_is_reported_with_its_exit_code():
    def die_in_the_child(i):
        if i >= 1:
            os._exit(3)
        return i

    with pytest.raises(RuntimeError, match="exit code 3"):
        map_in_processes(die_in_the_child, [0, 1], workers=2)


@forking
def test_a_daemonic_process_s_list_stays_in_it():
    with multiprocessing.get_context("fork").Pool(1) as pool:  # a pool's workers are daemonic
        assert pool.apply(process_count, (2, 100, 1)) == 1
        assert pool.apply(map_in_processes, (abs, [-1, -2, -3, -4], 2)) == [1, 2, 3, 4]


@forking
def test_what_this_process_has_buffered_is_written_once():
    script = (
        "from footholds.processes import map_in_processes\n"
        "print('before', end='')\n"  # buffered: stdout is a pipe
        "assert map_in_processes(abs, [-1, -2, -3, -4], 2) == [1, 2, 3, 4]\n"
    )
    env = {**os.environ, "PYTHONPATH": str(SRC_DIR)}
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True)
    assert out.stdout == "before"
