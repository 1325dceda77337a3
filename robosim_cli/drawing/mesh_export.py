"""`robosim export`'s files: the posed robot as GLB/glTF (with animation) or one
merged STL/OBJ/PLY mesh, or a numbered series of snapshots."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import InputError
from .geometry import LinkGeometry
from .gltf import Animation
from .scene import WorldPart, pose_scene

FORMATS = (".glb", ".gltf", ".stl", ".obj", ".ply")
SERIES_RE = re.compile(r"%0?\d*d")
MAX_SERIES_WIDTH = 12  # %012d: more digits than any sweep has steps


def output_format(out: Path) -> str:
    fmt = out.suffix.lower()
    if fmt not in FORMATS:
        raise InputError(
            f"-o {out}: unknown format {fmt or '(no extension)'}; use one of {', '.join(FORMATS)}"
        )
    return fmt


def series_paths(pattern: Path, n: int) -> list[Path]:
    """pose_%03d.stl -> pose_000.stl, pose_001.stl, ..."""
    text = str(pattern)
    match = SERIES_RE.search(text)
    if match is None:
        return [pattern] * n
    head, spec, tail = text[: match.start()], match.group(), text[match.end() :]
    return [Path(head + spec % k + tail) for k in range(n)]


def scene_bytes(
    fmt: str,
    links: list[LinkGeometry],
    poses: dict[str, np.ndarray],
    notify: Callable[[str], None],
    animation: Animation | None = None,
) -> bytes:
    if fmt in (".glb", ".gltf"):
        from . import gltf

        doc, blob = gltf.build(links, poses, animation)
        return gltf.glb_bytes(doc, blob) if fmt == ".glb" else gltf.gltf_bytes(doc, blob)
    return merged_mesh_bytes(fmt, pose_scene(links, poses), notify)


def merged_mesh_bytes(fmt: str, parts: list[WorldPart], notify: Callable[[str], None]) -> bytes:
    import trimesh

    tris = [(p, p.faces) for p in parts if p.faces is not None]
    lines = len(parts) - len(tris)
    if lines:
        notify(
            f"{lines} polyline(s) left out: {fmt[1:].upper()} holds triangles only (GLB keeps them)"
        )
    if not tris:
        raise InputError("nothing to draw: the selected links have no triangle geometry")
    offsets = np.cumsum([0] + [len(p.vertices) for p, _ in tris[:-1]])
    vertices = np.vstack([p.vertices for p, _ in tris])
    faces = np.vstack([f + o for (_, f), o in zip(tris, offsets)])
    colours = np.vstack([np.tile(np.array(p.rgba) * 255, (len(f), 1)) for p, f in tris])
    mesh = trimesh.Trimesh(vertices, faces, face_colors=colours.astype(np.uint8), process=False)
    # OBJ is text: 17 significant digits read back to the same double (trimesh's default
    # of 8 decimals would round a 1e-9 box to nothing)
    if fmt == ".obj":
        data = mesh.export(file_type="obj", digits=17)  # type: ignore[call-arg]
    else:
        data = mesh.export(file_type=fmt[1:])
    if isinstance(data, str):
        return data.encode("utf-8")
    if not isinstance(data, bytes):
        raise TypeError(f"trimesh exported {type(data).__name__} for {fmt}")
    return data
