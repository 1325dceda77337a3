"""Running a workspace on Dask: a local cluster of worker processes, or an
existing cluster by its scheduler's address.

Chunk tasks are submitted in order, at most `window` unfinished at a time (so the
scheduler holds a bounded backlog and partial maps are combined as they come),
and combined along voxels.TreeReducer's tree, each merge a task of its own:
the map is the one `run_local` gives, bit for bit. A worker that dies loses
what it held; Dask runs those tasks again from their inputs, which the graph
keeps until the result is in.

dask is imported here only, inside the functions: no other command loads it.
"""

from __future__ import annotations

import logging
import os
import re
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from ..errors import InputError
from .spec import WorkspaceSpec
from .voxels import TreeReducer, VoxelMap, chunk_map, combine

CONNECT_TIMEOUT_S = 5.0  # an unreachable --scheduler fails after this long
WINDOW_PER_WORKER = 4  # unfinished chunk tasks per worker
MALLOC_TRIM = 1 << 28  # glibc's settings in local workers (see local_client)
MALLOC_MMAP = 1 << 25


def quiet() -> None:
    """Dask's logging off on stderr (the scheduler's, nannies' and workers'): only
    errors. The environment variable reaches worker processes before they log."""
    os.environ["DASK_LOGGING__DISTRIBUTED"] = "error"
    import dask

    dask.config.set({"logging.distributed": "error"})
    for name in ("distributed", "distributed.nanny", "distributed.scheduler", "distributed.worker"):
        logging.getLogger(name).setLevel(logging.ERROR)


@contextmanager
def local_client(workers: int) -> Iterator[Any]:
    """A Client of a new local cluster: `workers` processes of one thread each,
    every server on 127.0.0.1 only (random ports), no dashboards."""
    quiet()
    import dask
    from distributed import Client, LocalCluster

    # Dask's nannies set MALLOC_TRIM_THRESHOLD_=64 KiB in their workers, which also
    # stops glibc from raising its mmap threshold: every chunk's arrays of a few MB
    # were then mapped and unmapped afresh, and a worker ran 2-3x slower than this
    # process. Keep such arrays on the heap (32 MiB is glibc's largest threshold).
    dask.config.set(
        {
            "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": MALLOC_TRIM,
            "distributed.nanny.pre-spawn-environ.MALLOC_MMAP_THRESHOLD_": MALLOC_MMAP,
        }
    )

    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            worker_dashboard_address=None,
            silence_logs=logging.ERROR,
            # The scheduler's HTTP server (health, metrics) binds 0.0.0.0:8787 unless told.
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        ) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        yield client


SCHEDULER_RE = re.compile(r"(tcp://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})")
WORKER_WAIT_S = 10.0  # how long a --scheduler with no workers is waited for


def check_scheduler_address(text: str) -> str | None:
    """Why `text` is not a scheduler address (tcp://HOST:PORT or HOST:PORT), or None."""
    m = SCHEDULER_RE.fullmatch(text.strip())
    if m is None:
        return f"{text!r} is not a scheduler address: give tcp://HOST:PORT or HOST:PORT"
    if not 1 <= int(m.group(3)) <= 65535:
        return f"{text!r}: the port must be 1 to 65535"
    return None


async def _identity(address: str, timeout: float) -> Any:
    from distributed.comm import connect

    comm = await connect(address, timeout=timeout)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        comm.abort()


def _not_a_scheduler(address: str, timeout: float, why: str) -> InputError:
    return InputError(
        f"--scheduler {address} is not a Dask scheduler "
        f"(or did not answer within {timeout:g} s){why}"
    )


def probe_scheduler(address: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """InputError unless a Dask scheduler answers at `address` within `timeout` s.

    The whole exchange (connect, ask its identity, read the answer) runs under
    one deadline: a server of another protocol may accept and never answer (an
    HTTP server), or answer bytes that Dask reads as a frame of exabytes."""
    import asyncio

    try:
        reply = asyncio.run(asyncio.wait_for(_identity(address, timeout), timeout))
    except (OSError, MemoryError, ValueError, TypeError, EOFError) as exc:
        # TimeoutError and Dask's CommClosedError are OSErrors; MemoryError is a
        # garbage length header read as a frame size.
        what = str(exc).strip()
        raise _not_a_scheduler(
            address, timeout, f" ({type(exc).__name__}: {what})" if what else ""
        ) from exc
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        raise _not_a_scheduler(address, timeout, ": it answered, but not as a scheduler")


@contextmanager
def remote_client(
    address: str,
    timeout: float = CONNECT_TIMEOUT_S,
    worker_wait: float = WORKER_WAIT_S,
    on_wait: Callable[[str], None] | None = None,
) -> Iterator[Any]:
    """A Client of the cluster whose scheduler is at `address`; InputError when none
    answers within `timeout` seconds, or it has no worker within `worker_wait`."""
    quiet()
    probe_scheduler(address, timeout)
    from distributed import Client

    try:
        client = Client(address, timeout=timeout, set_as_default=False)
    except (OSError, MemoryError, ValueError, TypeError) as exc:
        raise _not_a_scheduler(address, timeout, f" ({type(exc).__name__}: {exc})") from exc
    try:
        if not client.scheduler_info().get("workers"):
            if on_wait is not None:
                on_wait(f"waiting for a worker at {address} (at most {worker_wait:g} s)")
            try:
                client.wait_for_workers(1, timeout=worker_wait)
            except TimeoutError as exc:
                raise InputError(
                    f"--scheduler {address}: the scheduler has no workers "
                    f"(none joined within {worker_wait:g} s); start some with "
                    f"`dask worker {address}`"
                ) from exc
        yield client
    finally:
        client.close()


# Every module of robosim a chunk task loads (voxels.chunk_map on a WorkspaceSpec:
# its samples, the chain, the map; tests/test_workspace.py checks the list against a
# fresh process's). A worker must have these very sources, or its maps could differ.
TASK_MODULES = (
    "robosim_cli.workspace.spec",
    "robosim_cli.workspace.chain",
    "robosim_cli.workspace.measures",
    "robosim_cli.workspace.voxels",
    "robosim_cli.workspace.loop_chain",
    "robosim_cli.kinematics.layer",
    "robosim_cli.kinematics.mimic",
    "robosim_cli.kinematics.closing",
    "robosim_cli.kinematics.loops",
    "robosim_cli.kinematics.values",
    "robosim_cli.kinematics.transforms",
    "robosim_cli.sources.source",
    "robosim_cli.sources.urdf_closures",
    "robosim_cli.sources.urdf_model",
    "robosim_cli.sources.urdf_tree",
    "robosim_cli.sources.urdf_xml",
    "robosim_cli.language.record",
    "robosim_cli.errors",
    "robosim_cli.numbers",
)

# Run on each worker. It is compiled here, in a module of no importable name, so
# Dask's pickler sends it by value: it runs where robosim does not import.
_PROBE_SOURCE = """
def probe(names):
    import hashlib
    import importlib
    import importlib.util

    digest = hashlib.sha256()
    try:
        import pinocchio  # noqa: F401

        for name in names:
            importlib.import_module(name)
            with open(importlib.util.find_spec(name).origin, "rb") as f:
                digest.update(f.read())
    except ImportError as exc:
        return None, type(exc).__name__ + ": " + str(exc)
    return digest.hexdigest(), ""
"""


def _probe() -> Callable[[tuple[str, ...]], tuple[str | None, str]]:
    namespace: dict[str, Any] = {"__name__": "robosim_worker_probe"}
    exec(compile(_PROBE_SOURCE, "<robosim worker probe>", "exec"), namespace)
    return namespace["probe"]


def sources_digest(names: tuple[str, ...] = TASK_MODULES) -> str:
    """The sha256 of the task modules' sources, as the probe computes it on a worker."""
    import hashlib
    import importlib.util

    digest = hashlib.sha256()
    for name in names:
        spec = importlib.util.find_spec(name)
        assert spec is not None and spec.origin is not None
        with open(spec.origin, "rb") as f:
            digest.update(f.read())
    return digest.hexdigest()


def warm(client: Any) -> None:
    """Every worker imports robosim's kinematics (and Pinocchio) now, as part of
    starting up, rather than inside the first chunk; InputError when a worker
    cannot, or runs other sources of them than this process (its maps could differ)."""
    answers = client.run(_probe(), TASK_MODULES)
    mine = sources_digest()
    for worker, (digest, error) in sorted(answers.items()):
        if digest is None:
            raise InputError(
                f"the cluster's worker {worker} cannot run robosim's tasks ({error}); "
                "install robosim (and its dependencies) where the workers run"
            )
        if digest != mine:
            raise InputError(
                f"the cluster's worker {worker} runs another version of robosim than this "
                "process (its workspace sources differ); install the same robosim "
                "where the workers run"
            )


def worker_count(client: Any) -> int:
    return max(1, sum(client.nthreads().values()))


def run_cluster(
    spec: WorkspaceSpec,
    client: Any,
    progress: Callable[[int], None] | None = None,
    window: int | None = None,
) -> VoxelMap:
    """The spec's map, computed on the cluster of `client`."""
    from distributed import as_completed

    token = uuid.uuid4().hex[:12]
    window = window or WINDOW_PER_WORKER * worker_count(client)
    merges = [0]

    def merge(a, b):
        merges[0] += 1
        return client.submit(combine, a, b, key=f"workspace-combine-{token}-{merges[0]}")

    tree = TreeReducer(merge)
    sizes: dict[str, int] = {}
    running = as_completed(loop=client.loop, raise_errors=False)
    in_flight, done = 0, 0

    def collect(f) -> None:
        nonlocal in_flight, done
        if f.status == "error":
            _result(f)
        in_flight -= 1
        done += sizes.pop(f.key)
        if progress is not None:
            progress(done)

    for c in range(spec.n_chunks):
        key = f"workspace-chunk-{token}-{c}"
        start, stop = spec.chunk_range(c)
        sizes[key] = stop - start
        f = client.submit(chunk_map, spec, c, key=key)
        running.add(f)
        in_flight += 1
        tree.push(f)
        while in_flight >= window:
            collect(next(running))
    final = tree.result()
    for f in running:
        collect(f)
    return _result(final)


def _result(future):
    """The future's result; robosim's errors as they are, a worker's failures said."""
    from distributed import KilledWorker

    try:
        return future.result()
    except ImportError as exc:
        raise _no_robosim(exc) from exc
    except KilledWorker as exc:
        raise InputError(f"Dask gave up on a task: the workers running it died ({exc})") from exc


def _no_robosim(exc: ImportError) -> InputError:
    return InputError(
        f"the cluster's workers cannot run robosim's tasks ({exc}); install robosim "
        "(and its dependencies) where the workers run"
    )
