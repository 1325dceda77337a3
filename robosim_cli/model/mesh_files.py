"""Mesh files (STL, OBJ, DAE, GLB, glTF, PLY) read once each, split by material,
with the colours they name. A leaf of the model: the compiler needs it for the
mass of `(mesh ...)`, the drawing stage for URDF robots' meshes.

Imports trimesh only when a file is read.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import CompileError, Diagnostic, InputError, Note, Pos, error, warning
from ..primitives import RGBA, Point, Primitive

if TYPE_CHECKING:  # built where a mesh file is read
    from ..primitives.shape import Shape

MESH_GREY: RGBA = (0.72, 0.72, 0.74, 1.0)  # a mesh file that names no colour


class MeshCache:
    """Mesh files loaded once each (a `MeshLoader` for the primitives)."""

    def __init__(self) -> None:
        self._cache: dict[Path, list[Shape]] = {}

    def load(
        self, path: Path, scale: Point = (1.0, 1.0, 1.0), pos: Pos | None = None
    ) -> list[Shape]:
        """The file's parts scaled, each with its colour (grey when the file names
        none); an unreadable file is an error at `pos` (the mesh call) when given."""
        if path not in self._cache:
            try:
                self._cache[path] = _load_mesh_file(path)
            except InputError as exc:
                if pos is None:
                    raise
                raise CompileError([error(exc.message, pos)]) from exc
        from ..primitives.shape import Shape

        s = np.asarray(scale, float)
        return [Shape(v.vertices * s, v.faces, None, v.rgba) for v in self._cache[path]]


MAX_NOTES = 8  # other missing meshes located in the one warning


def reference_warning(primitives: list[Primitive]) -> Diagnostic | None:
    """The one warning of a compile about the mesh files not found (kept as
    references), at the first's (mesh ...) call, a note at each other one. A
    package:// name is not looked up by the compiler: no warning (the commands that
    draw look for it, through --package-dir and ROS_PACKAGE_PATH)."""
    seen: dict[tuple[str, Pos | None], Path] = {}
    for p in primitives:
        for ref in p.missing_meshes():
            if ref.path is not None:
                seen.setdefault((ref.name, ref.pos), ref.path)
    if not seen:
        return None
    (first, first_path), *rest = seen.items()
    files = len(set(seen.values()))
    more = (
        f" ({len(seen)} meshes, {files} file{'s' if files > 1 else ''}, not found)" if rest else ""
    )
    message = (
        f"mesh file not found: {first_path}; kept as a reference{more}: the URDF names it, "
        "the drawing commands leave it out"
    )
    notes = [Note(pos, f"mesh file not found: {path}") for (_, pos), path in rest[:MAX_NOTES]]
    if len(rest) > MAX_NOTES:
        notes.append(Note(None, f"... and {len(rest) - MAX_NOTES} more (mesh ...) calls"))
    return warning(message, first[1], *notes)


GLB_MAGIC = b"glTF"


def quick_check(path: Path) -> None:
    """What can be told of a mesh file without parsing it: it is there, a binary STL's
    size matches its triangle count, a .glb starts with glTF's magic. For mesh files
    no mass is computed from (collision meshes), whose full parse would cost every
    compile a load of each; formats trimesh cannot read but Pinocchio's assimp can
    (some .dae) are not refused."""
    suffix = path.suffix.lower()
    if suffix == ".stl":
        _check_stl(path)
        return
    try:
        with open(path, "rb") as fh:
            head = fh.read(4)
    except OSError as exc:
        raise InputError(f"cannot read mesh {path}: {exc.strerror}") from exc
    if suffix == ".glb" and head != GLB_MAGIC:
        raise InputError(f"cannot read mesh {path}: not a valid .glb file (no glTF header)")


def _check_stl(path: Path) -> None:
    """A binary STL says how many triangles it holds: the file's size must agree
    (trimesh reads any bytes as some triangles; Pinocchio's loader then refuses them)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(84)
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"cannot read mesh {path}: {exc.strerror}") from exc
    if head[:5].lower() == b"solid" and b"\0" not in head:
        return  # ASCII STL: trimesh's parser checks it
    if len(head) < 84 or size != 84 + 50 * int.from_bytes(head[80:84], "little"):
        raise InputError(
            f"cannot read mesh {path}: not a valid STL file (its size does not match the "
            "triangle count of a binary STL, and it is not ASCII STL)"
        )


# What trimesh's loaders raise on a file they cannot parse (each parser fails with
# whatever it hit first).
_PARSE_ERRORS = (
    ValueError,
    OSError,
    KeyError,
    IndexError,
    TypeError,
    AttributeError,
    NotImplementedError,
    EOFError,
    UnicodeDecodeError,
    AssertionError,  # trimesh's glTF reader asserts on short buffers
)


def _foreign_errors() -> tuple[type[BaseException], ...]:
    """The parse errors of the libraries trimesh reads with (pycollada's for .dae)."""
    try:
        from collada.common import DaeError
    except ImportError:
        return ()
    return (DaeError,)


def _load_mesh_file(path: Path) -> list[Shape]:
    import struct

    import trimesh

    from ..primitives.shape import Shape

    if path.suffix.lower() == ".stl":
        _check_stl(path)
    try:
        # process=False: trimesh would drop NaN and infinite vertices silently; they are
        # refused below, then duplicate vertices merged (STL files repeat them per face).
        loaded = trimesh.load(path, process=False)
    except (*_PARSE_ERRORS, struct.error, *_foreign_errors()) as exc:  # type: ignore[misc]
        raise InputError(f"cannot read mesh {path}: not a valid {path.suffix} file") from exc
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump(concatenate=False) if isinstance(g, trimesh.Trimesh)]
    elif isinstance(loaded, trimesh.Trimesh):
        meshes = [loaded]
    else:
        meshes = []
    try:
        parts = [
            Shape(
                np.asarray(m.vertices, float), np.asarray(m.faces, np.int64), None, _mesh_colour(m)
            )
            for m in meshes
            if len(m.faces)
        ]
    except _PARSE_ERRORS as exc:  # a lazily read buffer that does not hold what it says
        raise InputError(f"cannot read mesh {path}: not a valid {path.suffix} file") from exc
    for p in parts:
        if p.vertices.ndim != 2 or p.vertices.shape[1] != 3:
            raise InputError(f"cannot read mesh {path}: its vertices are not points in 3-D")
        faces = p.faces if p.faces is not None else np.zeros((0, 3), np.int64)
        if len(faces) and (faces.min() < 0 or faces.max() >= len(p.vertices)):
            raise InputError(f"cannot read mesh {path}: a face refers to a vertex it lacks")
    if not parts:
        raise InputError(f"cannot read mesh {path}: it holds no triangles")
    for k, p in enumerate(parts):
        bad = ~np.isfinite(p.vertices).all(axis=1)
        if bad.any():
            raise InputError(
                f"cannot read mesh {path}: {int(bad.sum())} of its {len(p.vertices)} vertices "
                f"are not finite (the first: vertex {int(np.argmax(bad))}"
                + (f" of part {k + 1})" if len(parts) > 1 else ")")
            )
    return [_merged(p) for p in parts]


def _merged(part: Shape) -> Shape:
    """Duplicate vertices merged (what trimesh's processing does on load)."""
    import trimesh

    from ..primitives.shape import Shape

    mesh = trimesh.Trimesh(part.vertices, part.faces, process=True)
    return Shape(
        np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), None, part.rgba
    )


def _mesh_colour(mesh) -> RGBA:
    """The colour a mesh file gives (DAE/OBJ materials), else grey."""
    visual = mesh.visual
    material = getattr(visual, "material", None)
    colour = None
    if material is not None:
        factor = getattr(material, "baseColorFactor", None)
        colour = factor if factor is not None else getattr(material, "diffuse", None)
    elif getattr(visual, "kind", None) in ("face", "vertex"):
        colour = visual.main_color
    if colour is None:
        return MESH_GREY
    c = np.asarray(colour, float).ravel()[:4]
    if c.max() > 1.0:
        c = c / 255.0
    if len(c) == 3:
        c = np.append(c, 1.0)
    r, g, b, a = (float(x) for x in c)
    return (r, g, b, a)
