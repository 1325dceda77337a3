"""Several rows of a batch in one Pinocchio call (kinematics/batch.py).

`Replicas.of(model, ids)` builds a model of a few copies of the robot side by
side: each copy's joints with the robot's own joint models (R*, P*, free
flyer, planar, spherical, translation) and joint placements, and only the asked
frames, each with its frame's parent joint and placement. One
`pin.framesForwardKinematics` over that many rows laid end to end then runs,
copy by copy, the very operations it runs on one row with the robot's own
model (each joint's transform from its q, placement * transform, parent *
that; a frame's parent joint * placement), so every pose is the same double,
bit for bit, for a fraction of the Python calls (each some hundred ns, where a
copy's arithmetic is some tens). Pinocchio's Data grows with the cube of the
joints (all of them scale with nv), so the copies stay few: REPLICA_JOINTS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

REPLICA_JOINTS = 24  # joints of all the copies together: a Data of about 1 MB, made in ~1 ms
MAX_COPIES = 8
WORTH_ROWS = 2000  # below this many rows, building the copies costs more than it saves
# Joint models that depend on their own q alone (not mimic or composite joints,
# which refer to other joints): revolute (RX, RY, RZ, unaligned, and continuous
# RUB*), prismatic (PX, PY, PZ, unaligned), free flyer, planar, spherical, translation.
OWN_Q_JOINTS = (
    "JointModelR",
    "JointModelP",
    "JointModelFreeFlyer",
    "JointModelSpherical",
    "JointModelTranslation",
)


@dataclass
class Replicas:
    """`copies` copies of a robot in one model; view: copies x F x 12, each asked
    frame's rotation (column-major) and translation in data.oMf."""

    model: pin.Model
    data: pin.Data
    copies: int
    view: np.ndarray

    @staticmethod
    def of(model: pin.Model, ids: list[int]) -> Replicas | None:
        """The copies for these frames, or None where they would not pay or
        cannot be made (joints that refer to others, one big robot)."""
        joints = model.njoints - 1
        copies = min(MAX_COPIES, REPLICA_JOINTS // max(1, joints))
        kinds = [model.joints[j].shortname() for j in range(1, model.njoints)]
        if copies < 2 or not ids or not all(k.startswith(OWN_Q_JOINTS) for k in kinds):
            return None
        side = pin.Model()
        for c in range(copies):
            shift = c * joints
            for j in range(1, model.njoints):
                parent = model.parents[j]
                name = f"{c}:{model.names[j]}"
                side.addJoint(
                    parent + shift if parent else 0, model.joints[j], model.jointPlacements[j], name
                )
            for k, f in enumerate(ids):
                frame = model.frames[f]
                parent = frame.parentJoint + shift if frame.parentJoint else 0
                kind = pin.FrameType.OP_FRAME
                side.addFrame(pin.Frame(f"{c}:{k}", parent, 0, frame.placement, kind), False)
        same_q = all(
            side.joints[c * joints + j].idx_q == c * model.nq + model.joints[j].idx_q
            for c in range(copies)
            for j in range(1, model.njoints)
        )
        if not same_q or side.nq != copies * model.nq or side.nframes != 1 + copies * len(ids):
            return None
        data = side.createData()
        view = frames_view(data, 1, copies * len(ids))
        if view is None:
            return None
        return Replicas(side, data, copies, view.reshape(copies, len(ids), 12))

    def placements(self, qs: np.ndarray, buf: np.ndarray) -> None:
        """buf[:len(qs)]: as batch.placements, `copies` rows per call; the last
        few rows padded with copies of the last one."""
        k, m = self.copies, len(qs)
        full = m - m % k
        every, model, data, view = pin.framesForwardKinematics, self.model, self.data, self.view
        for s in range(0, full, k):
            every(model, data, qs[s : s + k].reshape(-1))
            buf[s : s + k] = view
        if full < m:
            pad = np.repeat(qs[m - 1 :], k, axis=0)
            pad[: m - full] = qs[full:]
            every(model, data, pad.reshape(-1))
            buf[full:m] = view[: m - full]


def frames_view(data: pin.Data, first: int, count: int) -> np.ndarray | None:
    """A read-only count x 12 view of data.oMf[first:first + count] in Pinocchio's
    memory (each placement's 3x3 rotation, column-major, right after it the
    translation, one placement after the other), which follows the placements
    as Pinocchio updates them; None unless they are laid out so and placements
    written through data.oMf show in it."""
    rot = data.oMf[first].rotation
    start = rot.__array_interface__["data"][0]
    for i in range(first, first + count):
        placement = data.oMf[i]
        r, t = placement.rotation, placement.translation
        at = start + (i - first) * 96
        if (
            r.flags.owndata
            or r.strides != (8, 24)
            or t.strides != (8,)
            or r.__array_interface__["data"][0] != at
            or t.__array_interface__["data"][0] != at + 72
        ):
            return None
    view = np.lib.stride_tricks.as_strided(rot, (count, 12), (96, 8), writeable=False)
    marker = np.array([0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.5, -2.5, 3.5])
    for i in (first, first + count - 1):
        data.oMf[i] = pin.SE3(marker[:9].reshape(3, 3).T.copy(), marker[9:].copy())
        if not np.array_equal(view[i - first], marker):
            return None
    return view
