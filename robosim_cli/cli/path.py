"""`robosim path`: a checked, timed motion through waypoints (CSV/npy, GLB, PNG)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ..numbers import LENGTH_LIMIT, MIN_SIZE, parse_number
from .boundary import note, warn
from .options import (
    TOLERANCE_MAX,
    bounded,
    is_stdout,
    joint_option,
    joint_values,
    load,
    no_unit_warnings_option,
    parse_joint_values,
    source_options,
    warn_if_millimetres,
    warn_if_radians,
)

if TYPE_CHECKING:
    from ..kinematics.layer import Kinematics
    from ..sources.source import RobotSource

ORDER_KEY = "robosim.path.waypoints"
WAYPOINT_PARAMS = ("vias", "via_joints")
OUTPUT_SUFFIXES = (".csv", ".npy", ".glb", ".gltf")


class WaypointCommand(click.Command):
    """A command that keeps the command-line order of --via and --via-joints
    (click hands each option's values over apart)."""

    def make_parser(self, ctx: click.Context):
        parser = super().make_parser(ctx)
        parse = parser.parse_args

        def parse_args(args):
            opts, rest, order = parse(args)
            ctx.meta[ORDER_KEY] = [p.name for p in order if p.name in WAYPOINT_PARAMS]
            return opts, rest, order

        parser.parse_args = parse_args  # type: ignore[method-assign]
        return parser


STEP_RANGE = (MIN_SIZE, LENGTH_LIMIT)  # length units
SPEED_MIN = 1e-6  # a smaller fraction of the velocity limits gives times past any use


@click.command(
    cls=WaypointCommand,
    epilog="""
\b
Examples:
  robosim path ur5_robot --frame tool0 -j shoulder_lift_joint=-60,elbow_joint=60,wrist_2_joint=45 \\
      --via "0.5 0.3 0.3" --via "0.5 -0.2 0.3" -o path.csv
  robosim path ur5_robot --frame tool0 -j shoulder_lift_joint=-60,elbow_joint=60,wrist_2_joint=45 \\
      --via "0.4 0.2 0.4 180 0 90" --check
  robosim path robots/scara.lsp --frame quill -j arm2=60 --via-joints "arm1=90" \\
      --via "0.2 0.3 0.45" -o path.glb
  robosim path panda --frame panda_hand -j panda_joint4=-90,panda_joint6=90 \\
      --via "0.5 0.1 0.02" --world table.lsp --check   a program's obstacles (exit 1 if hit)
  robosim path ur5_robot --frame tool0 --via "0.4 0 0.5" --speed 0.5 --render path.png
  robosim path ur5_robot --frame tool0 --via "0.4 0 0.5" -o path.npy      SI: s, rad, m
""",
)
@source_options
@joint_option
@click.option(
    "--frame",
    required=True,
    metavar="NAME",
    help="The frame that follows the waypoints (a link, joint or Pinocchio frame).",
)
@click.option(
    "--via",
    "vias",
    multiple=True,
    metavar='"x y z [r p y]"',
    help="A Cartesian waypoint (repeatable, in order with --via-joints): a straight line "
    "to x y z (length units), the orientation turning by slerp to roll pitch yaw "
    "(degrees, URDF's fixed axes, also with --rad), or free when they are left out.",
)
@click.option(
    "--via-joints",
    "via_joints",
    multiple=True,
    metavar='"a=..,b=.."',
    help="A joint-space waypoint (repeatable): the joints given move linearly to these "
    "values (degrees like -j, metres for prismatic joints), the others keep theirs.",
)
@click.option(
    "--step",
    type=float,
    callback=bounded(*STEP_RANGE, what=" length units"),
    help="Length units between samples [default: the robot's size / 100]; a rotation "
    "counts as its angle times the size.",
)
@click.option(
    "--speed",
    type=float,
    default=1.0,
    show_default=True,
    callback=bounded(SPEED_MIN, 1, what=" (a fraction of each velocity limit)"),
    help="Fraction of each joint's velocity limit the slowest joint of each step runs at.",
)
@click.option(
    "--tolerance",
    type=float,
    callback=bounded(0, TOLERANCE_MAX, low_open=True, what=" length units"),
    help="Length units the frame may deviate from a straight line [default: the "
    "robot's size / 1000].",
)
@click.option(
    "--max-jump",
    type=float,
    callback=bounded(0, 1e9, low_open=True),
    help="Degrees (radians with --rad) a joint may move between two samples before it "
    "counts as a jump (an IK branch flip) [default: 10 deg]; prismatic joints: 10 steps.",
)
@click.option(
    "--check",
    is_flag=True,
    help="Fail (exit 1, nothing written) at the first violation: joint or velocity "
    "limit, jump, deviation, self-collision, collision with --world. Without it they "
    "are warnings.",
)
@click.option(
    "--world",
    "worlds",
    multiple=True,  # to refuse a second one, which click would keep silently
    metavar="SCENE",
    help="Obstacles: a .lsp program or .urdf file (or robot name) whose collision "
    "geometry, at its home pose, stands in the robot's world (once).",
)
@click.option(
    "-o",
    "--output",
    "outputs",
    multiple=True,
    type=click.Path(dir_okay=False, allow_dash=True, path_type=Path),
    help="Write the path (repeatable): .csv (t, joints in degrees/metres, the frame's "
    "x y z qx qy qz qw; - for standard output), .npy (the same columns in SI: s, rad, m) "
    "or .glb/.gltf (the animated robot with the frame's trace).",
)
@click.option(
    "--render",
    "figure",
    type=click.Path(dir_okay=False, path_type=Path),
    help="A .png: four viewports of the robot at the start and at the end, with the trace.",
)
@no_unit_warnings_option
@click.pass_context
def path(
    ctx: click.Context,
    source,
    root,
    rad,
    package_dirs,
    xacro_args,
    joint_specs,
    frame,
    vias,
    via_joints,
    step,
    speed,
    tolerance,
    max_jump,
    check,
    worlds,
    outputs,
    figure,
    no_unit_warnings,
):
    """Move FRAME of SOURCE through waypoints, from the -j values (default: home),
    and check the motion.

    --via waypoints are straight lines (IK at every sample, seeded from the
    sample before), --via-joints waypoints are linear in the joint values;
    they are visited in the order given. Each step between samples takes as long
    as its slowest joint needs at its velocity limit (URDF <limit velocity>, a
    program's (velocity V)) times --speed.

    Checked: joint limits, velocity limits, jumps between samples, the
    frame's deviation from each straight line (at the samples and halfway
    between them), self-collisions between links that are not parent and
    child (pairs that already touch at home are left out) and collisions with
    --world obstacles (Pinocchio and coal on the collision geometry, closed
    meshes as solids), over the whole motion, between the samples too.
    """
    from ..output import write_atomic
    from .path_report import path_csv_text, path_files, summary, written_text

    world = _one_world(worlds)
    texts = _ordered(ctx.meta.get(ORDER_KEY, []), vias, via_joints)
    if not texts:
        raise click.UsageError('no waypoints: give --via "x y z [r p y]" or --via-joints a=..')
    parsed = [_parse_waypoint(kind, k, text) for kind, k, text in texts]
    files_out = _file_outputs(outputs, figure)
    written = [*files_out, *([figure] if figure is not None else [])]
    robot = _read(source, root, package_dirs, xacro_args, frame, world, written)
    vias = [(k, text, values[:3]) for kind, k, text, values in parsed if kind == "vias"]
    warn_if_millimetres(
        robot.kin,
        robot.frame_id,
        [xyz for _, _, xyz in vias],
        lambda i: f'--via #{vias[i][0]} "{vias[i][1]}"',
        no_unit_warnings,
    )
    degrees = not rad
    limits = (step, speed, tolerance, max_jump)
    motion, settings = _plan(robot.kin, robot.frame_id, joint_specs, parsed, degrees, limits)
    scene, report = _check(robot, motion, settings, degrees, world, check)
    files, csv_text = path_files(
        robot.src, robot.kin, robot.world_scene, motion, degrees, files_out, figure
    )
    if files:
        write_atomic(files, robot.inputs)
    if any(is_stdout(p) for p in outputs):
        click.echo(csv_text or path_csv_text(robot.kin, motion, degrees), nl=False)
    else:
        click.echo(summary(motion, settings, report, scene))
    for out in files:
        click.echo(f"wrote {out}: {written_text(out, robot.kin, motion, degrees, world)}", err=True)


@dataclass
class _Robot:
    """The robot read for the path, and the obstacles' with --world."""

    src: RobotSource
    kin: Kinematics
    frame_id: int
    inputs: list[Path]  # every file read: never an output
    world_scene: tuple[Kinematics, RobotSource] | None


def _one_world(worlds: tuple[str, ...]) -> str | None:
    if len(worlds) > 1:
        raise click.BadParameter(
            f"given {len(worlds)} times ({', '.join(worlds)}): one scene only (put every "
            "obstacle in one file)",
            param_hint="'--world'",
        )
    return worlds[0] if worlds else None


def _file_outputs(outputs: tuple[Path, ...], figure: Path | None) -> list[Path]:
    """The -o files (not standard output), each of a format the path is written as."""
    files_out = [p for p in outputs if not is_stdout(p)]
    for out in files_out:
        if out.suffix.lower() not in OUTPUT_SUFFIXES:
            raise click.BadParameter(
                f"{out}: the path is written as {', '.join(OUTPUT_SUFFIXES)} (or - for CSV)",
                param_hint="'-o'",
            )
    if sum(is_stdout(p) for p in outputs) > 1:
        raise click.BadParameter("standard output (-) can be given once", param_hint="'-o'")
    if figure is not None and figure.suffix.lower() != ".png":
        raise click.BadParameter(f"{figure}: the figure is a .png", param_hint="'--render'")
    return files_out


def _read(source, root, package_dirs, xacro_args, frame: str, world: str | None, written) -> _Robot:
    """The robot and the --world obstacles, read before the work (their errors
    first); no output may be one of the files they read."""
    from ..output import refuse_inputs
    from ..sources.meshes import source_inputs

    refuse_inputs(written, [source, world])
    src, kin = load(source, root, package_dirs, xacro_args)
    inputs = source_inputs(src)
    refuse_inputs(written, inputs)
    frame_id = kin.frame_id(frame)
    world_scene = None
    if world is not None:  # read before the work: its errors come first
        world_scene = _load_world(world, package_dirs)
        inputs += source_inputs(world_scene[1])
        refuse_inputs(written, inputs)
    return _Robot(src, kin, frame_id, inputs, world_scene)


def _plan(kin, frame_id: int, joint_specs, parsed, degrees: bool, limits):
    """The motion from the -j values through the waypoints, and its settings;
    `limits` are --step, --speed, --tolerance and --max-jump as given."""
    from ..motion import paths
    from ..progress import Progress

    step, speed, tolerance, max_jump = limits
    start = joint_values(kin, joint_specs)
    warn_if_radians(kin, start, degrees)
    q_start = kin.configuration(start, degrees, limits=False)
    waypoints = _waypoints(kin, parsed, degrees)
    free = [wp.label for wp in waypoints if wp.cartesian and wp.rotation is None]
    if free:
        shown = ", ".join(free[:3]) + (f" and {len(free) - 3} more" if len(free) > 3 else "")
        note(
            f"{shown}: no roll pitch yaw given, so the frame's orientation is free on the "
            "way there (position-only IK)"
        )
    settings = paths.default_settings(
        kin,
        step,
        speed,
        tolerance,
        None if max_jump is None else (math.radians(max_jump) if degrees else max_jump),
    )
    motion = paths.plan_path(
        kin,
        frame_id,
        q_start,
        waypoints,
        settings,
        degrees,
        Progress(len(waypoints), "path: waypoints"),
        start_values={name: kin.joint(name).from_user(v, degrees) for name, v in start.items()},
    )
    return motion, settings


def _check(robot: _Robot, motion, settings, degrees: bool, world: str | None, check: bool):
    """The collision scene and every check's report; with --check, the first
    violation is the error, else each kind is a warning."""
    from ..motion import path_checks
    from ..motion.collision import collision_scene
    from ..progress import Progress
    from ..sources.meshes import resolve_mesh_path

    src, kin, world_scene = robot.src, robot.kin, robot.world_scene
    scene = collision_scene(
        kin,
        src,
        lambda f: resolve_mesh_path(f, src),
        warn,
        None
        if world_scene is None
        else (world_scene[0], world_scene[1], lambda f: resolve_mesh_path(f, world_scene[1])),
        settings.size,
    )
    if scene.home_pairs:
        note(
            f"{len(scene.home_pairs)} link pair(s) already touch at home and are not checked "
            f"for self-collision: {_pairs_text(scene.home_pairs)}"
        )
    report = path_checks.check_path(
        kin,
        motion,
        robot.frame_id,
        settings,
        degrees,
        scene.sweep,
        world,
        Progress(len(motion.q), "path: collisions"),
    )
    if check and not report.ok:
        raise path_checks.PathCheckError(motion, report)
    for first, count in report.in_time_order():
        more = f" ({count} in all)" if count > 1 else ""
        warn(f"path: {first.text(motion)}{more}")
    return scene, report


def _ordered(order: list[str], vias, via_joints) -> list[tuple[str, int, str]]:
    """(option, occurrence, text) of every waypoint, in command-line order."""
    queues = {"vias": list(vias), "via_joints": list(via_joints)}
    seen = {"vias": 0, "via_joints": 0}
    out = []
    for name in order:
        if seen[name] < len(queues[name]):
            out.append((name, seen[name] + 1, queues[name][seen[name]]))
            seen[name] += 1
    for name in WAYPOINT_PARAMS:  # values click gave that the order did not name
        for k in range(seen[name], len(queues[name])):
            out.append((name, k + 1, queues[name][k]))
    return out


def _option(kind: str) -> str:
    return "--via" if kind == "vias" else "--via-joints"


def _parse_waypoint(kind: str, k: int, text: str):
    """('cartesian', numbers) or ('joints', {name: number}); a usage error naming the
    option and the text otherwise."""
    option = _option(kind)
    hint = f"'{option}'"
    if kind == "vias":
        parts = text.replace(",", " ").split()
        numbers = [parse_number(p) for p in parts]
        if len(parts) not in (3, 6) or any(n is None for n in numbers):
            raise click.BadParameter(
                f'#{k} {text!r}: expected "x y z" or "x y z roll pitch yaw" (numbers: '
                "length units, then degrees)",
                param_hint=hint,
            )
        if any(abs(n) > LENGTH_LIMIT for n in numbers if n is not None):
            raise click.BadParameter(
                f"#{k} {text!r}: a number is out of range (within +-{LENGTH_LIMIT:g})",
                param_hint=hint,
            )
        return kind, k, text, [float(n) for n in numbers if n is not None]
    try:
        raw = parse_joint_values([text])
    except ValueError as exc:
        raise click.BadParameter(f"#{k} {text!r}: {exc}", param_hint=hint) from exc
    if not raw:
        raise click.BadParameter(f"#{k} {text!r}: expected NAME=VALUE pairs", param_hint=hint)
    values = {}
    for name, value_text in raw.items():
        value = parse_number(value_text)
        if value is None:
            raise click.BadParameter(
                f"#{k} {text!r}: {name}={value_text}: {value_text!r} is not a finite number",
                param_hint=hint,
            )
        if abs(value) > LENGTH_LIMIT:
            raise click.BadParameter(
                f"#{k} {text!r}: {name}={value_text} is out of range (within +-{LENGTH_LIMIT:g})",
                param_hint=hint,
            )
        values[name] = value
    return kind, k, text, values


def _waypoints(kin, parsed, degrees: bool):
    from ..errors import JointValueError, UnknownNameError
    from ..kinematics.transforms import rpy_matrix
    from ..motion.paths import Waypoint

    out = []
    for n, (kind, k, text, values) in enumerate(parsed, start=1):
        label = f'waypoint {n} ({_option(kind)} #{k} "{text}")'
        if kind == "vias":
            import numpy as np

            rotation = None
            if len(values) == 6:
                # degrees always, as ik's --rpy: --rad is for joint values
                rotation = rpy_matrix(*(math.radians(a) for a in values[3:]))
            out.append(Waypoint(label, position=np.array(values[:3]), rotation=rotation))
            continue
        si = {}
        for name, value in values.items():
            try:
                info = kin.joint(name)
            except UnknownNameError as exc:
                raise UnknownNameError("joint", name, exc.valid, hint=f" (in {label})") from None
            except JointValueError as exc:
                raise JointValueError(
                    f"{label}: {exc.message}", exc.joint, exc.value, exc.limits
                ) from None
            si[name] = info.from_user(value, degrees)
        warn_if_radians(kin, values, degrees, f"--via-joints #{k}")
        out.append(Waypoint(label, joints=si))
    return out


def _load_world(world: str, package_dirs):
    """The obstacles' robot, read as every SOURCE is (its warnings said)."""
    wsrc, wkin = load(world, None, package_dirs)
    return wkin, wsrc


def _pairs_text(pairs, shown: int = 4) -> str:
    text = ", ".join(f"{a}/{b}" for a, b in pairs[:shown])
    return text + (f", ... ({len(pairs) - shown} more)" if len(pairs) > shown else "")
