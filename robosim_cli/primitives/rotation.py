"""Roll, pitch and yaw (URDF's fixed axes, radians) to a rotation matrix and back: for
`place` (placed.py) and for the model and the sources, which need them without the
primitive classes."""

from __future__ import annotations

import math

import numpy as np

from .base import Point


def rotation_matrix(rpy: Point) -> np.ndarray:
    """Rz(yaw) · Ry(pitch) · Rx(roll), 3 x 3."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_rpy(r: np.ndarray) -> Point:
    """Roll, pitch, yaw (radians) of a rotation matrix (the inverse of rotation_matrix)."""
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) < 1e-12:  # gimbal lock: the roll is folded into the yaw
        return (0.0, pitch, math.atan2(-r[0, 1], r[1, 1]))
    return (math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0]))
