"""`robosim check`: every diagnostic of a program; nothing written."""

from __future__ import annotations

from pathlib import Path

import click

from .boundary import print_diagnostics
from .compile import counts_text, output_plan, summary
from .options import optional_program_argument


@click.command()
@optional_program_argument
@click.option(
    "--root", default=None, metavar="NAME", help="Object to use as the root link (programs only)."
)
def check(file: Path, root: str | None) -> None:
    """Report every diagnostic of FILE; write nothing. Exit 0 without errors.

    FILE is a .lsp program or a URDF (FILE.urdf, any file whose first element is
    <robot>, or the name of a robot of `robosim robots`). Without FILE: the one
    .lsp program in the current folder, or robot.lsp among several.

    For a program, check runs every check compile runs, short of writing. For a
    URDF: what every command says when it loads it, and its physical sense:
    inertias (positive definite, triangle inequality), masses of moving links,
    centres of mass far outside boxes, cylinders and spheres, joint limits of
    velocity or effort 0, continuous joints with limits.

    \b
    Examples:
      robosim check robots/paper_table4.lsp
      robosim check robot.urdf
      robosim check ur5_robot
    """
    from ..model.compile import compile_file
    from ..sources.urdf_check import is_urdf

    if is_urdf(file):
        _check_urdf(file, root)
        return

    compiled = compile_file(file, root=root)
    print_diagnostics(compiled.warnings)
    output_plan(compiled, file.parent)  # every check compile runs, short of writing
    click.echo(f"{file}: ok, {summary(compiled)}", err=True)


def _check_urdf(file: Path, root: str | None) -> None:
    """A URDF's diagnostics and summary; its errors raised as one CompileError."""
    from ..errors import CompileError
    from ..sources.urdf_check import check_urdf, urdf_counts, urdf_source

    if root is not None:
        raise click.UsageError(f"--root is for .lsp programs; {file} is a URDF, its root is fixed")
    source = urdf_source(file)
    diags = check_urdf(source)
    if any(d.severity == "error" for d in diags):
        raise CompileError(diags)
    print_diagnostics(diags)
    links, types = urdf_counts(source)
    warned = sum(d.severity == "warning" for d in diags)
    said = f"; {warned} warning{'s' * (warned != 1)}" if warned else ""
    click.echo(f"{file}: ok, {counts_text(links, types)}{said}", err=True)
