"""Repeated parts into frames: slots that several objects share with the same value
become one frame's slots, which those objects name in `a-kind-of`.

For each slot value written by two or more objects, the set of objects writing it
is a cluster; slots with the same cluster go into one frame. Each object is in
at most one cluster per slot, so its frames never disagree and the lookup order
does not matter. A frame is kept only when it makes the program shorter.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

# The slots a part is made of (placement and names stay with each object).
PART_SLOTS = (
    "joint",
    "axis",
    "limits",
    "velocity",
    "effort",
    "damping",
    "friction",
    "draw",
    "collision",
    "color",
    "inertial",
)


@dataclass
class Frame:
    name: str
    members: list[str]
    slots: dict[str, str]


def factor(objects: dict[str, dict[str, str]], taken: set[str]) -> list[Frame]:
    """Frames for `objects` (name -> slot texts), removing the slots they take over
    from the objects; `taken` holds the names a frame must not have."""
    clusters: dict[tuple[str, ...], dict[str, str]] = {}
    for slot in PART_SLOTS:
        by_value: dict[str, list[str]] = {}
        for name, slots in objects.items():
            if slot in slots:
                by_value.setdefault(slots[slot], []).append(name)
        for text, members in by_value.items():
            if len(members) >= 2:
                clusters.setdefault(tuple(members), {})[slot] = text
    frames: list[Frame] = []
    used = set(taken)
    # Biggest savings first, so the names go to the frames that matter most.
    ranked = sorted(clusters.items(), key=lambda kv: -_saving(kv[0], kv[1], 10))
    for group, slots in ranked:
        name = _frame_name(list(group), slots, used)
        if _saving(group, slots, len(name)) <= 0:
            continue
        used.add(name)
        frames.append(Frame(name, list(group), slots))
        for m in group:
            for slot in slots:
                del objects[m][slot]
    return frames


def _saving(members, slots: dict[str, str], name_length: int) -> int:
    text = sum(len(k) + len(v) + 4 for k, v in slots.items())
    overhead = name_length + 6 + len(members) * (name_length + 1) + 16
    return (len(members) - 1) * text - overhead


def _frame_name(members: list[str], slots: dict[str, str], used: set[str]) -> str:
    """The members' common suffix or prefix (the leg-independent part of their names,
    FL_KFE and HR_KFE -> KFE), else what the frame holds; made unique."""
    prefix = os.path.commonprefix(members)
    suffix = os.path.commonprefix([m[::-1] for m in members])[::-1]
    stem = max((prefix, suffix), key=len).strip("_-./ ")
    if len(stem) < 2 or not all(c.isalnum() or c in "_-" for c in stem):
        stem = slots.get("joint", "common")
    what = "part" if "draw" in slots or "inertial" in slots else "look"
    if what == "look" and set(slots) - {"color", "collision"}:
        what = "joint"
    base = f"{stem}_{what}"
    name, k = base, 2
    while name in used:
        name, k = f"{base}_{k}", k + 1
    return name
