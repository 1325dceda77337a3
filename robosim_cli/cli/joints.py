"""`robosim joints`: the movable joints of a robot, in batch column order."""

from __future__ import annotations

import json

import click

from ..numbers import clean
from .boundary import print_diagnostics
from .options import load, source_options


@click.command(
    epilog="""
\b
Examples:
  robosim joints robots/scara.lsp
  robosim joints                      the program of the current folder
  robosim joints talos_full_v2 --format json
  robosim joints ur5_robot --rad      limits in radians
"""
)
@source_options
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def joints(source, root, rad, package_dirs, xacro_args, fmt):
    """The movable joints of SOURCE in order: type, axis, limits, units.

    This is the column order of a .npy batch for `robosim fk --batch`. The axis
    is the joint's unit axis in its own frame; limits are in the unit shown
    (degrees for revolute joints, radians with --rad; metres for prismatic
    ones). Reversed or zero-width limits are shown as they are, with a
    warning: values outside them are refused unless --no-limits. Joints of
    several coordinates (floating, planar) take no value: they are listed after
    the table with their coordinates (nq positions, nv velocities). A joint
    whose home (its value where a command is given no -j) is not 0 gets a line
    too: a program's (home V), or 0 brought within the limits. JSON: a list of
    {"name", "type", "axis", "limits", "unit", "limits_problem", "home"}, the
    batch columns only.
    """
    from ..kinematics.joint_list import (
        joints_rows,
        limit_warnings,
        multi_dof_rows,
    )

    src, kin = load(source, root, package_dirs, xacro_args)
    degrees = not rad
    print_diagnostics(limit_warnings(kin, src, degrees))
    rows = joints_rows(kin, degrees)
    if fmt == "json":
        click.echo(json.dumps(rows, indent=2))
        return
    click.echo(render_joints(rows))
    for name in kin.mimics:
        click.echo(f"mimic: {kin.mimic_text(name)} (follows, takes no value)")
    for line in home_lines(kin, rows, degrees):
        click.echo(line)
    for line in render_multi_dof(multi_dof_rows(kin)):
        click.echo(line)


def render_joints(rows: list[dict]) -> str:
    if not rows:
        return "(no movable joints)"
    cells = []
    for r in rows:
        axis = " ".join(f"{clean(a):.6g}" for a in r["axis"]) if r["axis"] else "-"
        if r["limits"] is None:
            lim = "unbounded"
        else:
            lim = f"{r['limits'][0]:g} .. {r['limits'][1]:g}"
            if r.get("limits_problem"):
                lim += f" ({r['limits_problem']})"
        cells.append((r["name"], r["type"], axis, lim, r["unit"]))
    w = max(5, *(len(c[0]) for c in cells))
    aw = max(20, *(len(c[2]) for c in cells))
    lw = max(22, *(len(c[3]) for c in cells))
    out = [f"{'joint':<{w}}  {'type':<10}  {'axis':<{aw}}  {'limits':<{lw}}  unit"]
    for name, kind, axis, lim, unit in cells:
        out.append(f"{name:<{w}}  {kind:<10}  {axis:<{aw}}  {lim:<{lw}}  {unit}")
    return "\n".join(out)


def home_lines(kin, rows: list[dict], degrees: bool) -> list[str]:
    """A line for each joint whose home (where a command given no -j puts it) is
    not 0: a program's (home V), or 0 brought within the limits."""
    clamps = {c.joint: c for c in kin.home_clamps()}
    out = []
    for r in rows:
        name, unit = r["name"], r["unit"]
        if name in clamps:
            c = clamps[name]
            info = kin.joint(name)
            was = f"{info.user_value(c.home, degrees):g} {unit}"
            why = (
                f"{was} is outside its limits"
                if c.follower is None
                else f"{was} would put {c.follower} outside its limits"
            )
            out.append(f"home: {name} = {r['home']:g} {unit} ({why})")
        elif name in kin.homes:
            out.append(f"home: {name} = {r['home']:g} {unit} (its home slot)")
    return out


def render_multi_dof(rows: list[dict]) -> list[str]:
    """A line for each joint of several coordinates, after the table."""
    out = []
    for r in rows:
        q = f"nq {r['nq']}" + (f" ({r['position']})" if r["position"] else "")
        if r["value"]:
            words = " ".join(w for w in r["value"].split() if not w.startswith("("))
            rest = "every command but fk keeps it at home"
            if r["type"] == "ball":
                rest = "every command takes its three joints by name"
            takes = f'fk takes -j {r["name"]}="{words}": {r["value"]}; {rest}'
        else:
            takes = "takes no -j value, stays at home"
        out.append(f"{r['name']}: {r['type']} joint, {q}, nv {r['nv']} ({r['velocity']}); {takes}")
    return out
