"""A link or joint made again from another object's: the same result when every slot
it read has the same evaluation (a 2,000-link chain of one template makes one).

While a computation runs, the SlotReader records the slots it touches (read, looked
for, or asked where they are written). Its result is kept with, for each of them, the
evaluation the evaluator reused for it (language/evaluator.py: one per SlotDef and the
slots it depends on) and whether the slot was the object's own; a later object whose
same slots have the same evaluations, and the same ownership, would follow the very
same path and get the same result. A computation that reported anything is not kept:
its messages name its object.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from .slots import SlotReader

R = TypeVar("R")
D = TypeVar("D")

KEPT_PER_KIND = 4  # the latest results kept for each kind of computation

# For each slot touched, of the object in role k: (k, slot, its evaluation or None
# when the object has no such slot, whether the slot is the object's own).
Touched = tuple[tuple[int, str, object | None, bool], ...]


def replayed(
    reader: SlotReader, kind: str, roles: tuple[str, ...], compute: Callable[..., R], *args: Any
) -> tuple[R, bool]:
    """(compute(*args)'s result, True), or (a kept result, False) of an earlier computation
    of `kind` whose every touched slot has the same evaluation for the objects of
    `roles` (the object, its parent...). The caller mends what names the object."""
    kept = reader.replays.setdefault(kind, [])
    objects, evaluations = reader.ev.objects, reader.ev.evaluations
    for touched, result in kept:
        for role, slot, made, own in touched:
            obj = roles[role]
            if made is None:  # absent then
                if slot in objects[obj].slots:
                    break
            elif evaluations.get((obj, slot)) is not made or own != (
                objects[obj].slots[slot].owner == obj
            ):
                break
        else:
            return result, False
    reports, outer = reader.reports, reader.touched
    reader.touched = []
    try:
        result = compute(*args)
        seen = reader.touched
    finally:
        reader.touched = outer
    if outer is not None:
        outer.extend(seen)
    if reader.reports == reports:
        keys = _touched(reader, roles, seen)
        if keys is not None:
            kept.insert(0, (keys, result))
            del kept[KEPT_PER_KIND:]
    return result, True


def _touched(
    reader: SlotReader, roles: tuple[str, ...], seen: list[tuple[str, str]]
) -> Touched | None:
    """The touched slots as (role, slot, evaluation or None when absent, whether the
    object's own); None when one has no evaluation to be told by."""
    out: dict[tuple[int, str], tuple[object | None, bool]] = {}
    for obj, slot in seen:
        if obj not in roles:
            return None
        role = roles.index(obj)
        if (role, slot) in out:
            continue
        sd = reader.ev.objects[obj].slots.get(slot)
        if sd is None:
            out[(role, slot)] = (None, False)
            continue
        made = reader.ev.evaluations.get((obj, slot))
        if made is None:
            return None
        out[(role, slot)] = (made, sd.owner == obj)
    return tuple((role, slot, made, own) for (role, slot), (made, own) in out.items())


def mended(made: D, **fields: Any) -> D:
    """A kept result (a frozen dataclass with a __dict__) with the fields that name its
    object changed: dataclasses.replace without running __init__ and its checks again."""
    out = object.__new__(type(made))
    out.__dict__.update(made.__dict__, **fields)
    return out
