"""`robosim workspace`: where a frame can get to, from uniform joint samples,
as a voxel map; on this machine's cores or a Dask cluster."""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import click

from ..numbers import LENGTH_LIMIT, MIN_SIZE, num, parse_number
from ..progress import Progress
from .boundary import note
from .options import joint_option, joint_values, load, source_options, warn_if_radians

OUTPUT_SUFFIXES = (".npy", ".csv", ".ply")
MAX_WORKERS_PER_CORE = 4  # --workers beyond this many per core only thrash
# Without --workers, a run this process would finish in fewer seconds stays in it:
# a local cluster takes 2-6 s to start here, and two workers win back about half
# the run (bench/bench_workspace.py measures the crossing; docs/commands/workspace.md,
# "The engine").
CLUSTER_PAYS_AFTER = 10.0


@click.command(
    epilog="""
\b
Examples:
  robosim workspace ur5_robot --frame tool0                 10^6 samples, every core
  robosim workspace ur5_robot --frame tool0 --samples 1e7 --voxel 0.02 -o ws.ply
  robosim workspace robots/scara.lsp --frame tcp --render ws.png
  robosim workspace panda --frame panda_hand --joints panda_joint1,panda_joint2,panda_joint4
  robosim workspace ur5_robot --frame tool0 --workers 1 --format json   in this process
  robosim workspace ur5_robot --frame tool0 --samples 1e9 --scheduler tcp://10.0.0.5:8786
"""
)
@source_options
@joint_option
@click.option("--frame", required=True, metavar="NAME", help="The frame whose reach is mapped.")
@click.option(
    "--samples",
    "samples_text",
    default=None,
    metavar="N",
    help="Joint samples, uniform within the limits (a full turn for continuous joints). "
    "[default: 1e6; 5000 for a robot with closed loops, whose samples are each solved]",
)
@click.option(
    "--seed",
    type=click.IntRange(0, 2**63 - 1),
    default=0,
    show_default=True,
    help="The samples' seed, 0 to 2^63-1.",
)
@click.option(
    "--voxel",
    "voxel_text",
    default=None,
    metavar="SIZE",
    help="Voxel edge in metres (length units) [default: a round size, ~120 across the reach].",
)
@click.option(
    "--joints",
    "joints_text",
    default=None,
    metavar="a,b,...",
    help="Sample only these joints; the others stay at their -j values "
    "[default: every joint that moves the frame].",
)
@click.option(
    "--dexterous",
    "dexterous_text",
    default="50%",
    show_default=True,
    metavar="W|P%",
    help="Dexterous voxels: best manipulability >= W, or >= P% of the highest sampled.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="The occupied voxels: .npy (M x 6: x y z m, count, manipulability mean, max), "
    ".csv (the same with a header) or .ply (a point cloud coloured by manipulability).",
)
@click.option(
    "--render",
    type=click.Path(dir_okay=False, path_type=Path),
    metavar="OUT.png",
    help="Four viewports: density in the top, front and side planes, and the voxels "
    "coloured by manipulability in the isometric view, the robot in outline.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["table", "json"]),
    default="table",
    show_default=True,
    help="The report on standard output.",
)
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="Worker processes of a local Dask cluster; 1 runs in this process "
    "[default: one per core].",
)
@click.option(
    "--scheduler",
    metavar="tcp://HOST:PORT",
    default=None,
    help="Run on the existing Dask cluster of this scheduler (robosim installed on its workers).",
)
def workspace(
    source,
    root,
    rad,
    package_dirs,
    xacro_args,
    joint_specs,
    frame,
    samples_text,
    seed,
    voxel_text,
    joints_text,
    dexterous_text,
    output,
    render,
    fmt,
    workers,
    scheduler,
):
    """The workspace of a frame: where it gets to over uniform joint samples.

    Reports the reachable volume, or the area of the plane or surface, or the
    length of the line or curve the frame moves on: an estimate that
    converges to the set's measure, between the occupied cells (an upper
    bound) and the interior ones (a lower bound), with the estimate at N/4,
    N/2 and N samples (if it still grows, N was not enough); the samples'
    bounding box, the largest distance from the root,
    and the dexterous volume: voxels where the best manipulability sampled
    reaches a threshold. Manipulability is Yoshikawa's sqrt(det(J J^T)) of
    the frame's position Jacobian (the product of its singular values for a
    frame that moves in a plane). The same --seed and N give the same map
    whatever the workers.
    """
    from ..output import check_writable
    from ..workspace.summary import report

    samples, voxel, dexterous = _options(
        samples_text, voxel_text, workers, scheduler, dexterous_text, output, render
    )
    degrees = not rad
    src, kin, held, base_q = _robot_and_joints(
        source, root, package_dirs, xacro_args, joint_specs, degrees, output, render
    )
    names = _joint_names(joints_text)
    if samples is None:  # closed loops: each sample is solved by continuation, ~200/s
        samples = DEFAULT_SAMPLES if kin.loops is None else LOOP_SAMPLES
        if kin.loops is not None:
            note(
                f"{samples:,} samples (the default for a robot with closed loops: each "
                "sample's loops are solved); give --samples for more"
            )
    spec = _spec(src, kin, frame, names, held, base_q, degrees, voxel, samples, seed)
    for path in (output, render):
        if path is not None:
            check_writable(path)
    robot = _robot(src, kin, held, degrees) if render is not None else None

    vmap, engine, elapsed, started = _run(spec, workers, scheduler)
    rep = report(spec, vmap, kin, src.name, dexterous, degrees, held)
    files = _files(spec, vmap, rep, src.name, output, render, robot)
    _print(rep, fmt, elapsed, engine, started)
    for path in files:
        what = "picture" if path == render else f"{len(vmap)} voxels"
        click.echo(f"wrote {path}: {what}", err=True)


def _options(samples_text, voxel_text, workers, scheduler, dexterous_text, output, render):
    """The options checked on their own, before the robot loads: N, the voxel (None
    for auto) and --dexterous as (value, relative)."""
    from ..errors import InputError
    from .workspace_report import parse_dexterous

    if workers is not None and scheduler is not None:
        raise click.UsageError("give --workers or --scheduler, not both")
    if scheduler is not None:
        from ..workspace.engine import check_scheduler_address

        why = check_scheduler_address(scheduler)
        if why is not None:
            raise click.BadParameter(why, param_hint="'--scheduler'")
    samples = None if samples_text is None else _samples(samples_text)
    voxel = None
    if voxel_text is not None and voxel_text.strip().lower() != "auto":
        voxel = parse_number(voxel_text)
        if voxel is None:
            raise click.BadParameter(
                f"{voxel_text!r} is not a finite number (metres)", param_hint="'--voxel'"
            )
    if samples is not None and samples < 1:
        raise InputError(f"--samples {samples_text}: give at least one sample")
    if voxel is not None and not voxel > 0:
        raise InputError(f"--voxel {voxel_text}: the voxel size must be a positive length (m)")
    if voxel is not None and not MIN_SIZE <= voxel <= LENGTH_LIMIT:
        raise click.BadParameter(
            f"{voxel_text}: give a voxel of {num(MIN_SIZE)} to {num(LENGTH_LIMIT)} m "
            "(length units)",
            param_hint="'--voxel'",
        )
    most = MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)
    if workers is not None and workers > most:
        raise click.BadParameter(
            f"{workers}: at most {most} worker processes "
            f"({MAX_WORKERS_PER_CORE} per core of this machine's {os.cpu_count() or 1})",
            param_hint="'--workers'",
        )
    try:
        dexterous = parse_dexterous(dexterous_text)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--dexterous'") from exc
    _check_output_names(output, render)
    return samples, voxel, dexterous


def _check_output_names(output, render) -> None:
    if output is not None and output.suffix.lower() not in OUTPUT_SUFFIXES:
        raise click.UsageError(f"-o {output}: the voxel map is written as .npy, .csv or .ply")
    if render is not None and render.suffix.lower() != ".png":
        raise click.UsageError(f"--render {render}: the picture is a .png file")
    if output is not None and render is not None and output.resolve() == render.resolve():
        raise click.UsageError("-o and --render name the same file")


def _robot_and_joints(source, root, package_dirs, xacro_args, joint_specs, degrees, output, render):
    """The source and its kinematics (no output may overwrite an input), the -j
    values and the held configuration (Pinocchio's q)."""
    from ..output import refuse_inputs

    outputs = [output, render]
    refuse_inputs(outputs, [source])
    src, kin = load(source, root, package_dirs, xacro_args)
    from ..sources.meshes import source_inputs

    refuse_inputs(outputs, source_inputs(src))
    held = joint_values(kin, joint_specs)
    warn_if_radians(kin, held, degrees)
    # which joints are sampled is known later: the home notes wait for it (see _spec)
    every = [j.name for j in kin.settable]
    return src, kin, held, kin.configuration(held, degrees, elsewhere=every)


def _joint_names(joints_text):
    """--joints as a list of names (None: every joint that moves the frame)."""
    if joints_text is None:
        return None
    names = [n.strip() for n in joints_text.split(",") if n.strip()]
    if not names:
        raise click.BadParameter("name at least one joint", param_hint="'--joints'")
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise click.BadParameter(f"joint '{twice}' is given twice", param_hint="'--joints'")
    return names


def _spec(src, kin, frame, names, held, base_q, degrees, voxel, samples, seed):
    """The run's spec, the held joints checked; notes of the joints left out and of
    the voxel chosen."""
    from ..workspace import sampling

    spec, still, _ = sampling.make_spec(
        kin, src.urdf_text, frame, names, base_q, voxel, samples, seed
    )
    both = sorted(set(held) & set(spec.joints))
    if both:
        raise click.UsageError(
            f"joint '{both[0]}' is sampled and also given with -j; -j holds the joints "
            "that are not sampled (see --joints)"
        )
    kin.say_home({*held, *spec.joints}, degrees)  # the held joints at home
    sampling.check_held(kin, spec, held, degrees)
    if still:
        names_text = ", ".join(still)
        note(
            f"not sampled: {names_text} (turning {'it' if len(still) == 1 else 'them'} "
            f"does not move the origin of {frame}); --joints samples any joint"
        )
    if voxel is None:
        note(
            f"--voxel {num(spec.voxel)} m (a round size: about 120 voxels across the set, or "
            f"larger, for about {sampling.SAMPLES_PER_CELL} samples per voxel of it)"
        )
    return spec


def _files(spec, vmap, rep, name, output, render, robot) -> dict[Path, bytes]:
    """The files of -o and --render, written at once: path -> bytes."""
    from ..output import write_atomic
    from . import workspace_report as wr

    files: dict[Path, bytes] = {}
    if output is None and render is None:
        return files
    table = wr.voxel_table(vmap, spec.voxel)
    if output is not None:
        files[output] = wr.OUTPUT_WRITERS[output.suffix.lower()](table)
    if render is not None:
        from ..drawing.workspace_figure import workspace_png

        title = f"{name}: workspace of {spec.frame} ({spec.samples} samples)"
        unit = rep["units"]["manipulability"].rsplit("; unit ", 1)[-1].split(" (")[0]
        files[render] = workspace_png(table, spec.voxel, robot, title, unit)
    write_atomic(files)
    return files


def _print(rep: dict, fmt: str, elapsed: float, engine: str, started: float | None) -> None:
    """The report on standard output; on standard error, an unsettled estimate
    and how long the run took on what."""
    from . import workspace_report as wr

    click.echo(wr.render_json(rep) if fmt == "json" else wr.render_table(rep))
    _warn_if_unsettled(rep)
    samples = rep["samples"]
    rate = samples / elapsed if elapsed > 0 else math.inf
    start = f" (started in {started:.2f} s)" if started is not None else ""
    click.echo(
        f"{samples} samples in {elapsed:.2f} s ({rate:,.0f} samples/s) on {engine}{start}",
        err=True,
    )


DEFAULT_SAMPLES = 1_000_000
LOOP_SAMPLES = 5_000
MAX_SAMPLES = 1e15  # --samples: beyond this, no run ends
UNSETTLED = 0.01  # an estimate that moved more over the last doubling is said to be unsettled


def _warn_if_unsettled(rep: dict) -> None:
    from .boundary import warn

    conv = rep["convergence"]
    if len(conv) < 2 or not conv[-2]["estimate"]:
        return
    change = conv[-1]["estimate"] / conv[-2]["estimate"] - 1
    if abs(change) > UNSETTLED:
        warn(
            f"the estimate changed by {100 * change:+.1f} % over the last doubling of the "
            f"samples: it has not settled; give more --samples or a larger --voxel"
        )


def _samples(text: str) -> int:
    """N as an integer: 1000000, 1e6 or 1_000_000; a usage error when not a whole number."""
    value = parse_number(text.replace("_", ""))
    if value is not None and abs(value) > MAX_SAMPLES:
        raise click.BadParameter(
            f"{text!r}: at most {MAX_SAMPLES:.0e} samples", param_hint="'--samples'"
        )
    if value is None or value != int(value):
        raise click.BadParameter(
            f"{text!r} is not a whole number of samples", param_hint="'--samples'"
        )
    return int(value)


def _run(spec, workers, scheduler):
    """The map, what computed it, the seconds of the run and those of connecting
    to or starting a cluster (None in this process)."""
    from contextlib import AbstractContextManager

    from ..workspace.spec import CHUNK
    from ..workspace.voxels import estimate_seconds, run_local

    cores = os.cpu_count() or 1
    count = max(1, min(workers if workers is not None else cores, spec.n_chunks))
    engine_note = ""
    if workers is not None and count < workers:
        note(
            f"--workers {workers}: {count} used, one per chunk of {CHUNK:,} samples "
            f"({spec.n_chunks} chunk{'s' if spec.n_chunks > 1 else ''} here)"
        )
    if workers is None and scheduler is None and count > 1:
        guess = estimate_seconds(spec)
        if guess < CLUSTER_PAYS_AFTER:
            count = 1
            engine_note = (
                f", the default for a run of about {guess:.2g} s: a local cluster pays "
                f"from about {CLUSTER_PAYS_AFTER:g} s"
            )
    if scheduler is None and count == 1:
        t0 = time.perf_counter()
        vmap = run_local(spec, Progress(spec.samples, "workspace", "samples"))
        return vmap, f"1 worker (this process{engine_note})", time.perf_counter() - t0, None
    from ..workspace import engine as engine

    t0 = time.perf_counter()
    cluster: AbstractContextManager = (
        engine.remote_client(scheduler, on_wait=note)
        if scheduler is not None
        else engine.local_client(count)
    )
    with cluster as client:
        engine.warm(client)
        t1 = time.perf_counter()
        vmap = engine.run_cluster(spec, client, Progress(spec.samples, "workspace", "samples"))
        t2 = time.perf_counter()
        n = engine.worker_count(client)
    if scheduler is not None:
        return vmap, f"the Dask cluster at {scheduler} ({n} worker threads)", t2 - t1, t1 - t0
    return vmap, f"a local Dask cluster of {count} worker processes", t2 - t1, t1 - t0


def _robot(src, kin, held, degrees):
    """The robot posed for the figure's outline, before any sampling: meshes that
    cannot be found are the error they are everywhere; a robot without visual
    geometry is drawn as the map alone, with a warning."""
    from ..drawing.figure import figure_rows
    from .boundary import warn

    rows = figure_rows(src, kin, held, [(None, {})], degrees, True, 24, None, None, warn, True)
    if not rows:
        warn("--render: the robot has no visual geometry; the figure shows the map alone")
        return None
    return rows[0]
