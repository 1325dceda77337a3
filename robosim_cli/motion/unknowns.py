"""The unknowns of inverse kinematics: the settable joints that move a frame (on
its chain, driving a mimic on it, or driving a loop a passive joint of the chain
is in), with the limits the mimic joints they drive add to their own."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..kinematics import mimic
from ..kinematics.layer import JointInfo, Kinematics


@dataclass(frozen=True)
class Unknown:
    info: JointInfo
    lower: float  # -inf / inf when unbounded
    upper: float


def unknowns(kin: Kinematics, frame_id: int) -> list[Unknown]:
    """The settable joints that move the frame, in the robot's joint order, with
    limits narrowed by the limits of the mimic joints they drive."""
    model = kin.model
    support = set(model.supports[model.frames[frame_id].parentJoint])
    settable = {j.name: j for j in kin.settable}
    wanted = {n for n in settable if model.getJointId(n) in support}
    for name in kin.mimics:
        if model.getJointId(name) in support:
            driver, _, _ = mimic.chain(kin.mimics, name)
            if driver in settable:
                wanted.add(driver)
    if kin.loops is not None:  # a passive joint on the chain moves with its loops' driven ones
        loops = kin.loops.loops.joints
        groups = {
            g for j in loops if j.passive and model.getJointId(j.name) in support for g in j.groups
        }
        wanted.update(
            j.name for j in loops if not j.passive and j.groups & groups and j.name in settable
        )
    out = []
    for j in kin.settable:
        if j.name not in wanted:
            continue
        lo = -math.inf if j.lower is None else j.lower
        hi = math.inf if j.upper is None else j.upper
        for name in kin.mimics:
            driver, factor, offset = mimic.chain(kin.mimics, name)
            info = kin.joint_info(name)
            # a follower of multiplier 0 does not move with its driver: no bound on it
            if driver != j.name or factor == 0 or info.lower is None or info.upper is None:
                continue
            m_lo, m_hi = mimic.driver_range(info.lower, info.upper, factor, offset)
            lo, hi = max(lo, m_lo), min(hi, m_hi)
        if lo > hi:  # reversed limits, or mimics no value satisfies: left at the seed
            continue
        out.append(Unknown(j, lo, hi))
    return out
