"""The rows of the paper's figure: for each pose, the posed parts and link poses."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from . import export as ex
from .kinematics import Kinematics
from .scene import pose_scene
from .sources import RobotSource


def pose_label(values: dict[str, float], degrees: bool) -> str:
    if not values:
        return "home"
    unit = "°" if degrees else ""
    return ", ".join(f"{k}={v:g}{unit}" for k, v in values.items())


def figure_rows(
    src: RobotSource,
    kin: Kinematics,
    base: dict[str, float],
    poses: Sequence[tuple[str | None, dict[str, float]]],
    degrees: bool,
    limits: bool,
    sections: int,
    part: str | None,
    from_: str | None,
    notify: Callable[[str], None],
):
    links = ex.geometry(src, sections, notify)
    sel = ex.select(src, kin, part, from_)
    ex.check_not_empty(links, sel)
    rows = []
    for _, extra in poses:
        values = {**base, **extra}
        q = kin.configuration(values, degrees, limits)
        link_poses = ex.link_poses(kin, q, sel)
        rows.append((pose_label(values, degrees), pose_scene(links, link_poses), link_poses))
    return rows
