"""A robot source as MJCF, built with MuJoCo's model-editing API (`mujoco.MjSpec`).

Every URDF link is a body of its name, placed by its joint's origin in its parent's
body: a fixed joint is a body without a joint (welded, as MuJoCo welds it), so no
link is merged away, and the root stays a body of its own, fixed to the world (or
free, `floating`). Revolute and continuous joints are hinges, prismatic ones slides,
with the URDF's axis, range (a continuous joint has none), damping and friction
(frictionloss). Each body has the URDF's inertial as it is (mass, centre, the full
tensor, turned into the body frame); MuJoCo computes none from geometry. A mimic is
a joint equality (polycoef: offset, multiplier). What MJCF cannot say is an error
at its element.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import CompileError, Diagnostic, Pos, error
from ..importing.reading import Joint, Link, UrdfRobot, read_urdf
from ..kinematics.transforms import rpy_matrix
from ..sources.source import RobotSource
from . import ACTUATOR_KINDS
from .actuators import add_actuators
from .mjcf_geoms import Geoms, quat

if TYPE_CHECKING:
    import mujoco

DEFAULT_TIMESTEP = 0.002  # s, MuJoCo's own default
WORLD = "world"  # MuJoCo's world body's name


@dataclass(frozen=True)
class MjcfOptions:
    actuators: str = "position"  # one of ACTUATOR_KINDS
    floating: bool = False
    scene: bool = False
    timestep: float = DEFAULT_TIMESTEP
    mesh_folder: str = ""  # beside the output, for converted meshes ("" : NAME_meshes)


@dataclass
class Mjcf:
    spec: Any  # mujoco.MjSpec
    model: Any  # mujoco.MjModel: the spec compiled, which checks it
    files: dict[Path, bytes] = field(default_factory=dict)  # converted meshes to write
    warnings: list[Diagnostic] = field(default_factory=list)
    bodies: int = 0
    joints: int = 0
    actuators: int = 0

    def xml(self) -> str:
        """The MJCF, every number as the spec holds it (see mjcf_xml)."""
        from .mjcf_xml import exact_xml

        return exact_xml(self.spec)


def build_mjcf(src: RobotSource, out_dir: Path, options: MjcfOptions) -> Mjcf:
    """The MJCF of `src`, compiled by MuJoCo (so it loads); meshes MuJoCo cannot read
    are converted into `files`, named relative to `out_dir`."""
    import mujoco

    if options.actuators not in ACTUATOR_KINDS:
        raise ValueError(options.actuators)
    robot = read_urdf(src)
    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = True
    spec.option.timestep = options.timestep
    spec.modelfiledir = str(out_dir.resolve())
    folder = options.mesh_folder or f"{_stem(robot.name)}_meshes"
    geoms = Geoms(spec, src, out_dir, folder)
    file = src.listing or str(src.urdf_file or src.path or src.name)
    bodies = _bodies(spec, robot, geoms, options.floating)
    _mimics(spec, robot, options.timestep)
    geoms.finish()
    spec.assets = dict(geoms.assets)
    gains = add_actuators(spec, robot, options.actuators, options.timestep)
    if options.scene:
        _scene(spec)
    spec.comment = _comment(robot, options, gains)
    try:
        model = spec.compile()
    except ValueError as exc:  # MuJoCo's compiler refuses the model: say why, here
        raise CompileError([error(f"MuJoCo cannot load the MJCF: {exc}", _file_pos(file))]) from exc
    return Mjcf(spec, model, geoms.files, geoms.warnings, bodies, model.njnt, len(gains))


def _file_pos(file: str) -> Pos:
    return Pos.of_file(file)


def _stem(name: str) -> str:
    from ..model.urdf import file_stem

    return file_stem(name)


def _bodies(spec: mujoco.MjSpec, robot: UrdfRobot, geoms: Geoms, floating: bool) -> int:
    """Every link a body, depth first from the root, in the file's joint order."""
    if robot.root == WORLD:  # the URDF's own world link is MuJoCo's world body
        root = spec.worldbody
        if floating:
            message = f"--floating frees the base, but the URDF's root link is {WORLD!r}"
            raise CompileError([error(message, robot.links[WORLD].pos)])
    else:
        root = spec.worldbody.add_body(name=robot.root)
        if floating:
            root.add_freejoint(name=f"{robot.root}_free")
        _inertial(root, robot.links[robot.root], movable=floating)
    geoms.add(root, robot.links[robot.root])
    made = {robot.root: root}
    stack = list(reversed(robot.children.get(robot.root, [])))
    while stack:
        child = stack.pop()
        j = robot.joints[child]
        body = made[j.parent].add_body(name=child, pos=list(j.xyz), quat=quat(rpy_matrix(*j.rpy)))
        _joint(body, j)
        _inertial(body, robot.links[child], movable=j.type != "fixed")
        geoms.add(body, robot.links[child])
        made[child] = body
        if j.parent != WORLD:  # a link touches its parent at its joint: never a contact
            spec.add_exclude(bodyname1=j.parent, bodyname2=child)
        stack.extend(reversed(robot.children.get(child, [])))
    return len(made)


def _joint(body: Any, j: Joint) -> None:
    import mujoco

    if j.type == "fixed":
        return
    kind = mujoco.mjtJoint.mjJNT_SLIDE if j.type == "prismatic" else mujoco.mjtJoint.mjJNT_HINGE
    joint = body.add_joint(name=j.name, type=kind, axis=list(j.axis))
    lim = j.limit or {}
    if j.type in ("revolute", "prismatic"):
        lo, hi = lim.get("lower", 0.0), lim.get("upper", 0.0)
        if lo > hi:
            raise CompileError(
                [error(f"joint {j.name!r}: MJCF needs lower <= upper, got {lo:g} > {hi:g}", j.pos)]
            )
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.range = [lo, hi]
    else:
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    if j.damping:
        joint.damping = np.array([j.damping, 0.0, 0.0])
    if j.friction:
        joint.frictionloss = j.friction


def _inertial(body: Any, link: Link, movable: bool) -> None:
    """The link's inertial as URDF gives it: the tensor, given about the centre of mass
    in the link frame, is MuJoCo's fullinertia in the body frame. A link without one
    has no mass (MuJoCo accepts that only where nothing moves it on its own)."""
    i = link.inertial
    if i is None:
        if movable:
            raise CompileError(
                [
                    error(
                        f"link {link.name!r} moves but has no <inertial>: MuJoCo needs a mass "
                        "and an inertia for every moving body",
                        link.pos,
                    )
                ]
            )
        return
    ixx, ixy, ixz, iyy, iyz, izz = i.inertia
    body.explicitinertial = True
    body.mass = i.mass
    body.ipos = list(i.com)
    if ixy == ixz == iyz == 0:  # diagonal: as it is (a point mass's zeros included)
        body.inertia = [ixx, iyy, izz]
    else:
        body.fullinertia = [ixx, iyy, izz, ixy, ixz, iyz]


def _mimics(spec: mujoco.MjSpec, robot: UrdfRobot, timestep: float) -> None:
    """A mimic as a joint equality: follower = offset + multiplier * driver."""
    import mujoco

    for j in robot.joints.values():
        if j.mimic is None:
            continue
        driver, multiplier, offset = j.mimic
        data = np.zeros(12)
        data[0], data[1] = offset, multiplier
        eq = spec.add_equality(
            name=f"{j.name}_mimic",
            type=mujoco.mjtEq.mjEQ_JOINT,
            name1=j.name,
            name2=driver,
            objtype=mujoco.mjtObj.mjOBJ_JOINT,
            data=data,
        )
        # stiff: the constraint's time constant is MuJoCo's smallest stable one, two
        # timesteps, and its impedance near 1 (the follower keeps to 1e-4 of its driver)
        eq.solref = [2 * timestep, 1.0]
        eq.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]


def _scene(spec: mujoco.MjSpec) -> None:
    """A floor, a light and a camera, for `python -m mujoco.viewer --mjcf FILE`."""
    import mujoco

    spec.add_material(name="robosim_floor", rgba=[0.8, 0.8, 0.8, 1.0])
    floor = spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05]
    )
    floor.material = "robosim_floor"
    spec.worldbody.add_light(name="light", pos=[0.0, 0.0, 3.0], dir=[0.0, 0.0, -1.0])
    spec.worldbody.add_camera(
        name="front", pos=[2.0, -2.0, 1.5], xyaxes=[0.7, 0.7, 0, -0.3, 0.3, 0.9]
    )


def _comment(robot: UrdfRobot, options: MjcfOptions, gains: list[str]) -> str:
    fixed = [j.child for j in robot.joints.values() if j.type == "fixed"]
    lines = [
        f" MJCF of {robot.name!r}, made by robosim with MuJoCo's MjSpec. Each URDF link is a",
        " body of its name and each joint a joint of its name.",
    ]
    if fixed:
        lines.append(
            f" Welded to their parents (URDF fixed joints, no MuJoCo joint): {', '.join(fixed)}."
        )
    if gains:
        lines.append(f" Actuators ({options.actuators}), gains as robosim chose them:")
        lines += [f"   {g}" for g in gains]
    return "\n".join(lines) + "\n"
