"""glTF 2.0 (GLB or embedded .gltf) of a posed robot, optionally animated.

One node per link, named after the link, placed by its world pose; its mesh
holds one primitive per visual (triangles, or LINES for polylines) with a
material of the visual's colour. An animation carries translation and rotation
keyframes per link node. Written by hand (numpy + json) because trimesh's
exporter knows no animations.
"""

from __future__ import annotations

import base64
import json
import struct
from dataclasses import dataclass

import numpy as np

from ..kinematics.transforms import quaternions
from .geometry import LinkGeometry

FLOAT, UINT = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
TRIANGLES, LINES = 4, 1


@dataclass
class Animation:
    """Keyframes: at each of `times`, every link's world pose."""

    times: np.ndarray  # (S,) seconds
    poses: dict[str, np.ndarray]  # link -> (S, 4, 4)
    name: str = "sweep"


class _Builder:
    def __init__(self) -> None:
        self.blob = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(
        self, array: np.ndarray, kind: str, target: int | None = None, bounds: bool = False
    ) -> int:
        data = np.ascontiguousarray(array)
        while len(self.blob) % 4:
            self.blob.append(0)
        view = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": data.nbytes}
        if target is not None:
            view["target"] = target
        self.blob.extend(data.tobytes())
        self.views.append(view)
        acc = {
            "bufferView": len(self.views) - 1,
            "componentType": UINT if data.dtype == np.uint32 else FLOAT,
            "count": int(data.shape[0]),
            "type": kind,
        }
        if bounds:
            flat = data.reshape(data.shape[0], -1)
            acc["min"] = [float(x) for x in flat.min(axis=0)]
            acc["max"] = [float(x) for x in flat.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


def _trs(matrix: np.ndarray) -> tuple[list[float], list[float]]:
    t = [float(x) for x in matrix[:3, 3]]
    q = quaternions(matrix[:3, :3])
    return t, [float(x) for x in q / np.linalg.norm(q)]


def build(
    links: list[LinkGeometry],
    poses: dict[str, np.ndarray],
    animation: Animation | None = None,
) -> tuple[dict, bytes]:
    """The glTF JSON and its binary buffer for the links that have a pose."""
    b = _Builder()
    materials: list[dict] = []
    material_index: dict[tuple, int] = {}
    meshes: list[dict] = []
    nodes: list[dict] = []
    node_of: dict[str, int] = {}

    def material(rgba) -> int:
        key = tuple(round(float(c), 6) for c in rgba)
        if key not in material_index:
            mat = {
                "name": "rgba(" + ",".join(f"{c:g}" for c in key) + ")",
                "pbrMetallicRoughness": {
                    "baseColorFactor": list(key),
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.7,
                },
            }
            if key[3] < 1:
                mat["alphaMode"] = "BLEND"
            material_index[key] = len(materials)
            materials.append(mat)
        return material_index[key]

    for link in links:
        if link.name not in poses:
            continue
        node: dict = {"name": link.name}
        t, r = _trs(poses[link.name])
        node["translation"], node["rotation"] = t, r
        prims = []
        for v in link.visuals:
            pos = b.add(v.vertices.astype(np.float32), "VEC3", ARRAY_BUFFER, bounds=True)
            if v.faces is None:
                assert v.segments is not None
                idx, mode = v.segments.astype(np.uint32).reshape(-1), LINES
            else:
                idx, mode = v.faces.astype(np.uint32).reshape(-1), TRIANGLES
            ind = b.add(idx, "SCALAR", ELEMENT_ARRAY_BUFFER)
            prims.append(
                {
                    "attributes": {"POSITION": pos},
                    "indices": ind,
                    "mode": mode,
                    "material": material(v.rgba),
                }
            )
        if prims:
            node["mesh"] = len(meshes)
            meshes.append({"name": link.name, "primitives": prims})
        node_of[link.name] = len(nodes)
        nodes.append(node)

    doc: dict = {
        "asset": {"version": "2.0", "generator": "robosim"},
        "scene": 0,
        "scenes": [{"name": "robot", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
    }
    if meshes:
        doc["meshes"] = meshes
        doc["materials"] = materials
    if animation is not None:
        doc["animations"] = [_animation(b, animation, node_of)]
    doc["accessors"] = b.accessors
    doc["bufferViews"] = b.views
    doc["buffers"] = [{"byteLength": len(b.blob)}]
    return doc, bytes(b.blob)


def _animation(b: _Builder, anim: Animation, node_of: dict[str, int]) -> dict:
    time = b.add(np.asarray(anim.times, np.float32), "SCALAR", bounds=True)
    samplers, channels = [], []
    for link, node in node_of.items():
        mats = anim.poses[link]
        quats = quaternions(mats[:, :3, :3])
        quats /= np.linalg.norm(quats, axis=1, keepdims=True)
        for k in range(1, len(quats)):  # shortest path between keyframes
            if np.dot(quats[k - 1], quats[k]) < 0:
                quats[k] = -quats[k]
        for path, values in (("translation", mats[:, :3, 3]), ("rotation", quats)):
            out = b.add(values.astype(np.float32), "VEC3" if path == "translation" else "VEC4")
            samplers.append({"input": time, "output": out, "interpolation": "LINEAR"})
            channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})
    return {"name": anim.name, "samplers": samplers, "channels": channels}


def add_group(
    doc: dict, blob: bytes, other: dict, other_blob: bytes, name: str
) -> tuple[dict, bytes]:
    """`doc` with the nodes of a second document (`build`'s, not animated) under one
    more root node `name`; its buffer views, accessors, materials and meshes
    appended after doc's own."""
    data = bytearray(blob)
    while len(data) % 4:
        data.append(0)
    offset = len(data)
    data.extend(other_blob)
    counts = {key: len(doc.get(key, [])) for key in ("bufferViews", "accessors", "materials")}
    n_meshes, n_nodes = len(doc.get("meshes", [])), len(doc["nodes"])
    for view in other.get("bufferViews", []):
        doc["bufferViews"].append({**view, "byteOffset": view.get("byteOffset", 0) + offset})
    for acc in other.get("accessors", []):
        doc["accessors"].append({**acc, "bufferView": acc["bufferView"] + counts["bufferViews"]})
    doc.setdefault("materials", []).extend(other.get("materials", []))
    for mesh in other.get("meshes", []):
        prims = []
        for prim in mesh["primitives"]:
            moved = {k: v + counts["accessors"] for k, v in prim["attributes"].items()}
            prims.append(
                {
                    **prim,
                    "attributes": moved,
                    "indices": prim["indices"] + counts["accessors"],
                    "material": prim["material"] + counts["materials"],
                }
            )
        doc.setdefault("meshes", []).append({**mesh, "primitives": prims})
    for node in other["nodes"]:
        doc["nodes"].append({**node, "mesh": node["mesh"] + n_meshes} if "mesh" in node else node)
    roots = [n + n_nodes for n in other["scenes"][0]["nodes"]]
    doc["nodes"].append({"name": name, "children": roots})
    doc["scenes"][0]["nodes"].append(len(doc["nodes"]) - 1)
    doc["buffers"] = [{"byteLength": len(data)}]
    return doc, bytes(data)


def glb_bytes(doc: dict, blob: bytes) -> bytes:
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)
    blob = blob + b"\0" * (-len(blob) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    if blob:
        chunks += struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def gltf_bytes(doc: dict, blob: bytes) -> bytes:
    doc = dict(doc)
    doc["buffers"] = [
        {
            "byteLength": len(blob),
            "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii"),
        }
    ]
    return json.dumps(doc, indent=1).encode("utf-8")
