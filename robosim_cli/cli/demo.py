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
    type=click.Path(path_type=Path),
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
    from ..errors import InputError, Pos
    from ..kinematics.layer import kinematics_of
    from ..model.compile import compile_file
    from ..output import write_atomic
    from ..sources.robot_source import program_source

    if out_dir.exists() and not out_dir.is_dir():  # a file, or a symlink to one
        raise InputError(
            "this is a file, and the demo writes into a folder: give --out-dir FOLDER",
            Pos.of_file(str(out_dir)),
        )
    if out_dir.is_symlink() and not out_dir.exists():
        raise InputError(
            "this is a symlink to nothing: give --out-dir an existing folder or a new name",
            Pos.of_file(str(out_dir)),
        )
    source = paper_robot_path()
    out = out_dir / "paper_robot.urdf"
    figure = out_dir / "paper_robot.png"
    glb = out_dir / "paper_robot.glb"
    compiled = compile_file(source, out_dir=out_dir)
    robot = compiled.robot
    src = program_source(compiled, "paper_robot", out_dir)
    kin = kinematics_of(src)
    lines = [f"robosim demo: the robot of the paper's Table 4 ({source})"]
    lines.append(f"  wrote {out} ({len(robot.links)} links, {len(robot.joints)} joints)")
    for j in robot.joints:
        lines.append(f"  joint {j.name:<6} {j.type:<9} {j.parent} -> {j.child}")
    tip = kin.frame_id("arm4")
    # The centre of the far face of arm4's box (1 x 5 x 0.5, drawn from its origin).
    far_end = (0.5, 5.0, 0.25, 1.0)
    lines.append("  the end of arm4 (Pinocchio forward kinematics, length units):")
    for label, values in DEMO_POSES.items():
        (pose,) = kin.poses(kin.configuration(values), [tip])
        x, y, z = (pose @ far_end)[:3]
        given = ", ".join(f"{k}={v:g}" for k, v in values.items()) or "all joints 0"
        lines.append(f"    {label:<19} ({given:<12}) x={x:8.4f} y={y:8.4f} z={z:8.4f}")
    png, glb_bytes = _pictures(src, kin)
    lines.append(
        f"  wrote {figure} (the paper's figure: home, main axis rotated, last joint rotated)"
    )
    lines.append(f"  wrote {glb} (the robot with its main axis rotated 45 degrees)")
    # One plan: the URDF, its meshes, the figure and the GLB appear together or not at
    # all, and none of them (a symlink's target neither) outside --out-dir.
    files = {**compiled.urdf.files, out: compiled.urdf.text.encode("utf-8")}
    files.update({figure: png, glb: glb_bytes})
    write_atomic(files, compiled.inputs, root=out_dir)
    click.echo("\n".join(lines))


def _pictures(src, kin) -> tuple[bytes, bytes]:
    """The paper's figure (three poses, four viewports) and the posed robot as GLB."""
    from ..drawing.figure import figure_rows
    from ..drawing.geometry import link_geometry
    from ..drawing.mesh_export import scene_bytes
    from ..drawing.render import figure_png
    from ..drawing.selection import link_poses, select

    poses = [(label, values) for label, values in DEMO_POSES.items()]
    rows = figure_rows(src, kin, {}, poses, True, True, SECTIONS, None, None, note)
    png = figure_png(rows, title="robosim: the robot of the paper (Table 4)")
    links = link_geometry(src, SECTIONS, note)
    q = kin.configuration(DEMO_POSES["main axis rotated"])
    posed = link_poses(kin, q, select(src, kin, None, None))
    return png, scene_bytes(".glb", links, posed, note)
