"""A joint's facts with units (JointInfo), and a 1-dof joint's value in Pinocchio's
q, read and written (a continuous joint holds its angle as cos and sin)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JointInfo:
    name: str
    kind: str  # revolute, continuous, prismatic, or other (floating, planar...)
    axis: tuple[float, float, float] | None
    # SI: radians or length units, as the URDF gives them (reversed or zero-width
    # ones too: see `limits_problem`); None when unbounded (continuous joints).
    lower: float | None
    upper: float | None
    idx_q: int
    nq: int
    idx_v: int
    nv: int

    @property
    def angular(self) -> bool:
        return self.kind in ("revolute", "continuous")

    @property
    def limits_problem(self) -> str | None:
        """'reversed' (lower > upper: no value is within them), 'zero width' (lower ==
        upper: only that value), or None."""
        if self.lower is None or self.upper is None:
            return None
        if self.lower > self.upper:
            return "reversed"
        return "zero width" if self.lower == self.upper else None

    def limits_text(self, degrees: bool = True) -> str:
        """Why the limits refuse values, for messages ('' for ordinary limits)."""
        problem = self.limits_problem
        if problem == "reversed":
            return "its limits are reversed (lower > upper), so no value is within them"
        if problem == "zero width":
            value = self.user_value(self.lower or 0.0, degrees)
            return f"its limits have zero width, so only {value:g} is within them"
        return ""

    def unit(self, degrees: bool = True) -> str:
        if self.angular:
            return "deg" if degrees else "rad"
        return "m" if self.kind == "prismatic" else "-"

    def to_user(self, si: float, degrees: bool = True) -> float:
        return math.degrees(si) if self.angular and degrees else si

    def from_user(self, value: float, degrees: bool = True) -> float:
        return math.radians(value) if self.angular and degrees else value

    def user_value(self, si: float, degrees: bool = True) -> float:
        """`si` in user units without conversion noise: the shortest decimal whose
        conversion back is exactly `si`. degrees(radians(30)) is
        29.999999999999996, but 30 converts to the same radians, so 30.0 here; a
        value with no short form keeps every digit (it reads back the same)."""
        x = self.to_user(si, degrees)
        if not (self.angular and degrees) or not math.isfinite(x):
            return x + 0.0
        for digits in range(1, 18):
            short = float(f"{x:.{digits}g}")
            if math.radians(short) == si:
                return short + 0.0
        return x + 0.0


def get_q(q: np.ndarray, info: JointInfo) -> float:
    """A 1-dof joint's value in q, SI (a continuous joint's angle from its cos, sin)."""
    if info.kind == "continuous":
        return math.atan2(q[info.idx_q + 1], q[info.idx_q])
    return float(q[info.idx_q])


def set_q(q: np.ndarray, info: JointInfo, si: float) -> None:
    if info.kind == "continuous":
        q[info.idx_q], q[info.idx_q + 1] = math.cos(si), math.sin(si)
    else:
        q[info.idx_q] = si
