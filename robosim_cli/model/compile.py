"""The compiler's stages chained: program file -> objects -> values -> robot -> URDF.

The CLI and the kinematics sources call these and nothing else of the compiler.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import Diagnostic
from ..language.program import LoadedProgram, load
from ..language.record import Record
from .robot import RobotSpec, build_robot
from .urdf import UrdfDocument, to_urdf


class Compiled(Record):
    """A program compiled (a plain class, language/record.py)."""

    __slots__ = FIELDS = ("loaded", "robot", "urdf")

    def __init__(self, loaded: LoadedProgram, robot: RobotSpec, urdf: UrdfDocument) -> None:
        self.loaded = loaded
        self.robot = robot
        self.urdf = urdf

    @property
    def warnings(self) -> list[Diagnostic]:
        """Every warning of the compile (what compile and check say)."""
        return [*self.loaded.program.warnings, *self.robot.warnings]

    @property
    def load_warnings(self) -> list[Diagnostic]:
        """The warnings a command that loads the program says: all but the one about
        mesh files kept as references (the drawing commands say their own, where
        they looked; the others read no mesh)."""
        from .mesh_files import reference_warning

        drawn = [p for lk in self.robot.links for p in (*lk.primitives, *lk.collisions)]
        references = reference_warning(drawn)
        return [d for d in self.warnings if d != references]

    @property
    def inputs(self) -> list[Path]:
        """Every file the compile read: the program, its includes, its mesh files."""
        meshes = [
            f
            for link in self.robot.links
            for p in (*link.primitives, *link.collisions)
            for f in p.input_files()
        ]
        return [*self.loaded.program.files, *meshes]


def compile_file(
    path: Path,
    out_dir: Path | None = None,
    root: str | None = None,
    absolute: bool = False,
    text: str | None = None,
) -> Compiled:
    """Compile a program; mesh paths in the URDF are relative to `out_dir` (default:
    the program's folder), or absolute. With `text`, that is the program, compiled
    as if it were the file at `path` (which need not exist)."""
    path = Path(path)
    loaded = load(path, text)
    robot = build_robot(loaded.objects, loaded.evaluator, root, path.stem, str(path))
    doc = to_urdf(robot, Path(out_dir) if out_dir is not None else path.parent, None, absolute)
    return Compiled(loaded, robot, doc)
