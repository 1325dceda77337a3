"""robosim_cli.parallel: ordered, streaming work in forked worker processes.

Every pool test runs under a generous alarm (no test can hang the suite on a
busy machine) and checks that no worker process outlives the call."""

from __future__ import annotations

import functools
import os
import signal
import time

import numpy as np
import pytest

from robosim_cli.errors import JointValueError, Pos
from robosim_cli.parallel import (
    WorkerError,
    WorkerTraceback,
    can_fork,
    chunk_ranges,
    ordered_map,
)

LIMIT_S = 120  # far beyond what any of these needs, even on a loaded 2-core machine


@pytest.fixture(autouse=True)
def alarm():
    def expired(signum, frame):
        raise TimeoutError(f"pool test still running after {LIMIT_S} s")

    old = signal.signal(signal.SIGALRM, expired)
    signal.alarm(LIMIT_S)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)
    assert no_children()  # nothing left behind, not even a zombie


def no_children() -> bool:
    try:
        os.waitpid(-1, os.WNOHANG)
    except ChildProcessError:
        return True
    return False


def square_sum(chunk: range) -> int:
    return sum(i * i for i in chunk)


def slow_first(chunk: range) -> list[int]:
    if chunk.start == 0:  # the first chunk finishes last: order must still hold
        time.sleep(0.3)
    return list(chunk)


def pid_of(_chunk: object) -> int:
    return os.getpid()


def fail_on(bad: int, chunk: range) -> int:
    if bad in chunk:
        raise JointValueError("elbow is out of range", "elbow", 9.0, (0.0, 1.0), Pos("q.csv", 3, 1))
    return len(chunk)


def die(_chunk: object) -> None:
    os._exit(3)


def unpicklable(_chunk: object) -> None:
    class Local(Exception):
        pass

    raise Local("from a class defined inside a function")


def test_chunk_ranges_cover_in_order():
    for n in (0, 1, 999, 1000, 12345, 200_000):
        for workers in (1, 2, 3, 8):
            ranges = chunk_ranges(n, workers, per_worker=4, min_size=1000)
            assert [i for r in ranges for i in r] == list(range(n))
            assert len(ranges) <= 4 * workers
            if n >= 1000:
                assert min(len(r) for r in ranges) >= 1000
            sizes = {len(r) for r in ranges}
            assert max(sizes, default=0) - min(sizes, default=0) <= 1
    assert len(chunk_ranges(200_000, 2, per_worker=4, min_size=1000)) == 8
    assert chunk_ranges(10, 4, min_size=1000) == [range(10)]


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_results_in_input_order(workers):
    ranges = chunk_ranges(10_000, workers, min_size=100)
    expected = [sum(i * i for i in r) for r in ranges]
    assert list(ordered_map(square_sum, ranges, workers=workers)) == expected


def test_order_kept_when_an_early_chunk_is_slow():
    ranges = [range(k * 10, k * 10 + 10) for k in range(8)]
    got = list(ordered_map(slow_first, ranges, workers=2, ahead=8))
    assert got == [list(r) for r in ranges]


def test_workers_are_other_processes_and_one_means_this_one():
    chunks = list(range(6))
    assert set(ordered_map(pid_of, chunks, workers=1)) == {os.getpid()}
    if can_fork():
        pids = set(ordered_map(pid_of, chunks, workers=2))
        assert os.getpid() not in pids and 1 <= len(pids) <= 2


def test_closure_over_parent_state_with_fork():
    assert can_fork()  # the supported platform of this suite (Linux)
    table = np.random.default_rng(7).normal(size=(5000, 3))  # inherited, never pickled

    def rows_sum(chunk: range) -> np.ndarray:
        return table[chunk.start : chunk.stop].sum(axis=1)

    ranges = chunk_ranges(len(table), 2, min_size=500)
    got = np.concatenate(list(ordered_map(rows_sum, ranges, workers=2)))
    assert np.array_equal(got, table.sum(axis=1))


def test_partial_of_module_function():
    task = functools.partial(fail_on, -1)
    assert list(ordered_map(task, [range(3), range(5)], workers=2)) == [3, 5]


def test_streams_before_the_last_chunk_is_done():
    # A generator of chunks: the first result comes out before later chunks are read.
    read = []

    def chunks():
        for k in range(20):
            read.append(k)
            yield range(k, k + 1)

    it = ordered_map(square_sum, chunks(), workers=2, ahead=2)
    assert next(it) == 0
    assert len(read) < 20  # bounded: not all chunks were handed out to get the first
    it.close()


def test_progress_counts_results_in_the_parent():
    seen = []
    ranges = chunk_ranges(5000, 2, min_size=500)
    list(ordered_map(square_sum, ranges, workers=2, progress=seen.append))
    assert seen == list(range(1, len(ranges) + 1))
    seen.clear()
    list(ordered_map(square_sum, ranges, workers=1, progress=seen.append))
    assert seen == list(range(1, len(ranges) + 1))


@pytest.mark.parametrize("workers", [1, 2])
def test_worker_exception_same_type_and_attributes(workers):
    task = functools.partial(fail_on, 4321)
    with pytest.raises(JointValueError) as info:
        list(ordered_map(task, chunk_ranges(10_000, 2, min_size=100), workers=workers))
    exc = info.value
    assert (exc.message, exc.joint, exc.value, exc.limits) == (
        "elbow is out of range",
        "elbow",
        9.0,
        (0.0, 1.0),
    )
    assert exc.pos == Pos("q.csv", 3, 1)
    if workers > 1:
        assert isinstance(exc.__cause__, WorkerTraceback)
        assert "fail_on" in str(exc.__cause__)  # the worker's own traceback


def test_unpicklable_exception_is_described():
    with pytest.raises(WorkerError, match="Local: from a class defined inside") as info:
        list(ordered_map(unpicklable, [1, 2], workers=2))
    assert isinstance(info.value.__cause__, WorkerTraceback)


def test_dead_worker_is_an_error_not_a_hang():
    with pytest.raises(WorkerError, match="exit code 3"):
        list(ordered_map(die, [1, 2, 3], workers=2))


def die_on_first(chunk: int) -> int:
    if chunk == 0:
        os._exit(4)  # the other worker keeps going; this one is gone before its next chunk
    return chunk


def test_worker_dead_between_chunks_is_an_error():
    with pytest.raises(WorkerError, match="exit code 4"):
        list(ordered_map(die_on_first, list(range(40)), workers=2))


def test_closing_early_stops_the_workers():
    it = ordered_map(slow_first, [range(k, k + 1) for k in range(50)], workers=2)
    assert next(it) == [0]
    it.close()  # the fixture checks no worker is left


def test_keyboard_interrupt_in_the_parent_stops_the_workers():
    it = ordered_map(square_sum, [range(k, k + 1000) for k in range(50)], workers=2)
    with pytest.raises(KeyboardInterrupt):
        for k, _ in enumerate(it):
            if k == 2:
                it.throw(KeyboardInterrupt)


def sleepy(chunk: int) -> int:
    time.sleep(0.05)
    return chunk


def test_sigint_while_waiting_stops_the_workers():
    it = ordered_map(sleepy, list(range(200)), workers=2)
    with pytest.raises(KeyboardInterrupt):
        for k in it:
            if k == 1:
                os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C: the parent alone gets it
    # the fixture checks that no worker is left
