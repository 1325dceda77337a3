"""The `robosim` command line: chains the pipeline stages, prints diagnostics.

`RobosimGroup.invoke` is the one place where errors become messages and exit
codes (1 for bad input; click's own usage errors exit 2).
"""

from __future__ import annotations

import gc
import json
import sys
from pathlib import Path

import click

from .cli_report import print_diagnostics
from .errors import CompileError, RobosimError

EXAMPLES = """
\b
Examples:
  robosim demo                               compile the paper's robot
  robosim compile robots/paper_robot.lsp     write robots/paper_robot.urdf
  robosim compile robot.lsp -o -             URDF to stdout
  robosim check robot.lsp                    every diagnostic, no output
  robosim show robots/paper_robot.lsp arm3   slots of arm3 and where they come from
  robosim fk robots/paper_robot.lsp -j arm1=45   where every link is
  robosim fk ur5_robot --frame tool0         a robot of example-robot-data
  robosim robots                             the names of those robots
  robosim export ur5_robot -o ur5.glb        posed meshes for any glTF viewer
  robosim render robots/paper_robot.lsp -o fig.png   the paper's four viewports
  robosim dyn robots/scara.lsp               mass, gravity torques, mass matrix
"""


class RobosimGroup(click.Group):
    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except RobosimError as exc:
            print_diagnostics(exc.diagnostics())
            errors = sum(d.severity == "error" for d in exc.diagnostics())
            if errors > 1:
                click.echo(f"{errors} errors", err=True)
            ctx.exit(exc.exit_code)


@click.group(
    cls=RobosimGroup, epilog=EXAMPLES, context_settings={"help_option_names": ["-h", "--help"]}
)
@click.version_option(package_name="robosim")
def cli() -> None:
    """robosim: robots as parametric, inheritable frame programs, compiled to URDF."""


def _program_arg():
    # Existence is checked by the reader, so a missing file is bad input (exit 1)
    # like every other command's SOURCE, not a usage error.
    return click.argument("file", type=click.Path(path_type=Path))


def _summary(compiled, wrote_meshes: bool = False) -> str:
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


@cli.command(
    epilog="""
\b
Examples:
  robosim compile robots/paper_robot.lsp              -> robots/paper_robot.urdf
  robosim compile robots/scara.lsp -o build/scara.urdf
  robosim compile robot.lsp -o - | check_urdf /dev/stdin
"""
)
@_program_arg()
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
    from .output import refuse_inputs, write_atomic
    from .pipeline import compile_file

    to_stdout = output == "-"
    out = None if to_stdout else Path(output) if output else file.with_suffix(".urdf")
    refuse_inputs([out], [file])
    out_dir = Path.cwd() if out is None else out.parent
    compiled = compile_file(file, out_dir=out_dir, root=root)
    print_diagnostics(compiled.warnings)
    if to_stdout:
        write_atomic(compiled.urdf.files)
        sys.stdout.write(compiled.urdf.text)
        click.echo(f"{file}: {_summary(compiled, wrote_meshes=True)}", err=True)
        return
    write_atomic({**compiled.urdf.files, out: compiled.urdf.text.encode("utf-8")})
    click.echo(f"wrote {out}: {_summary(compiled, wrote_meshes=True)}", err=True)


@cli.command()
@_program_arg()
@click.option("--root", default=None, metavar="NAME", help="Object to use as the root link.")
def check(file: Path, root: str | None) -> None:
    """Report every diagnostic of FILE; write nothing. Exit 0 when clean.

    \b
    Example:
      robosim check robots/paper_table4.lsp
    """
    from .pipeline import compile_file

    compiled = compile_file(file, root=root)
    print_diagnostics(compiled.warnings)
    click.echo(f"{file}: ok, {_summary(compiled)}", err=True)


@cli.command()
@_program_arg()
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
    from .pipeline import load_frames
    from .show import describe_object, render_table

    loaded = load_frames(file)
    report = describe_object(loaded, object_name, slots)
    if fmt == "json":
        click.echo(json.dumps(report.to_json(), indent=2))
    else:
        click.echo(render_table(report))
    if report.failures:
        raise CompileError(report.failures)


@cli.command()
@click.option(
    "--out-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("robosim-demo"),
    show_default=True,
    help="Folder for what the demo writes.",
)
def demo(out_dir: Path) -> None:
    """The paper's robot (Table 4): URDF, poses, figure and GLB.

    \b
    Example:
      robosim demo --out-dir /tmp/demo
    """
    from .demo import run_demo

    run_demo(out_dir)


def _register() -> None:
    from .cli_drawing import export, render
    from .cli_kinematics import dyn, fk, joints, robots

    for command in (fk, joints, robots, dyn, export, render):
        cli.add_command(command)


_register()


def main() -> None:
    # The compiler allocates many small, long-lived nodes; collecting less often
    # saves about a sixth of a 10,000-object compile (mypy does the same).
    gc.set_threshold(200_000, 30, 30)
    cli(prog_name="robosim")


if __name__ == "__main__":
    main()
