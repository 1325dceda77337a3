"""Values written back: as the language writes them (messages, `show`), as JSON
(`show --format json`), and what kind of value each is (for messages)."""

from __future__ import annotations

from .values import NIL, Drawing, Radians, Symbol, Value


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


MESSAGE_CHARS = 240  # a value quoted in a message is cut here, with "..."


def to_lisp(v: Value, max_chars: int | None = MESSAGE_CHARS) -> str:
    """A value printed back as the language writes it; iterative, and cut after
    `max_chars` characters (None: in full; values are bounded in size anyway)."""
    out: list[str] = []
    length = 0
    stack: list[object] = [v]
    while stack:
        x = stack.pop()
        if isinstance(x, _Text):
            piece = x.text
        elif isinstance(x, tuple):
            if not x:
                piece = "nil"
            else:
                stack.append(_CLOSE)
                for k in range(len(x) - 1, -1, -1):
                    stack.append(x[k])
                    if k:
                        stack.append(_SPACE)
                piece = "("
        else:
            piece = _atom(x)  # type: ignore[arg-type]
        out.append(piece)
        length += len(piece)
        if max_chars is not None and length > max_chars:
            return "".join(out)[:max_chars] + "..."
    return "".join(out)


class _Text:
    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text


_CLOSE, _SPACE = _Text(")"), _Text(" ")


def _atom(v: Value) -> str:
    if isinstance(v, str):
        escaped = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return '"' + escaped.replace("\t", "\\t") + '"'
    if isinstance(v, Radians):
        return f"(rad {v.rad!r})"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, Drawing):
        return " ".join(p.described() for p in v.primitives) or "nil"
    return str(v)


def to_json(v: Value) -> object:
    """A value as JSON data: lists, numbers, strings, {"name": ...} for names, and
    the primitives of drawings. Iterative."""
    root: list[object] = []
    stack: list[tuple[Value, list[object]]] = [(v, root)]
    while stack:
        x, into = stack.pop()
        if isinstance(x, tuple):
            items: list[object] = []
            into.append(items)
            stack.extend((c, items) for c in reversed(x))
        elif isinstance(x, Symbol):
            into.append({"name": x.name})
        elif isinstance(x, Drawing):
            into.append([p.json() for p in x.primitives])
        else:
            into.append(x)
    return root[0]
