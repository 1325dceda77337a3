"""`robosim show`: the paper's "retrieve the value of a slot of an object"."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..errors import CompileError
from .options import program_argument


@click.command()
@program_argument
@click.argument("object_name", metavar="OBJECT")
@click.argument("slots", nargs=-1, metavar="[SLOT]...")
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def show(file: Path, object_name: str, slots: tuple[str, ...], fmt: str) -> None:
    """The slots of OBJECT: values and where they come from.

    Each slot's evaluated value, and where it comes from: the object's own
    definition or the ancestor it is inherited from, with file:line.

    \b
    Examples:
      robosim show robots/paper_robot.lsp arm4
      robosim show robots/paper_robot.lsp arm4 draw model_point --format json
    """
    from ..language.describe import describe_object, render_table
    from ..language.program import load

    loaded = load(file)
    report = describe_object(loaded, object_name, slots)
    if fmt == "json":
        click.echo(json.dumps(report.to_json(), indent=2))
    else:
        click.echo(render_table(report))
    if report.failures:
        raise CompileError(report.failures)
