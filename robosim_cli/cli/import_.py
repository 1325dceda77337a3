"""`robosim import`: a URDF (a file or an example-robot-data name) to a frame program."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from .boundary import note, print_diagnostics
from .options import package_dir_option, refuse_stray_args, xacro_arg_option

if TYPE_CHECKING:
    from ..sources.source import RobotSource


@click.command(
    "import",
    epilog="""
\b
Examples:
  robosim import solo12                  -> ./solo12.lsp (legs factored into frames)
  robosim import robot.urdf -o robot.lsp
  robosim import ur5_robot --flat -o -   every object in full, on stdout
  robosim import ur5_robot && robosim compile ur5_robot.lsp   the round trip
  robosim import robot.urdf.xacro --arg reach:=0.7   xacro first  -> ./robot.lsp
""",
)
@click.argument("source", metavar="FILE.urdf|FILE.xacro|NAME")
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
@package_dir_option
@xacro_arg_option
def import_(
    source: str,
    output: str | None,
    flat: bool,
    package_dirs: tuple[Path, ...],
    xacro_args: dict[str, str],
) -> None:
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

    A FILE.xacro (robot.urdf.xacro) is expanded by xacro first, with each --arg
    NAME:=VALUE, without ROS: $(find NAME) is found in --package-dir's folders,
    ROS_PACKAGE_PATH's and those above the file; the program's first line names
    the xacro file and its args.
    """
    from ..importing import import_urdf
    from ..output import atomic_file, is_special, landing, refuse_inputs

    if output == "":
        raise click.BadParameter("is empty: give a file name, or - for stdout", param_hint="-o")
    if source.lower().endswith(".lsp"):
        raise click.BadParameter("import reads a URDF file or a robot name, not a program")
    src = _read_source(source, xacro_args, package_dirs)
    print_diagnostics(src.warnings)
    out = _output_path(output, source, src)
    refuse_inputs([out], [src.path])
    # mesh names are relative to where the program lands (a symlink's target's folder)
    # a device or pipe (-o /dev/stdout) has no folder: names relative to here, as -o -
    out_dir = Path.cwd() if out is None or is_special(out) else landing(out).parent
    result = import_urdf(src, out_dir, flat=flat)
    refuse_inputs([out], [src.path, *result.meshes])  # a mesh the URDF reads, too
    print_diagnostics(result.warnings)
    what = (
        f"{result.links} link{'s' * (result.links != 1)}, "
        f"{result.joints} joint{'s' * (result.joints != 1)}; "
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


def _read_source(
    source: str, xacro_args: dict[str, str], package_dirs: tuple[Path, ...]
) -> RobotSource:
    """SOURCE read: a FILE.xacro expanded with its args, else a URDF or a robot name."""
    from ..sources.packages import ros_package_path
    from ..sources.robot_source import resolve_source

    refuse_stray_args(source, xacro_args)
    dirs = [*package_dirs, *ros_package_path()]
    # a bare NAME is ./NAME.urdf or the robot of that name, never ./NAME.lsp (an
    # earlier import of it, say)
    return resolve_source(source, None, dirs, programs=False, xacro_args=xacro_args)


def _output_path(output: str | None, source: str, src: RobotSource) -> Path | None:
    """Where the program goes (None: stdout): -o, else NAME.lsp beside the file
    read (robot.lsp for robot.urdf.xacro), else in the current folder."""
    from ..errors import Pos, SourceError
    from ..language.provenance import imported_from
    from ..sources.xacro_source import is_xacro, robot_stem

    if output == "-":
        return None
    if output:
        return Path(output)
    if src.kind == "urdf" and src.path is not None:
        stem = robot_stem(src.path) if is_xacro(source) else src.path.stem
        out = src.path.with_name(stem + ".lsp")
    else:
        out = Path(f"{src.name.replace('/', '_')}.lsp")
    if out.exists() and imported_from(out) is None:
        # the default name may be the user's own program: only an earlier import
        # (its first line says so) is replaced without -o
        raise SourceError(
            "exists and is not a program robosim import wrote (its first line is not "
            "`; robosim import of ...`); choose the output with -o",
            Pos.of_file(str(out)),
        )
    return out


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve()
    except (OSError, ValueError):
        return False
