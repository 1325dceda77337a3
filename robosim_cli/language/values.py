"""Run-time values of the language (printer.py writes them back as text and JSON).

Numbers are Python int/float, strings are str, lists are tuples, nil is the
empty tuple. Names are `Symbol`s so that "arm1" (a string) and arm1 (a name)
stay different. A `Drawing` holds the primitives `command` and `mesh` make.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import TypeGuard, Union

from ..primitives import Point, Primitive


@dataclass(frozen=True, slots=True)
class Symbol:
    name: str

    def __str__(self) -> str:
        return self.name


NIL: tuple = ()
T = Symbol("t")


@dataclass(frozen=True)
class Drawing:
    """The value of `(command ...)` / `(mesh ...)`: primitives in the object's D frame."""

    primitives: tuple[Primitive, ...]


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


def check_value(v: Value) -> None:
    """A value every later step can use: its numbers finite and within a double's
    range, its size (shared parts counted each time they are used) bounded.
    Iterative, and linear in the distinct parts: a value that shares one list
    2^40 times is measured without being flattened."""
    size: dict[int, int] = {}
    stack: list[tuple[Value, bool]] = [(v, False)]
    while stack:
        x, done = stack.pop()
        if isinstance(x, tuple):
            key = id(x)
            if key in size and not done:
                continue
            if not done:
                size[key] = -1  # being measured
                stack.append((x, True))
                stack.extend((c, False) for c in x if isinstance(c, tuple) and id(c) not in size)
                for c in x:
                    if not isinstance(c, tuple):
                        _check_atom(c)
                continue
            total = 1
            for c in x:
                total += size[id(c)] if isinstance(c, tuple) else _atom_size(c)
                if total > MAX_VALUE_SIZE:
                    raise LispError(
                        f"value too large (more than {MAX_VALUE_SIZE:,} elements and characters)"
                    )
            size[key] = total
        else:
            _check_atom(x)
            if isinstance(x, str) and len(x) > MAX_VALUE_SIZE:
                raise LispError(f"value too large (a string of {len(x):,} characters)")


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
