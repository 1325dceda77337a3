"""The one error boundary: where robosim's errors become messages and exit codes,
and the one place diagnostics and notes are printed (on stderr).

Exit codes follow click: 1 for bad input (`RobosimError`), 2 for usage errors
(click's own `UsageError`s, raised by the commands for option combinations),
3 for an internal error (any other exception: a bug, reported as one).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:
    from ..errors import Diagnostic


def print_diagnostics(diags: Iterable[Diagnostic]) -> None:
    from ..errors import format_diagnostic

    for d in diags:
        click.echo(format_diagnostic(d), err=True)


def warn(message: str) -> None:
    click.echo(f"warning: {message}", err=True)


def note(message: str) -> None:
    click.echo(f"note: {message}", err=True)


INTERNAL_ERROR = 3  # a bug of robosim's, not the user's input


class RobosimGroup(click.Group):
    def invoke(self, ctx: click.Context):
        # Imported here, not above: `robosim --help` is over before invoke (and every
        # command imports the errors module anyway).
        from ..errors import RobosimError

        try:
            return super().invoke(ctx)
        except RobosimError as exc:
            diags = exc.diagnostics()
            print_diagnostics(diags)
            errors = sum(d.severity == "error" for d in diags)
            if errors > 1:
                click.echo(f"{errors} errors", err=True)
            ctx.exit(exc.exit_code)
        except (click.ClickException, click.exceptions.Exit, click.Abort):
            raise  # usage errors (exit 2) and click's own exits
        except BrokenPipeError:
            # The reader of our output went away (robosim ... | head): nothing to say.
            sys.stderr.close()
            ctx.exit(1)
        except OSError as exc:  # the system refused (a full disk, a name too long): not a bug
            where = f" {exc.filename}" if exc.filename else ""
            click.echo(f"error: cannot read or write{where}: {exc.strerror or exc}", err=True)
            ctx.exit(1)
        except Exception as exc:  # the last net: whatever escaped is a bug, said plainly
            if os.environ.get("ROBOSIM_DEBUG") == "1":
                import traceback

                traceback.print_exc()
            click.echo(f"internal error: {type(exc).__name__}: {exc}", err=True)
            click.echo(
                "This is a bug in robosim. Please report it with the command and its input "
                "files; ROBOSIM_DEBUG=1 prints the traceback.",
                err=True,
            )
            ctx.exit(INTERNAL_ERROR)
