"""The geoms of an MJCF: each URDF <visual> a geom that collides with nothing (group 2,
the one MuJoCo's viewer shows), each <collision> a geom that collides (group 3,
hidden by default), placed by its origin in the body. Boxes, cylinders and spheres
are MuJoCo's own; meshes MuJoCo reads (STL, OBJ) are named where they lie, relative
to the output, scaled as the URDF scales them; others (DAE, GLB, PLY, a cone a
program drew, a mirroring scale) are converted to STL beside the output. Colours are
materials, one per colour."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import Diagnostic, Note, Pos, warning
from ..importing.reading import Link, Shape
from ..kinematics.transforms import rpy_matrix
from ..sources.source import RobotSource

READ_BY_MUJOCO = (".stl", ".obj")
MAX_FACES = 200_000  # MuJoCo's STL reader refuses more


def _SHELL():  # noqa: N802
    import mujoco

    return mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL


def _read_by_mujoco(path: Path) -> bool:
    """An OBJ, or a binary STL of at most MAX_FACES faces (MuJoCo reads no ASCII STL)."""
    suffix = path.suffix.lower()
    if suffix == ".obj":
        return True
    if suffix != ".stl":
        return False
    try:
        with open(path, "rb") as fh:
            head = fh.read(84)
        size = path.stat().st_size
    except OSError:
        return False
    faces = int.from_bytes(head[80:84], "little") if len(head) == 84 else -1
    return 0 < faces <= MAX_FACES and size == 84 + 50 * faces


VISUAL_GROUP, COLLISION_GROUP = 2, 3


class Geoms:
    def __init__(self, spec: Any, src: RobotSource, out_dir: Path, folder: str) -> None:
        self.spec, self.src, self.out_dir, self.folder = spec, src, out_dir.resolve(), folder
        self.files: dict[Path, bytes] = {}  # converted meshes, to write beside the output
        self.assets: dict[str, bytes] = {}  # the same, for MuJoCo's compile before writing
        self.warnings: list[Diagnostic] = []
        self.missing: list[Shape] = []
        self.materials: dict[tuple[float, ...], str] = {}
        self.meshes: dict[tuple[str, tuple[float, ...]], str] = {}
        self.names: set[str] = set()
        self.read: list[Path] = []  # the mesh files the MJCF names or converts (inputs)

    def add(self, body: Any, link: Link) -> None:
        for k, shape in enumerate(link.visuals):
            self._geom(body, shape, shape.name or f"{link.name}_visual_{k}", visual=True)
        for k, shape in enumerate(link.collisions):
            self._geom(body, shape, shape.name or f"{link.name}_collision_{k}", visual=False)

    def finish(self) -> None:
        """One warning for the mesh files not found, which are left out: at the
        program's (mesh ...) calls for a program, else at the URDF's <mesh>."""
        if not self.missing:
            return
        names = list(dict.fromkeys(s.geometry.reference for s in self.missing))
        places = self._program_places() if self.src.compiled is not None else {}
        at = [places.get(n) for n in names] if places else [s.pos for s in self.missing]
        shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
        self.warnings.append(
            warning(
                f"{len(names)} mesh file(s) not found, left out of the MJCF (MuJoCo needs the "
                f"file): {shown}",
                at[0],
                *(Note(p, "and this one") for p in at[1:10] if p is not None),
            )
        )

    def _program_places(self) -> dict[str, Pos | None]:
        """The (mesh ...) call of each mesh reference a program draws, by its name."""
        compiled = self.src.compiled
        assert compiled is not None
        out: dict[str, Pos | None] = {}
        for link in compiled.robot.links:
            for prim in (*link.primitives, *link.collisions):
                for ref in prim.missing_meshes():
                    out.setdefault(ref.name, ref.pos)
        return out

    def _unique(self, name: str) -> str:
        out, k = name, 2
        while out in self.names:
            out, k = f"{name}_{k}", k + 1
        self.names.add(out)
        return out

    def _geom(self, body: Any, shape: Shape, name: str, visual: bool) -> None:
        import mujoco

        g = shape.geometry
        kinds = {
            "box": (mujoco.mjtGeom.mjGEOM_BOX, [x / 2 for x in g.size]),
            "cylinder": (
                mujoco.mjtGeom.mjGEOM_CYLINDER,
                [g.size[0], g.size[1] / 2] if len(g.size) == 2 else [],
            ),  # fmt: skip
            "sphere": (mujoco.mjtGeom.mjGEOM_SPHERE, list(g.size[:1])),
        }
        mesh = None
        if g.kind == "mesh":
            mesh = self._mesh(shape)
            if mesh is None:
                return
        kind, size = kinds.get(g.kind, (mujoco.mjtGeom.mjGEOM_MESH, []))
        geom = body.add_geom(
            name=self._unique(name),
            type=kind,
            pos=list(shape.xyz),
            quat=quat(rpy_matrix(*shape.rpy)),
        )
        if size:
            geom.size = size + [0.0] * (3 - len(size))
        if mesh is not None:
            geom.meshname = mesh
        geom.group = VISUAL_GROUP if visual else COLLISION_GROUP
        if visual:
            geom.contype = geom.conaffinity = 0
            if shape.rgba is not None:
                geom.material = self._material(tuple(shape.rgba))
        geom.density = 0.0  # the body's inertial is the URDF's, not the geoms'

    def _material(self, rgba: tuple[float, ...]) -> str:
        if rgba not in self.materials:
            name = f"rgba_{len(self.materials) + 1}"
            self.spec.add_material(name=name, rgba=list(rgba))
            self.materials[rgba] = name
        return self.materials[rgba]

    def _mesh(self, shape: Shape) -> str | None:
        """The mesh asset of a shape's mesh; None (and remembered, or warned) when it
        cannot be one: not found, or more faces than MuJoCo reads."""
        g = shape.geometry
        data = self._generated(g.reference)
        if g.reference and data is None:
            self.missing.append(shape)
            return None
        path = g.path
        key = (str(path) if data is None else g.reference, tuple(g.scale))
        if key in self.meshes:
            return self.meshes[key]
        stem = Path(g.reference).stem if data is not None else path.stem if path else "mesh"
        name = self._mesh_name(stem)
        mirrored = any(s < 0 for s in g.scale)
        if data is None and path is not None and _read_by_mujoco(path) and not mirrored:
            self.read.append(path)
            rel = Path(os.path.relpath(path.parent.resolve() / path.name, self.out_dir)).as_posix()
            scale = list(g.scale)
        else:
            if path is not None and data is None:
                self.read.append(path)
            stl, faces = _converted(path, data, g.scale if mirrored else (1.0, 1.0, 1.0))
            if not 0 < faces <= MAX_FACES:
                why = (
                    f"has {faces:,} faces, more than the {MAX_FACES:,} MuJoCo reads"
                    if faces
                    else "has no faces as robosim reads it (trimesh)"
                )
                message = f"mesh {stem!r} {why}: left out of the MJCF"
                self.warnings.append(warning(message, shape.pos))
                return None
            # a name of its own: MuJoCo finds in-memory files by their name alone
            rel = f"{self.folder}/{name}.mjcf.stl"
            self.files[self.out_dir / rel] = stl
            self.assets[rel] = stl
            scale = [1.0, 1.0, 1.0] if mirrored else list(g.scale)
        mesh = self.spec.add_mesh(name=name, file=rel, scale=scale)
        mesh.inertia = _SHELL()  # a flat or open mesh is one too (no mass from it anyway)
        self.meshes[key] = name
        return name

    def _mesh_name(self, stem: str) -> str:
        """A mesh asset's name, from its file's name: unique, and a file name too."""
        from ..model.urdf import file_stem

        base = file_stem(stem)
        name, k = base, 2
        while name in self.meshes.values():
            name, k = f"{base}_{k}", k + 1
        return name

    def _generated(self, reference: str) -> bytes | None:
        """A cone a program drew: an STL the compile made in memory, not yet on disk."""
        compiled = self.src.compiled
        if not reference or compiled is None:
            return None
        wanted = (self.src.base_dir / reference).resolve()
        return next((d for p, d in compiled.urdf.files.items() if p.resolve() == wanted), None)


def quat(rot: np.ndarray) -> list[float]:
    """A rotation matrix as MuJoCo's quaternion (w x y z)."""
    import mujoco

    out = np.zeros(4)
    mujoco.mju_mat2Quat(out, np.asarray(rot, float).reshape(9))
    return [float(x) for x in out]


def _converted(
    path: Path | None, data: bytes | None, scale: tuple[float, ...]
) -> tuple[bytes, int]:
    """A mesh file (or STL bytes) as binary STL, scaled by `scale` (a mirror keeps its
    faces outward), and its number of faces."""
    import io

    import trimesh

    loaded = (
        trimesh.load(io.BytesIO(data), file_type="stl", force="mesh")
        if data is not None
        else trimesh.load(str(path), force="mesh")
    )
    mesh: Any = loaded if isinstance(loaded, trimesh.Trimesh) else trimesh.util.concatenate(loaded)
    if tuple(scale) != (1.0, 1.0, 1.0):
        mesh.apply_transform(np.diag([*scale, 1.0]))
        if np.prod(scale) < 0:
            mesh.invert()
    return bytes(mesh.export(file_type="stl")), len(mesh.faces)
