"""`robosim joints`: the movable joints of a robot, in batch column order."""

from __future__ import annotations

import json

import click

from .options import load, source_options


@click.command(
    epilog="""
\b
Examples:
  robosim joints robots/scara.lsp
  robosim joints talos_full_v2 --format json
"""
)
@source_options
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def joints(source, root, rad, fmt):
    """The movable joints of SOURCE in order: type, axis, limits, units.

    This is the column order of a .npy batch for `robosim fk --batch`.
    """
    from ..kinematics.joint_list import joints_rows, render_joints

    _, kin = load(source, root)
    rows = joints_rows(kin, degrees=not rad)
    if fmt == "json":
        click.echo(json.dumps(rows, indent=2))
        return
    click.echo(render_joints(rows))
    for name in kin.mimics:
        click.echo(f"mimic: {kin.mimic_text(name)} (follows, takes no value)")
