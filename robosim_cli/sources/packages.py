"""Finding the files a URDF names: package://NAME/... (the user's --package-dir
and ROS_PACKAGE_PATH folders, the ROS packages below them by package.xml name,
the folders above the URDF, example-robot-data), and file:// URIs."""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path
from urllib.parse import unquote

from ..errors import Diagnostic
from ..language.record import FrozenRecord
from .source import RobotSource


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


class Crawl(FrozenRecord):
    """The ROS packages found below a folder: package.xml <name> -> folder; how
    many folders were read, and whether MAX_CRAWLED stopped the crawl. (A plain
    class, language/record.py.)"""

    __slots__ = FIELDS = ("found", "read", "stopped")

    def __init__(self, found: dict[str, Path], read: int, stopped: bool) -> None:
        self.found = found
        self.read = read
        self.stopped = stopped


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
PACKAGE_URI = "package://"


def file_uri_problem(uri: str) -> str | None:
    """Why a file:// mesh name is malformed, with the fix, or None. A file:// URI
    names an absolute path (file:///PATH, or file://localhost/PATH), as ROS tools
    read it; file://meshes/a.stl is not a path relative to anything. One that
    names no path at all (file://, file:///) is no file name (`no_file_name` of
    meshes), not malformed."""
    if not uri.startswith(FILE_URI):
        return None
    rest = uri[len(FILE_URI) :]
    if rest.startswith("/") or rest.startswith("localhost/") or rest in ("", "localhost"):
        return None
    return (
        f"mesh '{uri}' is a malformed file:// URI: file:// names an absolute path "
        "(file:///ABSOLUTE/PATH, as ROS tools read it), not one relative to the URDF; "
        "for a name relative to the URDF's "
        f'folder, write filename="{unquote(rest)}"'
    )


def file_uri_path(uri: str) -> Path | None:
    """The absolute path of a well-formed file:// mesh name, percent-decoded as ROS's
    resource retriever reads it (file:///a%20b.stl is "/a b.stl"); None for others."""
    if file_uri_problem(uri) is not None or not uri.startswith(FILE_URI):
        return None
    path = unquote(uri[len(FILE_URI) :].removeprefix("localhost"))
    return Path(path) if path.strip("/") else None  # file:/// names no file


def ros_package_path() -> list[Path]:
    """ROS_PACKAGE_PATH's folders (colon-separated, as ROS tools read it; empty
    entries and folders that do not exist are skipped), a relative one made absolute
    from the current folder (xacro's $(find NAME) text is read from the URDF's)."""
    value = os.environ.get("ROS_PACKAGE_PATH", "")
    return [Path.cwd() / p for p in value.split(os.pathsep) if p and Path(p).is_dir()]


def file_source(
    path: Path,
    text: str,
    user_dirs: tuple[Path, ...],
    warnings: tuple[Diagnostic, ...] = (),
    name: str | None = None,
    listing: str | None = None,
    args: tuple[str, ...] = (),
) -> RobotSource:
    """URDF text read from a file (a URDF, or a xacro file's expansion): relative
    names resolve from its folder, package:// names in the folders above it."""
    return RobotSource(
        name or path.stem,
        "urdf",
        text,
        path.parent.resolve(),
        package_dirs_for(path),
        None,
        path,
        user_dirs,
        warnings,
        listing,
        args,
    )
