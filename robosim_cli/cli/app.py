"""The `robosim` command line: the group, its table of commands, and `main`.

Each command is one module of this package; they chain the pipeline's stages
and leave printing errors to the one boundary (boundary.RobosimGroup).

A command's module is imported only when that command runs or shows its own
help: `robosim --help` lists the commands from COMMANDS' summaries alone, so
it loads click and nothing of the commands (tests/test_cli_startup.py checks
the summaries against the commands' own help).
"""

from __future__ import annotations

import gc
from collections.abc import Iterator, MutableMapping

import click

from .boundary import RobosimGroup

# name: (its module in this package, whose attribute of the same name is the command;
# the first paragraph of the command's help, which `robosim --help` shortens to a line)
COMMANDS = {
    "compile": (
        "compile",
        "Compile a frame program FILE to URDF (without FILE: the one .lsp program in the "
        "current folder, or robot.lsp among several), or any SOURCE to MJCF.",
    ),
    "check": ("check", "Report every diagnostic of FILE; write nothing. Exit 0 without errors."),
    "show": ("show", "The slots of OBJECT: values and where they come from."),
    "demo": ("demo", "The paper's robot (Table 4): URDF, poses, figure and GLB."),
    "fk": ("fk", "World pose of every link of SOURCE at the given joint values."),
    "ik": ("ik", "Joint values that put FRAME of SOURCE at a target position (and orientation)."),
    "joints": ("joints", "The movable joints of SOURCE in order: type, axis, limits, units."),
    "robots": ("robots", "Robots of example-robot-data by name, with their DoF."),
    "dyn": ("dyn", "Mass, gravity torques and mass matrix of SOURCE at a pose."),
    "export": ("export", "The posed robot as a mesh file, in world coordinates."),
    "render": ("render", "The paper's figure: four viewports per pose, as a PNG."),
    "view": (
        "view",
        "Serve SOURCE in a browser page: a slider per joint, link frames and names, collision "
        'geometry, a link\'s slots and pose, "this part alone", "save pose".',
    ),
    "path": (
        "path",
        "Move FRAME of SOURCE through waypoints, from the -j values (default: home), and "
        "check the motion.",
    ),
    "sim": (
        "sim",
        "Simulate SOURCE in MuJoCo (its MJCF, as `robosim compile -o robot.xml` builds it): "
        "follow --path, --hold a pose, or fall --passive.",
    ),
    "import": (
        "import_",
        "Write a frame program that `robosim compile` turns back into an equivalent URDF: "
        "the same link and joint names, types, axes, limits, mimics, dynamics, origins (exact "
        "to the double), visuals and collisions, colours and inertials.",
    ),
    "workspace": (
        "workspace",
        "The workspace of a frame: where it gets to over uniform joint samples.",
    ),
}


class LazyCommands(MutableMapping[str, click.Command]):
    """The group's commands by name, each imported on first use; added ones kept as given."""

    def __init__(self, table: dict[str, tuple[str, str]]) -> None:
        self.table = table
        self.loaded: dict[str, click.Command] = {}

    def __getitem__(self, name: str) -> click.Command:
        if name not in self.loaded:
            module, _ = self.table[name]  # KeyError: no such command
            # __import__, not importlib.import_module: -X importtime reports only the former
            found = __import__(f"{__package__}.{module}", fromlist=[module])
            self.loaded[name] = getattr(found, module)
        return self.loaded[name]

    def __setitem__(self, name: str, command: click.Command) -> None:
        self.loaded[name] = command

    def __delitem__(self, name: str) -> None:
        raise TypeError("robosim's commands cannot be removed")

    def __iter__(self) -> Iterator[str]:
        yield from self.table
        yield from (name for name in self.loaded if name not in self.table)

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def stand_in(self, name: str) -> click.Command:
        """The command if loaded, else one with its summary only (for the listing)."""
        if name in self.loaded:
            return self.loaded[name]
        return click.Command(name, help=self.table[name][1])


class Robosim(RobosimGroup):
    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """click's listing, from the summaries: no command's module is imported for it."""
        commands = self.commands
        if isinstance(commands, LazyCommands):
            listing = click.Group(commands=[commands.stand_in(name) for name in commands])
            listing.format_commands(ctx, formatter)
        else:
            super().format_commands(ctx, formatter)


EXAMPLES = """
\b
Examples:
  robosim demo                               compile the paper's robot
  robosim compile robots/paper_robot.lsp     write robots/paper_robot.urdf
  robosim compile robot.lsp -o -             URDF to stdout
  robosim check robot.lsp                    every diagnostic, no output
  robosim show robots/paper_robot.lsp arm3   slots of arm3 and where they come from
  robosim fk robots/paper_robot.lsp -j arm1=45   where every link is
  robosim fk ur5_robot --frame tool0         a robot of example-robot-data
  robosim robots                             the names of those robots
  robosim export ur5_robot -o ur5.glb        posed meshes for any glTF viewer
  robosim render robots/paper_robot.lsp -o fig.png   the paper's four viewports
  robosim dyn robots/scara.lsp               mass, gravity torques, mass matrix
  robosim ik ur5_robot --frame tool0 --target "0.4 0.2 0.3"   joint values for a point
  robosim path ur5_robot --frame tool0 --via "0.4 0 0.5" --check   a checked motion
  robosim sim ur5_robot --path path.csv      the motion under physics (MuJoCo)
  robosim workspace robots/scara.lsp --frame quill   reach, volume, dexterity
  robosim view robots/paper_robot.lsp        live in a browser
  robosim import solo12                      a URDF as a frame program
"""


@click.group(
    cls=Robosim,
    commands=LazyCommands(COMMANDS),
    epilog=EXAMPLES,
    context_settings={"help_option_names": ["-h", "--help"]},
)
@click.version_option(package_name="robosim")
def cli() -> None:
    """robosim: robots as parametric, inheritable frame programs, compiled to URDF."""


def main() -> None:
    # The compiler allocates many small, long-lived nodes; collecting less often
    # saves about a sixth of a 10,000-object compile (mypy does the same).
    gc.set_threshold(200_000, 30, 30)
    try:
        cli(prog_name="robosim")
    finally:
        # The process is ending: its last collection would walk every object the run
        # made (a model, a program's nodes) to free what the OS frees anyway. Frozen
        # into the permanent generation they are left to it (some 25 ms of fk's
        # 250 ms). Finalizers registered with weakref.finalize still run.
        gc.freeze()
