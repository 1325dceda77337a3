"""`robosim fk`: joint values in, world poses out (table, JSON, CSV, batches)."""

from __future__ import annotations

from pathlib import Path

import click

from .options import (
    is_stdout,
    joint_option,
    joint_values,
    load,
    source_options,
    text_format,
    text_format_option,
    warn_if_radians,
)


@click.command(
    epilog="""
\b
Examples:
  robosim fk robots/paper_robot.lsp --joint arm1=45
  robosim fk --joint arm1=45                  the program of the current folder
  robosim fk ur5_robot -j shoulder_pan_joint=30,elbow_joint=-60 --frame tool0
  robosim fk panda --format json --jacobian panda_hand
  robosim fk robot.urdf --rad -j j1=1.57 -o pose.csv     CSV, from the extension
  robosim fk robot.lsp -o -                   to standard output
  robosim fk ur5_robot --batch configs.npy --frame tool0 -o poses.npy   radians in
  robosim fk ur5_robot --batch configs.npy --deg -o poses.npy           degrees in
  robosim fk robots/scara.lsp --batch q.csv -o poses.csv               degrees in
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
@text_format_option
@click.option(
    "--jacobian",
    metavar="FRAME",
    help="Add FRAME's 6xN Jacobian, world-aligned axes at its origin.",
)
@click.option(
    "--batch",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Many configurations: a .csv (header of joint names; angles in degrees, or "
    "radians with --rad) or a .npy (N x joints in `robosim joints` order; SI: radians "
    "and metres, or degrees with --deg). Needs -o.",
)
@click.option(
    "--deg",
    is_flag=True,
    help="A .npy batch's angles are in degrees (a .npy is radians otherwise).",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, allow_dash=True, path_type=Path),
    help="Write to this file, - for standard output; the format follows the extension. "
    "With --batch: .npy (N x frames x 4 x 4, metres) or .csv (- writes CSV).",
)
@click.option("--no-limits", is_flag=True, help="Allow values outside the joint limits.")
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="Worker processes for --batch; 1 runs in this process [default: one per core].",
)
def fk(
    source,
    root,
    rad,
    package_dirs,
    xacro_args,
    joint_specs,
    frames,
    fmt,
    jacobian,
    batch,
    deg,
    output,
    no_limits,
    workers,
):
    """World pose of every link of SOURCE at the given joint values.

    Positions are in metres (the URDF's length unit), roll/pitch/yaw in
    degrees (URDF's fixed-axis convention). JSON: {"units", "joints": {NAME:
    value}, "links": {LINK: {"xyz", "rpy", "quat" (x y z w), "matrix" (4x4
    row-major)}}}; "units" names the unit of each.
    """
    from ..kinematics import fk as report
    from ..kinematics import multidof
    from ..output import refuse_inputs, write_atomic
    from . import fk_report

    if rad and deg:
        raise click.UsageError("give --rad or --deg, not both")
    to_stdout = is_stdout(output)
    suffix = output.suffix.lower() if output is not None and not to_stdout else ""
    if batch is not None and output is None:
        raise click.UsageError("--batch needs -o OUT.npy or -o OUT.csv")
    if batch is not None and not to_stdout and suffix not in (".npy", ".csv"):
        raise click.UsageError(f"-o {output}: batch output must be .npy or .csv (or - for CSV)")
    if batch is not None and (jacobian or fmt is not None):
        raise click.UsageError("--batch writes poses only: --jacobian and --format do not apply")
    if batch is None and workers is not None:
        raise click.UsageError("--workers applies to --batch only")
    if batch is None and suffix == ".npy":
        raise click.UsageError(f"-o {output}: a .npy output needs --batch (one pose is text)")
    refuse_inputs([None if to_stdout else output], [source, batch])
    if batch is None:
        fmt = text_format(fmt, output, suffix, "fk")
    if jacobian and fmt == "csv":
        raise click.UsageError("--jacobian needs --format table or json")
    src, kin = load(source, root, package_dirs, xacro_args)
    from ..sources.meshes import source_inputs

    refuse_inputs([None if to_stdout else output], source_inputs(src))
    degrees = not rad
    values = joint_values(kin, joint_specs, multi_dof=batch is None, degrees=degrees)
    warn_if_radians(kin, values, degrees)
    if batch is not None:
        _fk_batch(kin, src, batch, output, frames, values, degrees, deg, not no_limits, workers)
        return
    base_q = multidof.configuration(kin, values, degrees, limits=not no_limits)
    pose = report.pose_report(kin, base_q, frames, degrees, jacobian, given=values)
    render = {
        "table": fk_report.render_table,
        "json": fk_report.render_json,
        "csv": fk_report.render_csv,
    }
    text = render[fmt](pose)
    if output is not None and not to_stdout:
        write_atomic({output: (text.rstrip("\n") + "\n").encode()})
        units = f" {fk_report.TABLE_UNITS}" if fmt == "csv" else ""  # the others say their own
        click.echo(f"wrote {output}: {len(pose['links'])} frames as {fmt}{units}", err=True)
    else:
        click.echo(text.rstrip("\n"))
        if fmt == "csv":  # the table ends with its units line; a CSV has none of its own
            click.echo(fk_report.TABLE_UNITS, err=True)


def _fk_batch(kin, src, batch, output, frames, held, degrees, deg, limits, workers):
    from ..kinematics.batch import write_poses
    from ..output import is_special
    from ..progress import Progress
    from ..sources.urdf_tree import leaf_links
    from .fk_batch import (
        batch_csv_text,
        check_batch_limits,
        check_batch_mimics,
        read_batch,
        units_read,
        write_batch,
        write_npy_rows,
    )

    columns, values, lines = read_batch(batch, kin)
    # -j's values (the others at home, but the batch's own columns: no note for them)
    base_q = kin.configuration(held, degrees, limits, elsewhere=[c.name for c in columns])
    # A .npy array is SI (radians, metres) unless --deg; a CSV file follows --joint.
    batch_degrees = deg if batch.suffix.lower() == ".npy" else degrees
    if limits:
        check_batch_limits(kin, columns, values, batch_degrees, lines, batch)
    names = list(frames) or leaf_links(src.urdf_text)
    ids = [kin.frame_id(n) for n in names]
    qs = kin.batch_configurations(columns, values, batch_degrees, base_q)
    if limits:
        check_batch_mimics(kin, qs, batch_degrees, lines, batch)
    progress = Progress(len(qs), "fk")
    read = units_read(batch, columns, batch_degrees)
    where = "standard output" if is_stdout(output) else str(output)
    if output.suffix.lower() == ".npy" and not is_special(output):  # rows written as done
        write_npy_rows(
            output,
            (len(qs), len(ids), 4, 4),
            lambda put: write_poses(kin.model, qs, ids, put, workers=workers, progress=progress),
        )
    else:
        poses = kin.batch_poses(qs, ids, progress, workers=workers)
        if is_stdout(output):
            click.echo(batch_csv_text(poses, names), nl=False)
        else:
            write_batch(output, poses, names)
    written = "4x4 poses in metres" if output.suffix.lower() == ".npy" else "xyz in metres"
    click.echo(
        f"wrote {where}: {len(qs)} configurations x {len(names)} frames ({', '.join(names)}); "
        f"{read}; {written}",
        err=True,
    )
