"""Run-time values of the language.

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


def kind_of(v: Value) -> str:
    """What a value is, for messages: 'an integer', 'a list', ..."""
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, int):
        return "an integer"
    if isinstance(v, float):
        return "a real"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, Symbol):
        return "a name"
    if isinstance(v, Drawing):
        return "a drawing"
    return "nil" if v == NIL else "a list"


def to_lisp(v: Value) -> str:
    """A value printed back as the language writes it."""
    if isinstance(v, tuple):
        return "nil" if not v else "(" + " ".join(to_lisp(x) for x in v) + ")"
    if isinstance(v, str):
        escaped = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return '"' + escaped.replace("\t", "\\t") + '"'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, Drawing):
        return " ".join(p.describe() for p in v.primitives) or "nil"
    return str(v)


def to_json(v: Value) -> object:
    if isinstance(v, tuple):
        return [to_json(x) for x in v]
    if isinstance(v, Symbol):
        return {"name": v.name}
    if isinstance(v, Drawing):
        return [p.to_json() for p in v.primitives]
    return v
