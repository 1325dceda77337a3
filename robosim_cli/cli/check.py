"""`robosim check`: every diagnostic of a program; nothing written."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from .boundary import print_diagnostics, warn
from .compile import check_loops, counts_text, output_plan, summary
from .options import (
    optional_program_argument,
    package_dir_option,
    refuse_stray_args,
    xacro_arg_option,
)

if TYPE_CHECKING:
    from ..errors import Diagnostic
    from ..sources.source import RobotSource

GEOMETRY_SECTIONS = 8  # facets of a round shape: its drawing is only read for its problems


@click.command()
@optional_program_argument
@click.option(
    "--root", default=None, metavar="NAME", help="Object to use as the root link (programs only)."
)
@package_dir_option
@xacro_arg_option
@click.option(
    "--no-unit-warnings",
    "no_units",
    is_flag=True,
    help="Leave out the warnings about numbers that look like the wrong unit (sizes, "
    "masses, densities, prismatic limits, velocities, mesh scales).",
)
def check(
    file: Path,
    root: str | None,
    package_dirs: tuple[Path, ...],
    xacro_args: dict[str, str],
    no_units: bool,
) -> None:
    """Report every diagnostic of FILE; write nothing. Exit 0 without errors.

    FILE is a .lsp program or a URDF (FILE.urdf, any file whose first element is
    <robot>, or the name of a robot of `robosim robots`), or a FILE.xacro, whose
    expansion with each --arg NAME:=VALUE is checked. Without FILE: the one .lsp
    program in the current folder, or robot.lsp among several. --package-dir DIR
    (and ROS_PACKAGE_PATH) is where package:// meshes and xacro's $(find NAME) are.
    --no-unit-warnings leaves out the findings of numbers that look like the wrong
    unit, a program's and a URDF's (a program silences one by (units_checked ...)).

    For a program, check runs every check compile runs, short of writing. For a
    URDF: what every command says when it loads it, and its physical sense:
    inertias (positive definite, triangle inequality), masses of moving links,
    centres of mass far outside boxes, cylinders and spheres, joint limits of
    velocity or effort 0, continuous joints with limits; and its visual and
    collision shapes read as the drawing commands read them (negative sizes,
    shapes of size 0, missing or unreadable meshes).

    \b
    Examples:
      robosim check robots/paper_table4.lsp
      robosim check robot.urdf
      robosim check ur5_robot
      robosim check robot.urdf.xacro --arg reach:=0.7
    """
    from ..model.compile import compile_file
    from ..sources.packages import ros_package_path
    from ..sources.robot_source import program_source, resolve_source
    from ..sources.urdf_check import is_urdf
    from ..sources.xacro_source import is_xacro

    refuse_stray_args(str(file), xacro_args)
    if is_xacro(str(file)) or is_urdf(file):
        if root is not None:
            raise click.UsageError(
                f"--root is for .lsp programs; {file} is a URDF, its root is fixed"
            )
        dirs = [*package_dirs, *ros_package_path()]
        # a URDF whatever its suffix (is_urdf said it is one), or a xacro's expansion
        source = resolve_source(str(file), None, dirs, programs=False, xacro_args=xacro_args)
        _check_urdf(file, source, no_units)
        return

    compiled = compile_file(file, root=root)
    print_diagnostics(_kept(compiled.warnings, no_units))
    output_plan(compiled, file.parent)  # every check compile runs, short of writing
    check_loops(program_source(compiled, file.stem, file.parent))  # closed loops assemble
    click.echo(f"{file}: ok, {summary(compiled)}", err=True)


def _kept(diags: list[Diagnostic], no_units: bool) -> list[Diagnostic]:
    """The diagnostics, without the unit findings under --no-unit-warnings."""
    return [d for d in diags if not (no_units and d.kind == "units")]


def _check_urdf(file: Path, source: RobotSource, no_units: bool) -> None:
    """A URDF's diagnostics and summary; its errors raised as one CompileError."""
    from ..errors import CompileError
    from ..sources.urdf_check import check_urdf, in_file_order, urdf_counts

    shape_errors, shape_warnings = _geometry_findings(source)
    diags = in_file_order(_kept(check_urdf(source), no_units) + shape_errors)
    for text in shape_warnings:  # said as the drawing commands say them
        warn(text)
    if any(d.severity == "error" for d in diags):
        raise CompileError(diags)
    print_diagnostics(diags)
    check_loops(source)  # closed loops (robosim's extension elements) assemble at home
    links, types = urdf_counts(source)
    warned = sum(d.severity == "warning" for d in diags) + len(shape_warnings)
    said = f"; {warned} warning{'s' * (warned != 1)}" if warned else ""
    click.echo(f"{file}: ok, {counts_text(links, types)}{said}", err=True)


def _geometry_findings(source: RobotSource) -> tuple[list[Diagnostic], list[str]]:
    """What the drawing commands say reading the URDF's visual and then its collision
    shapes: the errors of a shape they refuse, and the text of each warning about
    shapes left out (missing meshes, size 0), the same one said once."""
    from ..drawing.geometry import urdf_geometry
    from ..errors import RobosimError

    said: list[str] = []

    def collect(text: str) -> None:
        if text not in said:
            said.append(text)

    errors: list[Diagnostic] = []
    for collision in (False, True):
        try:
            urdf_geometry(source, GEOMETRY_SECTIONS, collect, collision=collision)
        except RobosimError as exc:
            errors.extend(d for d in exc.diagnostics() if d not in errors)
    return errors, said
