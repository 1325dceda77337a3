"""A robot source as MJCF, built with MuJoCo's model-editing API (`mujoco.MjSpec`).

Every URDF link is a body of its name, placed by its joint's origin in its parent's
body: a fixed joint is a body without a joint (welded, as MuJoCo welds it), so no
link is merged away, and the root stays a body of its own, fixed to the world (or
free, `floating`). Revolute and continuous joints are hinges, prismatic ones slides,
with the URDF's axis, range (a continuous joint has none), damping and friction
(frictionloss); planar and floating joints are in mjcf_joints. Each body has the
URDF's inertial as it is (mass, centre, the full tensor, turned into the body
frame); MuJoCo computes none from geometry. A mimic is a joint equality (polycoef:
offset, multiplier). What MJCF cannot say is an error at its element.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import CompileError, Diagnostic, Pos, error, warning
from ..importing.balls import merge_balls
from ..importing.mimics import dangling_mimics
from ..importing.reading import Joint, Link, UrdfRobot, read_urdf
from ..kinematics.transforms import rpy_matrix
from ..sources.source import RobotSource
from . import ACTUATOR_KINDS
from .actuators import add_actuators
from .mjcf_closures import add_closures, assemble
from .mjcf_geoms import Geoms, quat
from .mjcf_joints import MULTI_DOF, add_multi_dof, check_free_joints
from .mjcf_rest import exclude_home_contacts, on_floor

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
    read: list[Path] = field(default_factory=list)  # the mesh files it names (inputs)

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
    check_free_joints(src, robot)  # MuJoCo frees only the world's children
    robot = merge_balls(src, robot)  # a <robosim:ball>'s three joints: one ball joint
    warnings = dangling_mimics(robot.joints)  # a mimic of no moving joint, or of a mimic
    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = True
    spec.compiler.balanceinertia = True  # rounding-level A + B < C (a larger one is warned)
    spec.option.timestep = options.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.modelfiledir = str(out_dir.resolve())
    folder = options.mesh_folder or f"{_stem(robot.name)}_meshes"
    geoms = Geoms(spec, src, out_dir, folder)
    file = src.listing or str(src.urdf_file or src.path or src.name)
    bodies = _bodies(spec, robot, geoms, options.floating, warnings)
    _mimics(spec, robot, options.timestep)
    loops = add_closures(spec, robot, robot.loops, options.timestep)
    geoms.finish()
    spec.assets = dict(geoms.assets)
    with _refused(file):
        gains = add_actuators(spec, robot, options.actuators, options.timestep, loops.passive)
    if options.scene:
        _scene(spec)
    with _refused(file):
        model = spec.compile()
    home_pairs = exclude_home_contacts(spec, model)
    if home_pairs:
        model = spec.compile()
    lift = 0.0
    if options.scene and options.floating and robot.root != WORLD:
        lift = on_floor(spec, model, robot.root)
        model = spec.compile()
    if assemble(spec, model, loops):  # the drawn pose leaves a loop open: keyframe home
        model = spec.compile()
    spec.comment = _comment(robot, options, gains, lift, home_pairs, loops.comment())
    warnings += geoms.warnings
    return Mjcf(spec, model, geoms.files, warnings, bodies, model.njnt, len(gains), geoms.read)


@contextmanager
def _refused(file: str) -> Iterator[None]:
    """MuJoCo's compiler refusing the model, said as an error (what robosim did not
    foresee: the checks above make what they can say located errors or warnings)."""
    try:
        yield
    except ValueError as exc:
        reason = " ".join(str(exc).split())
        raise CompileError(
            [error(f"MuJoCo cannot load the MJCF: {reason}", _file_pos(file))]
        ) from exc


def _file_pos(file: str) -> Pos:
    return Pos.of_file(file)


def _stem(name: str) -> str:
    from ..model.urdf import file_stem

    return file_stem(name)


def _bodies(
    spec: mujoco.MjSpec, robot: UrdfRobot, geoms: Geoms, floating: bool, warnings: list
) -> int:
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
        _inertial(root, robot.links[robot.root], floating, _weld_mass(robot, robot.root), warnings)
    geoms.add(root, robot.links[robot.root])
    made = {robot.root: root}
    stack = list(reversed(robot.children.get(robot.root, [])))
    while stack:
        child = stack.pop()
        j = robot.joints[child]
        body = made[j.parent].add_body(name=child, pos=list(j.xyz), quat=quat(rpy_matrix(*j.rpy)))
        if j.type in MULTI_DOF:  # planar: two slides and a hinge; floating: free
            add_multi_dof(body, j)
        else:
            _joint(body, j, warnings)
        _inertial(body, robot.links[child], j.type != "fixed", _weld_mass(robot, child), warnings)
        geoms.add(body, robot.links[child])
        made[child] = body
        if j.parent != WORLD:  # a link touches its parent at its joint: never a contact
            spec.add_exclude(bodyname1=j.parent, bodyname2=child)
        stack.extend(reversed(robot.children.get(child, [])))
    return len(made)


def _joint(body: Any, j: Joint, warnings: list) -> None:
    import mujoco

    if j.type == "fixed":
        return
    kind = mujoco.mjtJoint.mjJNT_SLIDE if j.type == "prismatic" else mujoco.mjtJoint.mjJNT_HINGE
    joint = body.add_joint(name=j.name, type=kind, axis=list(j.axis))
    lim = j.limit or {}
    joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    if j.type in ("revolute", "prismatic"):
        lo, hi = lim.get("lower", 0.0), lim.get("upper", 0.0)
        if lo > hi:
            raise CompileError(
                [error(f"joint {j.name!r}: MJCF needs lower <= upper, got {lo:g} > {hi:g}", j.pos)]
            )
        if lo == hi:
            unit = "m" if j.type == "prismatic" else "rad"
            message = (
                f"joint {j.name!r} has no range (lower = upper = {lo:g} {unit}), which MJCF "
                "cannot say: it is left without limits"
            )
            warnings.append(warning(message, j.pos))
        else:
            joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            joint.range = [lo, hi]
    if j.damping:
        joint.damping = np.array([j.damping, 0.0, 0.0])
    if j.friction:
        joint.frictionloss = j.friction


def _weld_mass(robot: UrdfRobot, link: str) -> float:
    """The mass of a link and of the links welded below it (by fixed joints): what
    MuJoCo weighs a moving body by."""
    total, stack = 0.0, [link]
    while stack:
        name = stack.pop()
        inertial = robot.links[name].inertial
        total += inertial.mass if inertial is not None and inertial.mass > 0 else 0.0
        stack += [c for c in robot.children.get(name, []) if robot.joints[c].type == "fixed"]
    return total


TINY_MASS, TINY_INERTIA = 1e-6, 1e-12  # kg, kg m^2: for a moving link of no mass


def _inertial(body: Any, link: Link, jointed: bool, weld_mass: float, warnings: list) -> None:
    """The link's inertial as URDF gives it: the tensor, given about the centre of mass
    in the link frame, is MuJoCo's fullinertia in the body frame. MuJoCo refuses a
    moving body (`jointed`) of no mass (unless a link welded below it has one:
    `weld_mass`) or of no inertia, and a tensor no body has: they get the smallest
    valid ones, with a warning."""
    i = link.inertial
    at = link.inertial_pos or link.pos
    body.explicitinertial = True
    if i is None or i.mass <= 0:
        if jointed and weld_mass <= 0:
            message = (
                f"link {link.name!r} moves but has no mass, which MuJoCo refuses: given "
                f"{TINY_MASS:g} kg and {TINY_INERTIA:g} kg m^2 in the MJCF"
            )
            warnings.append(warning(message, at))
            body.mass, body.ipos, body.inertia = TINY_MASS, [0.0, 0.0, 0.0], [TINY_INERTIA] * 3
        elif i is not None:
            body.mass, body.ipos, body.inertia = 0.0, list(i.com), [0.0, 0.0, 0.0]
        return
    if jointed and not any(i.inertia):
        message = (
            f"link {link.name!r} moves and is a point mass (an inertia of 0), which MuJoCo "
            f"refuses: given {TINY_INERTIA:g} kg m^2 about each axis in the MJCF"
        )
        warnings.append(warning(message, at))
        i = replace(i, inertia=(TINY_INERTIA, 0.0, 0.0, TINY_INERTIA, 0.0, TINY_INERTIA))
    ixx, ixy, ixz, iyy, iyz, izz = i.inertia
    body.mass = i.mass
    body.ipos = list(i.com)
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    fixed = physical_inertia(tensor)
    if fixed is not None:
        moments = ", ".join(f"{x:.6g}" for x in np.linalg.eigvalsh(fixed))
        message = (
            f"link {link.name!r}: its inertia is no body's (not positive definite, or "
            f"against the triangle inequality), which MuJoCo refuses: written as the nearest "
            f"one that is, principal moments {moments} kg m^2"
        )
        warnings.append(warning(message, at))
        tensor = fixed
    if not (tensor[0, 1] or tensor[0, 2] or tensor[1, 2]):  # diagonal: as it is
        body.inertia = [tensor[0, 0], tensor[1, 1], tensor[2, 2]]
    else:
        body.fullinertia = [
            tensor[0, 0],
            tensor[1, 1],
            tensor[2, 2],
            tensor[0, 1],
            tensor[0, 2],
            tensor[1, 2],
        ]


def physical_inertia(tensor: np.ndarray) -> np.ndarray | None:
    """None for a tensor a body can have (principal moments positive, or all zero, and
    each at most the sum of the other two); else the nearest such tensor: the same
    axes, each moment at least 1e-9 of the largest (and 1e-12 kg m^2) and at most the
    sum of the others."""
    moments, axes = np.linalg.eigh(tensor)
    if not moments.any():
        return None
    scale = max(abs(moments).max(), 1e-300)
    floor = max(1e-9 * scale, 1e-12)  # MuJoCo diagonalises it again, and wants > 1e-15
    ok = moments.min() > floor and moments[2] <= moments[0] + moments[1] + floor
    if ok:
        return None
    m = np.maximum(moments, floor)
    m[2] = min(m[2], m[0] + m[1])  # eigh sorts them: only the largest can be too large
    return axes @ np.diag(m) @ axes.T


def _mimics(spec: mujoco.MjSpec, robot: UrdfRobot, timestep: float) -> None:
    """A mimic as a joint equality: follower = offset + multiplier * driver."""
    import mujoco

    for j in robot.joints.values():
        if j.mimic is None or j.type == "fixed":  # a fixed joint follows nothing: it is welded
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


def _comment(
    robot: UrdfRobot, options: MjcfOptions, gains: list[str], lift: float, home: list, loops: list
) -> str:
    fixed = [j.child for j in robot.joints.values() if j.type == "fixed"]
    lines = [
        f" MJCF of {robot.name!r}, made by robosim with MuJoCo's MjSpec. Each URDF link is a",
        " body of its name and each joint a joint of its name.",
    ]
    if fixed:
        lines.append(
            f" Welded to their parents (URDF fixed joints, no MuJoCo joint): {', '.join(fixed)}."
        )
    if home:
        lines.append(
            " Not colliding (their collision geometries touch at home, every joint at 0 within"
            f" its range): {', '.join(f'{a}-{b}' for a, b in home)}."
        )
    if lift:
        lines.append(
            f" The free base starts {lift:.6g} m up: its lowest collision geometry, every joint"
            " at 0, rests on the floor (z = 0)."
        )
    lines += loops
    if gains:
        lines.append(f" Actuators ({options.actuators}), gains as robosim chose them:")
        lines += [f"   {g}" for g in gains]
    return "\n".join(lines) + "\n"
