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

KEPT_PER_KIND = 4  # the latest results kept for each kind of computation

# For a slot of the object in role k: (role, slot, evaluation), evaluation None when
# the object has no such slot.
Touched = tuple[tuple[int, str, tuple[int, bool] | None], ...]


def evaluation(reader: SlotReader, obj: str, slot: str) -> tuple[int, bool] | None | bool:
    """What determines slot `slot` of `obj`: None when absent, (the evaluation's
    identity, whether the slot is the object's own); False when it has no shared
    evaluation (its value cannot be told equal to another object's)."""
    sd = reader.ev.objects[obj].slots.get(slot)
    if sd is None:
        return None
    shared = reader.ev.evaluations.get((obj, slot))
    if shared is None:
        return False
    return (id(shared), sd.owner == obj)


def replayed(
    reader: SlotReader, kind: str, roles: tuple[str, ...], compute: Callable[..., R], *args: Any
) -> tuple[R, bool]:
    """(compute(*args)'s result, True), or (a kept result, False) of an earlier computation
    of `kind` whose every touched slot has the same evaluation for the objects of
    `roles` (the object, its parent...). The caller mends what names the object."""
    kept = reader.replays.setdefault(kind, [])
    for touched, result in kept:
        for role, slot, made in touched:
            if evaluation(reader, roles[role], slot) != made:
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
    """The touched slots as roles and evaluations; None when one cannot be shared."""
    out: dict[tuple[int, str], tuple[int, bool] | None] = {}
    for obj, slot in seen:
        if obj not in roles:
            return None
        role = roles.index(obj)
        if (role, slot) in out:
            continue
        made = evaluation(reader, obj, slot)
        if made is False:
            return None
        out[(role, slot)] = made  # type: ignore[assignment]
    return tuple((role, slot, made) for (role, slot), made in out.items())
