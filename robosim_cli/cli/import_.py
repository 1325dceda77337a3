"""`robosim import`: a URDF (a file or an example-robot-data name) to a frame program."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .boundary import note, print_diagnostics


@click.command(
    "import",
    epilog="""
\b
Examples:
  robosim import solo12                  -> ./solo12.lsp (legs factored into frames)
  robosim import robot.urdf -o robot.lsp
  robosim import ur5_robot --flat -o -   every object in full, on stdout
  robosim import ur5_robot && robosim compile ur5_robot.lsp   the round trip
""",
)
@click.argument("source", metavar="FILE.urdf|NAME")
@click.option(
    "-o",
    "--output",
    "output",
    default=None,
    metavar="OUT.lsp",
    help="The program to write, or - for stdout. Default: NAME.lsp beside the URDF "
    "(in the current folder for a robot of example-robot-data).",
)
@click.option("--flat", is_flag=True, help="Write every object in full: no frames.")
@click.option(
    "--package-dir",
    "package_dirs",
    multiple=True,
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    metavar="DIR",
    help="Where package://NAME/... meshes are (also ROS_PACKAGE_PATH).",
)
def import_(source: str, output: str | None, flat: bool, package_dirs: tuple[Path, ...]) -> None:
    """Write a frame program that `robosim compile` turns back into an equivalent
    URDF: the same link and joint names, types, axes, limits, mimics, dynamics,
    origins (exact to the double), visuals and collisions, colours and inertials.

    Parts that repeat (the legs of a quadruped, the fingers of a hand) become
    frames the objects name in a-kind-of, holding the slots they share; mirrored
    parts (left and right legs) share one frame whose differing signs and mesh
    side words are parameters the objects set: (mirror_y -1), (side "r"). --flat
    writes every object in full. Mesh paths are relative to the program.
    Angles are in degrees where that is exact, else (rad X).

    The program is compiled before it is written: what the language cannot
    express (planar and floating joints, closed loops, several roots, a mimic of
    a mimic, numbers beyond 1e9, ...) is an error at the URDF's line; elements
    it leaves out (transmissions, gazebo) are a warning. Writes atomically and
    never over its input.
    """
    from ..errors import Pos, SourceError
    from ..importing import import_urdf
    from ..language.provenance import imported_from
    from ..output import atomic_file, is_special, landing, refuse_inputs
    from ..sources.packages import ros_package_path
    from ..sources.robot_source import resolve_source

    if output == "":
        raise click.BadParameter("is empty: give a file name, or - for stdout", param_hint="-o")
    if source.lower().endswith(".lsp"):
        raise click.BadParameter("import reads a URDF file or a robot name, not a program")
    # a bare NAME is ./NAME.urdf or the robot of that name, never ./NAME.lsp (an
    # earlier import of it, say)
    src = resolve_source(source, None, [*package_dirs, *ros_package_path()], programs=False)
    print_diagnostics(src.warnings)
    to_stdout = output == "-"
    if to_stdout:
        out = None
    elif output:
        out = Path(output)
    elif src.kind == "urdf" and src.path is not None:
        out = src.path.with_suffix(".lsp")
    else:
        out = Path(f"{src.name.replace('/', '_')}.lsp")
    if output is None and out is not None and out.exists() and imported_from(out) is None:
        # the default name may be the user's own program: only an earlier import
        # (its first line says so) is replaced without -o
        raise SourceError(
            "exists and is not a program robosim import wrote (its first line is not "
            "`; robosim import of ...`); choose the output with -o",
            Pos.of_file(str(out)),
        )
    refuse_inputs([out], [src.path])
    # mesh names are relative to where the program lands (a symlink's target's folder)
    # a device or pipe (-o /dev/stdout) has no folder: names relative to here, as -o -
    out_dir = Path.cwd() if out is None or is_special(out) else landing(out).parent
    result = import_urdf(src, out_dir, flat=flat)
    refuse_inputs([out], [src.path, *result.meshes])  # a mesh the URDF reads, too
    print_diagnostics(result.warnings)
    what = (
        f"{result.links} links, {result.joints} joints; "
        f"{result.frames} frame(s), {result.inheriting} object(s) inherit"
    )
    if out is None:
        sys.stdout.write(result.text)
        click.echo(f"{source}: {what}", err=True)
        return
    with atomic_file(out) as fh:
        fh.write(result.text.encode("utf-8"))
    click.echo(f"wrote {out}: {what}", err=True)
    if src.path is not None and _same_file(out.with_suffix(".urdf"), src.path):
        note(
            f"robosim compile {out} would write {out.with_suffix('.urdf')}, the URDF it was "
            f"imported from; compile refuses to (the program's first line names its source): "
            f"compile it with -o OTHER.urdf"
        )


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve()
    except (OSError, ValueError):
        return False
