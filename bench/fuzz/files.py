"""An input (Case: the program and the files of its own) and the files beside every input: the
meshes and includes programs name, beside the program and one folder up."""

from __future__ import annotations

import random
import struct
from dataclasses import dataclass, field
from pathlib import Path

BENCH = Path(__file__).resolve().parent.parent
REPO = BENCH.parent


def _stl(triangles) -> bytes:
    out = bytearray(b"robosim fuzz".ljust(80, b"\0"))
    out += struct.pack("<I", len(triangles))
    for tri in triangles:
        out += struct.pack("<3f", 0.0, 0.0, 0.0)
        for v in tri:
            out += struct.pack("<3f", *v)
        out += b"\0\0"
    return bytes(out)


def _cube(s: float = 0.1):
    v = [((i & 1) * s, (i >> 1 & 1) * s, (i >> 2 & 1) * s) for i in range(8)]
    faces = "023 031 457 476 015 054 267 273 046 062 137 175".split()  # outward, two a side
    return [tuple(v[int(i)] for i in f) for f in faces]


def _assets() -> tuple[dict[str, bytes], dict[str, bytes]]:
    """The files programs name: beside the program, and one folder up."""
    junk = random.Random(1234)
    garbage = bytes(junk.randrange(256) for _ in range(700))
    here = {
        "cube.stl": _stl(_cube()),
        "tri.stl": _stl([((0, 0, 0), (1, 0, 0), (0, 1, 0))]),
        "garbage.stl": garbage,
        "garbage.glb": garbage[::-1],
        "fake.glb": b"glTF\x02\x00\x00\x00" + garbage[:100],
        "empty.stl": b"",
        "ascii.stl": b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        b"vertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
        "tetra.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        "notes.txt": b"not a mesh\n",
        "lib.lsp": b"; templates for includers\n"
        b"(fz_tpl (a-kind-of (cyl)) (radius 0.1) (depth 0.5))\n"
        b"(fz_box (a-kind-of (box0)) (width 0.2) (length 0.3) (height 0.1))\n",
        "self.lsp": b'(include "self.lsp")\n(fz_self (width 1))\n',
        "bad.lsp": b"(fz_bad (width 1)\n",
        "nonutf8.lsp": b"; caf\xe9\n(fz_nu (width 1))\n",
        "loop_a.lsp": b'(include "loop_b.lsp")\n',
        "loop_b.lsp": b'(include "loop_a.lsp")\n',
    }
    up = {"cube.stl": here["cube.stl"], "lib.lsp": b"(fz_up (a-kind-of (sphere0)) (radius 0.1))\n"}
    return here, up


ASSETS, PARENT_ASSETS = _assets()


@dataclass
class Case:
    program: bytes
    files: dict[str, bytes] = field(default_factory=dict)  # per-input files beside it
    origin: str = "gen"
