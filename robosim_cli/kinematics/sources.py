"""Robot sources: a frame program, a URDF file, or a robot of example-robot-data.

Every source becomes URDF text plus where its relative and package:// paths
resolve. Programs are compiled in memory; nothing is written.
"""

from __future__ import annotations

import importlib.metadata
import os
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import SourceError, UnknownNameError, UrdfLoadError

if TYPE_CHECKING:
    import pinocchio as pin

    from ..model.compile import Compiled


@dataclass(frozen=True)
class RobotSource:
    name: str
    kind: str  # "program", "urdf" or "bundled"
    urdf_text: str
    base_dir: Path  # relative mesh paths resolve from here
    package_dirs: tuple[Path, ...] = ()
    compiled: Compiled | None = None  # for programs


def robots_folder() -> Path:
    """example-robot-data's robots/ folder (the wheel ships data, no module)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise SourceError(
            "example-robot-data is not installed (pip install example-robot-data)"
        ) from exc
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


@lru_cache(maxsize=1)
def bundled_robots() -> dict[str, Path]:
    """Robot name -> URDF path; a name is the file's stem, with the description
    folder in front where two stems collide (two robots are called anymal)."""
    folder = robots_folder()
    paths = sorted(folder.rglob("*.urdf"))
    stems: dict[str, int] = {}
    for p in paths:
        stems[p.stem] = stems.get(p.stem, 0) + 1
    out: dict[str, Path] = {}
    for p in paths:
        package = p.relative_to(folder).parts[0]
        out[p.stem if stems[p.stem] == 1 else f"{package}/{p.stem}"] = p
    return out


def package_dirs() -> tuple[Path, ...]:
    # package://example-robot-data/robots/... resolves from the share/ folder.
    return (robots_folder().parent.parent,)


def resolve_source(spec: str, root: str | None = None) -> RobotSource:
    """SOURCE as the commands take it: FILE.lsp, FILE.urdf or a bundled robot name."""
    path = Path(spec)
    suffix = path.suffix.lower()
    if suffix in (".lsp", ".urdf") or path.is_file():
        if path.is_dir():
            raise SourceError(f"{spec} is a directory, not a program or URDF file")
        if not path.exists():
            raise SourceError(f"no such file: {spec}")
        if not path.is_file():
            raise SourceError(f"{spec} is not a regular file")
        if suffix == ".lsp":
            return _program(path, root)
        if suffix == ".urdf":
            return _urdf_file(path)
        raise SourceError(f"{spec}: a source is a .lsp program, a .urdf file or a robot name")
    robots = bundled_robots()
    if spec not in robots:
        raise UnknownNameError("robot", spec, robots, hint=" (robosim robots lists them)")
    return bundled_source(spec)


def bundled_source(name: str) -> RobotSource:
    """A robot of example-robot-data by its name in `bundled_robots()`."""
    p = bundled_robots()[name]
    return RobotSource(name, "bundled", p.read_text(encoding="utf-8"), p.parent, package_dirs())


def program_source(compiled: Compiled, name: str, base_dir: Path) -> RobotSource:
    """A compiled program as a source; its URDF's relative paths resolve from `base_dir`."""
    return RobotSource(name, "program", compiled.urdf.text, base_dir.resolve(), (), compiled)


def _program(path: Path, root: str | None) -> RobotSource:
    from ..model.compile import compile_file

    compiled = compile_file(path, out_dir=path.parent, root=root)
    return program_source(compiled, path.stem, path.parent)


def _urdf_file(path: Path) -> RobotSource:
    import xml.etree.ElementTree as ET

    from ..errors import CompileError, Pos, error, remember_source

    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SourceError(f"cannot read {path}: {exc}") from exc
    try:  # urdfdom says only "XML_ERROR_PARSING_TEXT"; the XML parser says where
        ET.fromstring(text)
    except ET.ParseError as exc:
        remember_source(str(path), text)
        line, col = exc.position
        reason = str(exc).split(":")[0]
        raise CompileError(
            [error(f"not well-formed XML: {reason}", Pos(str(path), line, col + 1))]
        ) from exc
    return RobotSource(path.stem, "urdf", text, path.parent.resolve(), package_dirs_for(path))


def package_dirs_for(path: Path) -> tuple[Path, ...]:
    """Folders where package:// names of a URDF file may resolve: package://NAME/...
    names a folder NAME somewhere above the file."""
    return tuple(list(path.resolve().parents)[:7])


@contextmanager
def captured_stderr():
    """Capture what C code writes to file descriptor 2 (urdfdom's reasons)."""
    captured: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = os.dup(2)
        os.dup2(tmp.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            captured.append(tmp.read().decode("utf-8", "replace"))


def build_model(source: RobotSource) -> pin.Model:
    """Pinocchio model of the source's URDF; a bad URDF raises UrdfLoadError with the reason."""
    import pinocchio as pin

    failure: Exception | None
    with captured_stderr() as err:
        try:
            model = pin.buildModelFromXML(source.urdf_text)
        except (ValueError, RuntimeError) as exc:
            failure = exc
        else:
            failure = None
    if failure is not None:
        reason = _reason(err[0]) or str(failure)
        raise UrdfLoadError(source.name, reason) from failure
    return model


def _reason(stderr: str) -> str:
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    keep = [ln.removeprefix("Error:").strip() for ln in lines if not ln.startswith("at line")]
    return " ".join(keep)
