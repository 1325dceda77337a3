"""`robosim demo`: the main job on the bundled paper robot (Table 4): its URDF,
where the end of the arm is in the paper's three poses, the figure and a GLB."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import click

from .boundary import note

# The paper's figure: home, main axis rotated, last joint rotated.
DEMO_POSES: dict[str, dict[str, float]] = {
    "home": {},
    "main axis rotated": {"arm1": 45.0},
    "last joint rotated": {"arm4": 60.0},
}
SECTIONS = 48


def paper_robot_path() -> Path:
    return Path(str(resources.files("robosim_cli.robots").joinpath("paper_robot.lsp")))


@click.command()
@click.option(
    "--out-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("robosim-demo"),
    show_default=True,
    help="Folder for what the demo writes.",
)
def demo(out_dir: Path) -> None:
    """The paper's robot (Table 4): URDF, poses, figure and GLB.

    \b
    Example:
      robosim demo --out-dir /tmp/demo
    """
    from ..kinematics.layer import kinematics_of
    from ..kinematics.sources import program_source
    from ..model.compile import compile_file
    from ..output import write_atomic

    source = paper_robot_path()
    out = out_dir / "paper_robot.urdf"
    compiled = compile_file(source, out_dir=out_dir)
    write_atomic({**compiled.urdf.files, out: compiled.urdf.text.encode("utf-8")})
    robot = compiled.robot
    click.echo(f"robosim demo: the robot of the paper's Table 4 ({source})")
    click.echo(f"  wrote {out} ({len(robot.links)} links, {len(robot.joints)} joints)")
    for j in robot.joints:
        click.echo(f"  joint {j.name:<6} {j.type:<9} {j.parent} -> {j.child}")
    src = program_source(compiled, "paper_robot", out_dir)
    kin = kinematics_of(src)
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
    from ..drawing.figure import figure_rows
    from ..drawing.geometry import link_geometry
    from ..drawing.mesh_export import scene_bytes
    from ..drawing.render import render_figure
    from ..drawing.selection import link_poses, select
    from ..output import write_atomic

    figure = out_dir / "paper_robot.png"
    glb = out_dir / "paper_robot.glb"
    poses = [(label, values) for label, values in DEMO_POSES.items()]
    rows = figure_rows(src, kin, {}, poses, True, True, SECTIONS, None, None, note)
    render_figure(rows, figure, title="robosim: the robot of the paper (Table 4)")
    links = link_geometry(src, SECTIONS, note)
    q = kin.configuration(DEMO_POSES["main axis rotated"])
    posed = link_poses(kin, q, select(src, kin, None, None))
    write_atomic({glb: scene_bytes(".glb", links, posed, note)})
    click.echo(
        f"  wrote {figure} (the paper's figure: home, main axis rotated, last joint rotated)"
    )
    click.echo(f"  wrote {glb} (the robot with its main axis rotated 45 degrees)")
