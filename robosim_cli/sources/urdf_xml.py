"""A URDF's XML as robosim reads it, and where its elements are.

urdfdom (tinyxml2) does not check XML namespaces, so a file with an unbound
prefix inside a `<gazebo>` block loads in Pinocchio, ROS tools and yourdfpy.
robosim reads such a file the same way: `urdf_root` parses without namespace
processing when the strict parse fails on a namespace alone (prefixes then
stay part of the names, `foo:bar`). `element_positions` gives the line and
column where each element starts, for diagnostics.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported where a URDF is parsed: not on every command
    import xml.etree.ElementTree as ET


def parse_plain(text: str) -> tuple[ET.Element, dict[ET.Element, tuple[int, int]]]:
    """The tree without namespace processing, and each element's (line, column),
    both 1-based. Raises ET.ParseError (with .position) for XML that is not
    well-formed."""
    import pyexpat
    import xml.etree.ElementTree as ET

    builder = ET.TreeBuilder()
    parser = pyexpat.ParserCreate()  # no namespace_separator: prefixes are not resolved
    parser.buffer_text = True
    positions: dict[ET.Element, tuple[int, int]] = {}

    def start(tag: str, attrs: dict[str, str]) -> None:
        element = builder.start(tag, attrs)
        positions[element] = (parser.CurrentLineNumber, parser.CurrentColumnNumber + 1)

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(text.encode("utf-8"), True)
    except pyexpat.ExpatError as exc:
        err = ET.ParseError(str(exc))
        err.code, err.position = exc.code, (exc.lineno, exc.offset)
        raise err from exc
    return builder.close(), positions


@lru_cache(maxsize=8)
def urdf_root(text: str) -> ET.Element:
    """The root element of a URDF, strict where it can be, without namespaces
    where only they fail (see the module's note). Do not modify the tree: it is
    shared between callers."""
    import xml.etree.ElementTree as ET

    try:
        return ET.fromstring(text)
    except ET.ParseError:
        return parse_plain(text)[0]


def namespace_problem(text: str) -> ET.ParseError | None:
    """The strict parser's error when the text is well-formed XML that breaks
    only namespace rules (an unbound prefix...); None when the strict parse
    succeeds. Raises the error when the text is not well-formed XML at all."""
    import xml.etree.ElementTree as ET

    try:
        ET.fromstring(text)
    except ET.ParseError as strict:
        parse_plain(text)  # raises for XML that is not well-formed
        return strict
    return None


@lru_cache(maxsize=4)
def element_positions(text: str) -> tuple[ET.Element, dict[ET.Element, tuple[int, int]]]:
    """The tree and where its elements start (cached: diagnostics look often)."""
    return parse_plain(text)


def top_element(root: ET.Element, tag: str, name: str) -> ET.Element | None:
    """The robot's own <joint> or <link> of that name (not a <transmission>'s)."""
    for el in root.findall(tag):
        if el.get("name") == name:
            return el
    return None


SNIFF_BYTES = 64 * 1024  # a URDF's first element comes before this (after comments, a DTD)


def first_element(path: Path) -> str | None:
    """The tag of the file's first element when its start reads as XML; None for
    a file that is not (a program), cannot be read, or is not a regular file."""
    import pyexpat

    try:
        if not path.is_file():
            return None
        with open(path, "rb") as fh:
            head = fh.read(SNIFF_BYTES)
    except OSError:
        return None
    found: list[str] = []

    def start(tag: str, attrs: dict[str, str]) -> None:
        found.append(tag)
        raise StopIteration  # the first element is all we want

    parser = pyexpat.ParserCreate()
    parser.StartElementHandler = start
    try:
        parser.Parse(head, False)
    except (pyexpat.ExpatError, StopIteration):
        pass
    return found[0] if found else None
