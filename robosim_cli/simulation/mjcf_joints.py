"""MJCF joints for URDF joints of several degrees of freedom.

MuJoCo has no planar joint: a planar joint is two slides, along its frame's x and y,
then a hinge about its z, on the child's body, named NAME_x, NAME_y and NAME_theta
(MuJoCo applies a body's joints in order, so the body is at x, y in the parent's
plane and turned theta about z: Pinocchio's JointModelPlanar). A floating joint is a
MuJoCo free joint of its name, which MuJoCo allows only on a body whose parent is
the world (a URDF whose root link is `world`): elsewhere it is an error at the
joint. The free joint's qpos is the body's world pose (x y z, then w x y z), its
qpos0 the joint's origin. A ball joint that a `<robosim:ball>` element names (the
URDF has three continuous joints and two massless links for it: model/balls.py)
is one MuJoCo ball joint of the ball's name, the two links no bodies; its qpos is
the child's orientation in the parent (w x y z), Rz(yaw) Ry(pitch) Rx(roll) of the
three joints' values.
"""

from __future__ import annotations

from typing import Any

from ..errors import CompileError, error
from ..importing.reading import Joint, UrdfRobot
from ..sources.source import RobotSource

WORLD = "world"  # the URDF root link that is MuJoCo's world body
MULTI_DOF = ("planar", "floating", "ball")
PLANAR_PARTS = (("x", (1.0, 0.0, 0.0)), ("y", (0.0, 1.0, 0.0)), ("theta", (0.0, 0.0, 1.0)))


def planar_names(name: str) -> tuple[str, str, str]:
    """The MuJoCo joints of planar joint `name`: the x and y slides, the hinge."""
    return tuple(f"{name}_{part}" for part, _ in PLANAR_PARTS)  # type: ignore[return-value]


def check_free_joints(src: RobotSource, robot: UrdfRobot) -> None:
    """An error at each floating joint whose parent is not the world (the URDF's root
    link `world`), which MuJoCo cannot free: at the program's `joint` slot for a
    program, else at the URDF's <joint>."""
    program = {}
    if src.compiled is not None:
        program = {j.name: j.pos for j in src.compiled.robot.joints if j.pos is not None}
    errors = [
        error(
            f"joint {j.name!r} is floating, and MuJoCo frees only a body whose parent is "
            f"the world: its parent link {j.parent!r} is not the URDF's root link {WORLD!r}",
            program.get(j.name, j.pos),
        )
        for j in robot.joints.values()
        if j.type == "floating" and not j.parent == WORLD == robot.root
    ]
    if errors:
        raise CompileError(errors)


def add_multi_dof(body: Any, j: Joint) -> None:
    """The MuJoCo joints of planar or floating URDF joint `j` on its child's `body`
    (a floating one's parent is the world: `check_free_joints`)."""
    import mujoco

    if j.type == "floating":
        body.add_freejoint(name=j.name)
        return
    if j.type == "ball":
        joint = body.add_joint(name=j.name, type=mujoco.mjtJoint.mjJNT_BALL)
        if j.damping:
            joint.damping = [j.damping, 0.0, 0.0]
        if j.friction:
            joint.frictionloss = j.friction
        return
    for (part, axis), name in zip(PLANAR_PARTS, planar_names(j.name)):
        kind = mujoco.mjtJoint.mjJNT_HINGE if part == "theta" else mujoco.mjtJoint.mjJNT_SLIDE
        joint = body.add_joint(name=name, type=kind, axis=list(axis))
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        if j.damping:
            joint.damping = [j.damping, 0.0, 0.0]
        if j.friction:
            joint.frictionloss = j.friction
