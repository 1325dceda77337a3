"""`robosim joints`: the movable joints of a robot, in batch column order."""

from __future__ import annotations

import json

import click

from ..numbers import clean, counted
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
    batch columns, then the passive joints of closed loops (with "passive":
    true and their "loop"; they are no batch column: each loop solves its
    own from its driven joints, which have "driven": true).

    A robot with closed loops: a joint inside a loop is passive unless its
    object says (driven t); each loop is listed with its joints and degrees of
    freedom.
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
        click.echo(json.dumps([*rows, *passive_rows(kin, degrees)], indent=2))
        return
    click.echo(render_joints(rows))
    for name in kin.mimics:
        click.echo(f"mimic: {kin.mimic_text(name)} (follows, takes no value)")
    for line in loop_lines(kin):
        click.echo(line)
    for line in home_lines(kin, rows, degrees):
        click.echo(line)
    for line in render_multi_dof(multi_dof_rows(kin)):
        click.echo(line)


def loop_lines(kin) -> list[str]:
    """A line per passive joint and per loop (closure), after the table."""
    if kin.loops is None:
        return []
    loops = kin.loops.loops
    out = [
        f"passive: {name} (solved by loop '{kin.loops.loop_of(name)}', takes no value)"
        for name in loops.passive
    ]
    dof = loops.degrees_of_freedom(kin.home())
    for group in loops.groups:  # closures that share joints move together: one line
        members = [j for j in loops.joints if group in j.groups]
        listing = ", ".join(f"{j.name} ({'passive' if j.passive else 'driven'})" for j in members)
        closures = ", ".join(
            f"{c.name} ({c.type} joint of {c.child} onto {c.parent})"
            for c in loops.closures_of(group)
        )
        out.append(
            f"loop: {closures}; joints {listing}; {counted(dof[group], 'degree')} of freedom"
        )
    return out


def passive_rows(kin, degrees: bool) -> list[dict]:
    """The JSON rows of the passive joints (after the batch columns)."""
    if kin.loops is None:
        return []
    home = kin.user_values(kin.home(), degrees)
    out = []
    for name in kin.loops.loops.passive:
        j = kin.joint_info(name)
        limits = None
        if j.lower is not None and j.upper is not None:
            limits = [j.user_value(j.lower, degrees), j.user_value(j.upper, degrees)]
        out.append(
            {
                "name": name,
                "type": j.kind,
                "axis": list(j.axis) if j.axis else None,
                "limits": limits,
                "unit": j.unit(degrees),
                "limits_problem": j.limits_problem,
                "home": home.get(name),
                "passive": True,
                "loop": kin.loops.loop_of(name),
            }
        )
    return out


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
            rest = "ik, path, workspace, view and sim keep it at home"
            if r["type"] == "ball":
                rest = "the others take its three joints by name"
            takes = (
                f'fk, dyn, render and export take -j {r["name"]}="{words}": {r["value"]}; {rest}'
            )
        else:
            takes = "takes no -j value, stays at home"
        out.append(f"{r['name']}: {r['type']} joint, {q}, nv {r['nv']} ({r['velocity']}); {takes}")
    return out
