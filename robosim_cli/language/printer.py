"""Values written back: as the language writes them (messages, `show`), as JSON
(`show --format json`), and what kind of value each is (for messages)."""

from __future__ import annotations

from .values import NIL, Drawing, Symbol, Value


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
