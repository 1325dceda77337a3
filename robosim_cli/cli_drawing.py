"""Commands that draw: export (meshes, animations) and render (the paper's figure)."""

from __future__ import annotations

from pathlib import Path

import click

from .cli_options import drawing_options, joint_option, joint_values, load, source_options


def warn(message: str) -> None:
    click.echo(f"warning: {message}", err=True)


@click.command(
    epilog="""
\b
Examples:
  robosim export robots/paper_robot.lsp -j arm1=45 -o pose.glb
  robosim export talos_full_v2 -o talos.glb
  robosim export robots/scara.lsp -o scara.stl
  robosim export robots/paper_robot.lsp --sweep arm1=0:90:30 --fps 15 -o sweep.glb
  robosim export robots/paper_robot.lsp --sweep arm4=0:180:10 -o frames/pose_%03d.stl
  robosim export robots/paper_robot.lsp --part arm3 -o arm3.glb
"""
)
@source_options
@joint_option
@click.option(
    "-o",
    "--output",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="OUT.glb, .gltf, .stl, .obj or .ply; a name with %03d writes a series.",
)
@click.option(
    "--sweep",
    "sweeps",
    multiple=True,
    metavar="NAME=FROM:TO[:STEPS]",
    help="Move joints together over STEPS keyframes (default 30): a glTF animation, "
    "or one file per step with a numbered output name.",
)
@click.option(
    "--fps",
    type=click.FloatRange(min=0.1, max=1000),
    default=15.0,
    show_default=True,
    help="Keyframes per second of a sweep's animation.",
)
@drawing_options
def export(source, root, rad, joint_specs, output, sweeps, fps, no_limits, sections, part, from_):
    """The posed robot as a mesh file, in world coordinates.

    GLB/glTF keep one node per link, named after it, with its colours, the
    real meshes of URDF robots, and polylines as line primitives. STL, OBJ and
    PLY hold one merged mesh (lines left out). Cylinders, cones and spheres
    are tessellated with --sections facets.
    """
    from . import export as ex
    from .output import write_atomic

    fmt = ex.output_format(output)
    series = ex.SERIES_RE.search(output.name) is not None
    if part and from_:
        raise click.UsageError("give --part or --from, not both")
    if series and not sweeps:
        raise click.UsageError(f"-o {output}: a numbered series needs --sweep")
    if sweeps and not series and fmt not in (".glb", ".gltf"):
        raise click.UsageError(
            f"-o {output}: an animated sweep needs .glb or .gltf; for {fmt} snapshots use a "
            f"numbered name such as pose_%03d{fmt}"
        )
    try:
        parsed = [ex.parse_sweep(s) for s in sweeps]
        ex.check_sweeps(
            parsed, [p.split("=")[0].strip() for s in joint_specs for p in s.split(",")]
        )
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--sweep'") from exc
    from .output import refuse_inputs

    refuse_inputs([output], [source])
    src, kin = load(source, root)
    degrees = not rad
    values = joint_values(kin, joint_specs)
    base_q = kin.configuration(values, degrees, limits=not no_limits)
    notify = lambda msg: click.echo(f"note: {msg}", err=True)  # noqa: E731
    links = ex.geometry(src, sections, warn)
    sel = ex.select(src, kin, part, from_)
    ex.check_not_empty(links, sel)
    if not parsed:
        write_atomic({output: ex.scene_bytes(fmt, links, ex.link_poses(kin, base_q, sel), notify)})
        click.echo(f"wrote {output}: {len(sel.links)} links", err=True)
        return
    steps = ex.sweep_steps(parsed)
    qs = []
    for k in range(steps):
        step_values = dict(values)
        for s in parsed:
            step_values[s.joint] = s.start + (s.stop - s.start) * k / (steps - 1)
        qs.append(kin.configuration(step_values, degrees, limits=not no_limits))
    from .progress import Progress

    progress = Progress(steps, "export")
    if series:
        files = {}
        for k, path in enumerate(ex.series_paths(output, steps)):
            files[path] = ex.scene_bytes(fmt, links, ex.link_poses(kin, qs[k], sel), notify)
            progress(k + 1)
        write_atomic(files)
        click.echo(f"wrote {steps} files: {min(files)} .. {max(files)}", err=True)
        return
    import numpy as np

    from .gltf import Animation

    frames = []
    for k, q in enumerate(qs):
        frames.append(ex.link_poses(kin, q, sel))
        progress(k + 1)
    anim = Animation(
        np.arange(steps) / fps, {n: np.stack([f[n] for f in frames]) for n in frames[0]}
    )
    write_atomic({output: ex.scene_bytes(fmt, links, frames[0], notify, anim)})
    click.echo(
        f"wrote {output}: {len(sel.links)} links, {steps} keyframes at {fps:g} fps "
        f"({steps / fps:.2f} s)",
        err=True,
    )


@click.command(
    epilog="""
\b
Examples:
  robosim render robots/paper_robot.lsp -o figure.png
  robosim render robots/paper_robot.lsp --pose "" --pose arm1=45 --pose arm4=60 -o paper.png
  robosim render talos_full_v2 --labels -o talos.png
  robosim render robots/six_axis.lsp --from wrist1 -o wrist.png
"""
)
@source_options
@joint_option
@click.option(
    "--pose",
    "pose_specs",
    multiple=True,
    metavar='"a=10,b=20"',
    help='One row of viewports per pose (repeatable; "" is home). '
    "Without --pose: one row at the --joint values.",
)
@click.option(
    "-o",
    "--output",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The picture, a .png file.",
)
@click.option("--labels", is_flag=True, help="Write link names at their origins.")
@drawing_options
def render(
    source, root, rad, joint_specs, pose_specs, output, labels, no_limits, sections, part, from_
):
    """The paper's figure: four viewports per pose, as a PNG.

    Each pose is a row of top, front, side and isometric views, shaded, on a
    ground grid. Needs no display or GPU.

    --pose values add to the --joint ones.
    """
    from .errors import InputError
    from .figure import figure_rows
    from .render import render_figure

    if output.suffix.lower() != ".png":
        raise InputError(f"-o {output}: render writes a .png picture")
    if part and from_:
        raise click.UsageError("give --part or --from, not both")
    from .output import refuse_inputs

    refuse_inputs([output], [source])
    src, kin = load(source, root)
    base = joint_values(kin, joint_specs)
    poses = [(None, joint_values(kin, (spec,))) for spec in pose_specs] or [(None, {})]
    rows = figure_rows(src, kin, base, poses, not rad, not no_limits, sections, part, from_, warn)
    render_figure(rows, output, labels=labels, title=src.name)
    click.echo(f"wrote {output}: {len(rows)} pose(s) x 4 viewports", err=True)
