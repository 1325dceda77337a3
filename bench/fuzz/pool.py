"""The worker processes: each runs one input at a time under a time limit per stage (the
worker's CPU time by default); a worker past it has its stack dumped, is killed and replaced,
and one that dies is a finding."""

from __future__ import annotations

import multiprocessing as mp
import os
import re
import signal
import sys
import time
from dataclasses import dataclass, field
from multiprocessing.connection import wait as wait_for
from pathlib import Path

from .runner import worker_main

PINOCCHIO_LIMIT = 12  # the Pinocchio load's limit, in time limits: its time is not robosim's
BACKSTOP = 4  # with --clock cpu, a run is also stopped after this many limits of wall time


def cpu_seconds(pid: int) -> float | None:
    """A process's CPU time (user + system) from /proc; None where there is no /proc."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


@dataclass
class Worker:
    wid: int
    proc: mp.Process
    conn: object
    ready: bool = False
    job: tuple | None = None  # (tag, case, stages)
    stage: str = ""
    deadline: float = 0.0  # wall clock
    limit: float = 0.0  # of the stage running
    t0: float = 0.0  # when it started (wall)
    cpu0: float | None = None  # the worker's CPU seconds then (None: wall clock only)
    results: list = field(default_factory=list)


class Pool:
    """Worker processes, each running one input at a time under a time limit per stage;
    a worker past the limit is killed (after a stack dump) and replaced."""

    def __init__(self, n: int, cfg: dict) -> None:
        self.cfg = cfg
        self.ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
        self.workers = [self._spawn(i) for i in range(n)]
        self.announced = False

    def _spawn(self, wid: int) -> Worker:
        ours, theirs = self.ctx.Pipe()
        proc = self.ctx.Process(target=worker_main, args=(theirs, wid, self.cfg), daemon=True)
        proc.start()
        theirs.close()
        return Worker(wid, proc, ours, deadline=time.monotonic() + 120)

    def _replace(self, w: Worker) -> None:
        try:
            w.proc.kill()
        except OSError:
            pass
        w.proc.join(5)
        w.conn.close()
        self.workers[self.workers.index(w)] = self._spawn(w.wid)

    def stage_limit(self, stage: str) -> float:
        return self.cfg["timeout"] * (PINOCCHIO_LIMIT if stage == "pinocchio" else 1)

    def _hung(self, w: Worker, cpu: float | None) -> dict:
        """The record of a stage past its limit: where it was (a stack dump), then killed."""
        wall = time.monotonic() - w.t0
        stack_file = Path(self.cfg["root"]) / f"w{w.wid}.stack"
        where = ""
        try:
            os.kill(w.proc.pid, signal.SIGUSR1)
            time.sleep(0.3)
            dump = stack_file.read_text(errors="replace")
            frames = re.findall(r'File "([^"]+)", line (\d+) in (\S+)', dump)
            ours = [f for f in frames if f"{os.sep}robosim_cli{os.sep}" in f[0]]
            named = [f for f in ours if not f[2].startswith("<")] or ours  # not <genexpr>
            if named:  # most recent call first
                f = named[0]
                where = f" in {f[0][f[0].rfind('robosim_cli') :]} {f[2]}"
            lines = dump.splitlines()
            detail = "\n".join(lines[:25] + ["  ..."] + lines[-15:] if len(lines) > 40 else lines)
        except OSError:
            detail = ""
        try:
            stack_file.write_text("")
        except OSError:
            pass
        clock = f"{cpu:.1f} s of CPU, {wall:.1f} s wall" if cpu is not None else f"{wall:.1f} s"
        return {
            "stage": w.stage,
            "cls": "pinslow" if w.stage == "pinocchio" else "hang",
            "key": f"{w.stage}: over {w.limit:g} s{where}",
            "detail": f"stopped after {clock}\n{detail}",
            "exit": None,
            "stderr": "",
            "elapsed": wall,
            "pywarn": False,
        }

    def run(self, jobs, on_done, tick=None) -> None:
        """Run every job of the iterator; on_done(job, results) for each, in completion order."""
        jobs = iter(jobs)
        exhausted = False
        while True:
            for w in self.workers:
                if w.ready and w.job is None and not exhausted:
                    job = next(jobs, None)
                    if job is None:
                        exhausted = True
                        break
                    w.job, w.results, w.stage = job, [], "setup"
                    w.deadline = time.monotonic() + 60
                    w.conn.send(job)
            busy = [w for w in self.workers if w.job is not None or not w.ready]
            if exhausted and not any(w.job is not None for w in self.workers):
                return
            now = time.monotonic()
            timeout = max(0.0, min(w.deadline for w in busy) - now) if busy else 1.0
            if any(w.cpu0 is not None for w in busy):
                timeout = min(timeout, 0.2)  # look at the CPU clocks this often
            ready = wait_for([w.conn for w in busy], timeout=min(timeout, 1.0))
            for w in list(self.workers):
                if w.conn not in ready:
                    continue
                try:
                    msg = w.conn.recv()
                except (EOFError, OSError):
                    self._died(w, on_done)
                    continue
                if msg[0] == "ready":
                    w.ready = True
                    if not self.announced:
                        self.announced = True
                        print(f"robosim_cli imported from {Path(msg[1]).parent}", file=sys.stderr)
                elif msg[0] == "start":
                    w.stage, w.limit, w.t0 = msg[1], self.stage_limit(msg[1]), time.monotonic()
                    w.cpu0 = cpu_seconds(w.proc.pid) if self.cfg["clock"] == "cpu" else None
                    w.deadline = w.t0 + w.limit * (BACKSTOP if w.cpu0 is not None else 1)
                elif msg[0] == "result":
                    w.results.append(msg[1])
                    w.deadline, w.cpu0 = time.monotonic() + 60, None
                elif msg[0] == "done":
                    job, results = w.job, w.results
                    w.job, w.results, w.stage, w.cpu0 = None, [], "", None
                    on_done(job, results)
            now = time.monotonic()
            for w in list(self.workers):
                cpu = None
                if w.cpu0 is not None and w.job is not None:
                    used = cpu_seconds(w.proc.pid)
                    cpu = None if used is None else used - w.cpu0
                over_cpu = cpu is not None and cpu > w.limit
                if (now > w.deadline or over_cpu) and (w.job is not None or not w.ready):
                    if w.job is None:
                        raise SystemExit(f"worker {w.wid} did not start; see {self.cfg['root']}")
                    job, results = w.job, w.results + [self._hung(w, cpu)]
                    self._replace(w)
                    on_done(job, results)
            if tick:
                tick()

    def _died(self, w: Worker, on_done) -> None:
        w.proc.join(5)
        code = w.proc.exitcode
        if w.job is None:
            raise SystemExit(f"worker {w.wid} died at start (exit {code}); see {self.cfg['root']}")
        how = (
            f"signal {signal.Signals(-code).name}"
            if code is not None and code < 0
            else f"exit {code}"
        )
        log = Path(self.cfg["root"]) / f"w{w.wid}.log"
        try:
            detail = log.read_text(errors="replace")[-4000:]
        except OSError:
            detail = ""
        rec = {
            "stage": w.stage,
            "cls": "traceback",
            "key": f"worker died ({how}) in {w.stage}",
            "detail": detail,
            "exit": code,
            "stderr": "",
            "elapsed": 0.0,
            "pywarn": False,
        }
        job, results = w.job, w.results + [rec]
        self._replace(w)
        on_done(job, results)

    def map(self, jobs: list) -> list[list[dict]]:
        out: dict[int, list] = {}
        self.run(
            ((k, case, stages) for k, (case, stages) in enumerate(jobs)),
            lambda job, results: out.__setitem__(job[0], results),
        )
        return [out[k] for k in range(len(jobs))]

    def close(self) -> None:
        for w in self.workers:
            try:
                w.conn.send(None)
            except OSError:
                pass
        for w in self.workers:
            w.proc.join(2)
            if w.proc.is_alive():
                w.proc.kill()
                w.proc.join()
