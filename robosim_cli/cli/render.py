"""`robosim render`: the paper's figure, four viewports per pose, as a PNG."""

from __future__ import annotations

import click

from .boundary import warn
from .options import (
    default_output,
    drawing_options,
    joint_option,
    joint_values,
    load,
    output_option,
    source_options,
    warn_if_radians,
)


@click.command(
    epilog="""
\b
Examples:
  robosim render robots/paper_robot.lsp       writes robots/paper_robot.png
  robosim render robots/paper_robot.lsp -o figure.png
  robosim render robots/paper_robot.lsp --pose "" --pose arm1=45 --pose arm4=60 -o paper.png
  robosim render talos_full_v2 --labels       writes ./talos_full_v2.png
  robosim render robots/six_axis.lsp --from wrist1 -o wrist.png
  robosim render my_robot.urdf --package-dir ~/ws/src
"""
)
@source_options
@joint_option
@click.option(
    "--pose",
    "pose_specs",
    multiple=True,
    metavar='"a=10,b=20"',
    help='One row of viewports per pose (repeatable; "" is home). '
    "Without --pose: one row at the --joint values.",
)
@output_option(
    "The picture, a .png file. Default: NAME.png beside a .lsp program, ./NAME.png "
    "for a URDF file or a robot name."
)
@click.option("--labels", is_flag=True, help="Write link names at their origins.")
@drawing_options
def render(
    source,
    root,
    rad,
    package_dirs,
    xacro_args,
    joint_specs,
    pose_specs,
    output,
    labels,
    no_limits,
    sections,
    part,
    from_,
):
    """The paper's figure: four viewports per pose, as a PNG.

    Each pose is a row of top, front, side and isometric views, shaded, on a
    ground grid. Needs no display or GPU.

    --pose values add to the --joint ones, in the same units (degrees unless
    --rad, metres for prismatic joints).
    """
    from ..drawing.figure import figure_rows
    from ..drawing.render import render_figure
    from ..errors import InputError
    from ..output import refuse_inputs
    from ..sources.meshes import source_inputs

    if output is None:
        output = default_output(source, ".png")
    if output.suffix.lower() != ".png":
        raise InputError(f"-o {output}: render writes a .png picture")
    if part and from_:
        raise click.UsageError("give --part or --from, not both")
    refuse_inputs([output], [source])
    src, kin = load(source, root, package_dirs, xacro_args)
    degrees = not rad
    base = joint_values(kin, joint_specs, multi_dof=True, degrees=degrees)
    poses = [
        (None, joint_values(kin, (spec,), "--pose", multi_dof=True, degrees=degrees))
        for spec in pose_specs
    ] or [(None, {})]
    warn_if_radians(kin, base, degrees)
    warn_if_radians(kin, [kv for _, p in poses for kv in p.items()], degrees, "--pose")
    refuse_inputs([output], source_inputs(src))
    rows = figure_rows(src, kin, base, poses, degrees, not no_limits, sections, part, from_, warn)
    render_figure(rows, output, labels=labels, title=src.name)
    click.echo(f"wrote {output}: {len(rows)} pose(s) x 4 viewports", err=True)
