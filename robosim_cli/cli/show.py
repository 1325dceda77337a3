"""`robosim show`: the paper's "retrieve the value of a slot of an object"."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..errors import CompileError
from .options import default_program


@click.command()
@click.argument("file", metavar="[FILE]", type=click.Path(path_type=Path))
@click.argument("object_name", metavar="OBJECT", required=False)
@click.argument("slots", nargs=-1, metavar="[SLOT]...")
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def show(file: Path, object_name: str | None, slots: tuple[str, ...], fmt: str) -> None:
    """The slots of OBJECT: values and where they come from.

    Each slot's evaluated value, and where it comes from: the object's own
    definition or the ancestor it is inherited from, with file:line. Without
    FILE (when the first argument is no file, a folder for example, and does
    not end in .lsp):
    the program of the current folder, as for the other commands.

    \b
    Examples:
      robosim show robots/paper_robot.lsp arm4
      robosim show robots/paper_robot.lsp arm4 draw model_point --format json
      robosim show arm4 draw            the program of the current folder
    """
    from ..language.describe import describe_object, render_table
    from ..language.program import load

    if file.suffix.lower() != ".lsp" and not file.is_file():
        # `show OBJECT [SLOT]...`: every argument moves one place to the right
        slots = (object_name, *slots) if object_name is not None else slots
        object_name, file = str(file), Path(default_program(Path.cwd()))
    if object_name is None:
        raise click.UsageError("Missing argument 'OBJECT': which object's slots to show")
    loaded = load(file)
    report = describe_object(loaded, object_name, slots)
    if fmt == "json":
        click.echo(json.dumps(report.to_json(), indent=2))
    else:
        click.echo(render_table(report))
    if report.failures:
        raise CompileError(report.failures)
