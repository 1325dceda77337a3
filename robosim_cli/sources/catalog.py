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
