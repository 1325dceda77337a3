"""`robosim dyn`: mass, centre of mass, gravity torques and mass matrix at a pose."""

from __future__ import annotations

import click

from .options import joint_option, joint_values, load, source_options, warn_if_radians


@click.command(
    epilog="""
\b
Examples:
  robosim dyn robots/paper_robot.lsp -j arm2=90
  robosim dyn -j arm2=90                  the program of the current folder
  robosim dyn ur5_robot -j shoulder_lift_joint=-90 --format json
  robosim dyn ur5_robot --rad -j shoulder_lift_joint=-1.5708
"""
)
@source_options
@joint_option
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
@click.option("--no-limits", is_flag=True, help="Allow values outside the joint limits.")
def dyn(source, root, rad, package_dirs, xacro_args, joint_specs, fmt, no_limits):
    """Mass, gravity torques and mass matrix of SOURCE at a pose.

    Gravity torque: what each movable joint must apply to hold the pose
    (Pinocchio's generalized gravity, -9.81 m/s^2 along world z), per velocity
    coordinate: N·m for one that turns (revolute and continuous joints, the
    rotations of a floating joint, NAME[3..5], or of a planar one, NAME[2]), N
    for one that slides (prismatic joints, the translations of the others). Programs get their
    inertials from their geometry; URDF robots use their own; a robot without
    mass has no centre of mass. JSON: {"units", "values", "mass", "com" (null
    without mass), "joints", "gravity_torque": {NAME: value}, "mass_matrix",
    "moves_no_mass": [joints with no mass below them]}; "values" echoes the
    pose (every 1-dof joint, in its unit), "units" names the unit of each entry.
    """
    from ..kinematics import dyn as dynmod
    from . import dyn_report

    _, kin = load(source, root, package_dirs, xacro_args)
    degrees = not rad
    values = joint_values(kin, joint_specs, multi_dof=True, degrees=degrees)
    warn_if_radians(kin, values, degrees)
    q = kin.configuration(values, degrees, limits=not no_limits)
    report = dynmod.dynamics_report(kin, q, degrees, values)
    click.echo(
        dyn_report.render_json(report) if fmt == "json" else dyn_report.render_table(report, kin)
    )
