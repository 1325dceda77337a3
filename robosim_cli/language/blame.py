"""Where the evaluator's errors are said: which of the user's slots an error inside an
inherited expression is blamed on (the one whose value is the offending value, or holds
it, or shares a number with it); a slot that depends on itself; a missing slot."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import Diagnostic, Note, Pos, close_matches, did_you_mean, error
from .values import Value

if TYPE_CHECKING:
    from .objects import ResolvedObject, SlotDef


def blame(
    reads: list[tuple[str, str, Value]], bad: Value | None, objects: dict[str, ResolvedObject]
) -> tuple[str, str, Value] | None:
    """The slot read by a failing expression that supplied `bad`: one whose value is
    `bad`, else one whose value is part of it; a user's slot, not the prelude's."""
    user = [
        r for r in reads if not objects[objects[r[0]].slots[r[1]].owner].definition.from_prelude
    ]
    if bad is None:  # no value to match: the first of the user's slots read
        return user[0] if user else None
    for o, s, v in user:
        if type(v) is type(bad) and v == bad:
            return o, s, v
    for o, s, v in user:
        if _contains(bad, v):
            return o, s, v
    for o, s, v in user:  # a number of the user's in the bad value: (0 1 1e20) -> 1e20
        if _shares_number(bad, v):
            return o, s, v
    return None


def _numbers(value: Value, budget: int = 1000) -> set[float]:
    out, stack = set(), [value]
    while stack and budget > 0:
        budget -= 1
        x = stack.pop()
        if isinstance(x, tuple):
            stack.extend(x)
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            out.add(float(x))
    return out


def _shares_number(bad: Value, v: Value) -> bool:
    """A number other than 0 and ±1 (which any template writes) in both."""
    return bool((_numbers(bad) & _numbers(v)) - {0.0, 1.0, -1.0})


def _contains(container: Value, part: Value, budget: int = 10_000) -> bool:
    stack = [container]
    while stack and budget > 0:
        budget -= 1
        x = stack.pop()
        if type(x) is type(part) and x == part:
            return True
        if isinstance(x, tuple):
            stack.extend(x)
    return False


def cycle_error(
    objects: dict[str, ResolvedObject],
    active: list[tuple[str, str]],
    key: tuple[str, str],
    at: Pos | None,
) -> Diagnostic:
    """`key` read again while `active` (the slots being evaluated, in order) holds it."""
    chain = active[active.index(key) :] + [key]
    text = " -> ".join(f"{o}.{s}" for o, s in chain)
    notes = tuple(
        Note(objects[o].slots[s].pos, f"'{s}' of '{o}' is defined here") for o, s in chain[:-1]
    )
    return error(f"slot depends on itself: {text}", at, *notes)


def missing_slot(
    objects: dict[str, ResolvedObject],
    reading: tuple[str, SlotDef] | None,
    obj: str,
    slot: str,
    at: Pos | None,
) -> Diagnostic:
    """`obj` has no slot `slot`, read at `at` while evaluating `reading` (the object and
    the SlotDef being evaluated, if any)."""
    od = objects[obj].definition
    if reading is not None and reading[0] == obj and reading[1].owner != obj:
        sd = reading[1]
        # An inherited expression reads a slot the user's object lacks: say so at
        # the user's object, at its likely misspelling when it has one.
        own = {n: s for n, s in objects[obj].slots.items() if s.owner == obj}
        close = close_matches(slot, own)
        reader = f"'{sd.name}' (inherited from '{sd.owner}')"
        message = f"'{obj}' has no slot '{slot}', which {reader} reads"
        notes = [Note(at, f"'{sd.name}' of '{sd.owner}' reads '{slot}' here")]
        if close:
            typo = own[close[0]]
            message += f"; its slot '{close[0]}' looks like a misspelling of '{slot}'"
            return error(message, typo.pos, *notes)
        return error(message, od.pos, *notes)
    hint = did_you_mean(slot, objects[obj].slots)
    return error(
        f"'{obj}' has no slot '{slot}'{hint}", at, Note(od.pos, f"'{obj}' is defined here")
    )
