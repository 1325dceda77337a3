"""Which of the user's slots an error inside an inherited expression is blamed on:
the one whose value is the offending value, or holds it, or shares a number with it."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .values import Value

if TYPE_CHECKING:
    from .objects import ResolvedObject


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
