"""The commands' options and the parsing of their values: `--joint NAME=VALUE`,
numbers, `--sweep NAME=FROM:TO[:STEPS]`, `--pose`, and loading a SOURCE.

A malformed option value is a usage error (exit 2); a well-formed one that does
not fit the robot (an unknown joint, a value outside its limits) is bad input
(exit 1).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ..errors import JointValueError, RobosimError
from ..numbers import parse_number
from .boundary import note, print_diagnostics, warn

if TYPE_CHECKING:
    from ..drawing.keyframes import Sweep
    from ..kinematics.layer import Kinematics
    from ..sources.source import RobotSource


def optional_program_argument(f):
    """FILE, or without it the program of the current folder (see default_program)."""

    def chosen(ctx: click.Context, param: click.Parameter, value: Path | None) -> Path:
        return Path(default_program(Path.cwd())) if value is None else value

    return click.argument("file", type=click.Path(path_type=Path), required=False, callback=chosen)(
        f
    )


def xacro_args(values: tuple[str, ...]) -> dict[str, str]:
    """--arg NAME:=VALUE (xacro's own form) as NAME -> VALUE; the last one of a name wins."""
    args: dict[str, str] = {}
    for value in values:
        name, sep, text = value.partition(":=")
        if not sep or not name.strip() or name != name.strip():
            raise click.BadParameter(
                f"{value!r} is not NAME:=VALUE (e.g. --arg reach:=0.7)", param_hint="--arg"
            )
        args[name] = text
    return args


def refuse_stray_args(source: str, xacro_args: Mapping[str, str] | None) -> None:
    """--arg for a source that is no FILE.xacro is a usage error."""
    from ..sources.xacro_source import is_xacro

    if xacro_args and not is_xacro(source):
        raise click.UsageError("--arg is a xacro argument: the source is no FILE.xacro")


def xacro_arg_option(f):
    """--arg NAME:=VALUE (repeatable), a FILE.xacro's argument, as `xacro_args`: a dict."""
    return click.option(
        "--arg",
        "xacro_args",
        multiple=True,
        metavar="NAME:=VALUE",
        callback=lambda ctx, param, value: xacro_args(value),
        help="A xacro argument (repeatable), for a FILE.xacro: <xacro:arg name=...>'s value.",
    )(f)


def package_dir_option(f):
    """--package-dir DIR (repeatable) as `package_dirs`: a tuple of folders."""
    return click.option(
        "--package-dir",
        "package_dirs",
        multiple=True,
        type=click.Path(exists=True, file_okay=False, path_type=Path),
        callback=_from_the_current_folder,
        metavar="DIR",
        help="Where a URDF's package://NAME/... meshes and xacro's $(find NAME) are: "
        "DIR/NAME/..., or a package below DIR whose package.xml is named NAME "
        "(repeatable; searched before ROS_PACKAGE_PATH, colon-separated like ROS's, "
        "and the URDF's own folders).",
    )(f)


def _from_the_current_folder(ctx, param, dirs: tuple[Path, ...]) -> tuple[Path, ...]:
    """--package-dir folders made absolute from the current folder, where the user
    typed them: a relative one would be read from the URDF's folder later (xacro's
    $(find NAME) text, package:// names resolved beside the file)."""
    return tuple(Path.cwd() / d for d in dirs)


SOURCE_HELP = """SOURCE is a .lsp program (compiled in memory), a .urdf file, a
FILE.xacro (expanded by xacro, with each --arg NAME:=VALUE), or a robot name
from `robosim robots`; a bare NAME means a local NAME.lsp or NAME.urdf first.
Without SOURCE: the one .lsp program in the current folder, or robot.lsp when
there are several."""


def source_options(f):
    """SOURCE (optional) and the options of reading it; the command's help gets
    SOURCE_HELP (this runs before click.command reads the docstring)."""
    import inspect

    f.__doc__ = inspect.cleandoc(f.__doc__ or "") + "\n\n" + SOURCE_HELP
    f = xacro_arg_option(f)
    f = package_dir_option(f)
    f = click.option(
        "--root",
        default=None,
        metavar="NAME",
        help="Root object of a .lsp program (an error for other sources).",
    )(f)
    f = click.option(
        "--rad", is_flag=True, help="Angles (values, limits) in radians, not degrees."
    )(f)
    return click.argument("source", required=False, callback=_source_argument)(f)


def _source_argument(ctx: click.Context, param: click.Parameter, value: str | None) -> str:
    """SOURCE as given, the local NAME.lsp or NAME.urdf a bare NAME means, or,
    when it is left out, the program of the current folder; said on stderr."""
    from ..sources.robot_source import bundled_robots, local_file

    if value is None:
        return default_program(Path.cwd())
    local = local_file(value)
    if local is None:
        return value
    try:
        shadows = value in bundled_robots()
    except RobosimError:  # example-robot-data missing: nothing to shadow
        shadows = False
    also = " (before the bundled robot of that name)" if shadows else ""
    note(f"{value} is {local}{also}")
    return str(local)


def default_program(folder: Path) -> str:
    """The program a command without SOURCE uses (sources.robot_source.folder_program),
    said on stderr; a usage error when the folder has none, or several and no
    robot.lsp."""
    from ..sources.robot_source import folder_program

    chosen, why = folder_program(folder)
    if chosen is None:
        raise click.UsageError(why)
    note(f"using {chosen} ({why})")
    return chosen


def joint_option(f):
    return click.option(
        "-j",
        "--joint",
        "joint_specs",
        multiple=True,
        metavar="NAME=VALUE",
        help="Joint value (repeatable, or a=10,b=20): degrees for revolute and continuous "
        "joints (radians with --rad), metres for prismatic ones; fk takes a planar joint's "
        'x y theta as -j base="0.1 0.2 30" and a floating one\'s x y z roll pitch yaw. '
        "Others stay at home: 0, or "
        "the program's (home V), brought within the limits (a note says so).",
    )(f)


def load(
    source: str,
    root: str | None,
    package_dirs: Sequence[Path] = (),
    xacro_args: Mapping[str, str] | None = None,
) -> tuple[RobotSource, Kinematics]:
    """The source and its Kinematics; the warnings of reading it are printed.
    `package_dirs` (--package-dir) come before ROS_PACKAGE_PATH's; `xacro_args`
    (--arg) expand a FILE.xacro, and are a usage error for any other source."""
    from ..kinematics.layer import kinematics_of
    from ..sources.packages import ros_package_path
    from ..sources.robot_source import resolve_source

    refuse_stray_args(source, xacro_args)
    dirs = [*package_dirs, *ros_package_path()]
    src = resolve_source(source, root, dirs, xacro_args=xacro_args)
    if root is not None and src.kind != "program":
        raise click.UsageError(f"--root chooses the root object of a .lsp program, not of {source}")
    if src.compiled is not None:
        print_diagnostics(src.compiled.load_warnings)
    print_diagnostics(src.warnings)
    kin = kinematics_of(src)
    print_diagnostics(kin.warnings)
    kin.notify = note  # a home brought within the limits, once per joint
    return src, kin


def joint_values(
    kin: Kinematics,
    joint_specs: Sequence[str],
    option: str = "--joint",
    multi_dof: bool = False,
    degrees: bool = True,
) -> dict[str, float]:
    """--joint (or `option`'s) values as numbers in user units, checked against the
    robot's joints; with `multi_dof`, a planar or floating joint's value is a tuple
    of its numbers (`-j base="0.1 0.2 30"`, kinematics.multidof)."""
    try:
        raw = parse_joint_values(joint_specs)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint=f"'{option}'") from exc
    if not multi_dof:
        return numeric_values(raw, kin, option)
    from ..kinematics import multidof

    found = {name: multidof.find(kin, name) for name in raw}
    numbers = numeric_values({n: t for n, t in raw.items() if found[n] is None}, kin, option)
    out: dict = {
        name: numbers[name] if md is None else multidof.parse(md, raw[name], option, degrees)
        for name, md in found.items()
    }
    return out


def warn_if_radians(
    kin: Kinematics,
    values: Mapping[str, float] | Iterable[tuple[str, float]],
    degrees: bool,
    option: str = "--joint",
) -> None:
    """A warning when angles given in degrees look like radians: every angle given
    (but zero, the same in both) is a non-integer within ±2π, as in
    `-j arm1=0.785` (0.785 degrees) or `--sweep arm1=0:1.57`."""
    if not degrees:
        return
    pairs = list(values.items()) if isinstance(values, Mapping) else list(values)
    pairs = [(n, v) for n, v in pairs if not isinstance(v, tuple)]  # multi-dof ones: m and deg
    angles = [(n, v) for n, v in pairs if v != 0 and kin.joint(n).angular]
    if not angles or not all(v != int(v) and abs(v) <= 2 * math.pi for _, v in angles):
        return
    shown = ", ".join(f"{n}={v:g}" for n, v in angles[:4])
    more = f" (and {len(angles) - 4} more)" if len(angles) > 4 else ""
    value = angles[0][1]
    warn(
        f"{option} {shown}{more}: robosim reads angles in degrees, and these look like "
        f"radians; add --rad if they are ({value:g} rad is {math.degrees(value):.4g} deg)"
    )


no_unit_warnings_option = click.option(
    "--no-unit-warnings",
    is_flag=True,
    help="No warning for a target so far beyond the frame's reach (10 times) that it "
    "looks like millimetres or centimetres.",
)


def warn_if_millimetres(
    kin: Kinematics, frame_id: int, targets, label: Callable[[int], str], silenced: bool
) -> None:
    """A warning at the first target (N x 3, m) far beyond the frame's reach: it looks
    like millimetres (motion.reach); `label(i)` says where target i was given."""
    if silenced:
        return
    from ..motion.reach import first_unit_slip

    slip = first_unit_slip(kin, frame_id, targets)
    if slip is not None:
        i, message = slip
        warn(f"{label(i)}: {message} (--no-unit-warnings if it is meant)")


def joint_names(joint_specs: Sequence[str]) -> list[str]:
    """The joint names --joint options give (for checks before the robot is loaded)."""
    try:
        return list(parse_joint_values(joint_specs))
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--joint'") from exc


def parse_joint_values(specs: Sequence[str]) -> dict[str, str]:
    """NAME=VALUE pairs from repeated --joint options, each may hold a=1,b=2.

    Raises ValueError for a pair without '=' (a usage error)."""
    out: dict[str, str] = {}
    for spec in specs:
        for part in spec.split(","):
            part = part.strip()
            if not part:
                continue
            name, eq, value = part.partition("=")
            name = name.strip()
            if not eq or not name:
                raise ValueError(f"expected NAME=VALUE, got {part!r}")
            if name in out:
                raise ValueError(f"joint '{name}' is given twice ({out[name]} and {value.strip()})")
            out[name] = value.strip()
    return out


def numeric_values(
    raw: dict[str, str], kin: Kinematics, option: str = "--joint"
) -> dict[str, float]:
    out: dict[str, float] = {}
    for name, text in raw.items():
        info = kin.joint(name)  # unknown or fixed joints first: the clearer message
        value = parse_number(text)
        if value is None and len(text.split()) > 1:
            raise JointValueError(
                f"{option} {name}={text}: joint '{name}' is {info.kind} and takes one "
                f"number ({'an angle' if info.angular else 'a length, m'}), got "
                f"{len(text.split())}",
                name,
                text,
            )
        if value is None:
            raise JointValueError(
                f"{option} {name}={text}: {text!r} is not a finite number", name, text
            )
        out[name] = value
    return out


def parse_sweep(spec: str) -> Sweep:
    """NAME=FROM:TO[:STEPS]; ValueError for anything else (a usage error)."""
    from ..drawing.keyframes import MAX_STEPS, Sweep

    name, eq, rng = spec.partition("=")
    parts = rng.split(":")
    if not eq or not name.strip() or len(parts) not in (2, 3):
        raise ValueError(f"expected NAME=FROM:TO[:STEPS], got {spec!r}")
    start, stop = parse_number(parts[0]), parse_number(parts[1])
    steps_text = parts[2].strip() if len(parts) == 3 else None
    if (
        start is None
        or stop is None
        or (steps_text is not None and not re.fullmatch(r"[0-9]+", steps_text))
    ):
        raise ValueError(f"{spec!r}: FROM and TO must be finite numbers and STEPS an integer")
    steps = int(steps_text) if steps_text is not None else None
    if steps is not None and not 2 <= steps <= MAX_STEPS:
        raise ValueError(f"{spec!r}: STEPS must be between 2 and {MAX_STEPS}")
    return Sweep(name.strip(), start, stop, steps)


def sweeps_option_values(specs: Sequence[str], held: Sequence[str]) -> list[Sweep]:
    """--sweep values: each joint sweeps once, and not also held by --joint."""
    try:
        sweeps = [parse_sweep(s) for s in specs]
        seen: set[str] = set()
        for s in sweeps:
            if s.joint in seen:
                raise ValueError(f"joint '{s.joint}' is swept twice")
            if s.joint in held:
                raise ValueError(f"joint '{s.joint}' is both swept and set with --joint")
            seen.add(s.joint)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--sweep'") from exc
    return sweeps


def output_option(help: str):
    """-o/--output FILE, never a folder; without it the command's default
    (see `default_output`)."""
    return click.option(
        "-o",
        "--output",
        type=click.Path(dir_okay=False, path_type=Path),
        help=help,
    )


def default_output(source: str, suffix: str) -> Path:
    """Where export and render write without -o: NAME.SUFFIX beside a .lsp
    program, in the current folder for a URDF file or a bundled robot."""
    from ..sources.xacro_source import is_xacro, robot_stem

    path = Path(source)
    if path.suffix.lower() == ".lsp":
        return path.with_suffix(suffix)
    if path.suffix.lower() == ".urdf":
        return Path(path.stem + suffix)
    if is_xacro(source):  # robot.urdf.xacro -> robot.SUFFIX
        return Path(robot_stem(path) + suffix)
    return Path(source.replace("/", "_") + suffix)


def is_stdout(path: Path | None) -> bool:
    """-o - writes to standard output."""
    return path is not None and str(path) == "-"


def drawing_options(f):
    f = click.option(
        "--from", "from_", metavar="OBJECT", help="Draw OBJECT with all its descendants."
    )(f)
    f = click.option("--part", metavar="OBJECT", help="Draw OBJECT alone, in its own frame.")(f)
    f = click.option(
        "--sections",
        type=click.IntRange(min=3, max=1024),
        default=48,
        show_default=True,
        help="Facets around cylinders, cones and spheres (48 looks round; boxes "
        "always keep their 8 corners).",
    )(f)
    return click.option("--no-limits", is_flag=True, help="Allow values outside the limits.")(f)


# -- numbers and formats of the commands' own options ------------------------------------

TOLERANCE_MAX = 1e9
FORMAT_BY_SUFFIX = {".json": "json", ".csv": "csv", ".txt": "table"}


def bounded(low: float, high: float, low_open: bool = False, what: str = ""):
    """A click callback: the value (None passes) is a finite number in [low, high]
    ((low, high] when low_open); a usage error naming the option otherwise. (click's
    FloatRange lets nan through.)"""
    span = f"{'(' if low_open else '['}{low:g}, {high:g}]"

    def check(ctx: click.Context, param: click.Parameter, value: float | None) -> float | None:
        if value is None:
            return value
        inside = low < value if low_open else low <= value
        if not (math.isfinite(value) and inside and value <= high):
            raise click.BadParameter(f"must be a finite number in {span}{what}, got {value:g}")
        return value

    return check


def parse_numbers(
    text: str, count: int, option: str, what: str, limit: float | None = None
) -> list[float]:
    """`count` finite numbers separated by spaces or commas, each within +-limit when
    given; a usage error naming the option otherwise."""
    parts = [p for p in re.split(r"[\s,]+", text.strip()) if p]
    if len(parts) != count:
        raise click.BadParameter(
            f"expected {count} numbers ({what}), got {len(parts)}: {text!r}", param_hint=option
        )
    values = []
    for part in parts:
        value = parse_number(part)
        if value is None:
            raise click.BadParameter(
                f"{part!r} is not a finite number (in {text!r}; {what})", param_hint=option
            )
        if limit is not None and abs(value) > limit:
            raise click.BadParameter(
                f"{part!r} is out of range (in {text!r}; {what}: within +-{limit:g})",
                param_hint=option,
            )
        values.append(value)
    return values


def text_format_option(f):
    """--format for the commands whose text output text_format chooses (fk, ik)."""
    return click.option(
        "--format",
        "fmt",
        type=click.Choice(["table", "json", "csv"]),
        default=None,
        help="Output format [default: from -o's extension (.json, .csv, .txt), else table].",
    )(f)


def text_format(
    fmt: str | None, output: Path | None, suffix: str, command: str, strict: bool = False
) -> str:
    """--format, or the one -o's extension names (table without either); both and
    different is a usage error, and so is an extension the command does not write
    (with --format too when `strict`: the file's name would lie about its content)."""
    by_suffix = FORMAT_BY_SUFFIX.get(suffix)
    if fmt is not None and by_suffix is not None and fmt != by_suffix:
        raise click.UsageError(
            f"--format {fmt} and -o {output} disagree ({suffix} is {by_suffix}); "
            "drop --format or change the extension"
        )
    if by_suffix is None and suffix and (strict or fmt is None):
        fix = "" if strict else "; give one of these extensions, or --format"
        raise click.BadParameter(
            f"{output}: {command} writes .txt (table), .json or .csv{fix}", param_hint="'-o'"
        )
    return fmt or by_suffix or "table"
