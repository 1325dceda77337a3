"""`robosim check` of a URDF: what a file is (a URDF by its suffix or by its first
element, `<robot>`), and every diagnostic of one, located at its element.

The diagnostics are those every command says when it loads the URDF
(urdfdom's and Pinocchio's, robosim's own in `urdf_diagnostics`), or the
reasons it is refused, plus the physical-sense checks of `urdf_physics` and the
mesh sizes of `urdf_mesh_units` and the numbers in the wrong unit of
`urdf_units`, which only `check` runs.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..errors import Diagnostic
from .source import RobotSource
from .urdf_xml import first_element


def is_urdf(path: Path) -> bool:
    """A URDF by its name (FILE.urdf) or by its content (its first element is <robot>),
    or a robot of example-robot-data by its name (no such file here)."""
    return path.suffix.lower() == ".urdf" or first_element(path) == "robot" or _bundled(path)


def _bundled(path: Path) -> bool:
    from .robot_source import bundled_robots

    # as resolve_source: a robot's name (alexander_v1.lowerBodyOnly has a dot) with no such file
    return not path.exists() and str(path) in bundled_robots()


def urdf_source(path: Path) -> RobotSource:
    """The URDF as a source, whatever its suffix (`is_urdf` said it is one)."""
    from .robot_source import resolve_source

    return resolve_source(str(path), programs=False)


def check_urdf(source: RobotSource) -> list[Diagnostic]:
    """Every diagnostic of the source's URDF, in the order of the file: reading it,
    loading it (or why Pinocchio refuses it) and its physical sense."""
    from .urdf_diagnostics import UrdfText
    from .urdf_mesh_units import mesh_unit_diagnostics
    from .urdf_model import UrdfRefusedError, build_model
    from .urdf_physics import physics_diagnostics
    from .urdf_units import unit_diagnostics

    diags = list(source.warnings)
    try:
        build_model(source, diags)
    except UrdfRefusedError as exc:
        diags.extend(exc.diagnostics())
    # a xacro file's expansion is told under its listing, as import tells it
    told = Path(source.listing) if source.listing is not None else source.urdf_file
    located = UrdfText(source.urdf_text, told, source.name)
    diags.extend(physics_diagnostics(located))
    units = mesh_unit_diagnostics(located, source) + unit_diagnostics(located)
    diags.extend(replace(d, kind="units") if d.severity == "warning" else d for d in units)
    return in_file_order(diags)


def in_file_order(diags: list[Diagnostic]) -> list[Diagnostic]:
    """The diagnostics by their place in the file; those of no place first."""
    return sorted(diags, key=lambda d: (d.pos.line, d.pos.col) if d.pos is not None else (0, 0))


def urdf_counts(source: RobotSource) -> tuple[int, list[str]]:
    """The URDF's number of links and its joints' types, in file order."""
    from .urdf_xml import urdf_root

    root = urdf_root(source.urdf_text)
    return len(root.findall("link")), [j.get("type", "") for j in root.findall("joint")]
