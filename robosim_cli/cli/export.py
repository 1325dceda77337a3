"""`robosim export`: the posed robot as meshes (GLB/glTF with animation, STL, OBJ, PLY)."""

from __future__ import annotations

from pathlib import Path

import click

from ..numbers import counted
from .boundary import note, warn
from .options import (
    default_output,
    drawing_options,
    joint_names,
    joint_option,
    joint_values,
    load,
    output_option,
    source_options,
    sweeps_option_values,
    warn_if_radians,
)


@click.command(
    epilog="""
\b
Examples:
  robosim export robots/paper_robot.lsp -j arm1=45 -o pose.glb
  robosim export robots/paper_robot.lsp       writes robots/paper_robot.glb
  robosim export talos_full_v2                writes ./talos_full_v2.glb
  robosim export my_robot.urdf --package-dir ~/ws/src -o robot.glb
  robosim export robots/scara.lsp -o scara.stl
  robosim export robots/paper_robot.lsp --sweep arm1=0:90:30 --fps 15 -o sweep.glb
  robosim export robots/paper_robot.lsp --sweep arm4=0:180:10 -o frames/pose_%03d.stl
  robosim export robots/paper_robot.lsp --part arm3 -o arm3.glb
"""
)
@source_options
@joint_option
@output_option(
    "OUT.glb, .gltf, .stl, .obj or .ply; a name with %03d writes a series. "
    "Default: NAME.glb beside a .lsp program, ./NAME.glb for a URDF file or a robot name."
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
    callback=lambda ctx, param, v: _finite_fps(v),
    default=15.0,
    show_default=True,
    help="Keyframes per second of a sweep's animation.",
)
@drawing_options
def export(
    source,
    root,
    rad,
    package_dirs,
    xacro_args,
    joint_specs,
    output,
    sweeps,
    fps,
    no_limits,
    sections,
    part,
    from_,
):
    """The posed robot as a mesh file, in world coordinates.

    GLB/glTF keep one node per link, named after it, with its colours, the
    real meshes of URDF robots, and polylines as line primitives. STL, OBJ and
    PLY hold one merged mesh (lines left out). Cylinders, cones and spheres
    are tessellated with --sections facets. Coordinates are in metres.
    """
    from ..drawing.geometry import link_geometry
    from ..drawing.keyframes import keyframe_values, sweep_steps
    from ..drawing.mesh_export import output_format, scene_bytes
    from ..drawing.selection import check_not_empty, link_poses, select
    from ..output import refuse_inputs, write_atomic
    from ..sources.meshes import source_inputs

    if output is None:
        output = default_output(source, ".glb")
    fmt = output_format(output)
    series = _check_output(output, fmt, sweeps, part, from_)
    parsed = sweeps_option_values(sweeps, joint_names(joint_specs))
    refuse_inputs([output], [source])
    src, kin = load(source, root, package_dirs, xacro_args)
    degrees = not rad
    values = joint_values(kin, joint_specs, multi_dof=True, degrees=degrees)
    warn_if_radians(kin, values, degrees)
    ends = [(s.joint, v) for s in parsed for v in (s.start, s.stop)]
    warn_if_radians(kin, ends, degrees, "--sweep")
    swept = [s.joint for s in parsed]  # set by the sweep: no home note for them
    base_q = kin.configuration(values, degrees, limits=not no_limits, elsewhere=swept)
    meshes = source_inputs(src)  # the program, its includes, its meshes
    if not series:
        refuse_inputs([output], meshes)
    links = link_geometry(src, sections, warn)
    sel = select(src, kin, part, from_)
    check_not_empty(links, sel)
    if not parsed:
        write_atomic({output: scene_bytes(fmt, links, link_poses(kin, base_q, sel), note)})
        click.echo(f"wrote {output}: {counted(len(sel.links), 'link')}", err=True)
        return
    steps = sweep_steps(parsed)
    qs = [
        kin.configuration(v, degrees, limits=not no_limits)
        for v in keyframe_values(values, parsed, steps)
    ]
    if series:
        _write_series(output, fmt, links, kin, sel, qs, [source, *meshes])
    else:
        _write_animation(output, fmt, links, kin, sel, qs, fps)


def _check_output(output: Path, fmt: str, sweeps, part, from_) -> bool:
    """Whether -o names a numbered series; a usage error for an output the options
    cannot make (two placeholders, too wide a number, a series without --sweep, an
    animation in a format without one) and for --part with --from."""
    from ..drawing.mesh_export import MAX_SERIES_WIDTH, SERIES_RE

    series = SERIES_RE.search(output.name) is not None
    if len(SERIES_RE.findall(str(output))) > 1:
        raise click.UsageError(f"-o {output}: a numbered series takes one %d placeholder")
    width = SERIES_RE.search(output.name)
    if width is not None and int(width.group()[1:-1] or 0) > MAX_SERIES_WIDTH:
        raise click.UsageError(
            f"-o {output}: {width.group()} pads numbers to more than {MAX_SERIES_WIDTH} digits"
        )
    if part and from_:
        raise click.UsageError("give --part or --from, not both")
    if series and not sweeps:
        raise click.UsageError(f"-o {output}: a numbered series needs --sweep")
    if sweeps and not series and fmt not in (".glb", ".gltf"):
        raise click.UsageError(
            f"-o {output}: an animated sweep needs .glb or .gltf; for {fmt} snapshots use a "
            f"numbered name such as pose_%03d{fmt}"
        )
    return series


def _write_series(output: Path, fmt: str, links, kin, sel, qs, inputs) -> None:
    """One file per keyframe, numbered by -o's placeholder, none of them an input."""
    from ..drawing.mesh_export import scene_bytes, series_paths
    from ..drawing.selection import link_poses
    from ..output import refuse_inputs, write_atomic
    from ..progress import Progress

    steps = len(qs)
    progress = Progress(steps, "export")
    files = {}
    paths = series_paths(output, steps)
    refuse_inputs(paths, inputs)
    for k, path in enumerate(paths):
        files[path] = scene_bytes(fmt, links, link_poses(kin, qs[k], sel), note)
        progress(k + 1)
    write_atomic(files, root=output.parent)  # a numbered file never lands elsewhere
    click.echo(f"wrote {steps} files: {min(files)} .. {max(files)}", err=True)


def _write_animation(output: Path, fmt: str, links, kin, sel, qs, fps: float) -> None:
    """One glTF scene whose animation runs through the keyframes at `fps`."""
    import numpy as np

    from ..drawing.gltf import Animation
    from ..drawing.mesh_export import scene_bytes
    from ..drawing.selection import link_poses
    from ..output import write_atomic
    from ..progress import Progress

    steps = len(qs)
    progress = Progress(steps, "export")
    keyframes = []
    for k, q in enumerate(qs):
        keyframes.append(link_poses(kin, q, sel))
        progress(k + 1)
    poses = {n: np.stack([f[n] for f in keyframes]) for n in keyframes[0]}
    anim = Animation(np.arange(steps) / fps, poses)
    write_atomic({output: scene_bytes(fmt, links, keyframes[0], note, anim)})
    click.echo(
        f"wrote {output}: {counted(len(sel.links), 'link')}, {steps} keyframes at {fps:g} fps "
        f"({steps / fps:.2f} s)",
        err=True,
    )


def _finite_fps(value: float) -> float:
    if value != value:  # NaN passes every range check
        raise click.BadParameter("must be a finite number", param_hint="'--fps'")
    return value
