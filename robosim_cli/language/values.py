"""Run-time values of the language (printer.py writes them back as text and JSON).

Numbers are Python int/float, strings are str, lists are tuples, nil is the
empty tuple. Names are `Symbol`s so that "arm1" (a string) and arm1 (a name)
stay different. A `Drawing` holds the primitives `command` and `mesh` make.
"""

from __future__ import annotations

import math
import sys
from typing import TypeGuard, Union

from ..primitives import Point, Primitive
from .record import FrozenRecord


class Symbol(FrozenRecord):
    """A name as a value (a plain class, language/record.py)."""

    __slots__ = FIELDS = ("name",)

    def __init__(self, name: str) -> None:
        self.name = name

    def __str__(self) -> str:
        return self.name


NIL: tuple = ()
T = Symbol("t")


class Drawing(FrozenRecord):
    """The value of `(command ...)` / `(mesh ...)`: primitives in the object's D frame."""

    __slots__ = FIELDS = ("primitives",)

    def __init__(self, primitives: tuple[Primitive, ...]) -> None:
        self.primitives = primitives


class Radians(float):
    """An angle written `(rad X)` where a slot takes degrees: its value is X in
    degrees (what arithmetic and messages see), and it keeps X, so that robosim
    turns it back into exactly X radians (math.radians(math.degrees(x)) is not
    always x)."""

    rad: float

    def __new__(cls, rad: float) -> Radians:
        angle = super().__new__(cls, math.degrees(rad))
        angle.rad = float(rad)
        return angle


def radians_of(v: float) -> float:
    """An angle in degrees as radians: exactly X for a `(rad X)`."""
    return v.rad if isinstance(v, Radians) else math.radians(v)


Value = Union[int, float, str, Symbol, tuple, Drawing]


class LispError(Exception):
    """A run-time error inside an expression; the evaluator adds where.

    `value` is the offending value when one is to blame, so that an error inside
    an inherited expression can be reported at the slot that supplied it."""

    def __init__(self, message: str, value: Value | None = None) -> None:
        super().__init__(message)
        self.value = value


NUMBER_LIMIT = sys.float_info.max  # beyond a double every later step would overflow
MAX_VALUE_SIZE = 1_000_000  # atoms, list cells and string characters of one value


def check_value(v: Value, known: dict[int, tuple[tuple, int]] | None = None) -> None:
    """A value every later step can use: its numbers finite and within a double's
    range, its size (shared parts counted each time they are used) bounded.
    Iterative, and linear in the distinct parts: a value that shares one list
    2^40 times is measured without being flattened. `known` carries the sizes of
    lists measured before (each kept alive with its size, so its id stays its
    own): a big list passed from call to call is measured once."""
    size: dict[int, int] = {}
    if known:
        stack0: list[Value] = [v]
        while stack0:  # the known parts of v, found without walking them
            x = stack0.pop()
            if isinstance(x, tuple) and id(x) not in size:
                hit = known.get(id(x))
                if hit is not None and hit[0] is x:
                    size[id(x)] = hit[1]
                elif len(size) < 64:
                    stack0.extend(c for c in x if isinstance(c, tuple))
    stack: list[tuple[Value, bool]] = [(v, False)]
    while stack:
        x, done = stack.pop()
        if not isinstance(x, tuple):
            _check_atom(x)
            if isinstance(x, str) and len(x) > MAX_VALUE_SIZE:
                raise LispError(f"value too large (a string of {len(x):,} characters)")
            continue
        key = id(x)
        if not done:
            if key in size:
                continue
            size[key] = -1  # being measured
            stack.append((x, True))
            stack.extend((c, False) for c in x if c.__class__ is tuple and id(c) not in size)
            continue
        total = 1
        for c in x:  # the hot loop: a flat list of a million atoms is common
            kind = c.__class__
            if kind is tuple:
                total += size[id(c)]
            elif kind is float:
                total += 1
                if not -NUMBER_LIMIT <= c <= NUMBER_LIMIT:  # NaN fails too
                    _check_atom(c)
            elif kind is int:
                total += 1
                if c > NUMBER_LIMIT or c < -NUMBER_LIMIT:
                    _check_atom(c)
            elif kind is str:
                total += len(c) + 1
            else:
                total += 1
                _check_atom(c)
        if total > MAX_VALUE_SIZE:
            raise LispError(
                f"value too large (more than {MAX_VALUE_SIZE:,} elements and characters)"
            )
        size[key] = total
        if known is not None and total > 1000:
            known[key] = (x, total)


def _atom_size(x: Value) -> int:
    return len(x) + 1 if isinstance(x, str) else 1


def _check_atom(x: Value) -> None:
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        if isinstance(x, float) and not math.isfinite(x):
            raise LispError(f"a non-finite number ({x})")
        if abs(x) > NUMBER_LIMIT:
            raise LispError("a number too large (the limit is about 1e308)")


def is_number(v: object) -> TypeGuard[int | float]:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def as_point(v: Value) -> Point | None:
    """(x y z) or (x y) (z = 0) as three floats; None for anything else."""
    if isinstance(v, tuple) and len(v) in (2, 3) and all(is_number(c) for c in v):
        return (float(v[0]), float(v[1]), float(v[2]) if len(v) == 3 else 0.0)
    return None


def drawings_in(v: Value) -> list[Drawing] | None:
    """The drawings in a value (a drawing, or lists of drawings), else None. Iterative."""
    out: list[Drawing] = []
    stack = [v]
    while stack:
        x = stack.pop()
        if isinstance(x, Drawing):
            out.append(x)
        elif isinstance(x, tuple) and x:
            stack.extend(reversed(x))
        else:
            return None
    return out
