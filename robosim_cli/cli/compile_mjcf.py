"""`robosim compile SOURCE -o robot.xml` (or `--format mjcf`): MJCF, built with MuJoCo's
MjSpec by simulation/mjcf.py; this module reads the options and writes the files."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import click

from ..numbers import counted
from ..output import OutputPlan, is_special, landing
from .boundary import print_diagnostics
from .options import load

MJCF_ONLY = ("actuators", "floating", "scene")


def default_output(source: str) -> Path:
    """SOURCE.xml beside a program or URDF file; NAME.xml here for a robot's name."""
    path = Path(source)
    if path.is_file():
        return path.with_suffix(".xml")
    return Path(f"{source.rsplit('/', 1)[-1]}.xml")


def write_mjcf(
    source: str,
    output: str | None,
    root: str | None,
    package_dirs: Sequence[Path],
    xacro_args: dict[str, str],
    actuators: str,
    floating: bool,
    scene: bool,
) -> None:
    """The MJCF of SOURCE at `output` (- for stdout), with the meshes it converts in
    NAME_meshes/ beside it; written together or not at all."""
    from ..simulation.mjcf import MjcfOptions, build_mjcf
    from ..sources.meshes import source_inputs

    src, _ = load(source, root, package_dirs, xacro_args)
    to_stdout = output == "-"
    out = None if to_stdout else Path(output) if output else default_output(source)
    no_folder = out is None or is_special(out)
    out_dir = Path.cwd() if no_folder or out is None else landing(out).parent
    options = MjcfOptions(actuators=actuators, floating=floating, scene=scene)
    mjcf = build_mjcf(src, out_dir, options)
    print_diagnostics(mjcf.warnings)
    plan = OutputPlan(root=out_dir, inputs=[*source_inputs(src), *mjcf.read])
    for path, data in mjcf.files.items():
        plan.add(path, data)
    text = mjcf.xml()
    if out is not None:
        plan.add(out, text.encode("utf-8"), anywhere=True)
    plan.commit()
    what = (
        f"{counted(mjcf.bodies, 'body', 'bodies')}, {counted(mjcf.joints, 'joint')}, "
        f"{counted(mjcf.actuators, 'actuator')}"
        f" ({actuators if mjcf.actuators else 'none'})"
        + (f"; {len(mjcf.files)} mesh(es) converted for MuJoCo" if mjcf.files else "")
    )
    if to_stdout:
        click.echo(text, nl=False)
        click.echo(f"{source}: MJCF, {what}", err=True)
        return
    click.echo(f"wrote {out}: MJCF, {what}", err=True)
