"""Run-time values of the language (printer.py writes them back as text and JSON).

Numbers are Python int/float, strings are str, lists are tuples, nil is the
empty tuple. Names are `Symbol`s so that "arm1" (a string) and arm1 (a name)
stay different. A `Drawing` holds the primitives `command` and `mesh` make.
"""

from __future__ import annotations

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
    """A run-time error inside an expression; the evaluator adds where."""


def is_number(v: object) -> TypeGuard[int | float]:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def as_point(v: Value) -> Point | None:
    """(x y z) or (x y) (z = 0) as three floats; None for anything else."""
    if isinstance(v, tuple) and len(v) in (2, 3) and all(is_number(c) for c in v):
        return (float(v[0]), float(v[1]), float(v[2]) if len(v) == 3 else 0.0)
    return None
