"""`robosim robots`: which example-robot-data robots load, and their DoF."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import SourceError
from .sources import RobotSource, build_model, bundled_robots, package_dirs


@dataclass(frozen=True)
class CatalogEntry:
    name: str
    path: str
    nq: int | None
    nv: int | None
    joints: int | None
    problem: str | None = None

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "file": self.path,
            "dof": self.nv,
            "nq": self.nq,
            "joints": self.joints,
            "loads": self.problem is None,
            "problem": self.problem,
        }


def catalog() -> list[CatalogEntry]:
    entries = []
    for name, path in bundled_robots().items():
        src = RobotSource(
            name, "bundled", path.read_text(encoding="utf-8"), path.parent, package_dirs()
        )
        try:
            model = build_model(src)
        except SourceError as exc:
            reason = exc.message.split(": ", 2)[-1]
            entries.append(CatalogEntry(name, str(path), None, None, None, reason))
            continue
        entries.append(CatalogEntry(name, str(path), model.nq, model.nv, model.njoints - 1))
    return entries


def render_catalog(entries: list[CatalogEntry]) -> str:
    ok = [e for e in entries if e.problem is None]
    bad = [e for e in entries if e.problem is not None]
    w = max(4, *(len(e.name) for e in entries))
    lines = [f"{'robot':<{w}}  {'dof':>4}  {'nq':>4}"]
    lines += [f"{e.name:<{w}}  {e.nv:>4}  {e.nq:>4}" for e in ok]
    lines.append(f"\n{len(ok)} robots load in Pinocchio.")
    if bad:
        lines.append(f"Left out, {len(bad)} that Pinocchio cannot load:")
        lines += [f"  {e.name}: {e.problem}" for e in bad]
    return "\n".join(lines)
