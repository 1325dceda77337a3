"""`robosim check`: every diagnostic of a program; nothing written."""

from __future__ import annotations

from pathlib import Path

import click

from .boundary import print_diagnostics
from .compile import output_plan, summary
from .options import optional_program_argument


@click.command()
@optional_program_argument
@click.option("--root", default=None, metavar="NAME", help="Object to use as the root link.")
def check(file: Path, root: str | None) -> None:
    """Report every diagnostic of FILE; write nothing. Exit 0 when clean.

    Without FILE: the one .lsp program in the current folder, or robot.lsp among
    several. check runs every check compile runs, short of writing.

    \b
    Example:
      robosim check robots/paper_table4.lsp
    """
    from ..model.compile import compile_file

    compiled = compile_file(file, root=root)
    print_diagnostics(compiled.warnings)
    output_plan(compiled, file.parent)  # every check compile runs, short of writing
    click.echo(f"{file}: ok, {summary(compiled)}", err=True)
