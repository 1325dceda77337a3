"""How far a frame can reach, and targets so far beyond it that they look like
millimetres or centimetres (robosim's targets are metres)."""

from __future__ import annotations

import math

import numpy as np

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
