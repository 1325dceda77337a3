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
    return [Path(SERIES_RE.sub(lambda m, k=k: m.group() % k, text, count=1)) for k in range(n)]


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
