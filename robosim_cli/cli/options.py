"""The commands' options and the parsing of their values: `--joint NAME=VALUE`,
numbers, `--sweep NAME=FROM:TO[:STEPS]`, `--pose`, and loading a SOURCE.

A malformed option value is a usage error (exit 2); a well-formed one that does
not fit the robot (an unknown joint, a value outside its limits) is bad input
(exit 1).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ..errors import JointValueError
from ..numbers import parse_number
from .boundary import print_diagnostics

if TYPE_CHECKING:
    from ..drawing.keyframes import Sweep
    from ..kinematics.layer import Kinematics
    from ..kinematics.sources import RobotSource


def program_argument(f):
    # Existence is checked by the reader, so a missing file is bad input (exit 1)
    # like every other command's SOURCE, not a usage error.
    return click.argument("file", type=click.Path(path_type=Path))(f)


def source_options(f):
    f = click.option(
        "--root",
        default=None,
        metavar="NAME",
        help="Root object of a .lsp program (an error for other sources).",
    )(f)
    f = click.option(
        "--rad", is_flag=True, help="Angles (values, limits) in radians, not degrees."
    )(f)
    return click.argument("source")(f)


def joint_option(f):
    return click.option(
        "-j",
        "--joint",
        "joint_specs",
        multiple=True,
        metavar="NAME=VALUE",
        help="Joint value (repeatable, or a=10,b=20): degrees for revolute and continuous "
        "joints, length units for prismatic ones. Others stay at home (0).",
    )(f)


def load(source: str, root: str | None) -> tuple[RobotSource, Kinematics]:
    """The source and its Kinematics; a program's warnings are printed."""
    from ..kinematics.layer import kinematics_of
    from ..kinematics.sources import resolve_source

    src = resolve_source(source, root)
    if root is not None and src.kind != "program":
        raise click.UsageError(f"--root chooses the root object of a .lsp program, not of {source}")
    if src.compiled is not None:
        print_diagnostics(src.compiled.warnings)
    return src, kinematics_of(src)


def joint_values(kin: Kinematics, joint_specs: Sequence[str]) -> dict[str, float]:
    """--joint values as numbers in user units, checked against the robot's joints."""
    try:
        raw = parse_joint_values(joint_specs)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--joint'") from exc
    return numeric_values(raw, kin)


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


def numeric_values(raw: dict[str, str], kin: Kinematics) -> dict[str, float]:
    out: dict[str, float] = {}
    for name, text in raw.items():
        kin.joint(name)  # unknown or fixed joints first: the clearer message
        value = parse_number(text)
        if value is None:
            raise JointValueError(
                f"--joint {name}={text}: {text!r} is not a finite number", name, text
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
    if start is None or stop is None or (steps_text is not None and not steps_text.isdigit()):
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
    """-o/--output FILE, required, never a folder."""
    return click.option(
        "-o",
        "--output",
        required=True,
        type=click.Path(dir_okay=False, path_type=Path),
        help=help,
    )


def drawing_options(f):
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
