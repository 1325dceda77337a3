"""`RobotSource`: a robot as it comes in (a program, a URDF file, a bundled
robot), as URDF text plus where its relative and package:// paths resolve."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import Diagnostic
from ..language.record import FrozenRecord

if TYPE_CHECKING:
    from ..model.compile import Compiled


class RobotSource(FrozenRecord):
    """A robot as it comes in (a plain class, language/record.py)."""

    __slots__ = FIELDS = (
        "name",
        "kind",
        "urdf_text",
        "base_dir",
        "package_dirs",
        "compiled",
        "path",
        "user_package_dirs",
        "warnings",
        "listing",
        "args",
    )

    def __init__(
        self,
        name: str,
        kind: str,
        urdf_text: str,
        base_dir: Path,
        package_dirs: tuple[Path, ...] = (),
        compiled: Compiled | None = None,
        path: Path | None = None,
        user_package_dirs: tuple[Path, ...] = (),
        warnings: tuple[Diagnostic, ...] = (),
        listing: str | None = None,
        args: tuple[str, ...] = (),
    ) -> None:
        self.name = name
        self.kind = kind  # "program", "urdf" or "bundled"
        self.urdf_text = urdf_text
        self.base_dir = base_dir  # relative mesh paths resolve from here
        # package://NAME/... is DIR/NAME/... (or DIR is NAME)
        self.package_dirs = package_dirs
        self.compiled = compiled  # for programs
        self.path = path  # the file read (program, URDF file, bundled URDF)
        # Folders the user named (--package-dir, ROS_PACKAGE_PATH), searched first and
        # also for packages below them by their package.xml name.
        self.user_package_dirs = user_package_dirs
        self.warnings = warnings  # reading the source went on past these
        # The name the text's lines are told under when the text is no file of its own
        # (a xacro file's expansion: its lines are not the xacro file's).
        self.listing = listing
        self.args = args  # the xacro args it was expanded with, as name:=value

    @property
    def urdf_file(self) -> Path | None:
        """The URDF file the text is (None for a program, compiled in memory, and
        for a xacro file's expansion)."""
        return self.path if self.kind != "program" and self.listing is None else None
