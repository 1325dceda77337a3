"""`robosim robots`: which example-robot-data robots load, and their DoF."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import UrdfLoadError
from .robot_source import bundled_robots, bundled_source
from .urdf_model import build_model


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
        try:
            model = build_model(bundled_source(name))
        except UrdfLoadError as exc:
            entries.append(CatalogEntry(name, str(path), None, None, None, exc.reason))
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
