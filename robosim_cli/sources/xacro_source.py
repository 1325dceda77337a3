"""A xacro file (a ROS description's robot.urdf.xacro) as a source: xacro, the
PyPI package that runs without ROS, expands it with the user's `--arg`s, and the
URDF text it gives is read as a URDF file's is, its relative mesh names resolving
from the xacro file's folder and package:// names as for a URDF there.

`$(find NAME)` is ROS's package lookup (xacro asks ament_index, which needs a ROS
installation); here it is answered from the user's folders (--package-dir,
ROS_PACKAGE_PATH) and the folders above the xacro file, as package:// names are.
xacro's errors become robosim's, located at the xacro file they happened in.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import (
    CompileError,
    Diagnostic,
    Note,
    Pos,
    SourceError,
    did_you_mean,
    error,
    remember_source,
    warning,
)
from .packages import _package_name, file_source, package_dirs_for, packages_under
from .source import RobotSource

SUFFIX = ".xacro"


def is_xacro(spec: str) -> bool:
    """Whether SOURCE names a xacro file (FILE.xacro, FILE.urdf.xacro)."""
    return spec.lower().endswith(SUFFIX)


def robot_stem(path: Path) -> str:
    """robot.urdf.xacro -> robot (also robot.xacro)."""
    name = path.name[: -len(SUFFIX)] if path.name.lower().endswith(SUFFIX) else path.stem
    return name[: -len(".urdf")] if name.lower().endswith(".urdf") else name


def listing_name(path: Path) -> str:
    """The name the expanded URDF's lines are told under (they are not the xacro file's)."""
    return f"{path} (as xacro expands it)"


class PackageNotFound(SourceError):
    """$(find NAME) named a package that none of the folders holds."""

    def __init__(self, package: str, message: str) -> None:
        super().__init__(message)
        self.package = package


def xacro_source(
    path: Path, args: Mapping[str, str], user_dirs: Sequence[Path] = ()
) -> RobotSource:
    """The robot a xacro file describes, expanded with `args` (name -> value, as
    xacro's name:=value). Nothing is written."""
    if path.is_dir():
        raise SourceError("this is a directory, not a xacro file", Pos.of_file(str(path)))
    if not path.exists():
        raise SourceError("no such file", Pos.of_file(str(path)))
    if not path.is_file():
        raise SourceError("this is not a regular file", Pos.of_file(str(path)))
    dirs = tuple(Path(d) for d in user_dirs)
    text = expand(path, args, dirs)
    warnings = _undeclared_args(path, args)
    listing = listing_name(path)
    remember_source(listing, text)
    given = tuple(f"{k}:={v}" for k, v in args.items())
    return file_source(path, text, dirs, warnings, robot_stem(path), listing, given)


# <xacro:arg name="NAME" ...> declares an arg, $(arg NAME) uses one
# compiled when first used (re caches it), not at start-up
ARG_NAMED = r"""<xacro:arg\b[^>]*?\bname\s*=\s*["']([^"']*)["']|\$\(arg\s+([^\s)]+)"""


def _undeclared_args(path: Path, args: Mapping[str, str]) -> tuple[Diagnostic, ...]:
    """A warning for each --arg that neither the file nor the files it included
    (xacro's list of the last run) declares or uses: xacro ignores it, so a
    misspelt name would change nothing without a word."""
    import xacro

    if not args:
        return ()
    known: set[str] = set()
    for file in dict.fromkeys([str(path), *(str(f) for f in xacro.all_includes)]):
        try:
            text = Path(file).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            continue
        known.update(a or b for a, b in re.findall(ARG_NAMED, text))
    return tuple(
        warning(
            f'--arg {name}:=...: no <xacro:arg name="{name}"> or $(arg {name}) in this '
            f"file or the files it includes, so xacro ignores it{did_you_mean(name, known)}",
            Pos.of_file(str(path)),
        )
        for name in args
        if name not in known
    )


def expand(path: Path, args: Mapping[str, str], user_dirs: tuple[Path, ...] = ()) -> str:
    """The URDF text xacro makes of the file; its errors raised as robosim's."""
    import xml.parsers.expat

    import xacro

    try:
        with _find_from(path, user_dirs):
            # xacro adds the defaults of the args it meets to the mapping: a copy
            doc = xacro.process_file(str(path), mappings=dict(args))
        return str(doc.toprettyxml(indent="  "))
    except xml.parsers.expat.ExpatError as exc:
        where = _current_file(xacro, path)
        reason = xml.parsers.expat.ErrorString(exc.code) if exc.code else "not well-formed"
        pos = Pos(where, exc.lineno, exc.offset + 1) if exc.lineno else Pos.of_file(where)
        raise CompileError([error(f"not well-formed XML: {reason}", pos)]) from exc
    except xacro.XacroException as exc:
        raise CompileError([_xacro_error(xacro, exc, path)]) from exc
    except RecursionError as exc:  # a macro that instantiates itself, say
        where = _current_file(xacro, path)
        message = "xacro: recursion too deep (a macro that instantiates itself without end?)"
        raise SourceError(message, Pos.of_file(where)) from exc
    except RuntimeError as exc:  # xacro's check of an element's attributes, say
        raise CompileError([_xacro_error(xacro, exc, path)]) from exc
    except UnicodeDecodeError as exc:
        where = _current_file(xacro, path)
        raise SourceError("is not UTF-8 text", Pos.of_file(where)) from exc
    except OSError as exc:
        raise SourceError(f"cannot read: {exc.strerror}", Pos.of_file(str(path))) from exc


def _current_file(xacro: Any, path: Path) -> str:
    """The file xacro was reading when it stopped (an included one, maybe)."""
    stack = [f for f in (getattr(xacro, "filestack", None) or []) if f]
    return str(stack[-1]) if stack else str(path)


def _xacro_error(xacro: Any, exc: Exception, path: Path) -> Diagnostic:
    """xacro's message, at the line of the name it stopped at (in the innermost
    macro's file, else in the files being read, innermost first; else at the file
    it was reading), with the macros being instantiated and the files that
    included it as notes."""
    stack = [str(f) for f in (getattr(xacro, "filestack", None) or []) if f]
    where = stack[-1] if stack else str(path)
    from xacro.substitution_args import ArgException

    inner = getattr(exc, "exc", None)
    if isinstance(inner, ArgException) and inner.args:
        name = str(inner.args[0])
        message = (
            f"xacro: $(arg {name}) has no value: give it with --arg {name}:=VALUE (or "
            f'declare a default, <xacro:arg name="{name}" default="..."/>)'
        )
        needle = rf"\$\(arg\s+{re.escape(name)}\s*\)"
    elif isinstance(inner, PackageNotFound):
        message, needle = inner.message, re.escape(f"$(find {inner.package}")
    elif isinstance(inner, OSError) and inner.filename:
        message = f"xacro: cannot read {inner.filename}: {inner.strerror}"
        needle = re.escape(Path(str(inner.filename)).name)
    elif isinstance(inner, NameError) and inner.name:
        message = f"xacro: {inner.name!r} is no property, argument or function here"
        needle = rf"\$\{{(?:[^}}]*?\W)?({re.escape(inner.name)})\b"
    else:
        message, needle = "xacro: " + " ".join(str(exc).split()), ""
    macros = list(reversed(getattr(xacro, "macrostack", None) or []))
    defined = [str(m.history[-1][-1]) for m in macros if m.history and m.history[-1]]
    notes = [
        Note(None, f"when instantiating macro '{m.body.getAttribute('name')}'") for m in macros
    ]
    notes += [Note(Pos.of_file(f), "included from here") for f in reversed(stack[:-1])]
    found = (_find_in(f, needle) for f in dict.fromkeys([*defined, *reversed(stack)]))
    pos = next((p for p in found if p is not None), Pos.of_file(where))
    return Diagnostic("error", message, pos, tuple(notes))


def _find_in(file: str, needle: str) -> Pos | None:
    """The first place the pattern `needle` matches in the file (xacro's DOM keeps
    no lines), or None."""
    if not needle:
        return None
    try:
        text = Path(file).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    for number, line in enumerate(text.split("\n"), 1):
        found = re.search(needle, line)
        if found:
            remember_source(file, text)
            return Pos(file, number, found.start(1 if found.groups() else 0) + 1)
    return None


@contextmanager
def _find_from(path: Path, user_dirs: tuple[Path, ...]) -> Iterator[None]:
    """$(find NAME) answered from robosim's folders while xacro runs (xacro's own
    lookup needs ROS's ament_index); put back afterwards."""
    from xacro import substitution_args as sa

    def find(name: str) -> str:
        return str(package_folder(name, user_dirs, path))

    old = sa._eval_find, sa._eval_dict.get("find")
    sa._eval_find = find
    sa._eval_dict["find"] = find
    try:
        yield
    finally:
        sa._eval_find, sa._eval_dict["find"] = old


def package_folder(name: str, user_dirs: tuple[Path, ...], path: Path) -> Path:
    """The folder of the ROS package NAME: DIR/NAME or a package of that package.xml
    name below DIR, for the user's folders; then a folder NAME beside one above
    the xacro file, or a folder above it that is the package NAME."""
    for d in user_dirs:
        if (d / name).is_dir():
            return d / name
        found = packages_under(d.resolve()).found.get(name)
        if found is not None:
            return found
    above = package_dirs_for(path)
    for d in above:
        if (d / name).is_dir():
            return d / name
        if _package_name(d / "package.xml") == name:
            return d
    mine = f" and below {', '.join(str(d) for d in user_dirs)}" if user_dirs else ""
    raise PackageNotFound(
        name,
        f"$(find {name}): no ROS package {name!r} found (robosim looks for a folder "
        f"{name} in {above[0]} and the folders above it{mine}); xacro finds packages "
        f"with ROS, robosim in your folders: give --package-dir DIR, DIR holding the "
        f"folder {name} or a package of that name below it (ROS_PACKAGE_PATH too)",
    )
