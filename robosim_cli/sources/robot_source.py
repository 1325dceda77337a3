"""Robot sources: a frame program, a URDF file, or a robot of example-robot-data.

Every source becomes URDF text plus where its relative and package:// paths
resolve. Programs are compiled in memory; nothing is written.
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import tempfile
from collections.abc import Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import unquote

from ..errors import (
    CompileError,
    Diagnostic,
    Note,
    Pos,
    SourceError,
    UnknownNameError,
    UrdfLoadError,
    error,
    remember_source,
    warning,
)

if TYPE_CHECKING:
    import pinocchio as pin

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

    @property
    def urdf_file(self) -> Path | None:
        """The URDF file the text is (None for a program, compiled in memory)."""
        return self.path if self.kind != "program" else None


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
    spec: str, root: str | None = None, package_dirs: Sequence[Path] = (), programs: bool = True
) -> RobotSource:
    """SOURCE as the commands take it: FILE.lsp, FILE.urdf, a bare NAME of a local
    NAME.lsp or NAME.urdf, or a bundled robot name. `package_dirs` are the user's
    folders for package:// names (searched first, and for packages below them).
    Without `programs` (import reads URDFs) a bare NAME never means ./NAME.lsp."""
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
    ):
        if path.is_dir():
            raise SourceError("this is a directory, not a program or URDF file", Pos.of_file(spec))
        if not path.exists():
            raise SourceError("no such file", Pos.of_file(spec))
        if not path.is_file():
            raise SourceError("this is not a regular file", Pos.of_file(spec))
        if suffix == ".lsp":
            return _program(path, root, user_dirs)
        if suffix == ".urdf":
            return _urdf_file(path, user_dirs)
        raise SourceError(f"{spec}: a source is a .lsp program, a .urdf file or a robot name")
    robots = bundled_robots()
    if spec not in robots:
        raise UnknownNameError("robot", spec, robots, hint=" (robosim robots lists them)")
    return bundled_source(spec, user_dirs)


def bundled_source(name: str, user_package_dirs: tuple[Path, ...] = ()) -> RobotSource:
    """A robot of example-robot-data by its name in `bundled_robots()`."""
    p = bundled_robots()[name]
    text = p.read_text(encoding="utf-8")
    return RobotSource(name, "bundled", text, p.parent, package_dirs(), None, p, user_package_dirs)


def program_source(compiled: Compiled, name: str, base_dir: Path) -> RobotSource:
    """A compiled program as a source; its URDF's relative paths resolve from `base_dir`."""
    return RobotSource(name, "program", compiled.urdf.text, base_dir.resolve(), (), compiled)


def _program(path: Path, root: str | None, user_dirs: tuple[Path, ...]) -> RobotSource:
    from dataclasses import replace

    from ..model.compile import compile_file

    compiled = compile_file(path, out_dir=path.parent, root=root)
    src = program_source(compiled, path.stem, path.parent)
    return replace(src, path=path, user_package_dirs=user_dirs)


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
    return RobotSource(
        path.stem,
        "urdf",
        text,
        path.parent.resolve(),
        package_dirs_for(path),
        None,
        path,
        user_dirs,
        warnings,
    )


DECLARED_ENCODING = re.compile(rb"""^\s*<\?xml[^>]*\bencoding\s*=\s*["']([A-Za-z0-9._:-]+)["']""")


def _not_utf8_urdf(path: Path, exc: UnicodeDecodeError) -> Diagnostic:
    """The first byte that is not UTF-8, at its line and column (as for programs),
    and the encoding the file declares, when it declares another: urdfdom reads
    UTF-8 only."""
    from ..language.reader import _not_utf8

    found = _not_utf8(path, exc)
    data = exc.object if isinstance(exc.object, bytes) else b""
    declared = DECLARED_ENCODING.match(data[:200])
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


def package_dirs_for(path: Path) -> tuple[Path, ...]:
    """Folders where package:// names of a URDF file may resolve: package://NAME/...
    names a folder NAME somewhere above the file (or a folder above it is NAME)."""
    return tuple(list(path.resolve().parents)[:7])


# -- package:// names ------------------------------------------------------------------

PACKAGE_DEPTH = 5  # how deep below a user's folder packages are looked for
MAX_CRAWLED = 2000  # folders read below one user's folder at most (--package-dir / ...)
IGNORE_MARKERS = ("CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE")


def _package_name(manifest: Path) -> str | None:
    """The <name> of a ROS package.xml, or None."""
    import xml.etree.ElementTree as ET

    try:
        name = ET.parse(manifest).getroot().findtext("name")
    except (OSError, ET.ParseError):
        return None
    return name.strip() if name else None


@dataclass(frozen=True)
class Crawl:
    """The ROS packages found below a folder: package.xml <name> -> folder; how
    many folders were read, and whether MAX_CRAWLED stopped the crawl."""

    found: dict[str, Path]
    read: int
    stopped: bool


@lru_cache(maxsize=64)
def packages_under(folder: Path) -> Crawl:
    """ROS packages in and below `folder`, as rospack crawls: breadth first (the
    shallowest package of a name wins, then the first in sorted order), up to
    PACKAGE_DEPTH levels and MAX_CRAWLED folders; a package's own subfolders are
    not searched, nor hidden folders or those marked CATKIN_IGNORE, COLCON_IGNORE
    or AMENT_IGNORE. Each folder is read once (one directory listing)."""
    from collections import deque

    found: dict[str, Path] = {}
    queue = deque([(folder, 0)])
    read = 0
    while queue:
        if read >= MAX_CRAWLED:
            return Crawl(found, read, True)
        d, depth = queue.popleft()
        read += 1
        try:
            with os.scandir(d) as it:
                entries = list(it)
        except OSError:
            continue
        names = {e.name for e in entries}
        if "package.xml" in names:
            name = _package_name(d / "package.xml")
            if name:
                found.setdefault(name, d)
            continue
        if depth >= PACKAGE_DEPTH or any(m in names for m in IGNORE_MARKERS):
            continue
        subs = sorted(e.name for e in entries if not e.name.startswith(".") and _is_dir(e))
        queue.extend((d / sub, depth + 1) for sub in subs)
    return Crawl(found, read, False)


def _is_dir(entry: os.DirEntry[str]) -> bool:
    try:
        return entry.is_dir()
    except OSError:
        return False


def _named_one_level_down(folder: Path, name: str, rest: str) -> Path | None:
    """DIR/*/NAME/REST: a package folder called NAME one level below DIR (a
    ROS_PACKAGE_PATH of a workspace's src/ with repositories in it)."""
    for sub in _subfolders(folder):
        candidate = folder / sub / name / rest
        if candidate.is_file():
            return candidate
    return None


@lru_cache(maxsize=64)
def _subfolders(folder: Path) -> tuple[str, ...]:
    """The folder's subfolders that are not hidden, sorted (read once per run)."""
    try:
        with os.scandir(folder) as it:
            return tuple(sorted(e.name for e in it if not e.name.startswith(".") and _is_dir(e)))
    except OSError:
        return ()


def package_file(uri: str, src: RobotSource) -> Path | None:
    """The file a package://NAME/REST name means: in each of the user's folders
    DIR/NAME/REST, DIR/*/NAME/REST, or REST in a package NAME found below DIR by
    its package.xml (see `packages_under`); then in the source's own folders
    DIR/NAME/REST, or DIR/REST where DIR is the package NAME itself."""
    rest = uri.split("://", 1)[1].lstrip("/") if "://" in uri else uri
    name, _, inner = rest.partition("/")
    for d in src.user_package_dirs:
        if (d / rest).is_file():
            return d / rest
        if (below := _named_one_level_down(d, name, inner)) is not None:
            return below
        folder = packages_under(d.resolve()).found.get(name)
        if folder is not None and (folder / inner).is_file():
            return folder / inner
    for d in src.package_dirs:
        if (d / rest).is_file():
            return d / rest
        if (d / inner).is_file() and _package_name(d / "package.xml") == name:
            return d / inner
    return None


def package_search_text(src: RobotSource, uri: str = "package://NAME") -> str:
    """Where a package://NAME/... name was looked for, for a message."""
    rest = uri.split("://", 1)[1].lstrip("/") if "://" in uri else uri
    name = rest.partition("/")[0] or "NAME"
    parts = []
    for d in src.user_package_dirs:
        crawl = packages_under(d.resolve())
        how = (
            f"the crawl stopped after {crawl.read} folders: give --package-dir the "
            "folder that holds the package"
            if crawl.stopped
            else f"{crawl.read} folders read"
        )
        parts.append(
            f"{d / name}/..., {d / '*' / name}/... and the ROS packages below {d} by "
            f"package.xml name ({PACKAGE_DEPTH} levels deep at most; {how})"
        )
    if src.package_dirs:
        shown = ", ".join(str(d) for d in src.package_dirs)
        what = "the folders above the URDF" if src.kind == "urdf" else "example-robot-data"
        parts.append(f"{shown} ({what})")
    return "; ".join(parts) or "no folder (give --package-dir DIR or set ROS_PACKAGE_PATH)"


FILE_URI = "file://"


def file_uri_problem(uri: str) -> str | None:
    """Why a file:// mesh name is malformed, with the fix, or None. A file:// URI
    names an absolute path (file:///PATH, or file://localhost/PATH), as ROS tools
    read it; file://meshes/a.stl is not a path relative to anything."""
    if not uri.startswith(FILE_URI):
        return None
    rest = uri[len(FILE_URI) :]
    if rest.startswith("/") or rest.startswith("localhost/"):
        return None
    head = (
        f"mesh '{uri}' is a malformed file:// URI: file:// names an absolute path "
        "(file:///ABSOLUTE/PATH, as ROS tools read it)"
    )
    if rest in ("", "localhost"):
        return f"{head}, and this one names no file: write the mesh file's path after file://"
    return (
        f"{head}, not one relative to the URDF; for a name relative to the URDF's "
        f'folder, write filename="{unquote(rest)}"'
    )


def file_uri_path(uri: str) -> Path | None:
    """The absolute path of a well-formed file:// mesh name, percent-decoded as ROS's
    resource retriever reads it (file:///a%20b.stl is "/a b.stl"); None for others."""
    if file_uri_problem(uri) is not None or not uri.startswith(FILE_URI):
        return None
    rest = uri[len(FILE_URI) :]
    return Path(unquote(rest.removeprefix("localhost")))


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


# -- Pinocchio's model and urdfdom's reasons ---------------------------------------------


class UrdfRefusedError(UrdfLoadError):
    """Pinocchio refuses a URDF: urdfdom's reasons, one sentence each, located at
    the joint or link they name where the URDF is a file."""

    def __init__(self, source: str, reason: str, diagnostics: Sequence[Diagnostic]) -> None:
        super().__init__(source, reason)
        self._diagnostics = list(diagnostics)

    def diagnostics(self) -> list[Diagnostic]:
        return self._diagnostics or super().diagnostics()


def build_model(source: RobotSource, warnings: list[Diagnostic] | None = None) -> pin.Model:
    """Pinocchio model of the source's URDF; a bad URDF raises UrdfRefusedError
    with urdfdom's reasons, located. What urdfdom reports on a URDF that still
    loads is added to `warnings` (when given)."""
    import pinocchio as pin

    from .urdf_diagnostics import UrdfText

    located = UrdfText(source.urdf_text, source.urdf_file, source.name)
    own = source.kind != "program"  # a program's joints were checked by the compiler
    mimics: list[Diagnostic] = []
    if own:
        from .urdf_diagnostics import axis_errors, mimic_diagnostics

        mimics = mimic_diagnostics(located, shipped=source.kind == "bundled")
        diags = axis_errors(located) + [d for d in mimics if d.severity == "error"]
        if diags:
            reason = "; ".join(d.message.removeprefix(f"{located.label}: ") for d in diags)
            raise UrdfRefusedError(source.name, reason, diags)
    failure: Exception | None
    with captured_stderr() as err:
        try:
            model = pin.buildModelFromXML(source.urdf_text)
        except (ValueError, RuntimeError) as exc:
            failure = exc
        else:
            failure = None
    sentences = [(lv, t) for lv, t in urdfdom_sentences(err[0]) if lv != "info"]
    if failure is not None:
        from .urdf_diagnostics import refusal_diagnostics

        diags = refusal_diagnostics(located, sentences, str(failure))
        reason = "; ".join(s for _, s in sentences) or str(failure)
        raise UrdfRefusedError(source.name, reason, diags) from failure
    if warnings is not None:
        from .urdf_diagnostics import load_warnings, located_groups

        if sentences:
            warnings.extend(located_groups(located, sentences, "warning"))
        if own:
            warnings.extend(mimics)
            warnings.extend(load_warnings(located))
    return model


def urdfdom_sentences(stderr: str) -> list[tuple[str, str]]:
    """urdfdom's messages one by one, as (level, sentence): console_bridge writes
    "Error:   TEXT" then "at line N in FILE.cpp", which glued together read as
    one run-on line."""
    out: list[tuple[str, str]] = []
    for raw in stderr.splitlines():
        line = raw.strip()
        if not line or (line.startswith("at line ") and ".cpp" in line):
            continue
        level, sep, text = line.partition(":")
        if sep and level in ("Error", "Warning", "Info", "Debug"):
            # Info and Debug do not print by default; were they shown, they are not problems.
            if level in ("Error", "Warning"):
                out.append((level.lower(), " ".join(text.split())))
            else:
                out.append(("info", ""))
        elif out:  # a message that runs over several lines
            out[-1] = (out[-1][0], f"{out[-1][1]} {' '.join(line.split())}")
        else:
            out.append(("error", " ".join(line.split())))
    return out
