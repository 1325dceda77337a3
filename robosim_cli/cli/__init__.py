"""Stage 5: the command line. `robosim_cli.cli:main` is the console script."""

from .app import cli, main

__all__ = ["cli", "main"]
