"""Values of joints of several degrees of freedom, in user units, and Pinocchio's q.

A planar joint (Pinocchio's JointModelPlanar, nq 4: x, y, cos, sin; nv 3) takes
"x y theta": x and y in metres along its frame's x and y, theta about its z in
degrees (radians with --rad). A floating joint (FreeFlyer, nq 7: x y z and a unit
quaternion qx qy qz qw; nv 6) takes "x y z roll pitch yaw": metres, then degrees
about the fixed x, y and z axes as URDF's rpy (R = Rz(yaw) Ry(pitch) Rx(roll)).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import JointValueError

if TYPE_CHECKING:
    from .layer import Kinematics


@dataclass(frozen=True)
class MultiDof:
    """A multi-dof joint's value: its kind, coordinates and their units."""

    name: str
    kind: str  # planar or floating
    idx_q: int
    nq: int

    @property
    def coordinates(self) -> tuple[str, ...]:
        return COORDINATES[self.kind]

    def units(self, degrees: bool = True) -> tuple[str, ...]:
        angle = "deg" if degrees else "rad"
        return tuple("m" if c in ("x", "y", "z") else angle for c in self.coordinates)

    def form(self, degrees: bool = True) -> str:
        """What the value is, for messages: 'x y (m) theta (deg)'."""
        units = self.units(degrees)
        lengths = " ".join(c for c, u in zip(self.coordinates, units) if u == "m")
        angles = " ".join(c for c, u in zip(self.coordinates, units) if u != "m")
        return f"{lengths} (m) {angles} ({units[-1]})"


COORDINATES = {"planar": ("x", "y", "theta"), "floating": ("x", "y", "z", "roll", "pitch", "yaw")}
SHORTNAMES = {"JointModelPlanar": "planar", "JointModelFreeFlyer": "floating"}


def find(kin: Kinematics, name: str) -> MultiDof | None:
    """The planar or floating joint called `name`, or None (any other joint, or none)."""
    if not kin.model.existJointName(name):
        return None
    j = kin.model.joints[kin.model.getJointId(name)]
    kind = SHORTNAMES.get(j.shortname())
    return None if kind is None else MultiDof(name, kind, j.idx_q, j.nq)


def joints(kin: Kinematics) -> list[MultiDof]:
    """Every planar and floating joint of the robot, in joint order."""
    found = (find(kin, j.name) for j in kin.joints if j.kind == "other")
    return [m for m in found if m is not None]


def to_q(kind: str, values: Sequence[float], degrees: bool = True) -> np.ndarray:
    """Pinocchio's q of a joint of `kind` from its user values."""
    v = [float(x) for x in values]
    if kind == "planar":
        theta = math.radians(v[2]) if degrees else v[2]
        return np.array([v[0], v[1], math.cos(theta), math.sin(theta)])
    rpy = np.radians(v[3:]) if degrees else np.array(v[3:])
    quat = pin.Quaternion(pin.rpy.rpyToMatrix(rpy)).normalized()
    xyzw = np.asarray(quat.coeffs(), float)  # Pinocchio's order: x y z w
    return np.array([*v[:3], *xyzw])


def from_q(kind: str, q: np.ndarray, degrees: bool = True) -> tuple[float, ...]:
    """A joint's user values from its part of q (the inverse of `to_q`)."""
    q = np.asarray(q, float)
    if kind == "planar":
        theta = math.atan2(q[3], q[2])
        return (float(q[0]), float(q[1]), math.degrees(theta) if degrees else theta)
    quat = pin.Quaternion(q[6], q[3], q[4], q[5]).normalized()  # w x y z
    rpy = pin.rpy.matrixToRpy(quat.toRotationMatrix())
    angles = np.degrees(rpy) if degrees else rpy
    return (*(float(x) for x in q[:3]), *(float(a) for a in angles))


def parse(md: MultiDof, text: str, option: str = "--joint", degrees: bool = True) -> tuple:
    """The numbers of `-j NAME="a b c"` for a multi-dof joint, checked in count."""
    from ..numbers import parse_number

    words = text.replace(",", " ").split()
    count = len(md.coordinates)
    if len(words) != count:
        raise JointValueError(
            f"{option} {md.name}={text}: a {md.kind} joint takes {count} numbers, "
            f"{md.form(degrees)}, got {len(words)}",
            md.name,
            text,
        )
    numbers = tuple(parse_number(w) for w in words)
    bad = next((w for w, n in zip(words, numbers) if n is None), None)
    if bad is not None:
        raise JointValueError(
            f"{option} {md.name}={text}: {bad!r} is not a finite number", md.name, text
        )
    return numbers


def set_value(
    kin: Kinematics, q: np.ndarray, name: str, values: Sequence[float], degrees: bool
) -> None:
    """Set a multi-dof joint's part of q from its user values, in place."""
    md = find(kin, name)
    if md is None:
        kin.joint(name)  # the reason this joint takes no such value
        raise JointValueError(f"joint '{name}' takes one number, not {len(values)}", name)
    if len(values) != len(md.coordinates):
        raise JointValueError(
            f"a {md.kind} joint takes {len(md.coordinates)} numbers, {md.form(degrees)}", name
        )
    q[md.idx_q : md.idx_q + md.nq] = to_q(md.kind, values, degrees)


def configuration(
    kin: Kinematics, values: Mapping[str, float | tuple], degrees: bool = True, limits: bool = True
) -> np.ndarray:
    """`Kinematics.configuration` of the 1-dof values, then each planar or floating
    joint's part of q from its numbers (a tuple): they have no limits and no mimics."""
    single = {n: v for n, v in values.items() if not isinstance(v, tuple)}
    q = kin.configuration(single, degrees, limits=limits)  # type: ignore[arg-type]
    for name, value in values.items():
        if isinstance(value, tuple):
            set_value(kin, q, name, value, degrees)
    return q


def user_values(
    kin: Kinematics, q: np.ndarray, degrees: bool = True, given: Mapping | None = None
) -> dict[str, list[float]]:
    """Every planar and floating joint's value in q, in user units (a list each); a
    value in `given` as it was given (no 29.999999999999996 for 30)."""
    out = {}
    given = given or {}
    for md in joints(kin):
        values = from_q(md.kind, q[md.idx_q : md.idx_q + md.nq], degrees)
        if isinstance(given.get(md.name), tuple):
            values = given[md.name]
        out[md.name] = [v + 0.0 for v in values]
    return out
