"""Ball joints read back from a URDF: a `<robosim:ball>` element's three continuous
joints and two massless links (model/balls.py) as one joint of type "ball", for
import (a `(joint ball)` object) and MJCF (a MuJoCo ball joint)."""

from __future__ import annotations

from dataclasses import replace

from ..sources.source import RobotSource
from ..sources.urdf_balls import read_balls
from .reading import Joint, UrdfRobot

ZERO = (0.0, 0.0, 0.0)


def merge_balls(src: RobotSource, robot: UrdfRobot) -> UrdfRobot:
    """`robot` with each ball joint a `<robosim:ball>` names as one joint of type
    "ball" from its parent to its child, placed at its first joint's origin, and its
    two massless links left out. A ball whose joints are not robosim's chain (about
    z, y, x from the parent, the last two at the origin, through links of nothing)
    stays three hinges."""
    joints, links, children = dict(robot.joints), dict(robot.links), dict(robot.children)
    by_name = {j.name: j for j in robot.joints.values()}
    for ball in read_balls(src.urdf_text):
        found = [by_name.get(n) for n in reversed(ball.joints)]  # yaw (z) first
        chain = [j for j in found if j is not None]
        if len(chain) != 3 or not _is_ball_chain(chain, links, children):
            continue
        first, second, last = chain
        for middle in (first.child, second.child):
            del links[middle], children[middle], joints[middle]
        joints[last.child] = replace(
            last, name=ball.name, type="ball", parent=first.parent, xyz=first.xyz, rpy=first.rpy
        )
        parent_children = list(children.get(first.parent, []))
        parent_children[parent_children.index(first.child)] = last.child
        children[first.parent] = parent_children
    return replace(robot, joints=joints, links=links, children=children)


def _is_ball_chain(chain: list[Joint], links: dict, children: dict) -> bool:
    if any(j.type != "continuous" or j.mimic is not None for j in chain):
        return False
    axes = [(0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)]
    if any(tuple(j.axis) != a for j, a in zip(chain, axes)):
        return False
    if any(j.xyz != ZERO or j.rpy != ZERO for j in chain[1:]):
        return False
    for j, after in zip(chain, chain[1:]):
        link = links.get(j.child)
        if after.parent != j.child or children.get(j.child) != [after.child] or link is None:
            return False
        if link.visuals or link.collisions or (link.inertial and link.inertial.mass > 0):
            return False
    return True
