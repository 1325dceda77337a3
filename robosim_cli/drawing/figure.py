"""The rows of the paper's figure: for each pose, the posed parts and link poses."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from ..kinematics.layer import Kinematics
from ..sources.source import RobotSource
from .geometry import link_geometry
from .scene import FigureRow, pose_scene
from .selection import check_not_empty, link_poses, select

MAX_LABEL = 42  # characters that fit a viewport title beside the view's name


def pose_label(kin: Kinematics, values: dict[str, float], degrees: bool) -> str:
    """'arm1=45°, lift=0.2 m', shortened to '..., +3 more' when it would not fit."""
    if not values:
        return "home"
    marks = {"deg": "°", "rad": " rad", "m": " m"}
    items = [
        f'{k}="{" ".join(f"{x:g}" for x in v)}"'  # a planar, floating or ball joint's numbers
        if isinstance(v, tuple)
        else f"{k}={v:g}{marks.get(kin.joint(k).unit(degrees), '')}"
        for k, v in values.items()
    ]
    label = ", ".join(items)
    for shown in range(len(items) - 1, 0, -1):
        if len(label) <= MAX_LABEL:
            break
        label = ", ".join(items[:shown]) + f", +{len(items) - shown} more"
    return label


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
    empty_ok: bool = False,
) -> list[FigureRow]:
    """One row per pose. `empty_ok`: no rows, instead of the error, when no selected
    link has visual geometry (and none is missing: a mesh not found stays an error)."""
    links = link_geometry(src, sections, notify)
    sel = select(src, kin, part, from_)
    chosen = set(sel.links)
    if empty_ok and not any(g.visuals or g.missing for g in links if g.name in chosen):
        return []
    check_not_empty(links, sel)
    rows = []
    for name, extra in poses:
        values = {**base, **extra}
        q = kin.configuration(values, degrees, limits)
        posed = link_poses(kin, q, sel)
        label = pose_label(kin, values, degrees)
        if name:
            label = f"{name} ({label})" if values else name
        rows.append((label, pose_scene(links, posed), posed))
    return rows
