"""`robosim fk`: joint values in, world poses out (table, JSON, CSV, batches)."""

from __future__ import annotations

from pathlib import Path

import click

from .options import joint_option, joint_values, load, source_options


@click.command(
    epilog="""
\b
Examples:
  robosim fk robots/paper_robot.lsp --joint arm1=45
  robosim fk ur5_robot -j shoulder_pan_joint=30,elbow_joint=-60 --frame tool0
  robosim fk panda --format json --jacobian panda_hand
  robosim fk robot.urdf --rad -j j1=1.57 --format csv
  robosim fk ur5_robot --batch configs.npy --frame tool0 -o poses.npy
"""
)
@source_options
@joint_option
@click.option(
    "--frame",
    "frames",
    multiple=True,
    metavar="NAME",
    help="Only these frames (repeatable; any link, joint or Pinocchio frame name).",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["table", "json", "csv"]),
    default="table",
    show_default=True,
)
@click.option(
    "--jacobian",
    metavar="FRAME",
    help="Add FRAME's 6xN Jacobian, world-aligned axes at its origin.",
)
@click.option(
    "--batch",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Many configurations: a .csv (header of joint names) or .npy "
    "(N x joints, in `robosim joints` order). Needs -o.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write to this file (.npy or .csv for --batch).",
)
@click.option("--no-limits", is_flag=True, help="Allow values outside the joint limits.")
def fk(source, root, rad, joint_specs, frames, fmt, jacobian, batch, output, no_limits):
    """World pose of every link of SOURCE at the given joint values.

    SOURCE is a .lsp program (compiled in memory), a .urdf file, or a robot
    name from `robosim robots`. Positions are in the URDF's length units,
    roll/pitch/yaw in degrees (URDF's fixed-axis convention). JSON:
    {"joints": {NAME: value}, "links": {LINK: {"xyz", "rpy", "quat" (x y z w),
    "matrix" (4x4 row-major)}}}.
    """
    from ..kinematics import fk as report
    from ..output import refuse_inputs, write_atomic

    if batch is not None and output is None:
        raise click.UsageError("--batch needs -o OUT.npy or -o OUT.csv")
    if batch is not None and output.suffix.lower() not in (".npy", ".csv"):
        raise click.UsageError(f"-o {output}: batch output must be .npy or .csv")
    if batch is not None and (jacobian or fmt != "table"):
        raise click.UsageError("--batch writes poses only: --jacobian and --format do not apply")
    if batch is None and output is not None and output.suffix.lower() == ".npy":
        raise click.UsageError(f"-o {output}: a .npy output needs --batch (one pose is text)")
    if jacobian and fmt == "csv":
        raise click.UsageError("--jacobian needs --format table or json")
    refuse_inputs([output], [source, batch])
    src, kin = load(source, root)
    degrees = not rad
    values = joint_values(kin, joint_specs)
    base_q = kin.configuration(values, degrees, limits=not no_limits)
    if batch is not None:
        _fk_batch(kin, src, batch, output, frames, base_q, degrees, not no_limits)
        return
    pose = report.pose_report(kin, base_q, frames, degrees, jacobian)
    render = {"table": report.render_table, "json": report.render_json, "csv": report.render_csv}
    text = render[fmt](pose)
    if output is not None:
        write_atomic({output: (text.rstrip("\n") + "\n").encode()})
        click.echo(f"wrote {output}", err=True)
    else:
        click.echo(text.rstrip("\n"))


def _fk_batch(kin, src, batch, output, frames, base_q, degrees, limits):
    from ..kinematics.batches import check_batch_limits, read_batch, write_batch
    from ..kinematics.urdf_tree import leaf_links
    from ..progress import Progress

    columns, values, lines = read_batch(batch, kin)
    if limits:
        check_batch_limits(kin, columns, values, degrees, lines, batch)
    names = list(frames) or leaf_links(src.urdf_text)
    ids = [kin.frame_id(n) for n in names]
    qs = kin.batch_configurations(columns, values, degrees, base_q)
    poses = kin.batch_poses(qs, ids, Progress(len(qs), "fk"))
    write_batch(output, poses, names)
    click.echo(
        f"wrote {output}: {len(qs)} configurations x {len(names)} frames ({', '.join(names)})",
        err=True,
    )
