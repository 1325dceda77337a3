"""The chain of a workspace run on a robot with closed loops.

The numpy chain (chain.py) holds only when every joint between the root and the
frame is sampled or held. With loops, a passive joint on the way depends on the
driven ones through the loop: each sample is closed (kinematics/closing.py:
continuation from the sample before when it is within a step, else from the
home assembly, so every sample is in the assembly mode the robot is drawn in),
and the frame's position and Jacobian come from Pinocchio, the Jacobian taken
through the loops (J S: the velocity map keeping them closed). A sample that
does not assemble is dropped and counted, as one whose mimic leaves its limits.
Samples are closed in the order of their values (sorted), so that most start
from a neighbour.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..kinematics.layer import Kinematics
from . import measures as wm
from .spec import WorkspaceSpec

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class LoopChain:
    def __init__(self, kin: Kinematics, spec: WorkspaceSpec) -> None:
        assert kin.loops is not None
        self.kin, self.closing = kin, kin.loops
        self.fid = kin.frame_id(spec.frame)
        self.columns = [kin.joint_info(n) for n in spec.joints]
        self.base = np.asarray(spec.base_q, float)
        self.data = kin.model.createData()
        self.k = len(spec.joints)
        placements = kin.model.jointPlacements
        # an upper bound of the reach: every offset of the model at full length
        self.bound = sum(float(np.linalg.norm(p.translation)) for p in placements) + float(
            np.linalg.norm(kin.model.frames[self.fid].placement.translation)
        )

    def solve(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(which samples assemble (m,), positions (m, 3), Jacobians (3, k, m)) of
        (m, k) sampled values; NaN positions and zero Jacobians where they do not."""
        m = len(values)
        qs = np.tile(self.base, (m, 1))
        for c, info in enumerate(self.columns):
            if info.kind == "continuous":
                qs[:, info.idx_q], qs[:, info.idx_q + 1] = (
                    np.cos(values[:, c]),
                    np.sin(values[:, c]),
                )
            else:
                qs[:, info.idx_q] = values[:, c]
        self.kin.apply_mimics(qs)
        order = np.lexsort(values.T[::-1]) if m else np.zeros(0, int)
        closed, ok_sorted = self.closing.close_rows(qs[order])
        ok = np.empty(m, bool)
        ok[order] = ok_sorted
        points = np.full((m, 3), np.nan)
        jac = np.zeros((3, self.k, m))
        model, data = self.kin.model, self.data
        for row, i in enumerate(order):
            if not ok_sorted[row]:
                continue
            q = closed[row]
            pin.computeJointJacobians(model, data, q)
            points[i] = pin.updateFramePlacement(model, data, self.fid).translation
            full = pin.getFrameJacobian(model, data, self.fid, _LWA).reshape(6, model.nv)[:3]
            s, names = self.closing.velocity_map(q)
            index = {n: c for c, n in enumerate(names)}
            jac[:, :, i] = full @ s[:, [index[c.name] for c in self.columns]]
        return ok, points, jac

    def jacobian(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and Jacobians of the samples that assemble (see `solve`)."""
        ok, points, jac = self.solve(values)
        return points[ok], jac[:, :, ok]

    def evaluate(self, values: np.ndarray, rank: int = 3) -> tuple[np.ndarray, ...]:
        """chain.Chain.evaluate's, of the samples that assemble."""
        end, jac = self.jacobian(values)
        return end, wm.manipulability(jac, rank), wm.orientation_weights(jac, rank)
