"""`robosim demo`: the main job on the bundled paper robot."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import click

from .output import write_atomic
from .pipeline import compile_file


def paper_robot_path() -> Path:
    return Path(str(resources.files("robosim_cli.robots").joinpath("paper_robot.lsp")))


def run_demo(out_dir: Path) -> None:
    source = paper_robot_path()
    out = out_dir / "paper_robot.urdf"
    compiled = compile_file(source, out_dir=out_dir)
    write_atomic({**compiled.urdf.files, out: compiled.urdf.text.encode("utf-8")})
    robot = compiled.robot
    click.echo(f"robosim demo: the robot of the paper's Table 4 ({source})")
    click.echo(f"  wrote {out} ({len(robot.links)} links, {len(robot.joints)} joints)")
    for j in robot.joints:
        click.echo(f"  joint {j.name:<6} {j.type:<9} {j.parent} -> {j.child}")
