"""`RobotSource`: a robot as it comes in (a program, a URDF file, a bundled
robot), as URDF text plus where its relative and package:// paths resolve."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import Diagnostic

if TYPE_CHECKING:
    from ..model.compile import Compiled


@dataclass(frozen=True)
class RobotSource:
    name: str
    kind: str  # "program", "urdf" or "bundled"
    urdf_text: str
    base_dir: Path  # relative mesh paths resolve from here
    package_dirs: tuple[Path, ...] = ()  # package://NAME/... is DIR/NAME/... (or DIR is NAME)
    compiled: Compiled | None = None  # for programs
    path: Path | None = None  # the file read (program, URDF file, bundled URDF)
    # Folders the user named (--package-dir, ROS_PACKAGE_PATH), searched first and
    # also for packages below them by their package.xml name.
    user_package_dirs: tuple[Path, ...] = ()
    warnings: tuple[Diagnostic, ...] = ()  # reading the source went on past these
    # The name the text's lines are told under when the text is no file of its own
    # (a xacro file's expansion: its lines are not the xacro file's).
    listing: str | None = None
    args: tuple[str, ...] = ()  # the xacro args it was expanded with, as name:=value

    @property
    def urdf_file(self) -> Path | None:
        """The URDF file the text is (None for a program, compiled in memory, and
        for a xacro file's expansion)."""
        return self.path if self.kind != "program" and self.listing is None else None
