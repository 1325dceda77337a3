"""The findings (runs per class, and per distinct failure the smallest input that had it) and
what is printed of them: the reproducers kept (--keep), the list of findings, the summary."""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path

from .files import ASSETS, BENCH, PARENT_ASSETS, Case
from .runner import PYWARNING, error_headline, normalise
from .vocabulary import PROGRAM

sys.path.insert(0, str(BENCH))  # see bench/common.py
from common import print_summary, row  # noqa: E402

FAILURES = ("traceback", "hang", "noloc", "pinocchio")
INFO = ("suspect", "prelude", "disagree", "pywarn", "pinslow")
CLASS_TITLES = {
    "traceback": "tracebacks",
    "hang": "hangs/slow",
    "noloc": "errors without a location",
    "pinocchio": "Pinocchio-refused exit-0 URDFs",
    "suspect": "exit-0 URDFs that are wrong, Pinocchio or not",
    "prelude": "errors placed in the prelude, nothing in the program",
    "disagree": "check and compile disagree",
    "pywarn": "runs with Python warnings on stderr",
    "pinslow": "Pinocchio loads over their limit (Pinocchio's time)",
}


@dataclass
class Finding:
    cls: str
    key: str
    stage: str
    count: int
    case: Case
    detail: str
    stderr: str
    shrunk: Case | None = None
    shrink_tests: int = 0


class Findings:
    def __init__(self) -> None:
        self.runs = {c: 0 for c in (*FAILURES, "ok", *INFO)}
        self.total_runs = 0
        self.inputs = 0
        self.by_key: dict[tuple[str, str], Finding] = {}

    def _note(self, cls: str, key: str, stage: str, case: Case, detail: str, stderr: str) -> None:
        f = self.by_key.get((cls, key))
        if f is None:
            self.by_key[(cls, key)] = Finding(cls, key, stage, 1, case, detail, stderr)
            return
        f.count += 1
        if len(case.program) + sum(map(len, case.files.values())) < len(f.case.program) + sum(
            map(len, f.case.files.values())
        ):
            f.case, f.detail, f.stderr, f.stage = case, detail, stderr, stage

    def add(self, case: Case, results: list[dict]) -> None:
        self.inputs += 1
        by_stage = {}
        for rec in results:
            self.total_runs += 1
            by_stage[rec["stage"]] = rec
            self.runs[rec["cls"]] += 1
            if rec["cls"] != "ok":
                self._note(rec["cls"], rec["key"], rec["stage"], case, rec["detail"], rec["stderr"])
            if rec.get("suspect"):
                self.runs["suspect"] += 1
                self._note("suspect", rec["suspect"], rec["stage"], case, rec["suspect_detail"], "")
            if rec.get("prelude"):
                self.runs["prelude"] += 1
                self._note(
                    "prelude", rec["prelude"], rec["stage"], case, rec["stderr"], rec["stderr"]
                )
            if rec.get("pywarn"):
                self.runs["pywarn"] += 1
                line = PYWARNING.search(rec["stderr"])
                self._note(
                    "pywarn",
                    normalise(rec["stderr"][line.start() :] if line else "?"),
                    rec["stage"],
                    case,
                    rec["stderr"],
                    rec["stderr"],
                )
        c, k = by_stage.get("compile"), by_stage.get("check")
        if (
            c
            and k
            and c["cls"] in ("ok", "noloc")
            and k["cls"] in ("ok", "noloc")
            and (c["exit"] == 0) != (k["exit"] == 0)
        ):
            self.runs["disagree"] += 1
            failed = c if c["exit"] else k
            key = f"{failed['stage']} fails, the other exits 0: " + normalise(
                error_headline(failed["stderr"])
            )
            self._note("disagree", key, failed["stage"], case, failed["stderr"], failed["stderr"])

    def of(self, cls: str) -> list[Finding]:
        return sorted((f for f in self.by_key.values() if f.cls == cls), key=lambda f: -f.count)


def show_text(data: bytes, limit: int = 800) -> str:
    """A program for a terminal: control and non-UTF-8 bytes escaped, long ones elided."""
    text = data.decode("utf-8", "backslashreplace")
    text = "".join(c if c in "\n\t" or c.isprintable() else repr(c)[1:-1] for c in text)
    if len(text) > limit:
        text = text[: limit // 2] + f"\n... ({len(data)} bytes in all) ...\n" + text[-limit // 4 :]
    return text


def command_of(f: Finding) -> str:
    if f.stage == "check":
        return f"robosim check {PROGRAM}"
    out = f"robosim compile {PROGRAM} -o out/fuzz.urdf"
    return out + (" && load out/fuzz.urdf in Pinocchio" if f.stage == "pinocchio" else "")


def keep(findings: Findings, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for cls in (*FAILURES, *INFO):
        items = findings.of(cls)
        if not items:
            continue
        cdir = folder / cls
        cdir.mkdir(exist_ok=True)
        for name, data in PARENT_ASSETS.items():
            (cdir / name).write_bytes(data)
        for k, f in enumerate(items, 1):
            slug = re.sub(r"[^A-Za-z0-9]+", "_", f.key)[:60].strip("_")
            d = cdir / f"{k:03d}_{slug}"
            d.mkdir(exist_ok=True)
            case = f.shrunk or f.case
            for name, data in {**ASSETS, **case.files}.items():
                (d / name).write_bytes(data)
            (d / PROGRAM).write_bytes(case.program)
            (d / "original.lsp").write_bytes(f.case.program)
            (d / "info.txt").write_text(
                f"class: {CLASS_TITLES.get(cls, cls)}\nkey: {f.key}\nruns: {f.count}\n"
                f"origin: {f.case.origin}\ncommand: {command_of(f)}  (in this folder)\n"
                f"shrunk: {len(f.case.program)} -> {len(case.program)} bytes "
                f"in {f.shrink_tests} tests\n\n--- detail ---\n{f.detail}\n\n"
                f"--- stderr (original) ---\n{f.stderr}\n",
                errors="backslashreplace",
            )


def report(findings: Findings, wall: float, note: str) -> int:
    rows = [
        row("inputs", f"{findings.inputs}"),
        row("runs (compile, Pinocchio load, check)", f"{findings.total_runs}"),
    ]
    for cls in FAILURES:
        items = findings.of(cls)
        runs = findings.runs[cls]
        if cls == "traceback":
            measured = f"{len(items)} distinct ({runs} runs)"
        elif cls == "pinocchio":
            measured = f"{runs} URDFs ({len(items)} distinct)"
        else:
            measured = f"{runs} runs ({len(items)} distinct)"
        rows.append(row(CLASS_TITLES[cls], measured, "0", runs == 0))
    rows.append(row("ok runs", f"{findings.runs['ok']}"))
    for cls in INFO:
        rows.append(
            row(
                CLASS_TITLES[cls] + " (info)",
                f"{findings.runs[cls]} ({len(findings.of(cls))} distinct)",
            )
        )
    rate = findings.inputs / wall if wall else 0.0
    rows.append(row("wall time", f"{wall:.0f} s ({rate:.1f} inputs/s)"))
    print()
    for cls in (*FAILURES, *INFO):
        items = findings.of(cls)
        if not items:
            continue
        print(f"== {CLASS_TITLES[cls]}: {len(items)} distinct ==")
        for f in items:
            case = f.shrunk or f.case
            print(f"-- [{f.count} runs] {f.key}")
            print(f"   command: {command_of(f)}   origin: {f.case.origin}")
            if case.files:
                print(f"   with files: {', '.join(case.files)}")
            what = f.detail.strip().splitlines()
            if what and cls == "traceback":
                print(f"   {what[-1][:300]}")
            elif cls in ("noloc", "disagree"):
                print("   stderr: " + (error_headline(f.stderr) or "(empty)")[:300])
            elif cls in ("pinocchio", "suspect"):
                print("   " + f.detail[:300].replace("\n", "\n   "))
            print(
                "   program"
                + (f" (shrunk from {len(f.case.program)} bytes)" if f.shrunk else "")
                + ":"
            )
            print("     " + show_text(case.program).replace("\n", "\n     "))
        print()
    return print_summary(note, rows)
