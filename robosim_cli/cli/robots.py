"""`robosim robots`: which example-robot-data robots load, and their DoF."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:
    from ..sources.catalog import CatalogEntry


@click.command(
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
    """Robots of example-robot-data by name, with their DoF.

    Robots whose URDF Pinocchio cannot load are listed apart, with the reason.
    """
    from ..sources.catalog import catalog

    entries = catalog()
    if fmt == "json":
        click.echo(json.dumps([e.to_json() for e in entries], indent=2))
    else:
        click.echo(render_catalog(entries))


def render_catalog(entries: list[CatalogEntry]) -> str:
    ok = [e for e in entries if e.problem is None]
    bad = [e for e in entries if e.problem is not None]
    w = max(4, *(len(e.name) for e in entries))
    lines = [f"{'robot':<{w}}  {'dof':>4}  {'nq':>4}"]
    lines += [f"{e.name:<{w}}  {e.nv:>4}  {e.nq:>4}" for e in ok]
    lines.append(f"\n{len(ok)} robots load in Pinocchio.")
    if bad:
        lines.append(f"Left out, {len(bad)} that Pinocchio cannot load:")
        lines += [f"  {e.name}: {e.problem}" for e in bad]
    return "\n".join(lines)
