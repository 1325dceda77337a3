"""Collision checks for `robosim path`: the robot's collision geometry in
Pinocchio's GeometryModel, tested by coal (which the pin wheel ships).

Geometry: every `<collision>` of the URDF (a program's compiled URDF too): a
box, cylinder or sphere becomes coal's primitive, a mesh a BVH of its
triangles loaded by coal's own loader (what `pin.buildGeomFromUrdf` does). The
objects are built here rather than by `buildGeomFromUrdf` so that mesh files
are found where every other command finds them (the `find_mesh` the caller
hands in: --package-dir, ROS_PACKAGE_PATH, package.xml names, the URDF's
folders), a mesh not found is left out with one warning instead of failing the
whole load, and a program's generated cone meshes, which exist only in memory,
are used too. Each object hangs on its link's frame, as Pinocchio places them.

Which pairs are tested (self-collision), as MoveIt's setup assistant disables
pairs in an SRDF:

- never two objects on the same moving body (links joined by fixed joints move
  as one: their relative pose never changes), nor on bodies one joint apart
  (parent and child links, which touch at their joint by design);
- never a pair that already touches at home (`Kinematics.home`: Pinocchio's
  neutral configuration, brought within the joint limits where it lies outside them):
  URDF collision meshes often overlap at rest where two links nest (panda's
  fingers, its link5 and link7), and such a pair would be reported at every
  sample. The pairs left out this way are listed (`home_pairs`) and the command
  says which.

Obstacles (`--world scene.lsp|scene.urdf`): the world's collision geometry at
its home pose, placed in the robot's world frame (the world's root at the
origin), fixed; every robot object is tested against every obstacle. A world
with no collision geometry left (meshes not found, numbers unreadable) is an
InputError: nothing of it could be checked.

Touching: two objects closer than the scene's gap (GAP_OF_SIZE of the robot's
size: 85 um on the UR5), a closed mesh holding the other object counted too
(solids.py); over a path, between the samples too, by conservative advancement
(sweep.py).
"""

from __future__ import annotations

import math
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..kinematics.layer import Kinematics
from ..kinematics.transforms import rpy_matrix
from ..sources.source import RobotSource
from ..sources.urdf_xml import urdf_root
from .sweep import GAP_OF_SIZE, Bodies, Sweep, Touch

MeshFinder = Callable[[str], "Path | None"]  # a URDF mesh filename -> the file, or None


@dataclass(frozen=True)
class Contact:
    """Two objects in collision: robot links, or a robot link and an obstacle."""

    kind: str  # "self" or "world"
    first: str  # a robot link
    second: str  # a robot link (self) or an obstacle's link (world)


@dataclass(frozen=True)
class _Object:
    link: str  # the link the geometry belongs to
    frame: int  # its frame in the model it was built for
    placement: pin.SE3  # in that frame
    geometry: object  # a coal CollisionGeometry
    mesh: str  # the file, or "" for a primitive


class CollisionScene:
    """The robot's collision objects, the obstacles', and the pairs tested.

    `contacts(q)` gives at most one Contact per kind (the first pair in collision
    of each: self, world); `sweep(qs)` the first contact of each kind over the
    motion through the samples qs, between the samples too (sweep.py). `gap`:
    objects closer than this (length units) touch."""

    def __init__(
        self,
        kin: Kinematics,
        objects: list[_Object],
        obstacles: list[tuple[str, pin.SE3, object]],
        gap: float = GAP_OF_SIZE,
    ) -> None:
        model = kin.model
        self.kin = kin
        placed: list[pin.GeometryObject] = []
        self.links: list[str] = []
        for k, o in enumerate(objects):
            frame = model.frames[o.frame]
            placement = frame.placement * o.placement
            joint = frame.parentJoint
            placed.append(
                pin.GeometryObject(f"{o.link}_{k}", joint, o.frame, placement, o.geometry)
            )
            self.links.append(o.link)
        self.robot_count = len(objects)
        self.obstacle_links: list[str] = []
        for k, (link, placement, geometry) in enumerate(obstacles):
            placed.append(pin.GeometryObject(f"world:{link}_{k}", 0, 0, placement, geometry))
            self.obstacle_links.append(link)
        bodies = Bodies(model, ["universe", *(j.kind for j in kin.joints)], placed)
        self.self_pairs = self._self_pairs(model, placed)
        self.home_pairs: list[tuple[str, str]] = []
        if self.self_pairs:
            probe = Sweep(bodies, self.self_pairs, gap)
            touching = probe.touching(kin.home())
            kept = []
            for (a, b), touches in zip(self.self_pairs, touching):
                pair = (self.links[a], self.links[b])
                if not touches:
                    kept.append((a, b))
                elif pair not in self.home_pairs:
                    self.home_pairs.append(pair)
            self.self_pairs = kept
        self.world_pairs = [
            (a, self.robot_count + b)
            for a in range(self.robot_count)
            for b in range(len(self.obstacle_links))
        ]
        self._pairs = [*self.self_pairs, *self.world_pairs]
        self._kind_of = ["self"] * len(self.self_pairs) + ["world"] * len(self.world_pairs)
        self.checker = Sweep(bodies, self._pairs, gap)
        self.geometry = self.checker.exact

    def _self_pairs(
        self, model: pin.Model, objects: list[pin.GeometryObject]
    ) -> list[tuple[int, int]]:
        pairs = []
        for a in range(self.robot_count):
            ja = objects[a].parentJoint
            for b in range(a + 1, self.robot_count):
                jb = objects[b].parentJoint
                if ja == jb or model.parents[ja] == jb or model.parents[jb] == ja:
                    continue
                pairs.append((a, b))
        return pairs

    @property
    def pair_count(self) -> int:
        return len(self._pairs)

    def _contact(self, p: int) -> Contact:
        a, b = self._pairs[p]
        if self._kind_of[p] == "self":
            return Contact("self", self.links[a], self.links[b])
        return Contact("world", self.links[a], self.obstacle_links[b - self.robot_count])

    def contacts(self, q: np.ndarray) -> list[Contact]:
        """The first self-collision and the first collision with an obstacle at q."""
        out: dict[str, Contact] = {}
        for p, touches in enumerate(self.checker.touching(q) if self._pairs else []):
            if touches and self._kind_of[p] not in out:
                out[self._kind_of[p]] = self._contact(p)
        return list(out.values())

    def sweep(
        self, qs: np.ndarray, progress: Callable[[int], None] | None = None
    ) -> list[tuple[Contact, Touch]]:
        """The first contact of each kind (self, world) over the motion through the
        samples qs (q linear between them), with where it is and how many steps
        touch."""
        if not self._pairs:
            return []
        found = self.checker.sweep(np.asarray(qs, float), self._kind_of, progress)
        return [(self._contact(t.pair), t) for t in found.values()]


# -- building the objects --------------------------------------------------------------


def collision_scene(
    kin: Kinematics,
    src: RobotSource,
    find_mesh: MeshFinder,
    notify: Callable[[str], None],
    world: tuple[Kinematics, RobotSource, MeshFinder] | None = None,
    size: float = 1.0,
) -> CollisionScene:
    """The robot's collision objects (and the world's, when given) with the pairs
    to test; objects closer than GAP_OF_SIZE * `size` (the robot's, length units)
    touch. Meshes not found are left out, with one warning through `notify`."""
    missing: list[str] = []
    malformed: list[str] = []
    objects = collision_objects(kin, src, find_mesh, missing, malformed)
    obstacles: list[tuple[str, pin.SE3, object]] = []
    if world is not None:
        wkin, wsrc, wfind = world
        q = wkin.configuration({}, limits=False)
        data = wkin.model.createData()
        pin.framesForwardKinematics(wkin.model, data, q)
        for o in collision_objects(wkin, wsrc, wfind, missing, malformed):
            obstacles.append((o.link, data.oMf[o.frame] * o.placement, o.geometry))
    if malformed:
        notify(
            f"{len(malformed)} collision object(s) with unreadable numbers left out of the "
            f"collision checks: link {', link '.join(malformed)}"
        )
    if missing:
        shown = ", ".join(dict.fromkeys(missing[:3]))
        more = f", ... ({len(missing) - 3} more)" if len(missing) > 3 else ""
        notify(
            f"{len(missing)} collision mesh(es) not found ({shown}{more}); left out of the "
            "collision checks (--package-dir DIR says where packages are)"
        )
    if world is not None and not obstacles:
        left = " left (see the warnings above)" if missing or malformed else ""
        raise InputError(
            f"--world {world[1].name} has no collision geometry{left}: nothing of the "
            "world can be checked"
        )
    return CollisionScene(kin, objects, obstacles, GAP_OF_SIZE * size)


def collision_objects(
    kin: Kinematics,
    src: RobotSource,
    find_mesh: MeshFinder,
    missing: list[str],
    malformed: list[str] | None = None,
) -> list[_Object]:
    """Every `<collision>` of the source's links with a geometry coal can test; one
    whose numbers cannot be read is left out, its link named in `malformed`."""
    import coal

    loader = coal.CachedMeshLoader()
    # A program's generated meshes (cones) by the file they would be: the URDF names
    # them relative to the program's folder.
    generated = (
        {Path(k).resolve(): v for k, v in src.compiled.urdf.files.items()}
        if src.compiled is not None
        else {}
    )
    out: list[_Object] = []
    with tempfile.TemporaryDirectory(prefix="robosim-collision-") as tmp:
        for link in urdf_root(src.urdf_text).iter("link"):
            name = link.get("name", "")
            if not kin.model.existFrame(name, pin.FrameType.BODY):
                continue
            frame = kin.model.getFrameId(name, pin.FrameType.BODY)
            for col in link.findall("collision"):
                shape = col.find("geometry")
                element = shape[0] if shape is not None and len(shape) else None
                if element is None:
                    continue
                try:
                    origin = _origin(col.find("origin"))
                    geometry, mesh = _geometry(
                        element, src, find_mesh, generated, Path(tmp), loader
                    )
                except _Malformed as exc:
                    if malformed is not None:
                        malformed.append(f"{name} (<{element.tag}> {exc})")
                    continue
                if geometry is None:
                    if mesh:
                        missing.append(f"link {name}: {mesh}")
                    continue
                out.append(_Object(name, frame, origin, geometry, mesh))
    return out


class _Malformed(Exception):
    """A collision primitive whose numbers cannot be read (urdfdom has warned at it)."""


def _numbers(element: ET.Element, attr: str, default: str, count: int | None = None) -> list[float]:
    """An attribute's numbers (`count` of them when given), the default when it is
    absent; _Malformed when it is present but not that many finite numbers."""
    text = element.get(attr)
    try:
        values = [float(v) for v in (default if text is None else text).split()]
    except ValueError as exc:
        raise _Malformed(attr) from exc
    if not values or not all(math.isfinite(v) for v in values):
        raise _Malformed(attr)
    if count is not None and len(values) != count:
        raise _Malformed(attr)
    return values


def _origin(el: ET.Element | None) -> pin.SE3:
    if el is None:
        return pin.SE3.Identity()
    xyz = _numbers(el, "xyz", "0 0 0", 3)
    rpy = _numbers(el, "rpy", "0 0 0", 3)
    return pin.SE3(rpy_matrix(*rpy), np.array(xyz))


def _geometry(
    element: ET.Element,
    src: RobotSource,
    find_mesh: MeshFinder,
    generated: dict[Path, bytes],
    tmp: Path,
    loader,
) -> tuple[object | None, str]:
    """The coal geometry of a URDF <box>, <cylinder>, <sphere> or <mesh>, and the
    mesh's filename ("" for a primitive); None when it cannot be had."""
    import coal

    tag = element.tag
    if tag == "box":
        size = _numbers(element, "size", "0 0 0", 3)
        return (coal.Box(*size) if min(size) > 0 else None), ""
    if tag == "cylinder":
        (r,), (h,) = _numbers(element, "radius", "0", 1), _numbers(element, "length", "0", 1)
        return (coal.Cylinder(r, h) if r > 0 and h > 0 else None), ""
    if tag == "sphere":
        (r,) = _numbers(element, "radius", "0", 1)
        return (coal.Sphere(r) if r > 0 else None), ""
    if tag != "mesh":
        return None, ""
    filename = element.get("filename", "")
    scale = _numbers(element, "scale", "1 1 1")
    scale = scale * 3 if len(scale) == 1 else scale
    if len(scale) != 3:
        raise _Malformed("scale")
    path = find_mesh(filename)
    made = generated.get((src.base_dir / filename).resolve()) if generated else None
    if path is None and made is not None:  # a program's cone, only in memory
        path = tmp / f"generated_{len(list(tmp.iterdir()))}.stl"
        path.write_bytes(made)
    if path is None:
        return None, filename
    try:
        return loader.load(str(path), np.array(scale, float)), str(path)
    except ValueError as exc:  # coal's loader (assimp) cannot read the file
        raise InputError(f"{path}: cannot read this collision mesh (assimp refuses it)") from exc
