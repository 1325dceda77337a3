"""Mimics the language cannot say, made what Pinocchio loads (issue 20): Pinocchio
reads a URDF's joints without following its mimics, so a file whose mimic names a
missing joint, or a mimic, loads; the import takes it too, with a warning."""

from __future__ import annotations

import os

from ..errors import Diagnostic, did_you_mean, warning
from .reading import Joint


def dangling_mimics(joints: dict[str, Joint]) -> list[Diagnostic]:
    """Mimics the language cannot say, made what Pinocchio loads, each with a warning
    at its <mimic>: a mimic of a joint the robot does not move (missing, fixed, or
    itself) is left out, the joint moving on its own as Pinocchio moves it; a mimic of
    a mimic follows the driving joint, with the chain's multiplier and offset composed
    (q = m1 (m2 d + o2) + o1: the same motion, one <mimic> of the driver)."""
    movable = {j.name: j for j in joints.values() if j.type != "fixed"}
    out = []
    for j in joints.values():
        if j.mimic is None:
            continue
        other = movable.get(j.mimic[0])
        if other is None or other is j:
            names = [n for n in movable if n != j.name]
            what = "not a moving joint of this robot" + _hint(j.name, j.mimic[0], names)
            message = (
                f"joint {j.name!r} mimics {j.mimic[0]!r}, {what}: imported as a joint of "
                "its own, as Pinocchio loads it (the <mimic> left out)"
            )
            out.append(warning(message, j.mimic_pos or j.pos))
            j.mimic = None
    for j in joints.values():
        composed = _driver_of(j, movable)
        if composed is not None and composed != j.mimic:
            assert j.mimic is not None
            unit = "m" if j.type == "prismatic" else "rad"
            message = (
                f"joint {j.name!r} mimics {j.mimic[0]!r}, itself a mimic: imported as a mimic "
                f"of the driving joint {composed[0]!r} (multiplier {composed[1]:.17g}, offset "
                f"{composed[2]:.17g} {unit}), the same motion"
            )
            out.append(warning(message, j.mimic_pos or j.pos))
            j.mimic = composed
    return out


def _driver_of(j: Joint, movable: dict[str, Joint]) -> tuple[str, float, float] | None:
    """(driver, multiplier, offset) of `j` through its chain of mimics (None when `j`
    is no mimic); a chain that comes back to itself ends where it repeats."""
    if j.mimic is None:
        return None
    name, factor, offset = j.mimic
    seen = {j.name}
    while name not in seen and (up := movable[name].mimic) is not None:
        seen.add(name)
        name, factor, offset = up[0], up[1] * factor, factor * up[2] + offset
    return name, factor, offset


def _hint(name: str, other: str, names: list[str]) -> str:
    """The joint a mimic of the missing `other` most likely means: one whose name ends
    in it, of the longest prefix shared with the follower's own (Right_pinky_q2's
    'pinky_q1': Right_pinky_q1, not Left_pinky_q1); else the closest name."""
    ends = [n for n in names if n.endswith(other)]
    if not ends:
        return did_you_mean(other, names)
    best = max(ends, key=lambda n: len(os.path.commonprefix([n, name])))
    return f" (did you mean {best!r}?)"
