"""`robosim demo`: the main job on the bundled paper robot."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import click

from .output import write_atomic
from .pipeline import compile_file

# The paper's figure: home, main axis rotated, last joint rotated.
DEMO_POSES = {"home": {}, "main axis rotated": {"arm1": 45.0}, "last joint rotated": {"arm4": 60.0}}


def paper_robot_path() -> Path:
    return Path(str(resources.files("robosim_cli.robots").joinpath("paper_robot.lsp")))


def run_demo(out_dir: Path) -> None:
    from .kinematics import Kinematics
    from .sources import RobotSource, build_model

    source = paper_robot_path()
    out = out_dir / "paper_robot.urdf"
    compiled = compile_file(source, out_dir=out_dir)
    write_atomic({**compiled.urdf.files, out: compiled.urdf.text.encode("utf-8")})
    robot = compiled.robot
    click.echo(f"robosim demo: the robot of the paper's Table 4 ({source})")
    click.echo(f"  wrote {out} ({len(robot.links)} links, {len(robot.joints)} joints)")
    for j in robot.joints:
        click.echo(f"  joint {j.name:<6} {j.type:<9} {j.parent} -> {j.child}")
    src = RobotSource("paper_robot", "program", compiled.urdf.text, out_dir, (), compiled)
    kin = Kinematics(build_model(src), "paper_robot")
    tip = kin.frame_id("arm4")
    # The centre of the far face of arm4's box (1 x 5 x 0.5, drawn from its origin).
    far_end = (0.5, 5.0, 0.25, 1.0)
    click.echo("  the end of arm4 (Pinocchio forward kinematics):")
    for label, values in DEMO_POSES.items():
        (pose,) = kin.poses(kin.configuration(values), [tip])
        x, y, z = (pose @ far_end)[:3]
        given = ", ".join(f"{k}={v:g}" for k, v in values.items()) or "all joints 0"
        click.echo(f"    {label:<19} ({given:<12}) x={x:8.4f} y={y:8.4f} z={z:8.4f}")
    _pictures(src, kin, out_dir)


def _pictures(src, kin, out_dir: Path) -> None:
    """The paper's figure (three poses, four viewports) and the posed robot as GLB."""
    from . import export as ex
    from .figure import figure_rows
    from .render import render_figure

    figure = out_dir / "paper_robot.png"
    glb = out_dir / "paper_robot.glb"
    notify = lambda msg: click.echo(f"note: {msg}", err=True)  # noqa: E731
    poses = [(label, values) for label, values in DEMO_POSES.items()]
    rows = figure_rows(src, kin, {}, poses, True, True, 48, None, None, notify)
    render_figure(rows, figure, title="robosim: the robot of the paper (Table 4)")
    links = ex.geometry(src, 48, notify)
    sel = ex.select(src, kin, None, None)
    q = kin.configuration(DEMO_POSES["main axis rotated"])
    write_atomic({glb: ex.scene_bytes(".glb", links, ex.link_poses(kin, q, sel), notify)})
    click.echo(
        f"  wrote {figure} (the paper's figure: home, main axis rotated, last joint rotated)"
    )
    click.echo(f"  wrote {glb} (the robot with its main axis rotated 45 degrees)")
