"""`robosim robots`: which example-robot-data robots load, and their DoF."""

from __future__ import annotations

import json

import click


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
    from ..sources.catalog import catalog, render_catalog

    entries = catalog()
    if fmt == "json":
        click.echo(json.dumps([e.to_json() for e in entries], indent=2))
    else:
        click.echo(render_catalog(entries))
