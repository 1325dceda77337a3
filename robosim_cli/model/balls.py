"""A ball joint in the URDF, which has none: three continuous joints and two
massless links, with robosim's extension element to read it back as one joint.

Ball joint NAME moving object O from parent P (its origin the ball's placement) is

    P -NAME_ball_z-> link NAME_ball_z -NAME_ball_y-> link NAME_ball_y -NAME_ball_x-> O

continuous joints about z, then y, then x (no <limit>: they turn freely), the first
at the ball's origin, the other two at the origin of the links before them, which
have no inertial, visual or collision. So O's orientation in P is
Rz(yaw) Ry(pitch) Rx(roll), URDF's fixed-axis roll-pitch-yaw, with roll, pitch and
yaw the values of NAME_ball_x, NAME_ball_y and NAME_ball_z. After the joints:

    <robosim:ball joint="NAME" joints="NAME_ball_x NAME_ball_y NAME_ball_z"/>

names the ball and its three joints in roll, pitch, yaw order (the namespace
`xmlns:robosim="urn:robosim:urdf:1"` on <robot>, as the closures'). A name already
taken by a link or joint of the robot gets `_` added until it is free.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace

from .joints import JointSpec
from .xml_text import quoteattr

AXES = (("z", (0.0, 0.0, 1.0)), ("y", (0.0, 1.0, 0.0)), ("x", (1.0, 0.0, 0.0)))


def ball_parts(j: JointSpec, taken: set[str]) -> list[JointSpec]:
    """The three continuous joints of ball joint `j`, from its parent to its child
    (about z, y, x); the first two's children are the massless links named as them.
    The names are added to `taken`."""
    names = []
    for axis, _ in AXES:
        name = f"{j.name}_ball_{axis}"
        while name in taken:
            name += "_"
        taken.add(name)
        names.append(name)
    parents = [j.parent, names[0], names[1]]
    children = [names[0], names[1], j.child]
    zero = (0.0, 0.0, 0.0)
    return [
        replace(
            j,
            name=name,
            type="continuous",
            parent=parent,
            child=child,
            xyz=j.xyz if k == 0 else zero,
            rpy=j.rpy if k == 0 else zero,
            axis=axis,
            limit=False,
            damping=j.damping,
            friction=j.friction,
        )
        for k, (name, parent, child, (_, axis)) in enumerate(zip(names, parents, children, AXES))
    ]


def expand_balls(
    joints: Sequence[JointSpec], taken: Iterable[str]
) -> tuple[list[JointSpec], list[str], list[str]]:
    """The robot's joints with each ball joint as its three continuous ones; the
    massless links they add; the <robosim:ball> elements' lines."""
    names = set(taken)
    out: list[JointSpec] = []
    links: list[str] = []
    elements: list[str] = []
    for j in joints:
        if j.type != "ball":
            out.append(j)
            continue
        parts = ball_parts(j, names)
        out += parts
        links += [parts[0].child, parts[1].child]
        order = " ".join(p.name for p in reversed(parts))  # roll, pitch, yaw
        elements.append(f"  <robosim:ball joint={quoteattr(j.name)} joints={quoteattr(order)}/>")
    return out, links, elements
