"""The one error boundary: where robosim's errors become messages and exit codes,
and the one place diagnostics and notes are printed (on stderr).

Exit codes follow click: 1 for bad input (`RobosimError`), 2 for usage errors
(click's own `UsageError`s, raised by the commands for option combinations).
"""

from __future__ import annotations

from collections.abc import Iterable

import click

from ..errors import Diagnostic, RobosimError, format_diagnostic


def print_diagnostics(diags: Iterable[Diagnostic]) -> None:
    for d in diags:
        click.echo(format_diagnostic(d), err=True)


def warn(message: str) -> None:
    click.echo(f"warning: {message}", err=True)


def note(message: str) -> None:
    click.echo(f"note: {message}", err=True)


class RobosimGroup(click.Group):
    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except RobosimError as exc:
            diags = exc.diagnostics()
            print_diagnostics(diags)
            errors = sum(d.severity == "error" for d in diags)
            if errors > 1:
                click.echo(f"{errors} errors", err=True)
            ctx.exit(exc.exit_code)
