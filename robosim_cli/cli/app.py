"""The `robosim` command line: the group, its commands, and `main`.

Each command is one module of this package; they chain the pipeline's stages
and leave printing errors to the one boundary (boundary.RobosimGroup).
"""

from __future__ import annotations

import gc

import click

from .boundary import RobosimGroup
from .check import check
from .compile import compile
from .demo import demo
from .dyn import dyn
from .export import export
from .fk import fk
from .ik import ik
from .import_ import import_
from .joints import joints
from .path import path
from .render import render
from .robots import robots
from .show import show
from .sim import sim
from .view import view
from .workspace import workspace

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
    cls=RobosimGroup, epilog=EXAMPLES, context_settings={"help_option_names": ["-h", "--help"]}
)
@click.version_option(package_name="robosim")
def cli() -> None:
    """robosim: robots as parametric, inheritable frame programs, compiled to URDF."""


for _command in (
    compile,
    check,
    show,
    demo,
    fk,
    ik,
    joints,
    robots,
    dyn,
    export,
    render,
    view,
    path,
    sim,
    import_,
    workspace,
):
    cli.add_command(_command)


def main() -> None:
    # The compiler allocates many small, long-lived nodes; collecting less often
    # saves about a sixth of a 10,000-object compile (mypy does the same).
    gc.set_threshold(200_000, 30, 30)
    cli(prog_name="robosim")
