"""Start-up: what `robosim --help` and a plain `robosim fk` load, and the command table
that lets `--help` list the commands without importing them (robosim_cli/cli/app.py).

No timings here (bench/bench_startup.py measures them): these check which modules a run
imports, in a fresh interpreter each, and that the listing is click's own.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from robosim_cli.cli import cli
from robosim_cli.cli.app import COMMANDS

ROBOTS = Path(__file__).resolve().parent.parent / "robots"


def loaded_modules(*args: str) -> set[str]:
    """The modules a fresh interpreter holds after `robosim ARGS` (output discarded)."""
    code = (
        "import contextlib, io, sys\n"
        "from robosim_cli.cli import cli\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        f"        cli({list(args)!r}, prog_name='robosim')\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print(sorted(sys.modules))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(ast.literal_eval(proc.stdout.strip().splitlines()[-1]))


def test_help_imports_click_and_the_table_only():
    modules = loaded_modules("--help")
    heavy = {"numpy", "pinocchio", "lark", "trimesh", "importlib.metadata", "robosim_cli.errors"}
    assert not heavy & modules
    commands = {m for m in modules if m.startswith("robosim_cli.cli.")}
    assert commands == {"robosim_cli.cli.app", "robosim_cli.cli.boundary"}


def test_a_command_imports_its_own_module_and_not_the_others():
    modules = loaded_modules("fk", str(ROBOTS / "paper_robot.lsp"), "-j", "arm1=45")
    assert "robosim_cli.cli.fk" in modules
    others = {f"robosim_cli.cli.{module}" for module, _ in COMMANDS.values()} - {
        "robosim_cli.cli.fk"
    }
    assert not others & modules
    # Neither the installed packages' metadata nor the modules of other outputs.
    assert not {"importlib.metadata", "secrets", "json", "csv"} & modules


def test_the_table_names_every_command_by_its_own_name():
    for name, (module, _) in COMMANDS.items():
        command = cli.commands[name]
        assert command.name == name
        assert command.callback is not None and command.callback.__module__.endswith(module)
        assert not command.hidden and not command.deprecated and command.short_help is None


@pytest.mark.parametrize("limit", [20, 45, 57, 70, 120])
def test_each_summary_shortens_as_the_commands_own_help(limit):
    for name, (_, summary) in COMMANDS.items():
        stand_in = click.Command(name, help=summary)
        assert stand_in.get_short_help_str(limit) == cli.commands[name].get_short_help_str(limit)


@pytest.mark.parametrize("width", [50, 80, 120])
def test_the_listing_is_clicks_own_from_the_loaded_commands(width):
    """--help from the table, and from a plain group holding the commands themselves."""
    lazy = CliRunner().invoke(cli, ["--help"], terminal_width=width)
    assert lazy.exception is None and lazy.exit_code == 0
    eager = click.Group(commands=[cli.commands[name] for name in COMMANDS])
    ctx = click.Context(eager, info_name="robosim", terminal_width=width)
    formatter = ctx.make_formatter()
    eager.format_commands(ctx, formatter)
    listing = formatter.getvalue()
    assert "Commands:" in listing and "workspace" in listing
    assert listing in lazy.output


def test_a_misspelt_command_is_offered_the_closest():
    result = CliRunner().invoke(cli, ["fkk"])
    assert isinstance(result.exception, SystemExit) and result.exit_code == 2
    assert "No such command 'fkk'. Did you mean 'fk'?" in result.output


def test_robots_folder_is_the_installed_distributions():
    # found beside the installed packages without importlib.metadata: the same folder
    # the distribution's own metadata names
    import importlib.metadata
    from pathlib import Path

    from robosim_cli.sources.robot_source import ROBOTS_DATA, robots_folder

    dist = importlib.metadata.distribution("example-robot-data")
    assert robots_folder() == Path(str(dist.locate_file(ROBOTS_DATA)))
    assert (robots_folder() / "ur_description").is_dir()
