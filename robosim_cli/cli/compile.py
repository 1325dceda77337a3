"""`robosim compile`: a frame program to URDF, written atomically."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ..errors import Pos, SourceError
from ..simulation import ACTUATOR_KINDS
from .boundary import print_diagnostics
from .options import optional_program_argument, package_dir_option, xacro_arg_option

if TYPE_CHECKING:
    from ..model.compile import Compiled
    from ..output import OutputPlan


def counts_text(links: int, joint_types: list[str]) -> str:
    """'5 links, 4 joints (4 revolute)': links and joints by type."""
    counts: dict[str, int] = {}
    for kind in joint_types:
        counts[kind] = counts.get(kind, 0) + 1
    kinds = ", ".join(f"{n} {t}" for t, n in sorted(counts.items()))
    joints = len(joint_types)
    return f"{links} link{'s' * (links != 1)}, {joints} joint{'s' * (joints != 1)}" + (
        f" ({kinds})" if kinds else ""
    )


def summary(compiled: Compiled, wrote_meshes: bool = False) -> str:
    """'5 links, 4 joints (4 revolute)' and what has no URDF form or went elsewhere."""
    robot = compiled.robot
    text = counts_text(len(robot.links), [j.type for j in robot.joints])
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
  robosim compile robots/scara.lsp -o scara.xml       MJCF, position servos
  robosim compile panda -o panda.xml --scene          then: python -m mujoco.viewer --mjcf panda.xml
  robosim compile solo12 -o solo12.xml --floating --actuators motor
"""
)
@optional_program_argument
@click.option(
    "-o",
    "--output",
    "output",
    default=None,
    metavar="FILE",
    help="Output file, or - for stdout: URDF, or MJCF when it ends in .xml. Default: "
    "FILE with .urdf (.xml for MJCF) beside the input.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["urdf", "mjcf"]),
    default=None,
    help="URDF, or MJCF (MuJoCo's format; any SOURCE: a program, a URDF, a robot's "
    "name). Default: MJCF when -o ends in .xml, else URDF.",
)
@click.option(
    "--actuators",
    type=click.Choice(ACTUATOR_KINDS),
    default=None,
    help="MJCF: the driven joints' actuators: position servos (the default), motor "
    "(torque or force), velocity servos, or none.",
)
@click.option(
    "--floating", is_flag=True, help="MJCF: a free base instead of one fixed to the world."
)
@click.option("--scene", is_flag=True, help="MJCF: add a floor, a light and a camera.")
@package_dir_option
@xacro_arg_option
@click.option("--root", default=None, metavar="NAME", help="Object to use as the root link.")
def compile(
    file: Path,
    output: str | None,
    fmt: str | None,
    actuators: str | None,
    floating: bool,
    scene: bool,
    package_dirs: tuple[Path, ...],
    xacro_args: dict[str, str],
    root: str | None,
) -> None:
    """Compile a frame program FILE to URDF (without FILE: the one .lsp program in
    the current folder, or robot.lsp among several), or any SOURCE to MJCF.

    Writes atomically: after any error nothing is written and an existing
    output file is left untouched; no output may be one of the files the
    program reads (itself, its includes, its meshes). Generated cone meshes go
    to NAME_meshes/ beside the URDF; with -o - (stdout) beside the program,
    named by absolute paths in the URDF. A one-line summary goes to stderr.

    MJCF (-o FILE.xml or --format mjcf) is built with MuJoCo's own MjSpec and
    checked by MuJoCo's compiler before it is written: every URDF link a body of
    its name, every joint a joint of its name, mimics as joint equalities, the
    URDF's inertials as they are, and actuators for the driven joints (see the
    compile page of the documentation for how the servo gains are chosen).
    """
    mjcf = fmt == "mjcf" or (fmt is None and output is not None and output.lower().endswith(".xml"))
    if mjcf and output is not None and output.lower().endswith(".urdf"):
        raise click.UsageError(f"--format mjcf -o {output}: an MJCF file ends in .xml, not .urdf")
    if mjcf:
        from .compile_mjcf import write_mjcf

        options = (actuators or "position", floating, scene)
        write_mjcf(str(file), output, root, package_dirs, xacro_args, *options)
        return
    given = [f"--{n}" for n, v in (("actuators", actuators), ("floating", floating),
                                   ("scene", scene)) if v]  # fmt: skip
    if given or package_dirs or xacro_args:
        given += ["--package-dir"] * bool(package_dirs) + ["--arg"] * bool(xacro_args)
        what = ", ".join(given)
        raise click.UsageError(f"{what}: for MJCF output (-o FILE.xml or --format mjcf)")
    _urdf(file, output, root)


def _urdf(file: Path, output: str | None, root: str | None) -> None:
    from ..language.provenance import refuse_import_source
    from ..model.compile import compile_file
    from ..output import is_special, landing, refuse_inputs
    from ..sources.robot_source import program_source
    from ..sources.urdf_check import is_urdf
    from ..sources.xacro_source import is_xacro

    if is_xacro(str(file)):
        raise SourceError(
            f"this is a xacro file: `robosim import {file}` makes a program of it, `robosim "
            f"check {file}` checks it, `robosim compile {file} -o robot.xml` makes its MJCF "
            "(each with --arg NAME:=VALUE)",
            Pos.of_file(str(file)),
        )
    if is_urdf(file):  # before its output is found to be itself
        raise SourceError(
            f"this is already a URDF: `robosim import {file}` makes a program of it, "
            f"`robosim check {file}` checks it",
            Pos.of_file(str(file)),
        )
    to_stdout = output == "-"
    out = None if to_stdout else Path(output) if output else file.with_suffix(".urdf")
    refuse_inputs([out], [file])
    refuse_import_source(file, out)  # `; robosim import of "robot.urdf"`: not over it
    # A URDF on stdout or into a device or pipe (-o /dev/stdout) has no folder of its
    # own: its generated meshes go beside the program, named by absolute paths.
    no_folder = out is None or is_special(out)
    # mesh names are relative to where the URDF lands (a symlink's target's folder)
    out_dir = file.parent if no_folder or out is None else landing(out).parent
    compiled = compile_file(file, out_dir=out_dir, root=root, absolute=no_folder)
    print_diagnostics(compiled.warnings)
    check_loops(program_source(compiled, file.stem, file.parent))
    plan = output_plan(compiled, out_dir)
    if out is not None:
        plan.add(out, compiled.urdf.text.encode("utf-8"), anywhere=True)
    plan.commit()
    if to_stdout:
        sys.stdout.write(compiled.urdf.text)
        click.echo(f"{file}: {summary(compiled, wrote_meshes=True)}", err=True)
        return
    click.echo(f"wrote {out}: {summary(compiled, wrote_meshes=True)}", err=True)


def check_loops(src) -> None:
    """A robot's closed loops assembled at home, as every command will: a loop that
    cannot close there, whose driven joints do not match its degrees of freedom, or
    whose passive joints it leaves outside their limits, is the error at its `closes`
    slot (a note says a loop drawn open). Nothing for a robot without loops
    (Pinocchio is not even loaded)."""
    from ..sources.urdf_closures import located_closures

    if not located_closures(src.urdf_text, None if src.urdf_file is None else str(src.urdf_file)):
        return
    from ..kinematics.layer import kinematics_of
    from .boundary import note

    kin = kinematics_of(src)
    kin.notify = note
    assert kin.loops is not None
    kin.loops.check_limits(kin.home())


def output_plan(compiled: Compiled, out_dir: Path) -> OutputPlan:
    """The plan of a compile's files: its generated meshes, inside `out_dir`, none of
    them a file the program reads. `check` builds it too, to run every check."""
    from ..output import OutputPlan

    plan = OutputPlan(root=out_dir, inputs=compiled.inputs)
    for path, data in compiled.urdf.files.items():
        plan.add(path, data)
    return plan
