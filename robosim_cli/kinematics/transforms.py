"""Rigid transforms in numpy, vectorised over leading axes.

One quaternion convention everywhere robosim writes one: (x, y, z, w) with
w >= 0.
"""

from __future__ import annotations

import math

import numpy as np


def quaternions(rot: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) quaternions x y z w (w >= 0)."""
    m = rot
    t = np.stack(
        [
            1 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2],
            1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
            1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2],
            1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2],
        ],
        axis=-1,
    )
    best = np.argmax(t, axis=-1)  # Shepperd: divide by the largest, for stability
    q = np.empty(m.shape[:-2] + (4,))
    s = np.sqrt(np.maximum(np.take_along_axis(t, best[..., None], -1)[..., 0], 1e-300)) * 2
    cases = [
        (
            s / 4,
            (m[..., 2, 1] - m[..., 1, 2]) / s,
            (m[..., 0, 2] - m[..., 2, 0]) / s,
            (m[..., 1, 0] - m[..., 0, 1]) / s,
        ),
        (
            (m[..., 2, 1] - m[..., 1, 2]) / s,
            s / 4,
            (m[..., 0, 1] + m[..., 1, 0]) / s,
            (m[..., 0, 2] + m[..., 2, 0]) / s,
        ),
        (
            (m[..., 0, 2] - m[..., 2, 0]) / s,
            (m[..., 0, 1] + m[..., 1, 0]) / s,
            s / 4,
            (m[..., 1, 2] + m[..., 2, 1]) / s,
        ),
        (
            (m[..., 1, 0] - m[..., 0, 1]) / s,
            (m[..., 0, 2] + m[..., 2, 0]) / s,
            (m[..., 1, 2] + m[..., 2, 1]) / s,
            s / 4,
        ),
    ]
    for k, (w, x, y, z) in enumerate(cases):
        sel = best == k
        q[sel] = np.stack([x, y, z, w], axis=-1)[sel]
    q *= np.where(q[..., 3:4] < 0, -1.0, 1.0)
    return q + 0.0  # -0.0 becomes 0.0: w >= 0 without a sign bit


def transform_points(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, 3) points moved by a 4 x 4 rigid transform."""
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: Rz(yaw) · Ry(pitch) · Rx(roll), 3 x 3."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (radians) of a rotation matrix, as URDF writes them."""
    import pinocchio as pin

    r, p, y = (float(a) for a in pin.rpy.matrixToRpy(rot))
    return r, p, y


def pose_fields(m: np.ndarray) -> dict:
    """xyz, rpy (degrees), quaternion (x y z w, w >= 0) and the matrix of a 4x4 pose."""
    rot = m[:3, :3]
    return {
        # + 0.0 everywhere: no "-0.0" in what a user reads
        "xyz": [float(c) + 0.0 for c in m[:3, 3]],
        "rpy": [math.degrees(a) + 0.0 for a in matrix_rpy(rot)],
        "quat": [float(c) + 0.0 for c in quaternions(rot)],
        "matrix": [[float(c) + 0.0 for c in row] for row in m],
    }


def skew(v) -> np.ndarray:
    """The cross-product matrix of a 3-vector: skew(a) @ b == a x b."""
    x, y, z = float(v[0]), float(v[1]), float(v[2])
    return np.array(((0.0, -z, y), (z, 0.0, -x), (-y, x, 0.0)))
