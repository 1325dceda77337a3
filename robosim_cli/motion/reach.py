"""How far a frame can reach, and targets so far beyond it that they look like
millimetres or centimetres (robosim's targets are metres)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..kinematics.layer import Kinematics

REACH_RATIO = 10.0  # a target this many times beyond the reach looks like the wrong unit


def reach_bound(kin: Kinematics, frame_id: int) -> float | None:
    """An upper bound of the frame's distance from the world origin (m): every offset
    of its chain at full length, prismatic strokes at their far ends. None when the
    chain has a floating or planar joint, or a stroke without finite limits."""
    model = kin.model
    frame = model.frames[frame_id]
    total = float(np.linalg.norm(frame.placement.translation))
    jid = frame.parentJoint
    while jid > 0:
        info = kin.joints[jid - 1]
        if info.kind == "other":
            return None
        total += float(np.linalg.norm(model.jointPlacements[jid].translation))
        if info.kind == "prismatic":
            j = model.joints[jid]
            lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
            if not (math.isfinite(lo) and math.isfinite(hi)):
                return None
            total += max(abs(float(lo)), abs(float(hi)))
        jid = model.parents[jid]
    return total


@dataclass(frozen=True)
class ChainReach:
    """How far a frame can be from the first joint of its chain that moves: `bound`,
    every offset after that joint at full length plus the strokes of the prismatic
    joints at their far ends (a triangle inequality, so a target farther away than
    that cannot be reached). That joint's origin is fixed in the world, or moves only
    with the joints before it, which stay at the seed's values."""

    joint: int  # Pinocchio's id of the first moving joint
    bound: float  # length units
    origin: np.ndarray | None  # the joint's origin in the world, when no joint before it moves
    model: pin.Model  # for the origin at a seed, when joints before it move
    data: pin.Data  # its own, made once

    @staticmethod
    def of(kin: Kinematics, frame_id: int) -> ChainReach | None:
        """The reach of `frame_id` from the first 1-dof joint of its chain (any of them
        may move: a settable joint, a mimic of one elsewhere, a passive joint), or None
        when no bound is known: a robot with closed loops, a multi-dof joint or an
        unbounded stroke after that joint, or no 1-dof joint on the chain."""
        model = kin.model
        if kin.loops is not None:
            return None
        frame = model.frames[frame_id]
        chain = list(model.supports[frame.parentJoint])[1:]
        first = next((k for k, j in enumerate(chain) if kin.joints[j - 1].kind != "other"), None)
        if first is None:
            return None
        total = float(np.linalg.norm(frame.placement.translation))
        for k, jid in enumerate(chain[first:]):
            info = kin.joints[jid - 1]
            if info.kind == "other":
                return None
            if k > 0:
                total += float(np.linalg.norm(model.jointPlacements[jid].translation))
            if info.kind == "prismatic":
                if info.lower is None or info.upper is None:
                    return None
                stroke = max(abs(info.lower), abs(info.upper))
                if not math.isfinite(stroke):
                    return None
                total += stroke
        jid = chain[first]
        origin = None
        if model.parents[jid] == 0:
            origin = np.array(model.jointPlacements[jid].translation)
        return ChainReach(jid, total, origin, model, model.createData())

    def distance(self, point: np.ndarray, q_seed: np.ndarray) -> float:
        """The distance from the first moving joint's origin to `point` (the joints
        before it at q_seed's values)."""
        origin = self.origin
        if origin is None:
            data = self.data
            pin.forwardKinematics(self.model, data, q_seed)
            parent = self.model.parents[self.joint]
            origin = data.oMi[parent].act(self.model.jointPlacements[self.joint].translation)
        d = point - origin
        return math.sqrt(d.dot(d))


def first_unit_slip(kin: Kinematics, frame_id: int, targets: np.ndarray) -> tuple[int, str] | None:
    """The first of N x 3 targets (m) that lies more than REACH_RATIO times beyond the
    frame's reach, and what to say of it (most likely millimetres, or centimetres,
    with the target in metres); None when every one is within that."""
    bound = reach_bound(kin, frame_id)
    points = np.asarray(targets, float).reshape(-1, 3)
    if bound is None or bound <= 0 or len(points) == 0:
        return None
    far = np.flatnonzero(np.linalg.norm(points, axis=1) > REACH_RATIO * bound)
    if len(far) == 0:
        return None
    i = int(far[0])
    xyz = [float(c) for c in points[i]]
    distance = math.dist(xyz, (0.0, 0.0, 0.0))
    unit, factor = "millimetres", 1000.0
    if distance / 1000 < bound / REACH_RATIO:  # in millimetres it would be tiny
        unit, factor = "centimetres", 100.0
    shown = " ".join(f"{c:g}" for c in xyz)
    metres = " ".join(f"{c / factor:g}" for c in xyz)
    return i, (
        f"the target ({shown}) m is {distance:.4g} m from the base, beyond the reach of "
        f"'{kin.model.frames[frame_id].name}' (at most {bound:.3g} m): did you give {unit}? "
        f"robosim's targets are in metres: ({metres})"
    )
