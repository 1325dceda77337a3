"""Options and helpers shared by the commands that take a robot SOURCE."""

from __future__ import annotations

import click

from .cli_report import print_diagnostics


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


def load(source: str, root: str | None):
    from .kinematics import Kinematics, urdf_mimics
    from .sources import build_model, resolve_source

    src = resolve_source(source, root)
    if root is not None and src.kind != "program":
        raise click.UsageError(f"--root chooses the root object of a .lsp program, not of {source}")
    if src.compiled is not None:
        print_diagnostics(src.compiled.warnings)
    return src, Kinematics(build_model(src), src.name, urdf_mimics(src.urdf_text))


def joint_values(kin, joint_specs: tuple[str, ...]) -> dict[str, float]:
    from .fk import numeric_values, parse_joint_values

    try:
        raw = parse_joint_values(joint_specs)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="'--joint'") from exc
    return numeric_values(raw, kin)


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
