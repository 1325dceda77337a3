"""Ordered, streaming work on every core: `ordered_map` runs a task over chunks
in worker processes and yields the results in input order, each as soon as it
and all before it are done; `chunk_ranges` splits N items into chunks sized for
the pool.

How it works: `workers` processes are started with the 'fork' start method
where there is one (Linux, and the BSDs): they inherit the parent's memory as
it is (a built model, a loaded batch), so nothing is rebuilt or sent ahead and
a worker starts in about a millisecond. Each worker holds at most one chunk at
a time (no pipe can fill both ways), and at most `ahead` chunks (default twice
the workers) are out between the first not yet yielded and the last handed
out, so the results waiting for an earlier one stay bounded in memory. Only
the chunks and the results cross between processes (pickled): keep a chunk
small (a `range` of rows, say) and let the task read the data it inherited.

The task: with 'fork', any callable works, a closure over the parent's state
included (it is inherited, never pickled). Without 'fork' (macOS and Windows
start fresh interpreters), the task must pickle: a module-level function or a
functools.partial of one over picklable arguments.

Errors: an exception in a worker is raised again in the parent, the same type
with the same arguments and attributes, `from` a WorkerTraceback that carries
the worker's own traceback; one that cannot cross is a WorkerError naming it.
A worker that dies (a signal, os._exit) is a WorkerError too, never a hang. On
any way out (an error, Ctrl-C, the caller closing the iterator early) the
workers are terminated and joined: no process outlives the call. Workers
ignore SIGINT: Ctrl-C reaches the parent alone, which stops them; writing the
output only after the last result (or atomically) leaves nothing half-written.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
import sys
import traceback
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import Connection, wait
from typing import Any, TypeVar

C = TypeVar("C")
R = TypeVar("R")

MIN_CHUNK = 1000  # items: below this a chunk's hand-over costs more than it runs
CHUNKS_PER_WORKER = 4  # a few, so a slow worker (a busy core) does not hold the rest up


class WorkerError(RuntimeError):
    """A worker process died, or raised an exception that cannot be sent back."""


class WorkerTraceback(Exception):
    """The cause of an exception re-raised from a worker: the worker's traceback."""

    def __str__(self) -> str:
        return "\n" + str(self.args[0]) if self.args else ""


def default_workers() -> int:
    """One worker per core."""
    return os.cpu_count() or 1


def can_fork() -> bool:
    """True where workers are forked (inherit the parent's state) rather than spawned."""
    return "fork" in multiprocessing.get_all_start_methods()


def chunk_ranges(
    n: int,
    workers: int | None = None,
    *,
    per_worker: int = CHUNKS_PER_WORKER,
    min_size: int = MIN_CHUNK,
) -> list[range]:
    """Split items 0..n-1 into consecutive ranges for `workers` processes: about
    `per_worker` chunks each, none smaller than `min_size` (but one chunk when
    n is smaller), sizes differing by at most one. [] for n == 0."""
    if n <= 0:
        return []
    w = default_workers() if workers is None else max(1, workers)
    count = max(1, min(w * max(1, per_worker), n // max(1, min_size)))
    size, extra = divmod(n, count)
    out, start = [], 0
    for k in range(count):
        stop = start + size + (1 if k < extra else 0)
        out.append(range(start, stop))
        start = stop
    return out


def ordered_map(
    task: Callable[[C], R],
    chunks: Iterable[C],
    *,
    workers: int | None = None,
    progress: Callable[[int], None] | None = None,
    ahead: int | None = None,
) -> Iterator[R]:
    """Yield task(chunk) for each chunk, in input order, streaming.

    `workers` processes (default one per core; 1 runs in this process, no
    pool; never more than there are chunks when `chunks` has a length).
    `progress(n_done)` is called in the parent with the number of results
    yielded so far, after each. `ahead`: the most chunks handed out beyond the
    first not yet yielded (default 2 x workers). Close the iterator (or run it
    to the end) to stop the workers; an abandoned one stops them when it is
    garbage-collected."""
    w = default_workers() if workers is None else max(1, workers)
    if hasattr(chunks, "__len__"):
        w = max(1, min(w, len(chunks)))  # type: ignore[arg-type]
    if w == 1:
        return _serial(task, chunks, progress)
    return _pooled(task, iter(chunks), w, progress, max(w, ahead or 2 * w))


def _serial(
    task: Callable[[C], R], chunks: Iterable[C], progress: Callable[[int], None] | None
) -> Iterator[R]:
    for done, chunk in enumerate(chunks, 1):
        yield task(chunk)
        if progress is not None:
            progress(done)


def _pooled(
    task: Callable[[C], R],
    chunks: Iterator[C],
    workers: int,
    progress: Callable[[int], None] | None,
    ahead: int,
) -> Iterator[R]:
    pool = _Pool(task, workers)
    try:
        done: dict[int, Any] = {}  # finished, waiting for an earlier one
        next_out, handed, exhausted = 0, 0, False
        while True:
            while not exhausted and pool.idle and handed - next_out < ahead:
                chunk = next(chunks, _END)
                if chunk is _END:
                    exhausted = True
                else:
                    pool.give(handed, chunk)
                    handed += 1
            if next_out == handed and exhausted:
                break
            while next_out not in done:
                index, ok, value = pool.take()
                done[index] = (ok, value)
            ok, value = done.pop(next_out)
            if not ok:
                _raise_from_worker(value)
            next_out += 1
            yield value
            if progress is not None:
                progress(next_out)
    except BaseException:
        pool.stop(kill=True)
        raise
    pool.stop(kill=False)


_END: Any = object()


class _Pool:
    """Worker processes, each with its own pipe and at most one chunk."""

    def __init__(self, task: Callable[[Any], Any], workers: int) -> None:
        method = "fork" if can_fork() else "spawn"
        ctx: Any = multiprocessing.get_context(method)
        for stream in (sys.stdout, sys.stderr):  # a fork must not repeat buffered output
            stream.flush()
        self.procs: list[Any] = []
        self.conns: list[Connection] = []
        self.busy: dict[Connection, int] = {}
        try:
            for _ in range(workers):
                mine, theirs = ctx.Pipe()
                proc = ctx.Process(target=_worker, args=(task, theirs), daemon=True)
                proc.start()
                theirs.close()
                self.procs.append(proc)
                self.conns.append(mine)
        except BaseException:
            self.stop(kill=True)
            raise

    @property
    def idle(self) -> bool:
        return len(self.busy) < len(self.conns)

    def give(self, index: int, chunk: Any) -> None:
        conn = next(c for c in self.conns if c not in self.busy)
        conn.send((index, chunk))
        self.busy[conn] = index

    def take(self) -> tuple[int, bool, Any]:
        """The next result to arrive, from any busy worker: (index, ok, value)."""
        while True:
            for conn in wait(list(self.busy)):
                assert isinstance(conn, Connection)
                try:
                    index, ok, value = conn.recv()
                except EOFError:
                    proc = self.procs[self.conns.index(conn)]
                    proc.join(1.0)
                    raise WorkerError(
                        f"a worker process stopped (exit code {proc.exitcode}) "
                        f"while working on chunk {self.busy[conn] + 1}"
                    ) from None
                del self.busy[conn]
                return index, ok, value

    def stop(self, kill: bool) -> None:
        """Let the workers finish (kill=False) or terminate them; join them all."""
        for conn, proc in zip(self.conns, self.procs):
            if kill:
                proc.terminate()
            else:
                try:
                    conn.send(None)
                except OSError:  # already gone
                    proc.terminate()
        for proc in self.procs:
            proc.join(5.0)
            if proc.is_alive():
                proc.kill()
                proc.join()
        for conn in self.conns:
            conn.close()
        self.procs, self.conns, self.busy = [], [], {}


def _worker(task: Callable[[Any], Any], conn: Connection) -> None:
    """A worker's loop: (index, chunk) in, (index, ok, result or error) out."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    while True:
        try:
            message = conn.recv()
        except EOFError:  # the parent is gone
            return
        if message is None:
            return
        index, chunk = message
        try:
            reply = (index, True, task(chunk))
        except BaseException as exc:  # noqa: BLE001 - every failure goes back to the parent
            reply = (index, False, _error_payload(exc))
        try:
            conn.send(reply)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            conn.send((index, False, _error_payload(exc)))


def _error_payload(exc: BaseException) -> tuple[Any, ...]:
    """What the parent needs to raise the same exception: its class, args, attributes
    and the traceback as text, or (None, description, traceback) when it cannot pickle."""
    text = "".join(traceback.format_exception(exc))
    payload = (type(exc), exc.args, dict(vars(exc)) if hasattr(exc, "__dict__") else {}, text)
    try:
        pickle.loads(pickle.dumps(payload))
    except (pickle.PicklingError, TypeError, AttributeError, ValueError, ImportError):
        return (None, f"{type(exc).__module__}.{type(exc).__qualname__}: {exc}", {}, text)
    return payload


def _raise_from_worker(payload: tuple[Any, ...]) -> None:
    cls, args, state, text = payload
    if cls is None:
        raise WorkerError(f"a worker raised {args}") from WorkerTraceback(text)
    # BaseException.__new__ sets args without running the class's own __init__
    # (whose parameters may differ from its args, as for JointValueError).
    exc = cls.__new__(cls, *args)
    exc.args = args
    exc.__dict__.update(state)
    raise exc from WorkerTraceback(text)
