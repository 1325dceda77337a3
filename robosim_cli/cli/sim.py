"""`robosim sim`: the robot moving under physics (MuJoCo), following a path, holding a
pose or left to gravity; per joint the tracking error and the torques it took, and
whether its motors can do it."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import InputError
from .boundary import print_diagnostics, warn
from .options import joint_option, joint_values, load, source_options

DEFAULT_STEP = 0.001  # s
SETTLE = 0.5  # s simulated after a path's end


def _finite(ctx, param, value):
    """A duration or timestep that is a number (FloatRange lets nan and inf by)."""
    import math

    if value is not None and not math.isfinite(value):
        raise click.BadParameter(f"{value} is not a finite number of seconds")
    return value


@click.command(
    epilog="""
\b
Examples:
  robosim path ur5_robot --frame tool0 --via "0.4 0 0.5" --speed 0.1 -o path.csv
  robosim sim ur5_robot --path path.csv --control computed-torque -o run.csv
  robosim sim ur5_robot --hold -j shoulder_lift_joint=-90 --duration 2
  robosim sim robots/paper_robot.lsp --passive -j arm2=60 --integrator rk4 --render run.png
  robosim sim panda --hold -j panda_joint4=-90,panda_joint6=90 --glb run.glb --format json
"""
)
@source_options
@joint_option
@click.option("--path", "path_csv", type=click.Path(path_type=Path), default=None,
              metavar="FILE.csv",
              help="Follow this motion (what `robosim path -o` writes).")  # fmt: skip
@click.option("--hold", is_flag=True, help="Hold the -j pose (the default without --path).")
@click.option("--passive", is_flag=True, help="No control: the robot moves under gravity.")
@click.option("--duration", type=click.FloatRange(min=0, min_open=True), default=None,
              callback=_finite,
              help="Simulated time in s (default: the path's and 0.5 s more; "
              "2 s otherwise).")  # fmt: skip
@click.option("--timestep", type=click.FloatRange(1e-6, 0.05), default=DEFAULT_STEP,
              callback=_finite,
              show_default=True, help="MuJoCo's timestep, s.")  # fmt: skip
@click.option("--control", type=click.Choice(["servo", "computed-torque"]), default="servo",
              show_default=True,
              help="servo: the MJCF's position servos; computed-torque: the inverse dynamics "
              "torque of the reference plus a PD term, limited by each joint's "
              "effort.")  # fmt: skip
@click.option("--integrator", type=click.Choice(["implicitfast", "rk4", "euler", "implicit"]),
              default="implicitfast", show_default=True, help="MuJoCo's integrator.")  # fmt: skip
@click.option("-o", "--output", type=click.Path(path_type=Path), default=None,
              metavar="run.csv|run.npz", help="The trajectory: t, then per joint its position, "
              "velocity and torque (SI).")  # fmt: skip
@click.option("--glb", type=click.Path(path_type=Path), default=None, metavar="run.glb",
              help="An animation of the motion, for any glTF viewer.")  # fmt: skip
@click.option("--render", type=click.Path(path_type=Path), default=None, metavar="run.png",
              help="A figure of the joints' errors and torques over time.")  # fmt: skip
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table",
              show_default=True)  # fmt: skip
def sim(source, root, rad, package_dirs, xacro_args, joint_specs, path_csv, hold, passive,
        duration, timestep, control, integrator, output, glb, render, fmt):  # fmt: skip
    """Simulate SOURCE in MuJoCo (its MJCF, as `robosim compile -o robot.xml` builds
    it): follow --path, --hold a pose, or fall --passive.

    Reports per joint the largest and RMS difference from the reference (deg, or
    mm for a prismatic joint), the peak torque (N m, or N) and whether it reached
    the joint's effort limit, and when; the contacts that happened (the geoms,
    first time); for --passive, the energy drift. A joint whose torque reaches its
    effort makes the command fail (exit 1) after its report and files: its motor
    cannot do it. -j sets the start (and the held) pose, degrees or metres.
    """
    from ..kinematics.layer import get_q
    from ..simulation.mjcf import MjcfOptions, build_mjcf
    from ..simulation.sim import Settings
    from . import sim_report

    modes = sum((path_csv is not None, hold, passive))
    if modes > 1:
        raise click.UsageError("give one of --path, --hold and --passive")
    explicit = click.get_current_context().get_parameter_source("control")
    if passive and explicit == click.core.ParameterSource.COMMANDLINE:
        raise click.UsageError(f"--control {control}: a --passive run has no control")
    if duration is not None and duration < timestep:
        raise click.UsageError(
            f"--duration {duration:g} s is shorter than one --timestep {timestep:g} s"
        )
    if path_csv is not None and path_csv.suffix.lower() == ".npz":
        raise click.BadParameter(
            f"{path_csv}: --path reads CSV (as `robosim path -o` and `sim -o run.csv` "
            "write it), not NPZ",
            param_hint="--path",
        )
    plan = _plan(path_csv, output, glb, render)
    src, kin = load(source, root, package_dirs, xacro_args)
    values = joint_values(kin, joint_specs)
    q = kin.configuration(values, degrees=not rad)
    start = {j.name: get_q(q, j) for j in kin.joints if j.kind != "other"}
    actuators = "none" if passive else "motor" if control == "computed-torque" else "position"
    mjcf = build_mjcf(src, Path.cwd(), MjcfOptions(actuators=actuators, timestep=timestep))
    print_diagnostics(mjcf.warnings)
    driven = [mjcf.model.actuator(a).name for a in range(mjcf.model.nu)]
    reference = None
    if path_csv is not None:
        from .sim_input import read_reference

        limits = {n: (kin.joint(n).lower, kin.joint(n).upper) for n in driven}
        slides = frozenset(n for n in driven if kin.joint(n).kind == "prismatic")
        reference = read_reference(path_csv, driven, limits, slides)
        start.update(zip(reference.joints, reference.q[0]))
        overridden = [n for n in values if n in reference.joints]
        if overridden:
            warn(
                f"-j {', '.join(overridden)}: the path starts these joints at its first "
                "sample; -j sets only the joints the path does not drive"
            )
    length = duration or (float(reference.times[-1]) + SETTLE if reference is not None else 2.0)
    _fits(mjcf.model, length, timestep)
    settings = Settings(length, timestep, None if passive else control, integrator)
    run = _run(mjcf.model, settings, start, reference)
    rows = sim_report.joint_rows(run)
    text = (
        sim_report.report_json(run, rows, passive)
        if fmt == "json"
        else sim_report.table(run, rows, passive)
    )
    click.echo(text)
    _write(run, kin, src, plan, (output, glb, render))
    _judge(rows, passive)


def _memory() -> float:
    """Half the machine's memory, bytes (8 GiB where it cannot be asked)."""
    import os

    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2
    except (ValueError, OSError, AttributeError):
        return 8 * 2.0**30


def _fits(model, duration: float, timestep: float) -> None:
    """A usage error (before the run) for a run whose record, every step's state, does
    not fit in memory: it was a MemoryError."""
    steps = round(duration / timestep)
    need = 8.0 * (steps + 1) * (6 + model.nq + model.nv + 4 * model.nu)  # float64s per step
    if need > _memory():
        raise click.UsageError(
            f"--duration {duration:g} s at --timestep {timestep:g} s is {steps:.4g} steps, "
            f"whose record ({need / 2**30:.3g} GiB) does not fit in memory (at most "
            f"{_memory() / 2**30:.3g} GiB): give a shorter --duration or a larger --timestep"
        )


def _judge(rows: list[dict], passive: bool) -> None:
    """Fail (exit 1) if a joint's torque demand reached its effort: its motor cannot."""
    over = [r for r in rows if r["exceeded_at"] is not None]
    if not over or passive:
        return
    r, unit = over[0], over[0]["torque_unit"]
    asked = ""
    if r.get("peak_demand") is not None:
        asked = f" (the computed torque asks for up to {r['peak_demand']:.4g} {unit})"
    raise InputError(
        f"joint {r['joint']!r} reaches its effort limit, {r['effort']:.4g} {unit}, at "
        f"t = {r['exceeded_at']:.4g} s{asked}: its motor cannot do it"
        + (f"; {len(over) - 1} more joint(s) too" if len(over) > 1 else "")
    )


def _plan(path_csv, output: Path | None, glb: Path | None, render: Path | None):
    """The files to write, checked before the run: their suffixes, and none of them
    the --path it reads."""
    from ..output import OutputPlan

    plan = OutputPlan(inputs=[path_csv])
    for path, suffixes, option in ((output, (".csv", ".npz"), "-o"), (glb, (".glb",), "--glb"),
                                   (render, (".png",), "--render")):  # fmt: skip
        if path is not None and path.suffix.lower() not in suffixes:
            raise click.BadParameter(f"{path} is not {' or '.join(suffixes)}", param_hint=option)
        if path is not None:
            plan.check(path, anywhere=True)
    return plan


def _run(model, settings, start, reference):
    from ..progress import Progress
    from ..simulation.sim import Unstable, simulate

    steps = int(round(settings.duration / settings.timestep))
    progress = Progress(steps, "simulating", "steps")
    try:
        return simulate(
            model, settings, start, reference, lambda t: progress(int(round(t / settings.timestep)))
        )
    except Unstable as exc:
        raise InputError(
            f"the simulation is unstable at t = {exc.t:.4g} s (MuJoCo's accelerations are not "
            "finite): nothing is reported or written; likely causes: a reference far from "
            "the start (a path whose columns' units are wrong, such as degrees marked [rad]), "
            f"or a timestep too large for the model (--timestep {settings.timestep:g} s: try "
            "a smaller one)"
        ) from exc


def _write(run, kin, src, plan, paths) -> None:
    """The files asked for (`paths`: -o, --glb, --render), written together or not at
    all."""
    from . import sim_report

    output, glb, render = paths
    if run.stopped:
        click.echo("note: stopped (Ctrl+C): no file written", err=True)
        raise click.exceptions.Exit(130)
    if output is not None:
        plan.add(output, sim_report.trajectory_bytes(run, output.suffix.lower()), anywhere=True)
    if glb is not None:
        from .sim_pictures import animation

        plan.add(glb, animation(run, kin, src), anywhere=True)
    if render is not None:
        from .sim_pictures import figure

        plan.add(render, figure(run), anywhere=True)
    plan.commit()
    for path in paths:
        if path is not None:
            click.echo(f"wrote {path}", err=True)
