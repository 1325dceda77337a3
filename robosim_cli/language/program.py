"""A program read, its objects resolved, ready to evaluate: what the model stage
and `robosim show` start from."""

from __future__ import annotations

from pathlib import Path

from .evaluator import Evaluator
from .objects import Program, ResolvedObject, load_program, resolve_inheritance
from .record import Record


class LoadedProgram(Record):
    __slots__ = FIELDS = ("program", "objects", "evaluator")

    def __init__(
        self, program: Program, objects: dict[str, ResolvedObject], evaluator: Evaluator
    ) -> None:
        self.program = program
        self.objects = objects
        self.evaluator = evaluator


def load(path: Path, text: str | None = None) -> LoadedProgram:
    """Read `path` and its includes (with the prelude), resolve inheritance; with
    `text`, that is the program at `path`."""
    program = load_program(Path(path), text=text)
    objects = resolve_inheritance(program)
    return LoadedProgram(program, objects, Evaluator(objects))
