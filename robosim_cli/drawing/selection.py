"""Which links are drawn, and how they are posed: the paper's functions 5 and 6.

`--part OBJECT` draws one object alone in its own frame; `--from OBJECT` an
object with all its descendants. Shared by export, render and the viewer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, UnknownNameError
from ..kinematics.layer import Kinematics
from ..sources.meshes import missing_text
from ..sources.source import RobotSource
from ..sources.urdf_tree import subtree
from .geometry import LinkGeometry


@dataclass
class Selection:
    """Which links are drawn, and whether they are posed by the joints."""

    links: list[str]
    fixed_pose: dict[str, np.ndarray] | None = None  # --part: the object in its own frame


def select(src: RobotSource, kin: Kinematics, part: str | None, from_: str | None) -> Selection:
    names = kin.link_names()
    for flag, value in (("--part", part), ("--from", from_)):
        if value is not None and value not in names:
            raise UnknownNameError("link", value, names, hint=f" ({flag})")
    if part is not None:
        return Selection([part], {part: np.eye(4)})
    if from_ is not None:
        return Selection(subtree(src.urdf_text, from_))
    return Selection(names)


def link_poses(kin: Kinematics, q: np.ndarray, sel: Selection) -> dict[str, np.ndarray]:
    """World pose of every selected link at q (or the part's own frame)."""
    if sel.fixed_pose is not None:
        return sel.fixed_pose
    ids = [kin.frame_id(n) for n in sel.links]
    return dict(zip(sel.links, kin.poses(q, ids)))


def check_not_empty(links: list[LinkGeometry], sel: Selection) -> None:
    """An error when no selected link has anything to draw; when their meshes were
    not found it says how many, where robosim looked and how to point it at them."""
    chosen = set(sel.links)
    if not any(g.visuals for g in links if g.name in chosen):
        missing = [m for g in links if g.name in chosen for m in g.missing]
        if missing:
            found_elsewhere = any(m.kind == "not found" for m in missing)
            advice = (
                ". Point robosim at the packages with --package-dir DIR (repeatable) or "
                "ROS_PACKAGE_PATH"
                if found_elsewhere  # not for a mesh without a file name, a folder, a URL
                else ""
            )
            raise InputError(f"nothing to draw: {missing_text(missing)}{advice}")
        raise InputError("nothing to draw: the selected links have no visual geometry")
