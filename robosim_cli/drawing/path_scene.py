"""Pictures of a path (`robosim path`): the glTF animation of the motion with the
frame's trace, and the four-viewport figure with the trace.

The GLB is `gltf.build`'s document (one node per link, animated by the link
poses at the path's sample times) with one more node, `trace`: a mesh whose one
primitive is a LINE_STRIP through the frame's positions, in world coordinates,
and a material of its own colour. The obstacles of `--world`, when given, are
one more root node, `obstacles`, with a child node per obstacle link, named
after it (suffixed WORLD_SUFFIX where a robot link, `trace` or `obstacles` has
the name), at its pose in the world, drawn in OBSTACLE_RGBA. The figure is
`render`'s, two rows (the robot at the start and at the end of the path), the
trace drawn in both as line segments, and the obstacles in both.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import gltf
from .geometry import LinkGeometry, Visual
from .render import figure_png
from .scene import FigureRow, WorldPart, pose_scene

LINE_STRIP = 3
TRACE_RGBA = (0.85, 0.1, 0.55, 1.0)  # magenta: apart from the palette's link colours
TRACE_NAME = "trace"
OBSTACLE_RGBA = (0.93, 0.69, 0.13, 1.0)  # amber: the obstacles of --world
OBSTACLES_NAME = "obstacles"
WORLD_SUFFIX = " (world)"  # an obstacle link named as a robot link (or trace, obstacles)

Obstacles = tuple[list[LinkGeometry], dict[str, np.ndarray]]  # geometry, world poses


def obstacle_geometry(links: list[LinkGeometry]) -> list[LinkGeometry]:
    """The obstacles' links with every visual in OBSTACLE_RGBA."""
    return [
        LinkGeometry(
            g.name,
            [Visual(v.vertices, v.faces, v.segments, OBSTACLE_RGBA) for v in g.visuals],
            g.missing,
        )
        for g in links
    ]


def unique_obstacles(obstacles: Obstacles, taken: set[str]) -> Obstacles:
    """The obstacles with every link name not in `taken` (the robot's links, the
    trace's and the group's nodes) kept, the others suffixed WORLD_SUFFIX (and a
    number, if that is taken too), so that no two nodes share a name."""
    geometry, poses = obstacles
    used = set(taken)
    names: dict[str, str] = {}
    for name in [*(g.name for g in geometry), *poses]:
        if name in names:
            continue
        new, n = name, 1
        while new in used:
            new = f"{name}{WORLD_SUFFIX}" + (f" {n}" if n > 1 else "")
            n += 1
        names[name] = new
        used.add(new)
    return (
        [LinkGeometry(names[g.name], g.visuals, g.missing) for g in geometry],
        {names[k]: v for k, v in poses.items()},
    )


def strictly_increasing(times: np.ndarray) -> np.ndarray:
    """The sample times as float32, each after the one before (glTF requires an
    animation's input to increase strictly; float32 may round neighbours equal)."""
    out = np.asarray(times, np.float32).copy()
    for k in range(1, len(out)):
        if out[k] <= out[k - 1]:
            out[k] = np.nextafter(out[k - 1], np.float32(np.inf))
    return out


def path_gltf(
    links: list[LinkGeometry],
    link_poses: Sequence[dict[str, np.ndarray]],
    times: np.ndarray,
    trace: np.ndarray,
    name: str = "path",
    binary: bool = True,
    obstacles: Obstacles | None = None,
) -> bytes:
    """A GLB (or, not `binary`, an embedded .gltf) of the motion: the links animated
    through `link_poses` (one dict of link -> 4 x 4 world pose per sample) at `times`
    (s), `trace` (N x 3, the frame's positions) as a LINE_STRIP, and the obstacles
    (their geometry and world poses) standing still."""
    first = link_poses[0]
    poses = {n: np.stack([p[n] for p in link_poses]) for n in first}
    anim = gltf.Animation(strictly_increasing(times).astype(float), poses, name)
    doc, blob = gltf.build(links, first, anim if len(times) > 1 else None)
    doc, blob = add_line_strip(doc, blob, trace, TRACE_NAME, TRACE_RGBA)
    if obstacles is not None:
        taken = {TRACE_NAME, OBSTACLES_NAME, *first, *(g.name for g in links)}
        geometry, world_poses = unique_obstacles(obstacles, taken)
        other, other_blob = gltf.build(obstacle_geometry(geometry), world_poses)
        doc, blob = gltf.add_group(doc, blob, other, other_blob, OBSTACLES_NAME)
    return gltf.glb_bytes(doc, blob) if binary else gltf.gltf_bytes(doc, blob)


def add_line_strip(
    doc: dict, blob: bytes, points: np.ndarray, name: str, rgba: tuple[float, ...]
) -> tuple[dict, bytes]:
    """`doc` with one more node: a LINE_STRIP through `points` (world coordinates),
    its own material; the binary buffer grown to hold the positions."""
    pts = np.ascontiguousarray(np.asarray(points, np.float32).reshape(-1, 3))
    if len(pts) < 2:
        return doc, blob
    data = bytearray(blob)
    while len(data) % 4:
        data.append(0)
    views = doc["bufferViews"]
    views.append(
        {
            "buffer": 0,
            "byteOffset": len(data),
            "byteLength": pts.nbytes,
            "target": gltf.ARRAY_BUFFER,
        }
    )
    data.extend(pts.tobytes())
    accessors = doc["accessors"]
    accessors.append(
        {
            "bufferView": len(views) - 1,
            "componentType": gltf.FLOAT,
            "count": len(pts),
            "type": "VEC3",
            "min": [float(x) for x in pts.min(axis=0)],
            "max": [float(x) for x in pts.max(axis=0)],
        }
    )
    materials = doc.setdefault("materials", [])
    materials.append(
        {
            "name": name,
            "pbrMetallicRoughness": {
                "baseColorFactor": list(rgba),
                "metallicFactor": 0.0,
                "roughnessFactor": 1.0,
            },
        }
    )
    meshes = doc.setdefault("meshes", [])
    meshes.append(
        {
            "name": name,
            "primitives": [
                {
                    "attributes": {"POSITION": len(accessors) - 1},
                    "mode": LINE_STRIP,
                    "material": len(materials) - 1,
                }
            ],
        }
    )
    nodes = doc["nodes"]
    nodes.append({"name": name, "mesh": len(meshes) - 1})
    doc["scenes"][0]["nodes"].append(len(nodes) - 1)
    doc["buffers"] = [{"byteLength": len(data)}]
    return doc, bytes(data)


def trace_part(points: np.ndarray) -> WorldPart:
    """The trace as line segments through the points, for the figure."""
    pts = np.asarray(points, float).reshape(-1, 3)
    n = len(pts)
    segments = np.column_stack([np.arange(n - 1), np.arange(1, n)]) if n > 1 else None
    return WorldPart(TRACE_NAME, pts, None, segments, TRACE_RGBA)


def path_figure(
    links: list[LinkGeometry],
    rows: Sequence[tuple[str, dict[str, np.ndarray]]],
    trace: np.ndarray,
    title: str,
    obstacles: Obstacles | None = None,
) -> bytes:
    """A PNG: one row of four viewports per (label, link poses), the trace and the
    obstacles in each."""
    part = trace_part(trace)
    still = [] if obstacles is None else pose_scene(obstacle_geometry(obstacles[0]), obstacles[1])
    figure: list[FigureRow] = []
    for label, poses in rows:
        parts = pose_scene(links, poses) + still
        if part.segments is not None:
            parts.append(part)
        figure.append((label, parts, poses))
    return figure_png(figure, title=title)
