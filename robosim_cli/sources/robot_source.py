"""Robot sources: a frame program, a URDF file, or a robot of example-robot-data.

Every source becomes URDF text plus where its relative and package:// paths
resolve. Programs are compiled in memory; nothing is written.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import (
    CompileError,
    Diagnostic,
    Note,
    Pos,
    SourceError,
    UnknownNameError,
    error,
    remember_source,
    warning,
)
from .packages import file_source
from .source import RobotSource
from .urdf_xml import first_element

if TYPE_CHECKING:
    from ..model.compile import Compiled


ROBOTS_DATA = "cmeel.prefix/share/example-robot-data/robots"  # in the wheel's site-packages


@lru_cache(maxsize=1)
def robots_folder() -> Path:
    """example-robot-data's robots/ folder (the wheel ships data, no module): looked
    for beside the installed packages first (a few stat calls), then asked of
    importlib.metadata (some 30 ms of imports)."""
    import sys

    for entry in sys.path:
        folder = Path(entry or ".") / ROBOTS_DATA
        if entry and folder.is_dir():
            return folder
    import importlib.metadata  # here: a program or URDF file never pays for it

    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise SourceError(
            "example-robot-data is not installed (pip install example-robot-data)"
        ) from exc
    return Path(str(dist.locate_file(ROBOTS_DATA)))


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


LOCAL_SUFFIXES = (".lsp", ".urdf")


def local_file(
    spec: str, folder: Path | None = None, suffixes: tuple[str, ...] = LOCAL_SUFFIXES
) -> Path | None:
    """The local NAME.lsp (or else NAME.urdf) a bare name means, when there is one:
    a local file wins over a bundled robot of the same name. `suffixes`: the kinds
    of local file that count."""
    path = Path(spec)
    if path.suffix.lower() in LOCAL_SUFFIXES or path.is_file() or not spec.strip():
        return None
    for suffix in suffixes:
        candidate = (folder or Path()) / f"{spec}{suffix}"
        if candidate.is_file():
            return candidate if folder is not None else Path(f"{spec}{suffix}")
    return None


def resolve_source(
    spec: str,
    root: str | None = None,
    package_dirs: Sequence[Path] = (),
    programs: bool = True,
    xacro_args: Mapping[str, str] | None = None,
) -> RobotSource:
    """SOURCE as the commands take it: FILE.lsp, FILE.urdf, FILE.xacro (expanded by
    xacro with `xacro_args`, its defaults for the others), a bare NAME of a local
    NAME.lsp or NAME.urdf, or a bundled robot name. `package_dirs` are the user's
    folders for package:// names and xacro's $(find) (searched first, and for
    packages below them). Without `programs` (import reads URDFs) a bare NAME never
    means ./NAME.lsp."""
    from .xacro_source import is_xacro, xacro_source

    local = local_file(spec, suffixes=LOCAL_SUFFIXES if programs else (".urdf",))
    path = local if local is not None else Path(spec)
    suffix = path.suffix.lower()
    user_dirs = tuple(Path(d) for d in package_dirs)
    # a name with a folder in it (./x, /dev/zero) is a path, unless it is the name of a
    # bundled robot (anymal_b_simple_description/anymal) and no such file is here
    looks_like_path = ("/" in spec or spec.startswith(".")) and not (
        not path.exists() and spec in bundled_robots()
    )
    # a folder of that name is told as one, unless a bundled robot has the name
    is_folder = path.is_dir() and spec not in bundled_robots()
    if (
        local is not None
        or suffix in LOCAL_SUFFIXES
        or looks_like_path
        or path.is_file()
        or is_folder
        or is_xacro(spec)
    ):
        if path.is_dir():
            raise SourceError("this is a directory, not a program or URDF file", Pos.of_file(spec))
        if not path.exists():
            raise SourceError("no such file", Pos.of_file(spec))
        if not path.is_file():
            raise SourceError("this is not a regular file", Pos.of_file(spec))
        if suffix == ".lsp":
            return _program(path, root, user_dirs)
        if is_xacro(str(path)):
            return xacro_source(path, xacro_args or {}, user_dirs)
        if suffix == ".urdf" or first_element(path) == "robot":  # a URDF by its content
            return _urdf_file(path, user_dirs)
        raise SourceError(
            f"{spec}: a source is a .lsp program, a URDF (FILE.urdf, or a file whose first "
            "element is <robot>), a FILE.xacro or a robot name"
        )
    robots = bundled_robots()
    if spec not in robots:
        raise UnknownNameError("robot", spec, robots, hint=" (robosim robots lists them)")
    return bundled_source(spec, user_dirs)


def bundled_source(name: str, user_package_dirs: tuple[Path, ...] = ()) -> RobotSource:
    """A robot of example-robot-data by its name in `bundled_robots()`."""
    p = bundled_robots()[name]
    text = p.read_text(encoding="utf-8")
    return RobotSource(name, "bundled", text, p.parent, package_dirs(), None, p, user_package_dirs)


def program_source(
    compiled: Compiled,
    name: str,
    base_dir: Path,
    path: Path | None = None,
    user_package_dirs: tuple[Path, ...] = (),
) -> RobotSource:
    """A compiled program as a source; its URDF's relative paths resolve from `base_dir`."""
    text, folder = compiled.urdf.text, base_dir.resolve()
    return RobotSource(name, "program", text, folder, (), compiled, path, user_package_dirs)


def _program(path: Path, root: str | None, user_dirs: tuple[Path, ...]) -> RobotSource:
    from ..model.compile import compile_file

    compiled = compile_file(path, out_dir=path.parent, root=root)
    return program_source(compiled, path.stem, path.parent, path, user_dirs)


def _urdf_file(path: Path, user_dirs: tuple[Path, ...] = ()) -> RobotSource:
    import xml.etree.ElementTree as ET

    from .urdf_xml import namespace_problem

    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise CompileError([_not_utf8_urdf(path, exc)]) from exc
    except OSError as exc:
        raise SourceError(f"cannot read {path}: {exc}") from exc
    remember_source(str(path), text)
    warnings: tuple[Diagnostic, ...] = ()
    try:  # urdfdom says only "XML_ERROR_PARSING_TEXT"; the XML parser says where
        problem = namespace_problem(text)
    except ET.ParseError as exc:
        line, col = exc.position
        reason = _expat_reason(exc)
        raise CompileError(
            [error(f"not well-formed XML: {reason}", Pos(str(path), line, col + 1))]
        ) from exc
    if problem is not None:
        line, col = problem.position
        reason = _expat_reason(problem)
        warnings = (
            warning(
                f"XML namespaces: {reason}; read on without namespace checks, as "
                "Pinocchio and ROS tools (urdfdom) do",
                Pos(str(path), line, col + 1),
            ),
        )
    return file_source(path, text, user_dirs, warnings)


# compiled when first used (re caches it), not at start-up
DECLARED_ENCODING = rb"""^\s*<\?xml[^>]*\bencoding\s*=\s*["']([A-Za-z0-9._:-]+)["']"""


def _not_utf8_urdf(path: Path, exc: UnicodeDecodeError) -> Diagnostic:
    """The first byte that is not UTF-8, at its line and column (as for programs),
    and the encoding the file declares, when it declares another: urdfdom reads
    UTF-8 only."""
    from ..language.reader import _not_utf8

    found = _not_utf8(path, exc)
    data = exc.object if isinstance(exc.object, bytes) else b""
    declared = re.match(DECLARED_ENCODING, data[:200])
    if declared is None or declared.group(1).decode().lower().replace("_", "-") in UTF8_NAMES:
        return found
    name = declared.group(1).decode()
    note = Note(
        None,
        f"the file declares encoding {name!r}, but URDF readers (urdfdom, robosim) read "
        f"UTF-8 only: convert it, e.g. iconv -f {name} -t UTF-8, and declare UTF-8",
    )
    return Diagnostic(found.severity, found.message, found.pos, (*found.notes, note))


UTF8_NAMES = ("utf-8", "utf8")


def _expat_reason(exc: Exception) -> str:
    """The XML parser's reason from its error code (not from its message text)."""
    from xml.parsers.expat import ErrorString

    code = getattr(exc, "code", None)
    return ErrorString(code) if isinstance(code, int) and code else "not well-formed"


MAX_LISTED = 20  # programs named in a message at most


def folder_program(folder: Path) -> tuple[str | None, str]:
    """The program a command without SOURCE uses: the one .lsp file in `folder`, or
    robot.lsp among several, and why; (None, the problem) when there is none."""
    programs = sorted(p.name for p in folder.glob("*.lsp") if p.is_file())
    listed = ", ".join(programs[:MAX_LISTED]) + (
        f", ... ({len(programs) - MAX_LISTED} more)" if len(programs) > MAX_LISTED else ""
    )
    if len(programs) == 1:
        return programs[0], "the one program in the current folder"
    if "robot.lsp" in programs:
        return "robot.lsp", f"of the {len(programs)} programs here: {listed}"
    if not programs:
        return None, (
            "no SOURCE given and no .lsp program in the current folder; give a .lsp "
            "program, a .urdf file or a robot name (robosim robots lists them)"
        )
    return None, (
        f"no SOURCE given and {len(programs)} programs in the current folder, none "
        f"of them robot.lsp: {listed}; name one"
    )
