"""The first line `robosim import` writes: which URDF a program was imported from.

`; robosim import of "/abs/path/robot.urdf"` (the path JSON-quoted, so any name
fits on one line); for a xacro file, the args it was expanded with follow:
`; robosim import of "/abs/path/robot.urdf.xacro" --arg reach:=0.7`. `robosim
compile` reads it and refuses to write over that file: `robosim import robot.urdf
&& robosim compile robot.lsp` would otherwise replace the user's original with
the round trip. Deleting the line lifts the refusal.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import CompileError, Pos, error

MARKER = "; robosim import of "


def marker_line(urdf: Path, args: tuple[str, ...] = ()) -> str:
    """The line; `args` (name:=value) JSON-quoted where a shell would need quotes."""
    import json  # here, not at start-up: every compile imports this module

    quoted = (a if PLAIN_ARG.fullmatch(a) else json.dumps(a) for a in args)
    return MARKER + json.dumps(str(urdf.resolve())) + "".join(f" --arg {a}" for a in quoted)


PLAIN_ARG = re.compile(r"[\w.,:=/+@%-]+")


def imported_from(program: Path) -> Path | None:
    """The URDF the program's first line names, or None (no such line, unreadable)."""
    try:
        with open(program, "rb") as fh:
            first = fh.readline(8192)
    except OSError:
        return None  # the compile itself says what is wrong with the file
    line = first.decode("utf-8", "replace").rstrip("\r\n")
    if not line.startswith(MARKER):
        return None
    import json

    try:
        name, _ = json.JSONDecoder().raw_decode(line[len(MARKER) :])  # then args, maybe
    except ValueError:
        return None
    return Path(name) if isinstance(name, str) and name else None


def refuse_import_source(program: Path, out: Path | None) -> None:
    """An output that is the URDF `program` was imported from is refused."""
    source = imported_from(program)
    if source is None or out is None:
        return
    try:
        same = out.resolve() == source.resolve()
    except (OSError, ValueError):
        return
    if same:
        message = (
            f"{out} is the URDF this program was imported from: compiling over it would "
            "replace the original; choose another output with -o, or delete this line "
            "to allow it"
        )
        raise CompileError([error(message, Pos(str(program), 1, 1))])
