"""Printing diagnostics: the one place they become text on stderr."""

from __future__ import annotations

import click

from .errors import Diagnostic, format_diagnostic


def print_diagnostics(diags: list[Diagnostic]) -> None:
    for d in diags:
        click.echo(format_diagnostic(d), err=True)
