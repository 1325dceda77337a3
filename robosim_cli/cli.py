"""The `robosim` command line: chains the pipeline stages, prints diagnostics.

`RobosimGroup.invoke` is the one place where errors become messages and exit
codes (1 for bad input; click's own usage errors exit 2).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from .errors import Diagnostic, RobosimError, format_diagnostic

EXAMPLES = """
\b
Examples:
  robosim demo                               compile the paper's robot
  robosim compile robots/paper_robot.lsp     write robots/paper_robot.urdf
  robosim compile robot.lsp -o -             URDF to stdout
  robosim check robot.lsp                    every diagnostic, no output
  robosim show robots/paper_robot.lsp arm3   slots of arm3 and where they come from
  robosim fk robots/paper_robot.lsp -j arm1=45   where every link is
  robosim fk ur5_robot --frame tool0         a robot of example-robot-data
  robosim robots                             the names of those robots
  robosim export ur5_robot -o ur5.glb        posed meshes for any glTF viewer
  robosim render robots/paper_robot.lsp -o fig.png   the paper's four viewports
  robosim dyn robots/scara.lsp               mass, gravity torques, mass matrix
"""


def print_diagnostics(diags: list[Diagnostic]) -> None:
    for d in diags:
        click.echo(format_diagnostic(d), err=True)


class RobosimGroup(click.Group):
    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except RobosimError as exc:
            print_diagnostics(exc.diagnostics())
            errors = sum(d.severity == "error" for d in exc.diagnostics())
            if errors > 1:
                click.echo(f"{errors} errors", err=True)
            ctx.exit(exc.exit_code)


@click.group(
    cls=RobosimGroup, epilog=EXAMPLES, context_settings={"help_option_names": ["-h", "--help"]}
)
@click.version_option(package_name="robosim")
def cli() -> None:
    """robosim: robots as parametric, inheritable frame programs, compiled to URDF."""


def _program_arg():
    return click.argument("file", type=click.Path(exists=True, dir_okay=False, path_type=Path))


def _summary(compiled) -> str:
    robot = compiled.robot
    counts: dict[str, int] = {}
    for j in robot.joints:
        counts[j.type] = counts.get(j.type, 0) + 1
    kinds = ", ".join(f"{n} {t}" for t, n in sorted(counts.items()))
    text = f"{len(robot.links)} links, {len(robot.joints)} joints" + (
        f" ({kinds})" if kinds else ""
    )
    if compiled.urdf.polylines:
        text += f"; {compiled.urdf.polylines} polyline(s) have no URDF form, kept for export"
    return text


@cli.command(
    epilog="""
\b
Examples:
  robosim compile robots/paper_robot.lsp              -> robots/paper_robot.urdf
  robosim compile robots/scara.lsp -o build/scara.urdf
  robosim compile robot.lsp -o - | check_urdf /dev/stdin
"""
)
@_program_arg()
@click.option(
    "-o",
    "--output",
    "output",
    default=None,
    help="Output URDF file, or - for stdout. Default: FILE with .urdf beside the input.",
)
@click.option("--root", default=None, metavar="NAME", help="Object to use as the root link.")
def compile(file: Path, output: str | None, root: str | None) -> None:
    """Compile a frame program FILE to URDF.

    Writes atomically: after any error nothing is written and an existing
    output file is left untouched. A one-line summary goes to stderr.
    """
    from .output import write_atomic
    from .pipeline import compile_file

    to_stdout = output == "-"
    out = None if to_stdout else Path(output) if output else file.with_suffix(".urdf")
    out_dir = Path.cwd() if out is None else out.parent
    compiled = compile_file(file, out_dir=out_dir, root=root)
    print_diagnostics(compiled.warnings)
    if to_stdout:
        write_atomic(compiled.urdf.files)
        sys.stdout.write(compiled.urdf.text)
        click.echo(f"{file}: {_summary(compiled)}", err=True)
        return
    write_atomic({**compiled.urdf.files, out: compiled.urdf.text.encode("utf-8")})
    click.echo(f"wrote {out}: {_summary(compiled)}", err=True)


@cli.command()
@_program_arg()
@click.option("--root", default=None, metavar="NAME", help="Object to use as the root link.")
def check(file: Path, root: str | None) -> None:
    """Report every diagnostic of FILE; write nothing. Exit 0 when clean.

    \b
    Example:
      robosim check robots/paper_table4.lsp
    """
    from .pipeline import compile_file

    compiled = compile_file(file, root=root)
    print_diagnostics(compiled.warnings)
    click.echo(f"{file}: ok, {_summary(compiled)}", err=True)


@cli.command()
@_program_arg()
@click.argument("object_name", metavar="OBJECT")
@click.argument("slots", nargs=-1, metavar="[SLOT]...")
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def show(file: Path, object_name: str, slots: tuple[str, ...], fmt: str) -> None:
    """Every resolved slot of OBJECT (or the named SLOTs): value and origin.

    Each slot's evaluated value, and where it comes from: the object's own
    definition or the ancestor it is inherited from, with file:line.

    \b
    Examples:
      robosim show robots/paper_robot.lsp arm4
      robosim show robots/paper_robot.lsp arm4 draw model_point --format json
    """
    from .pipeline import load_frames
    from .show import describe_object, render_table

    loaded = load_frames(file)
    report = describe_object(loaded, object_name, slots)
    if fmt == "json":
        click.echo(json.dumps(report.to_json(), indent=2))
    else:
        click.echo(render_table(report))
    if report.failures:
        raise_failures(report.failures)


def raise_failures(diags: list[Diagnostic]) -> None:
    from .errors import CompileError

    raise CompileError(diags)


@cli.command()
@click.option(
    "--out-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("robosim-demo"),
    show_default=True,
    help="Folder for what the demo writes.",
)
def demo(out_dir: Path) -> None:
    """Compile the paper's robot (Table 4) and show what came out.

    \b
    Example:
      robosim demo --out-dir /tmp/demo
    """
    from .demo import run_demo

    run_demo(out_dir)


# -- kinematics: fk, joints, robots ---------------------------------------------------

SOURCE_HELP = "SOURCE is a .lsp program, a .urdf file or a robot name from `robosim robots`."


def _source_options(f):
    f = click.option("--root", default=None, metavar="NAME", help="Root object (programs only).")(f)
    f = click.option("--rad", is_flag=True, help="Revolute/continuous values in radians.")(f)
    return click.argument("source")(f)


def _joint_option(f):
    return click.option(
        "-j",
        "--joint",
        "joint_specs",
        multiple=True,
        metavar="NAME=VALUE",
        help="Joint value (repeatable, or a=10,b=20): degrees for revolute and continuous "
        "joints, length units for prismatic ones. Others stay at home (0).",
    )(f)


def _load(source: str, root: str | None):
    from .kinematics import Kinematics
    from .sources import build_model, resolve_source

    src = resolve_source(source, root)
    if src.compiled is not None:
        print_diagnostics(src.compiled.warnings)
    return src, Kinematics(build_model(src), src.name)


def _joint_values(kin, joint_specs: tuple[str, ...]) -> dict[str, float]:
    from .fk import numeric_values, parse_joint_values

    try:
        raw = parse_joint_values(joint_specs)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--joint'") from exc
    return numeric_values(raw, kin)


@cli.command(
    epilog="""
\b
Examples:
  robosim fk robots/paper_robot.lsp --joint arm1=45
  robosim fk ur5_robot -j shoulder_pan_joint=30,elbow_joint=-60 --frame tool0
  robosim fk panda --format json --jacobian panda_hand
  robosim fk robot.urdf --rad -j j1=1.57 --format csv
  robosim fk ur5_robot --batch configs.npy --frame tool0 -o poses.npy
"""
)
@_source_options
@_joint_option
@click.option(
    "--frame",
    "frames",
    multiple=True,
    metavar="NAME",
    help="Only these frames (repeatable; any link, joint or Pinocchio frame name).",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["table", "json", "csv"]),
    default="table",
    show_default=True,
)
@click.option(
    "--jacobian",
    metavar="FRAME",
    help="Add FRAME's 6xN Jacobian, world-aligned axes at its origin.",
)
@click.option(
    "--batch",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Many configurations: a .csv (header of joint names) or .npy "
    "(N x joints, in `robosim joints` order). Needs -o.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write to this file (.npy or .csv for --batch).",
)
@click.option("--no-limits", is_flag=True, help="Allow values outside the joint limits.")
def fk(source, root, rad, joint_specs, frames, fmt, jacobian, batch, output, no_limits):
    """World pose of every link of SOURCE at the given joint values.

    SOURCE is a .lsp program (compiled in memory), a .urdf file, or a robot
    name from `robosim robots`. Positions are in the URDF's length units,
    roll/pitch/yaw in degrees (URDF's fixed-axis convention). JSON:
    {"joints": {NAME: value}, "links": {LINK: {"xyz", "rpy", "quat" (x y z w),
    "matrix" (4x4 row-major)}}}.
    """
    from . import fk as fkmod

    if batch is not None and output is None:
        raise click.UsageError("--batch needs -o OUT.npy or -o OUT.csv")
    if batch is not None and output.suffix.lower() not in (".npy", ".csv"):
        raise click.UsageError(f"-o {output}: batch output must be .npy or .csv")
    src, kin = _load(source, root)
    degrees = not rad
    values = _joint_values(kin, joint_specs)
    base_q = kin.configuration(values, degrees, limits=not no_limits)
    if batch is not None:
        _fk_batch(kin, src, batch, output, frames, base_q, degrees, not no_limits)
        return
    report = fkmod.pose_report(kin, base_q, frames, degrees, jacobian)
    render = {"table": fkmod.render_table, "json": fkmod.render_json, "csv": fkmod.render_csv}
    text = render[fmt](report)
    if output is not None:
        from .output import write_atomic

        write_atomic({output: (text.rstrip("\n") + "\n").encode()})
        click.echo(f"wrote {output}", err=True)
    else:
        click.echo(text.rstrip("\n"))


def _fk_batch(kin, src, batch, output, frames, base_q, degrees, limits):
    from . import fk as fkmod
    from .progress import Progress

    columns, values, lines = fkmod.read_batch(batch, kin)
    if limits:
        fkmod.check_batch_limits(kin, columns, values, degrees, lines, batch)
    names = list(frames) or fkmod.leaf_links(src.urdf_text)
    ids = [kin.frame_id(n) for n in names]
    qs = kin.batch_configurations(columns, values, degrees, base_q)
    poses = kin.batch_poses(qs, ids, Progress(len(qs), "fk"))
    fkmod.write_batch(output, poses, names)
    click.echo(
        f"wrote {output}: {len(qs)} configurations x {len(names)} frames ({', '.join(names)})",
        err=True,
    )


@cli.command(
    epilog="""
\b
Examples:
  robosim joints robots/scara.lsp
  robosim joints talos_full_v2 --format json
"""
)
@_source_options
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def joints(source, root, rad, fmt):
    """The movable joints of SOURCE in order: type, axis, limits, units.

    This is the column order of a .npy batch for `robosim fk --batch`.
    """
    from .fk import joints_rows, render_joints

    _, kin = _load(source, root)
    rows = joints_rows(kin, degrees=not rad)
    click.echo(json.dumps(rows, indent=2) if fmt == "json" else render_joints(rows))


@cli.command(
    epilog="""
\b
Examples:
  robosim robots
  robosim robots --format json
"""
)
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
def robots(fmt):
    """The robots of example-robot-data, by the names SOURCE takes, with their DoF.

    Robots whose URDF Pinocchio cannot load are listed apart, with the reason.
    """
    from .catalog import catalog, render_catalog

    entries = catalog()
    if fmt == "json":
        click.echo(json.dumps([e.to_json() for e in entries], indent=2))
    else:
        click.echo(render_catalog(entries))


# -- meshes and pictures: export, render ------------------------------------------------


def _drawing_options(f):
    f = click.option(
        "--from", "from_", metavar="OBJECT", help="Draw OBJECT with all its descendants."
    )(f)
    f = click.option("--part", metavar="OBJECT", help="Draw OBJECT alone, in its own frame.")(f)
    f = click.option(
        "--sections",
        type=click.IntRange(min=3),
        default=48,
        show_default=True,
        help="Facets around cylinders, cones and spheres (48 looks round; boxes "
        "always keep their 8 corners).",
    )(f)
    return click.option("--no-limits", is_flag=True, help="Allow values outside the limits.")(f)


@cli.command(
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
@_source_options
@_joint_option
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
    type=click.FloatRange(min=0.1),
    default=15.0,
    show_default=True,
    help="Keyframes per second of a sweep's animation.",
)
@_drawing_options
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
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--sweep'") from exc
    src, kin = _load(source, root)
    degrees = not rad
    values = _joint_values(kin, joint_specs)
    base_q = kin.configuration(values, degrees, limits=not no_limits)
    notify = lambda msg: click.echo(f"note: {msg}", err=True)  # noqa: E731
    links = ex.geometry(src, sections, notify)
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

    frames = [ex.link_poses(kin, q, sel) for q in qs]
    anim = Animation(
        np.arange(steps) / fps, {n: np.stack([f[n] for f in frames]) for n in frames[0]}
    )
    write_atomic({output: ex.scene_bytes(fmt, links, frames[0], notify, anim)})
    click.echo(
        f"wrote {output}: {len(sel.links)} links, {steps} keyframes at {fps:g} fps "
        f"({steps / fps:.2f} s)",
        err=True,
    )


@cli.command(
    epilog="""
\b
Examples:
  robosim render robots/paper_robot.lsp -o figure.png
  robosim render robots/paper_robot.lsp --pose "" --pose arm1=45 --pose arm4=60 -o paper.png
  robosim render talos_full_v2 --labels -o talos.png
  robosim render robots/six_axis.lsp --from wrist1 -o wrist.png
"""
)
@_source_options
@_joint_option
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
@_drawing_options
def render(
    source, root, rad, joint_specs, pose_specs, output, labels, no_limits, sections, part, from_
):
    """The paper's figure: each pose a row of four viewports (top, front,
    side, isometric), shaded, on a ground grid. Needs no display or GPU.

    --pose values add to the --joint ones.
    """
    from .errors import InputError
    from .figure import figure_rows
    from .render import render_figure

    if output.suffix.lower() != ".png":
        raise InputError(f"-o {output}: render writes a .png picture")
    if part and from_:
        raise click.UsageError("give --part or --from, not both")
    src, kin = _load(source, root)
    base = _joint_values(kin, joint_specs)
    poses = [(None, _joint_values(kin, (spec,))) for spec in pose_specs] or [(None, {})]
    notify = lambda msg: click.echo(f"note: {msg}", err=True)  # noqa: E731
    rows = figure_rows(src, kin, base, poses, not rad, not no_limits, sections, part, from_, notify)
    render_figure(rows, output, labels=labels, title=src.name)
    click.echo(f"wrote {output}: {len(rows)} pose(s) x 4 viewports", err=True)


@cli.command(
    epilog="""
\b
Examples:
  robosim dyn robots/paper_robot.lsp -j arm2=90
  robosim dyn ur5_robot -j shoulder_lift_joint=-90 --format json
"""
)
@_source_options
@_joint_option
@click.option(
    "--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True
)
@click.option("--no-limits", is_flag=True, help="Allow values outside the joint limits.")
def dyn(source, root, rad, joint_specs, fmt, no_limits):
    """Mass, centre of mass, gravity torques and mass matrix of SOURCE at a pose.

    Gravity torque: what each movable joint must apply to hold the pose
    (Pinocchio's generalized gravity, -9.81 m/s^2 along world z), N·m for
    revolute joints, N for prismatic ones. Programs get their inertials from
    their geometry; URDF robots use their own. JSON: {"mass", "com",
    "joints", "gravity_torque": {NAME: value}, "mass_matrix"}.
    """
    from . import dyn as dynmod

    _, kin = _load(source, root)
    q = kin.configuration(_joint_values(kin, joint_specs), not rad, limits=not no_limits)
    report = dynmod.dynamics_report(kin, q)
    click.echo(dynmod.render_json(report) if fmt == "json" else dynmod.render_table(report, kin))


def main() -> None:
    cli(prog_name="robosim")


if __name__ == "__main__":
    main()
