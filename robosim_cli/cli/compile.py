"""`robosim compile`: a frame program to URDF, written atomically."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from .boundary import print_diagnostics
from .options import program_argument

if TYPE_CHECKING:
    from ..model.compile import Compiled


def summary(compiled: Compiled, wrote_meshes: bool = False) -> str:
    """'5 links, 4 joints (4 revolute)' and what has no URDF form or went elsewhere."""
    robot = compiled.robot
    counts: dict[str, int] = {}
    for j in robot.joints:
        counts[j.type] = counts.get(j.type, 0) + 1
    kinds = ", ".join(f"{n} {t}" for t, n in sorted(counts.items()))
    text = f"{len(robot.links)} links, {len(robot.joints)} joints" + (
        f" ({kinds})" if kinds else ""
    )
    if compiled.urdf.polylines:
        text += f"; {compiled.urdf.polylines} polyline(s) have no URDF form, kept for export"
    if wrote_meshes and compiled.urdf.files:
        folders = sorted({str(p.parent) for p in compiled.urdf.files})
        text += f"; {len(compiled.urdf.files)} cone mesh(es) in {', '.join(folders)}"
    return text


@click.command(
    epilog="""
\b
Examples:
  robosim compile robots/paper_robot.lsp              -> robots/paper_robot.urdf
  robosim compile robots/scara.lsp -o build/scara.urdf
  robosim compile robot.lsp -o - | check_urdf /dev/stdin
"""
)
@program_argument
@click.option(
    "-o",
    "--output",
    "output",
    default=None,
    metavar="FILE",
    help="Output URDF file, or - for stdout. Default: FILE with .urdf beside the input.",
)
@click.option("--root", default=None, metavar="NAME", help="Object to use as the root link.")
def compile(file: Path, output: str | None, root: str | None) -> None:
    """Compile a frame program FILE to URDF.

    Writes atomically: after any error nothing is written and an existing
    output file is left untouched. A one-line summary goes to stderr.
    """
    from ..model.compile import compile_file
    from ..output import refuse_inputs, write_atomic

    to_stdout = output == "-"
    out = None if to_stdout else Path(output) if output else file.with_suffix(".urdf")
    refuse_inputs([out], [file])
    out_dir = Path.cwd() if out is None else out.parent
    compiled = compile_file(file, out_dir=out_dir, root=root)
    print_diagnostics(compiled.warnings)
    if to_stdout:
        write_atomic(compiled.urdf.files)
        sys.stdout.write(compiled.urdf.text)
        click.echo(f"{file}: {summary(compiled, wrote_meshes=True)}", err=True)
        return
    assert out is not None
    write_atomic({**compiled.urdf.files, out: compiled.urdf.text.encode("utf-8")})
    click.echo(f"wrote {out}: {summary(compiled, wrote_meshes=True)}", err=True)
