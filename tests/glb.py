"""A small GLB reader for tests: JSON, and accessors as numpy arrays."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

TYPES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
COMPONENTS = {5126: np.float32, 5125: np.uint32, 5123: np.uint16, 5121: np.uint8}


class Glb:
    def __init__(self, path: Path) -> None:
        data = Path(path).read_bytes()
        magic, version, length = struct.unpack_from("<III", data, 0)
        assert magic == 0x46546C67 and version == 2 and length == len(data)
        jlen, jtype = struct.unpack_from("<II", data, 12)
        assert jtype == 0x4E4F534A
        self.json = json.loads(data[20 : 20 + jlen])
        rest = 20 + jlen
        self.bin = b""
        if rest < len(data):
            blen, btype = struct.unpack_from("<II", data, rest)
            assert btype == 0x004E4942
            self.bin = data[rest + 8 : rest + 8 + blen]

    def accessor(self, index: int) -> np.ndarray:
        acc = self.json["accessors"][index]
        view = self.json["bufferViews"][acc["bufferView"]]
        width = TYPES[acc["type"]]
        dtype = COMPONENTS[acc["componentType"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        arr = np.frombuffer(self.bin, dtype, acc["count"] * width, start)
        return arr.reshape(acc["count"], width) if width > 1 else arr

    def node(self, name: str) -> dict:
        return next(n for n in self.json["nodes"] if n["name"] == name)

    def node_matrix(self, name: str) -> np.ndarray:
        n = self.node(name)
        x, y, z, w = n.get("rotation", [0, 0, 0, 1])
        m = np.eye(4)
        m[:3, :3] = [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
        m[:3, 3] = n.get("translation", [0, 0, 0])
        return m

    def primitives(self, name: str) -> list[dict]:
        n = self.node(name)
        return self.json["meshes"][n["mesh"]]["primitives"] if "mesh" in n else []
