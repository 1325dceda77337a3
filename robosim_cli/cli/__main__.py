"""`python -m robosim_cli.cli`: the same CLI as the `robosim` script."""

from .app import main

main()
