"""`robosim export`: the posed robot as GLB/glTF (with animation) or one merged
STL/OBJ/PLY mesh, or a numbered series of snapshots."""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError, UnknownNameError
from .kinematics import Kinematics
from .scene import LinkGeometry, WorldPart, pose_scene
from .sources import RobotSource, joint_edges

FORMATS = (".glb", ".gltf", ".stl", ".obj", ".ply")
MAX_STEPS = 10_000  # keyframes of one sweep: enough for minutes of smooth motion
SERIES_RE = re.compile(r"%0?\d*d")


@dataclass(frozen=True)
class Sweep:
    joint: str
    start: float
    stop: float
    steps: int | None


def parse_sweep(spec: str) -> Sweep:
    """NAME=FROM:TO[:STEPS]; ValueError for anything else (a usage error)."""
    name, eq, rng = spec.partition("=")
    parts = rng.split(":")
    if not eq or not name.strip() or len(parts) not in (2, 3):
        raise ValueError(f"expected NAME=FROM:TO[:STEPS], got {spec!r}")
    from .fk import parse_number

    start, stop = parse_number(parts[0]), parse_number(parts[1])
    steps_text = parts[2].strip() if len(parts) == 3 else None
    if start is None or stop is None or (steps_text is not None and not steps_text.isdigit()):
        raise ValueError(f"{spec!r}: FROM and TO must be finite numbers and STEPS an integer")
    steps = int(steps_text) if steps_text is not None else None
    if steps is not None and not 2 <= steps <= MAX_STEPS:
        raise ValueError(f"{spec!r}: STEPS must be between 2 and {MAX_STEPS}")
    return Sweep(name.strip(), start, stop, steps)


def check_sweeps(sweeps: Sequence[Sweep], fixed: Sequence[str]) -> None:
    """Each joint sweeps once, and not also held by --joint."""
    seen: set[str] = set()
    for s in sweeps:
        if s.joint in seen:
            raise ValueError(f"joint '{s.joint}' is swept twice")
        if s.joint in fixed:
            raise ValueError(f"joint '{s.joint}' is both swept and set with --joint")
        seen.add(s.joint)


def sweep_steps(sweeps: Sequence[Sweep], default: int = 30) -> int:
    given = {s.steps for s in sweeps if s.steps is not None}
    if len(given) > 1:
        raise InputError(
            f"--sweep: the joints move together over the same steps, got {sorted(given)} steps"
        )
    return given.pop() if given else default


def geometry(src: RobotSource, sections: int, warn: Callable[[str], None]) -> list[LinkGeometry]:
    from .meshes import program_geometry, urdf_geometry

    if src.compiled is not None:
        return program_geometry(src.compiled.robot, sections)
    return urdf_geometry(src.urdf_text, src.base_dir, src.package_dirs, sections, warn)


def subtree(urdf_text: str, link: str) -> list[str]:
    children: dict[str, list[str]] = {}
    for p, c in joint_edges(urdf_text):
        children.setdefault(p, []).append(c)
    out, stack = [], [link]
    while stack:
        n = stack.pop()
        out.append(n)
        stack.extend(reversed(children.get(n, [])))
    return out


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
    if sel.fixed_pose is not None:
        return sel.fixed_pose
    ids = [kin.frame_id(n) for n in sel.links]
    return dict(zip(sel.links, kin.poses(q, ids)))


def check_not_empty(links: list[LinkGeometry], sel: Selection) -> None:
    chosen = set(sel.links)
    if not any(g.visuals for g in links if g.name in chosen):
        raise InputError("nothing to draw: the selected links have no visual geometry")


# -- writers --------------------------------------------------------------------------


def scene_bytes(
    fmt: str,
    links: list[LinkGeometry],
    poses: dict[str, np.ndarray],
    notify: Callable[[str], None],
    animation=None,
) -> bytes:
    if fmt in (".glb", ".gltf"):
        from . import gltf

        doc, blob = gltf.build(links, poses, animation)
        return gltf.glb_bytes(doc, blob) if fmt == ".glb" else gltf.gltf_bytes(doc, blob)
    return merged_mesh_bytes(fmt, pose_scene(links, poses), notify)


def merged_mesh_bytes(fmt: str, parts: list[WorldPart], notify: Callable[[str], None]) -> bytes:
    import trimesh

    tris = [p for p in parts if p.faces is not None]
    lines = len(parts) - len(tris)
    if lines:
        notify(
            f"{lines} polyline(s) left out: {fmt[1:].upper()} holds triangles only (GLB keeps them)"
        )
    if not tris:
        raise InputError("nothing to draw: the selected links have no triangle geometry")
    offsets = np.cumsum([0] + [len(p.vertices) for p in tris[:-1]])
    vertices = np.vstack([p.vertices for p in tris])
    faces = np.vstack([p.faces + o for p, o in zip(tris, offsets)])
    colours = np.vstack([np.tile(np.array(p.rgba) * 255, (len(p.faces), 1)) for p in tris])
    mesh = trimesh.Trimesh(vertices, faces, face_colors=colours.astype(np.uint8), process=False)
    data = mesh.export(file_type=fmt[1:])
    return data.encode("utf-8") if isinstance(data, str) else data


def output_format(out: Path) -> str:
    fmt = out.suffix.lower()
    if fmt not in FORMATS:
        raise InputError(
            f"-o {out}: unknown format {fmt or '(no extension)'}; use one of {', '.join(FORMATS)}"
        )
    return fmt


def series_paths(pattern: Path, n: int) -> list[Path]:
    text = str(pattern)
    return [Path(SERIES_RE.sub(lambda m, k=k: m.group() % k, text, count=1)) for k in range(n)]
