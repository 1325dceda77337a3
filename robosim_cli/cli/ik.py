"""`robosim ik`: joint values that put a frame at a target (one, or a batch)."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..numbers import LENGTH_LIMIT
from .boundary import note, warn
from .options import (
    TOLERANCE_MAX,
    bounded,
    is_stdout,
    joint_option,
    joint_values,
    load,
    no_unit_warnings_option,
    parse_numbers,
    source_options,
    text_format,
    text_format_option,
    warn_if_millimetres,
    warn_if_radians,
)

DEFAULT_ANGLE_TOLERANCE = 1e-5  # rad


SEED_MAX = 2**63 - 1


@click.command(
    epilog="""
\b
Examples:
  robosim ik ur5_robot --frame tool0 --target "0.4 0.2 0.3"          position only
  robosim ik ur5_robot --frame tool0 --target "0.4 0.2 0.3" --rpy "180 0 90"
  robosim ik panda --frame panda_hand --target "0.5 0 0.4" --quat "1 0 0 0"
  robosim ik robots/six_axis.lsp --frame tcp --target "0.5 0.2 0.5" -j upper_arm=20   seeded
  robosim ik panda --frame panda_hand --target "0.5 0 0.4" --format json
  robosim ik ur5_robot --frame tool0 --batch targets.csv -o q.csv     a CSV of targets
  robosim ik ur5_robot --frame tool0 --batch poses.npy -o q.npy       N x 7 in, SI out
  robosim ik ur5_robot --frame tool0 --batch poses.npy -o q.npy --workers 1   one process
"""
)
@source_options
@joint_option
@click.option(
    "--frame",
    required=True,
    metavar="NAME",
    help="The frame to place (any link, joint or Pinocchio frame name).",
)
@click.option(
    "--target",
    metavar='"X Y Z"',
    help="Where the frame's origin goes, in the world (length units: metres for URDFs).",
)
@click.option(
    "--rpy",
    metavar='"R P Y"',
    help="The frame's orientation: roll, pitch, yaw in degrees (fixed x, y, z as URDF's rpy).",
)
@click.option(
    "--quat",
    metavar='"X Y Z W"',
    help="The frame's orientation as a quaternion x y z w (normalised).",
)
@click.option(
    "--position-only",
    is_flag=True,
    help="Place the origin only, any orientation (implied without --rpy and --quat).",
)
@click.option(
    "--batch",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Many targets: a .csv with a header x,y,z[,qx,qy,qz,qw | roll,pitch,yaw] "
    "(degrees), or a .npy N x 3 or N x 7 (x y z qx qy qz qw; SI). Each target is seeded "
    "from the last solution in its block of 500 rows. Needs -o.",
)
@text_format_option
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, allow_dash=True, path_type=Path),
    help="Write to this file, - for standard output; the format follows the extension. "
    "With --batch: .csv (deg or rad, metres) or .npy (rad, metres), - writes CSV.",
)
@click.option(
    "--tolerance",
    type=float,
    callback=bounded(0, TOLERANCE_MAX, low_open=True),
    default=1e-6,
    show_default=True,
    help="Largest position error of a solution, in length units.",
)
@click.option(
    "--angle-tolerance",
    type=float,
    callback=bounded(0, TOLERANCE_MAX, low_open=True),
    default=None,
    help="Largest angle error of a solution, in degrees (radians with --rad) [default: 1e-5 rad].",
)
@click.option(
    "--max-iterations",
    type=click.IntRange(min=1, max=10**9),
    default=2000,
    show_default=True,
    help="Steps per target, over all restarts.",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0, max=SEED_MAX),
    default=0,
    show_default=True,
    help="Seed of the random restarts (a run is the same for the same seed).",
)
@click.option(
    "--strict", is_flag=True, help="With --batch: exit 1 when any target has no solution."
)
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="Worker processes for --batch; 1 runs in this process [default: one per core].",
)
@no_unit_warnings_option
def ik(
    source,
    root,
    rad,
    package_dirs,
    xacro_args,
    joint_specs,
    frame,
    target,
    rpy,
    quat,
    position_only,
    batch,
    fmt,
    output,
    tolerance,
    angle_tolerance,
    max_iterations,
    seed,
    strict,
    workers,
    no_unit_warnings,
):
    """Joint values that put FRAME of SOURCE at a target position (and orientation).

    The solution lies within the joint limits; mimic joints follow their driver;
    joints that do not move the frame keep their seed value (-j, else home).
    Joint values are printed like fk's: degrees for revolute and continuous
    joints (radians with --rad; continuous ones in (-180, 180]), length units
    for prismatic ones. The residuals: position error in length units, angle
    error in degrees (radians with --rad). The same command gives the same
    answer: the solver's restarts are seeded (--seed).

    A target the frame cannot match with its degrees of freedom (a SCARA's
    tool given a roll or a pitch) is refused without a search: the message
    says how many it has, which of x, y, z, roll, pitch, yaw it can match,
    and what to ask instead (--rpy with the roll and pitch it keeps, or
    --position-only).

    Exit status: 0 when solved; 1 when there is no solution (the message gives
    the best residuals, the joint values that reached them and why the search
    ended, or that the target is beyond the chain's reach), or with --batch
    when no target (with --strict: not every target) is solved; 2 for a usage
    error. A batch's output is written in full either way, a failed row with
    success 0 and its best residuals; its blocks of 500 rows run on every core.
    """
    from ..output import refuse_inputs
    from ..sources.meshes import source_inputs

    degrees = not rad
    to_stdout = is_stdout(output)
    suffix = output.suffix.lower() if output is not None and not to_stdout else ""
    fmt = _check_options(
        target, rpy, quat, batch, output, fmt, position_only, strict, suffix, workers
    )
    xyz = None if target is None else parse_numbers(target, 3, "'--target'", "x y z", LENGTH_LIMIT)
    rotation = _orientation(rpy, quat)
    atol = _angle_tolerance(angle_tolerance, degrees)
    refuse_inputs([None if to_stdout else output], [source, batch])
    src, kin = load(source, root, package_dirs, xacro_args)
    refuse_inputs([None if to_stdout else output], source_inputs(src))

    fid = kin.frame_id(frame)  # an unknown frame is the first error, before -j's
    values = joint_values(kin, joint_specs)
    warn_if_radians(kin, values, degrees)
    q_seed = kin.configuration(values, degrees)
    targets = _targets(kin, fid, xyz, batch, no_unit_warnings)
    only = position_only or (rotation is None if targets is None else targets.rotations is None)
    solver = _solver(kin, fid, frame, only, tolerance, atol, max_iterations, seed)
    if only and not position_only:
        note("no orientation given: solving for the position only (--position-only)")
    if targets is not None and position_only and targets.rotations is not None:
        note(f"--position-only: the orientation columns of {batch} are ignored")
    if targets is None:
        assert xyz is not None
        text = _solve_one(kin, solver, frame, (xyz, rotation), q_seed, degrees, fmt)
        return _emit(text, output, fmt)
    from .ik_batch import solve_batch_rows

    solve_batch_rows(kin, solver, frame, targets, batch, output, q_seed, degrees, strict, workers)


def _targets(kin, fid: int, xyz, batch: Path | None, no_unit_warnings: bool):
    """The targets of --batch (None without it), with a warning at the first target
    (or --target) so far beyond the frame's reach that it looks like millimetres."""
    from .ik_report import read_targets

    if batch is None:
        warn_if_millimetres(kin, fid, [xyz], lambda i: "--target", no_unit_warnings)
        return None
    targets = read_targets(batch)
    where = targets.where
    warn_if_millimetres(kin, fid, targets.xyz, lambda i: where(batch, i), no_unit_warnings)
    return targets


def _angle_tolerance(value: float | None, degrees: bool) -> float:
    """--angle-tolerance in radians (typed in degrees unless --rad)."""
    if value is None:
        return DEFAULT_ANGLE_TOLERANCE
    return math.radians(value) if degrees else value


def _solver(kin, fid: int, frame: str, only: bool, tolerance, atol, max_iterations, seed):
    """The solver for FRAME; an error when no joint moves it."""
    from ..errors import InputError
    from ..motion.ik import IkSolver

    solver = IkSolver(
        kin,
        fid,
        position_only=only,
        tolerance=tolerance,
        angle_tolerance=atol,
        max_iterations=max_iterations,
        seed=seed,
    )
    if not solver.unknowns:
        raise InputError(f"no joint moves frame '{frame}': there is nothing to solve for")
    return solver


def _emit(text: str, output, fmt: str) -> None:
    """A single solve's text on stdout, or written to -o's file."""
    if output is not None and not is_stdout(output):
        from ..output import write_atomic

        write_atomic({output: (text.rstrip("\n") + "\n").encode()})
        click.echo(f"wrote {output}: the solution as {fmt}", err=True)
    else:
        click.echo(text.rstrip("\n"))


def _check_options(target, rpy, quat, batch, output, fmt, position_only, strict, suffix, workers):
    """Usage errors of option combinations; the text format of a single solve."""
    to_stdout = is_stdout(output)
    if rpy is not None and quat is not None:
        raise click.UsageError("give the orientation once: --rpy or --quat, not both")
    if batch is None:
        if target is None:
            raise click.UsageError('give --target "X Y Z" (or --batch FILE of targets)')
        if position_only and (rpy is not None or quat is not None):
            raise click.UsageError(
                "--position-only ignores the orientation: drop it or --rpy/--quat"
            )
        if suffix == ".npy":
            raise click.UsageError(f"-o {output}: a .npy output needs --batch")
        if strict:
            raise click.UsageError("--strict is for --batch")
        if workers is not None:
            raise click.UsageError("--workers applies to --batch only")
        fmt = text_format(fmt, output, suffix, "ik", strict=True)
    else:
        for name, value in (("--target", target), ("--rpy", rpy), ("--quat", quat)):
            if value is not None:
                raise click.UsageError(f"--batch reads the targets from its file: drop {name}")
        if output is None:
            raise click.UsageError("--batch needs -o OUT.csv or -o OUT.npy (- for CSV)")
        if not to_stdout and suffix not in (".npy", ".csv"):
            raise click.BadParameter(
                f"{output}: batch output must be .csv or .npy (or -)", param_hint="'-o'"
            )
        if fmt is not None:
            raise click.UsageError("--batch writes CSV or .npy by -o's extension: drop --format")
    return fmt


def _solve_one(kin, solver, frame: str, where, q_seed, degrees: bool, fmt: str) -> str:
    """One target's solution (`where`: its xyz and rotation) as text in `fmt`;
    InputError when there is none."""
    from ..errors import InputError
    from ..motion import freedom_text as words
    from ..motion.targets import target_pose
    from .ik_report import (
        batch_csv,
        joint_spec,
        joint_spec_units,
        render_json,
        render_table,
        report_residuals,
        solution_report,
    )

    pose = target_pose(*where)
    only = solver.position_only
    freedom = solver.freedom(q_seed)
    if solver.out_of_reach(freedom, pose):  # no search can succeed: say why at once
        reason = words.cannot(frame, freedom, solver, pose)
        raise InputError(f"no solution: {reason}{words.instead(freedom, solver, batch=False)}")
    beyond = solver.beyond_reach(pose, q_seed)
    if beyond is not None:  # nor can it here
        raise InputError(f"no solution: {_beyond_words(kin, solver, frame, *beyond)}")
    result = solver.solve(pose, q_seed)
    report = solution_report(kin, solver, frame, pose, result, degrees)
    if not result.success:
        goal = f"{solver.tolerance:g} m"
        goal += "" if only else f" and {_angle(solver.angle_tolerance, degrees)}"
        raise InputError(
            f"no solution: {frame} did not come within {goal} of the target in "
            f"{result.iterations} iterations and {result.restarts} restarts"
            f"{_stop_words(result.stop)}; the best: "
            f"{report_residuals(report)}, at -j {joint_spec(report, kin)} "
            f"{joint_spec_units(report, kin)}"
            f"{words.too_few(frame, freedom, only)}"
        )
    if fmt == "json":
        return render_json(report)
    if fmt == "csv":
        return batch_csv(kin, [result], degrees, only)
    return render_table(report, kin)


def _beyond_words(kin, solver, frame: str, distance: float, bound: float) -> str:
    """Why a target beyond the chain's reach bound has no solution."""
    assert solver.reach is not None
    return (
        f"the target is {distance:.4g} m from {kin.model.names[solver.reach.joint]}, the "
        f"first joint that moves {frame}, beyond the chain's reach: every offset after "
        f"it at full length comes to {bound:.4g} m"
    )


def _stop_words(stop: str) -> str:
    """Why a search that found nothing ended (IkResult.stop), for the message."""
    from ..motion.ik_search import RECENT_STARTS, Stop

    return {
        Stop.STALLED: f" (it stopped improving: its last {RECENT_STARTS} starts came no closer)",
        Stop.ITERATIONS: " (--max-iterations)",
        Stop.RESTARTS: " (its restart cap)",
    }.get(stop, "")


def _angle(rad: float, degrees: bool) -> str:
    return f"{math.degrees(rad):g} deg" if degrees else f"{rad:g} rad"


def _orientation(rpy: str | None, quat: str | None):
    """The rotation matrix --rpy (degrees) or --quat gives, or None."""
    from ..kinematics.transforms import rpy_matrix

    if rpy is not None:
        r, p, y = parse_numbers(rpy, 3, "'--rpy'", "roll pitch yaw in degrees", 1e9)
        return rpy_matrix(math.radians(r), math.radians(p), math.radians(y))
    if quat is None:
        return None
    from ..motion.targets import quaternion_matrix

    values = parse_numbers(quat, 4, "'--quat'", "x y z w", 1e9)
    norm = math.sqrt(sum(v * v for v in values))
    try:
        rot = quaternion_matrix(values)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--quat'") from exc
    if abs(norm - 1) > 1e-3:
        warn(f"--quat {quat}: not a unit quaternion (length {norm:.6g}); normalised")
    return rot
