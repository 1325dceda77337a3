"""A program read, its objects resolved, ready to evaluate: what the model stage
and `robosim show` start from."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .evaluator import Evaluator
from .objects import Program, ResolvedObject, load_program, resolve_inheritance


@dataclass
class LoadedProgram:
    program: Program
    objects: dict[str, ResolvedObject]
    evaluator: Evaluator


def load(path: Path, text: str | None = None) -> LoadedProgram:
    """Read `path` and its includes (with the prelude), resolve inheritance; with
    `text`, that is the program at `path`."""
    program = load_program(Path(path), text=text)
    objects = resolve_inheritance(program)
    return LoadedProgram(program, objects, Evaluator(objects))
