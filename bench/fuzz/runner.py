"""One input through robosim, in a worker process: `compile`, the URDF through Pinocchio,
`check`, each run in-process through click's CliRunner; and what happened, as a class and a
key (distinct failures have distinct keys)."""

from __future__ import annotations

import faulthandler
import os
import re
import resource
import shutil
import signal
import sys
import time
import traceback
from pathlib import Path

from .files import ASSETS, PARENT_ASSETS, REPO, Case
from .vocabulary import PROGRAM

PRELUDE = REPO / "robosim_cli" / "language" / "prelude.lsp"  # the worker's, once it imports
GEOMETRY_LINKS = 300  # Pinocchio's geometry loading is slow beyond some hundred links

HEADLINE_SKIP = re.compile(r"^(?:\S.*?: )?(?:warning|note): |^\S.*?:\d+: \w*Warning: ")
LOCATED = re.compile(r"^\S.*?:\d+:\d+: error: |^\S.*?: error: ")
PYWARNING = re.compile(r"^\S.*?:\d+: \w*Warning: ", re.M)
INTERNAL = re.compile(r"^(?:\S+: )?internal error:? *(.*)", re.M)


def urdf_suspects(text: str) -> list[tuple[str, str]]:
    """What is wrong in a URDF that Pinocchio may still take: (what, where) pairs."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        return [("XML that is not well-formed", str(exc))]
    found: dict[str, str] = {}

    def nums(v: str | None) -> list[float]:
        try:
            return [float(x) for x in (v or "").split()]
        except ValueError:
            return []

    names: dict[tuple[str, str], int] = {}
    for el in root.iter():
        if el.tag in ("link", "joint") and el.get("name") is not None:
            k = (el.tag, el.get("name"))
            names[k] = names.get(k, 0) + 1
            if names[k] == 2:
                found.setdefault(f"two {el.tag}s of one name", el.get("name"))
        for attr, value in el.attrib.items():
            if re.search(r"\b(?:inf|nan)\b", value, re.I):
                found.setdefault("a non-finite number", f"<{el.tag} {attr}={value!r}>")
        v = nums(el.get("xyz")) if el.tag == "axis" else []
        if len(v) == 3 and not any(v):
            found.setdefault("a zero axis", f"<axis xyz={el.get('xyz')!r}>")
        sizes = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",)}
        for attr in sizes.get(el.tag, ()):
            if any(x <= 0 for x in nums(el.get(attr))):
                found.setdefault(
                    "a primitive of zero or negative size", f"<{el.tag} {attr}={el.get(attr)!r}>"
                )
        if el.tag == "mass" and any(x <= 0 for x in nums(el.get("value"))):
            found.setdefault("a mass that is not positive", f"<mass value={el.get('value')!r}>")
        if el.tag == "inertia" and any(
            x <= 0 for a in ("ixx", "iyy", "izz") for x in nums(el.get(a))
        ):
            found.setdefault("an inertia that is not positive", str(el.attrib))
    return list(found.items())


def normalise(message: str, case_dir: str = "") -> str:
    """A message's shape: paths, quoted names and numbers replaced, so runs that differ only
    in those count as one distinct failure."""
    m = message.splitlines()[0] if message.strip() else "(empty)"
    if case_dir:
        m = m.replace(case_dir + os.sep, "").replace(case_dir, "")
    m = re.sub(r"'[^']*'|\"[^\"]*\"", "'X'", m)
    m = re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "N", m)
    m = re.sub(r"/\S+", "PATH", m)
    return m[:100]


def shape(message: str) -> str:
    """A message up to its first detail: 'no robot found', "'X' expects numbers", ..."""
    return re.split(r": | \(|; |, got | got ", message)[0]


def error_headline(stderr: str) -> str:
    for line in stderr.splitlines():
        if line.startswith("  ") or not line.strip() or HEADLINE_SKIP.match(line):
            continue
        return line
    return ""


def where_in_robosim(frames: list[tuple[str, int, str]], exc_type: str) -> str:
    """The innermost robosim frame of a traceback's (file, line, function) frames, outermost
    first; for a RecursionError, where the limit struck is arbitrary: the robosim function
    that recurses most."""

    def name(f, with_line: bool = True) -> str:
        k = f[0].rfind(f"{os.sep}robosim_cli{os.sep}")
        rel = f[0][k + 1 :] if k >= 0 else os.path.basename(f[0])
        return f"{rel}:{f[1]} in {f[2]}" if with_line else f"{rel} in {f[2]}"

    ours = [f for f in frames if f"{os.sep}robosim_cli{os.sep}" in f[0]]
    if exc_type == "RecursionError" and ours:
        counts: dict[str, int] = {}
        for f in ours:
            counts[name(f, False)] = counts.get(name(f, False), 0) + 1
        return max(counts, key=lambda k: counts[k])
    return name(ours[-1]) if ours else (name(frames[-1]) if frames else "?")


def traceback_key(exc: BaseException, tb) -> tuple[str, str]:
    """(key, text) of an exception CliRunner caught."""
    frames = [(f.filename, f.lineno, f.name) for f in traceback.extract_tb(tb)]
    where = where_in_robosim(frames, type(exc).__name__)
    lines = "".join(traceback.format_exception(type(exc), exc, tb)).splitlines()
    if len(lines) > 60:
        lines = lines[:20] + ["  ..."] + lines[-30:]
    return f"{type(exc).__name__} at {where}", "\n".join(lines)[:6000]


def internal_error_key(stderr: str, exit_code: int, case_dir: str) -> str:
    """The key of robosim's own 'internal error' report: the exception's type and, from the
    traceback ROBOSIM_DEBUG=1 prints, its innermost robosim frame."""
    m = INTERNAL.search(stderr)
    exc_type = m.group(1).split(":")[0].strip() if m else ""
    tb_text = (
        stderr[stderr.rfind("Traceback (most recent call last):") :]
        if "Traceback (most recent call last):" in stderr
        else ""
    )
    frames = [
        (f, int(n), fn) for f, n, fn in re.findall(r'File "([^"]+)", line (\d+), in (\S+)', tb_text)
    ]
    if exc_type and frames:
        return (
            f"{exc_type} at {where_in_robosim(frames, exc_type)} (internal error, exit {exit_code})"
        )
    what = normalise(m.group(1) if m else error_headline(stderr), case_dir)
    return f"internal error, exit {exit_code}: {what}"


class Runner:
    """robosim's CLI in this process, one input at a time (lives in a worker)."""

    def __init__(self, wdir: Path, timeout: float, geometry: bool, clock: str) -> None:
        from click.testing import CliRunner

        from robosim_cli.cli import cli

        self.cli, self.runner = cli, CliRunner()
        self.wdir, self.timeout, self.geometry, self.clock = wdir, timeout, geometry, clock
        try:
            import robosim_cli.errors as errors

            self.source_cache = getattr(errors, "_source_cache", None)
        except ImportError:
            self.source_cache = None
        import pinocchio

        self.pin = pinocchio
        self.case_dir = wdir / "x" / "y" / "case"

    def prepare(self, case: Case) -> Path:
        os.chdir(self.wdir.parent)
        shutil.rmtree(self.wdir, ignore_errors=True)
        (self.case_dir / "out").mkdir(parents=True)
        for name, data in PARENT_ASSETS.items():
            (self.case_dir.parent / name).write_bytes(data)
        for name, data in {**ASSETS, **case.files}.items():
            (self.case_dir / name).write_bytes(data)
        (self.case_dir / PROGRAM).write_bytes(case.program)
        os.chdir(self.case_dir)
        return self.case_dir / PROGRAM

    def invoke(self, args: list[str]) -> dict:
        import warnings

        if isinstance(self.source_cache, dict):
            self.source_cache.clear()  # the same file name holds a new program every time
        t0, c0 = time.perf_counter(), time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            res = self.runner.invoke(self.cli, args)
        elapsed = time.perf_counter() - t0
        spent = time.process_time() - c0 if self.clock == "cpu" else elapsed
        try:
            stderr = res.stderr
        except ValueError:
            stderr = res.output
        rec = {
            "elapsed": elapsed,
            "exit": res.exit_code,
            "stderr": stderr[:4000],
            "pywarn": bool(PYWARNING.search(stderr[:100000])),
        }
        exc = res.exception
        case_dir = str(self.case_dir)
        if exc is not None and not isinstance(exc, SystemExit):
            key, detail = traceback_key(exc, res.exc_info[2] if res.exc_info else None)
            return {**rec, "cls": "traceback", "key": key, "detail": detail}
        if INTERNAL.search(stderr) or res.exit_code == 3:
            tb_at = stderr.find("Traceback (most recent call last):")
            detail = stderr[tb_at:] if tb_at >= 0 else stderr
            if len(detail) > 6000:
                detail = detail[:2000] + "\n  ...\n" + detail[-4000:]
            return {
                **rec,
                "cls": "traceback",
                "detail": detail,
                "key": internal_error_key(stderr, res.exit_code, case_dir),
            }
        if res.exit_code not in (0, 1, 2):
            return {
                **rec,
                "cls": "traceback",
                "key": f"exit status {res.exit_code}",
                "detail": stderr[:6000],
            }
        if spent > self.timeout:
            return {
                **rec,
                "cls": "hang",
                "key": f"{args[0]}: slow (done, but over {self.timeout:g} s)",
                "detail": f"{spent:.1f} s ({self.clock})\n{stderr[:2000]}",
            }
        if res.exit_code == 1:
            head = error_headline(stderr)
            if not LOCATED.match(head):
                # the message up to its first detail: "error: no robot found", ...
                key = shape(normalise(head, case_dir).removeprefix("error: "))
                return {**rec, "cls": "noloc", "key": "error: " + key, "detail": stderr[:3000]}
            if head.startswith(str(PRELUDE)) and f"{args[1]}:" not in stderr:
                rec["prelude"] = "error: " + shape(normalise(head.split(": error: ", 1)[-1]))
        return {**rec, "cls": "ok", "key": "", "detail": ""}

    def pinocchio(self, out: Path) -> dict:
        t0 = time.perf_counter()
        rec = {"exit": 0, "stderr": "", "pywarn": False}
        case_dir = str(self.case_dir)
        if not out.is_file():
            return {
                **rec,
                "elapsed": 0.0,
                "cls": "pinocchio",
                "key": "exit 0 but no URDF written",
                "detail": "",
            }
        try:
            text = out.read_bytes().decode("utf-8")
            odd = urdf_suspects(text)
            if odd:  # Pinocchio may take it, but it is not what a URDF should say
                rec["suspect"] = "URDF with " + " and ".join(what for what, _ in odd)
                rec["suspect_detail"] = "\n".join(where for _, where in odd)[:2000]
            model = self.pin.buildModelFromXML(text)
            if self.geometry and text.count("<link ") <= GEOMETRY_LINKS:
                for kind in (self.pin.GeometryType.VISUAL, self.pin.GeometryType.COLLISION):
                    try:
                        self.pin.buildGeomFromUrdf(
                            model, str(out), kind, package_dirs=[str(out.parent)]
                        )
                    except Exception as exc:
                        raise RuntimeError(f"{kind.name.lower()} geometry: {exc}") from exc
        except Exception as exc:  # noqa: BLE001 - any refusal is the finding
            detail = f"{type(exc).__name__}: {exc}"
            return {
                **rec,
                "elapsed": time.perf_counter() - t0,
                "cls": "pinocchio",
                "key": normalise(detail, case_dir),
                "detail": detail[:3000],
            }
        return {**rec, "elapsed": time.perf_counter() - t0, "cls": "ok", "key": "", "detail": ""}


def worker_main(conn, wid: int, cfg: dict) -> None:
    """A pool worker: reads (tag, case, stages), reports each stage's start and result."""
    root = Path(cfg["root"])
    wdir = root / f"w{wid}"
    log = open(root / f"w{wid}.log", "a", buffering=1)
    os.dup2(log.fileno(), 2)  # C++ chatter of urdfdom and Pinocchio, and any worker trouble
    faulthandler.enable(log)
    dump = open(root / f"w{wid}.stack", "w", buffering=1)
    faulthandler.register(signal.SIGUSR1, file=dump, all_threads=False)
    sys.path.insert(0, cfg["robosim"])
    os.environ["ROBOSIM_DEBUG"] = "1"  # robosim's last net prints the traceback too
    global PRELUDE
    import robosim_cli

    PRELUDE = Path(robosim_cli.__file__).parent / "language" / "prelude.lsp"
    if cfg["memory_mb"]:
        limit = cfg["memory_mb"] * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    sys.setrecursionlimit(1000)
    runner = Runner(wdir, cfg["timeout"], cfg["geometry"], cfg["clock"])
    conn.send(("ready", sys.modules["robosim_cli"].__file__))
    while True:
        msg = conn.recv()
        if msg is None:
            return
        tag, case, stages = msg
        program = runner.prepare(case)
        out = runner.case_dir / "out" / "fuzz.urdf"
        compiled_ok = False
        for stage in stages:
            if stage == "pinocchio" and not compiled_ok:
                continue
            conn.send(("start", stage))
            if stage == "compile":
                rec = runner.invoke(["compile", str(program), "-o", str(out)])
                compiled_ok = rec["exit"] == 0 and rec["cls"] == "ok"
            elif stage == "check":
                rec = runner.invoke(["check", str(program)])
            else:
                rec = runner.pinocchio(out)
            conn.send(("result", {**rec, "stage": stage}))
        conn.send(("done",))
