"""Ordered, streaming work on every core: `ordered_map` runs a task over chunks
in worker processes and yields the results in input order, each as soon as it
and all before it are done; `chunk_ranges` splits N items into chunks sized for
the pool.

How it works: `workers` processes are forked (os.fork, on Linux and the BSDs):
they inherit the parent's memory as it is (a built model, a loaded batch), so
nothing is rebuilt or sent ahead and a worker starts in about a millisecond
(and the multiprocessing package is not even imported). Each worker holds at
most one chunk at a time (no pipe can fill both ways), and at most `ahead`
chunks (default twice the workers) are out between the first not yet yielded
and the last handed out, so the results waiting for an earlier one stay
bounded in memory. Only the chunks and the results cross between processes
(pickled): keep a chunk small (a `range` of rows, say) and let the task read
the data it inherited, and write big results where the parent can see them
(memory mapped shared, a file) rather than return them.

The task: any callable, a closure over the parent's state included: it is
inherited, never pickled. Where there is no fork (Windows; macOS, whose system
libraries are not fork-safe) every chunk runs in this process, as with
workers=1.

Errors: an exception in a worker is raised again in the parent, the same type
with the same arguments and attributes, `from` a WorkerTraceback that carries
the worker's own traceback; one that cannot cross is a WorkerError naming it.
A worker that dies (a signal, os._exit) is a WorkerError too, never a hang. On
any way out (an error, Ctrl-C, the caller closing the iterator early) the
workers are killed and reaped: no process outlives the call. Workers ignore
SIGINT: Ctrl-C reaches the parent alone, which stops them; writing the output
only after the last result (or atomically) leaves nothing half-written.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import struct
import sys
from collections.abc import Callable, Iterable, Iterator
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
    """True where workers can be forked: Linux and the BSDs (macOS's system libraries
    are not safe to fork, and Windows has no fork)."""
    return hasattr(os, "fork") and sys.platform != "darwin"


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
    if w == 1 or not can_fork():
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
    """Forked worker processes, each with a pipe either way and at most one chunk."""

    def __init__(self, task: Callable[[Any], Any], workers: int) -> None:
        for stream in (sys.stdout, sys.stderr):  # a fork must not repeat buffered output
            stream.flush()
        self.workers: list[_Worker] = []
        try:
            for _ in range(workers):
                self.workers.append(_Worker.fork(task, self.workers))
        except BaseException:
            self.stop(kill=True)
            raise

    @property
    def idle(self) -> bool:
        return any(w.chunk is None for w in self.workers)

    def give(self, index: int, chunk: Any) -> None:
        worker = next(w for w in self.workers if w.chunk is None)
        try:
            _send(worker.to_child, (index, chunk))
        except BrokenPipeError:  # it died between two chunks
            raise WorkerError(f"a worker process stopped ({worker.reap()})") from None
        worker.chunk = index

    def take(self) -> tuple[int, bool, Any]:
        """The next result to arrive, from any busy worker: (index, ok, value)."""
        busy = {w.from_child: w for w in self.workers if w.chunk is not None}
        poll = select.poll()
        for fd in busy:
            poll.register(fd, select.POLLIN)
        fd = poll.poll()[0][0]
        worker = busy[fd]
        chunk = worker.chunk or 0
        try:
            index, ok, value = _receive(fd)
        except EOFError:
            code = worker.reap()
            raise WorkerError(
                f"a worker process stopped ({code}) while working on chunk {chunk + 1}"
            ) from None
        worker.chunk = None
        return index, ok, value

    def stop(self, kill: bool) -> None:
        """Let the workers finish (kill=False: their input ends) or kill them; reap all."""
        for w in self.workers:
            if kill:
                w.kill()
            os.close(w.to_child)  # the worker reads the end of its input and exits
        for w in self.workers:
            w.reap()
            os.close(w.from_child)
        self.workers = []


class _Worker:
    def __init__(self, pid: int, to_child: int, from_child: int) -> None:
        self.pid, self.to_child, self.from_child = pid, to_child, from_child
        self.chunk: int | None = None  # the index of the chunk it works on
        self.status: str | None = None

    @staticmethod
    def fork(task: Callable[[Any], Any], others: list[_Worker]) -> _Worker:
        down_r, down_w = os.pipe()
        up_r, up_w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the worker: never returns into the parent's code
            code = 1
            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's
                for fd in [down_w, up_r, *(f for o in others for f in (o.to_child, o.from_child))]:
                    os.close(fd)
                _serve(task, down_r, up_w)
                code = 0
            finally:
                try:
                    sys.stdout.flush()
                    sys.stderr.flush()
                finally:
                    os._exit(code)
        os.close(down_r)
        os.close(up_w)
        return _Worker(pid, down_w, up_r)

    def kill(self) -> None:
        if self.status is None:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

    def reap(self) -> str:
        """How the worker ended ('exit code 3', 'signal 9'), waiting for it."""
        if self.status is None:
            try:
                _, status = os.waitpid(self.pid, 0)
            except ChildProcessError:  # reaped by someone else
                self.status = "unknown status"
            else:
                code = os.waitstatus_to_exitcode(status)
                self.status = f"signal {-code}" if code < 0 else f"exit code {code}"
        return self.status


def _serve(task: Callable[[Any], Any], down: int, up: int) -> None:
    """A worker's loop: (index, chunk) in, (index, ok, result or error) out, until
    its input ends."""
    while True:
        try:
            index, chunk = _receive(down)
        except EOFError:
            return
        try:
            reply = (index, True, task(chunk))
        except BaseException as exc:  # noqa: BLE001 - every failure goes back to the parent
            reply = (index, False, _error_payload(exc))
        try:
            data = pickle.dumps(reply, protocol=pickle.HIGHEST_PROTOCOL)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:  # the result
            data = pickle.dumps((index, False, _error_payload(exc)))
        _write_all(up, struct.pack("<Q", len(data)) + data)


def _send(fd: int, message: Any) -> None:
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    _write_all(fd, struct.pack("<Q", len(data)) + data)


def _receive(fd: int) -> Any:
    (size,) = struct.unpack("<Q", _read_exactly(fd, 8))
    return pickle.loads(_read_exactly(fd, size))


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _read_exactly(fd: int, size: int) -> bytes:
    parts, left = [], size
    while left:
        part = os.read(fd, min(left, 1 << 20))
        if not part:
            raise EOFError
        parts.append(part)
        left -= len(part)
    return b"".join(parts)


def _error_payload(exc: BaseException) -> tuple[Any, ...]:
    """What the parent needs to raise the same exception: its class, args, attributes
    and the traceback as text, or (None, description, traceback) when it cannot pickle."""
    import traceback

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
