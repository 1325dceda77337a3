"""The stages chained: program file -> frames -> values -> tree -> URDF.

Each function here only composes stages; the CLI calls these and nothing else
of the compiler.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .errors import Diagnostic
from .evaluator import Evaluator
from .frames import Program, ResolvedFrame, load_program, resolve_inheritance
from .tree import RobotSpec, build_tree
from .urdf import UrdfDocument, to_urdf


@dataclass
class Frames:
    program: Program
    frames: dict[str, ResolvedFrame]
    evaluator: Evaluator


@dataclass
class Compiled:
    frames: Frames
    robot: RobotSpec
    urdf: UrdfDocument

    @property
    def warnings(self) -> list[Diagnostic]:
        return [*self.frames.program.warnings, *self.robot.warnings]


def load_frames(path: Path) -> Frames:
    program = load_program(path)
    frames = resolve_inheritance(program)
    return Frames(program, frames, Evaluator(frames))


def compile_file(path: Path, out_dir: Path | None = None, root: str | None = None) -> Compiled:
    """Compile a program; mesh paths in the URDF are relative to `out_dir`."""
    path = Path(path)
    loaded = load_frames(path)
    robot = build_tree(loaded.frames, loaded.evaluator, root=root, name=path.stem)
    doc = to_urdf(robot, Path(out_dir) if out_dir is not None else path.parent)
    return Compiled(loaded, robot, doc)
