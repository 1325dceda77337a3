"""Finding a URDF's mesh files: package:// and file:// names and paths relative
to the URDF, where robosim looked when one is missing (one warning, a note at
each <mesh>), and the list of files a source reads (which no output may
overwrite). Drawing, export, ik and the viewer all ask here."""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from ..errors import Diagnostic, Note, Pos, format_diagnostic
from ..language.record import FrozenRecord
from .packages import (
    FILE_URI,
    PACKAGE_URI,
    file_uri_path,
    file_uri_problem,
    package_file,
    package_search_text,
)
from .source import RobotSource


class MissingMesh(FrozenRecord):
    """A URDF visual's mesh that was left out: its name, where robosim looked (or
    why it did not read it), the <mesh> element (when the URDF is a file), and why:
    "not found", "not a file" (a folder, a FIFO...), "unsupported" (a URI scheme
    robosim does not read) or "unnamed" (no file name). (A plain class,
    language/record.py.)"""

    __slots__ = FIELDS = ("filename", "looked", "pos", "kind")

    def __init__(
        self, filename: str, looked: str, pos: Pos | None = None, kind: str = "not found"
    ) -> None:
        self.filename = filename
        self.looked = looked
        self.pos = pos
        self.kind = kind

    @property
    def note(self) -> str:
        """What is wrong with this one <mesh>, for a note at its line."""
        if self.kind == "unnamed":
            return self.looked or "a <mesh> without a file name"
        if self.kind == "unsupported":
            return f"{SCHEMES_READ}; {self.filename!r} is left out"
        if self.kind == "not a file":
            return f"mesh {self.filename!r}: {self.looked}"
        return f"mesh {self.filename!r} not found"


SCHEMES_READ = "robosim reads file:// and package:// names and plain paths"

URI_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]+://")  # 2+ letters: C://x is a path

MAX_NOTES = 8  # <mesh> elements located in one warning at most


def source_inputs(src: RobotSource) -> list[Path]:
    """Every file the source reads: a program with its includes and meshes, or a
    URDF file with its meshes (no output may overwrite one)."""
    files = list(src.compiled.inputs) if src.compiled is not None else []
    if src.urdf_file is not None:
        files.append(src.urdf_file)
    return files + mesh_inputs(src)


def mesh_inputs(src: RobotSource) -> list[Path]:
    """Every mesh file drawing the source reads, found without reading them (an
    output must not overwrite one)."""
    if src.compiled is not None:
        return [
            f
            for link in src.compiled.robot.links
            for p in (*link.primitives, *link.collisions)
            for f in p.input_files()
        ]
    from ..sources.urdf_xml import urdf_root

    found = []
    for link in urdf_root(src.urdf_text).iter("link"):
        for mesh in link.findall("visual/geometry/mesh"):
            path = resolve_mesh_path(mesh.get("filename", ""), src)
            if path is not None:
                found.append(path)
    return found


def resolve_mesh_path(filename: str, src: RobotSource) -> Path | None:
    """A URDF mesh filename as a file: package:// (also package:/// as seen in
    example-robot-data; see `package_file` for where it looks), file:// (percent-
    decoded) or relative to the URDF's folder; None when there is no such file."""
    found = find_mesh(filename, src)
    return found if isinstance(found, Path) else None


def find_mesh(filename: str, src: RobotSource, pos: Pos | None = None) -> Path | MissingMesh:
    """The file a URDF mesh filename names, or why there is none (at `pos`, the
    <mesh> element). The path is kept as written, not resolved: a symlink
    link.stl -> a file without suffix is read as the .stl its name says."""
    if (unnamed := no_file_name(filename)) is not None:
        return MissingMesh(filename, unnamed, pos, "unnamed")
    if filename.startswith(PACKAGE_URI):
        found = package_file(filename, src)
        return (
            found if found is not None else MissingMesh(filename, where_looked(filename, src), pos)
        )
    if filename.startswith("file://"):
        absolute = file_uri_path(filename)  # None for a malformed one (an error when drawn)
        if absolute is None:
            return MissingMesh(filename, where_looked(filename, src), pos)
        p = absolute
    elif URI_SCHEME.match(filename):
        return MissingMesh(filename, SCHEMES_READ, pos, "unsupported")
    else:
        p = Path(filename)
        if not p.is_absolute():
            p = src.base_dir / p
    try:
        if p.is_file():
            return p
        what = "a folder" if p.is_dir() else "not a regular file" if p.exists() else None
    except OSError as exc:  # a name the file system refuses (too long, ...)
        return MissingMesh(filename, f"{p}: {exc.strerror}", pos, "not a file")
    if what is not None:
        return MissingMesh(filename, f"{p} is {what}", pos, "not a file")
    return MissingMesh(filename, where_looked(filename, src), pos)


def no_file_name(filename: str) -> str | None:
    """What is wrong with a mesh name that names no file, or None for one that
    does: an empty name, a file:// URI without a path (file://, file:///,
    file://localhost/) or a package:// name without a package (package://).
    One finding everywhere: check and import refuse it at the <mesh>, the
    drawing commands leave it out (no folder to point them at finds it)."""
    name = filename.strip()
    if not name:
        return "a <mesh> without a file name"
    if name.startswith(FILE_URI) and not name[len(FILE_URI) :].removeprefix("localhost").strip("/"):
        return f"mesh {filename!r} has no file name (file:///ABSOLUTE/PATH names one)"
    if name.startswith(PACKAGE_URI) and not name[len(PACKAGE_URI) :].strip("/"):
        return f"mesh {filename!r} has no file name (package://NAME/PATH names one)"
    return None


def where_looked(filename: str, src: RobotSource) -> str:
    if filename.startswith("package://"):
        return f"package:// names looked for in {package_search_text(src, filename)}"
    if filename.startswith("file://"):
        absolute = file_uri_path(filename)
        if absolute is None:  # malformed: file_uri_problem says why
            return file_uri_problem(filename) or f"{filename} is a malformed file:// URI"
        return f"{filename} names the path {absolute}"
    if Path(filename).is_absolute():
        return "an absolute path"
    return f"relative names looked for in {src.base_dir}"


def missing_text(missing: Sequence[MissingMesh], shown: int = 3) -> str:
    """'2 meshes not found (1 file: a.stl); package:// names looked for in ...',
    and the meshes left out for other reasons (a folder, a URI scheme robosim
    does not read, no file name)."""
    parts = []
    for kind in ("not found", "not a file", "unsupported", "unnamed"):
        some = [m for m in missing if m.kind == kind]
        if not some:
            continue
        meshes = "1 mesh" if len(some) == 1 else f"{len(some)} meshes"
        if kind == "unnamed":
            parts.append(f"{meshes} without a file name")
            continue
        names = list(dict.fromkeys(m.filename for m in some))
        listed = ", ".join(names[:shown])
        if len(names) > shown:
            listed += f", ... ({len(names) - shown} more)"
        files = "1 file" if len(names) == 1 else f"{len(names)} files"
        why = "; ".join(dict.fromkeys(m.looked for m in some))
        verb = "not found" if kind == "not found" else "not read"
        parts.append(f"{meshes} {verb} ({files}: {listed}); {why}")
    return "; ".join(parts)


def missing_warning(missing: Sequence[MissingMesh]) -> str:
    """The one warning about the meshes left out (without its 'warning: '), with a
    note at each <mesh> element where the URDF is a file (MAX_NOTES at most)."""
    located = [Note(m.pos, m.note) for m in missing if m.pos is not None and m.pos.line > 0]
    return noted_warning(missing_text(missing) + "; left out", located, "<mesh> elements")


def noted_warning(message: str, notes: Sequence[Note], what: str) -> str:
    """A warning with a note at each element it is about (MAX_NOTES at most, then
    how many more `what`), as text without its 'warning: '."""
    shown = list(notes[:MAX_NOTES])
    if len(notes) > MAX_NOTES:
        shown.append(Note(None, f"... and {len(notes) - MAX_NOTES} more {what}"))
    text = format_diagnostic(Diagnostic("warning", message, None, tuple(shown)))
    return text.removeprefix("warning: ")
