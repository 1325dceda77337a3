"""Numbers that look like the wrong unit: a program in millimetres (its size and
mass), a prismatic stroke far beyond the robot, a velocity in degrees per second,
an ik or path target in millimetres. Each is a warning at the number with the fix;
(units_checked (KIND)) silences one, --no-unit-warnings the command line's; the
robots bundled with robosim give none."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from click.testing import CliRunner

from robosim_cli.cli.app import cli
from robosim_cli.sources.robot_source import bundled_robots

REPO = Path(__file__).resolve().parent.parent
PROGRAMS = [
    p
    for p in sorted((REPO / "robots").glob("*.lsp"))
    if not (REPO / "tests" / "golden" / f"{p.stem}.err").exists()
]

# a robot drawn in millimetres: a cylinder r 100 h 200, boxes 100x100x700 and 40x40x100
MM = """(base
  (draw (command "cylinder" '(0 0 0) 100 200))
  (children (arm)))
(arm
  (model_point (0 0 200))
  (draw (command "box" '(-50 -50 0) '(50 50 700)))
  (children (slide)))
(slide
  (joint prismatic)
  (model_point (0 0 700))
  (limits (0 100))
  (draw (command "box" '(-20 -20 0) '(20 20 100))))
"""

# in metres, but for a stroke in millimetres and velocities in deg/s and mm/s
METRES = """(base
  (draw (command "cylinder" '(0 0 0) 0.1 0.2))
  (children (arm)))
(arm
  (model_point (0 0 0.2))
  (draw (command "box" '(-0.05 -0.05 0) '(0.05 0.05 0.3)))
  (velocity 180)
  (children (slide)))
(slide
  (joint prismatic)
  (model_point (0 0 0.3))
  (limits (0 100))
  (velocity 250)
  (draw (command "box" '(-0.02 -0.02 0) '(0.02 0.02 0.1))))
"""


def _check(tmp_path: Path, text: str, name: str = "r.lsp"):
    path = tmp_path / name
    path.write_text(text)
    result = CliRunner().invoke(cli, ["check", str(path)])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.output
    return path, result


def _at(text: str, needle: str) -> tuple[int, int]:
    """Line and column (1-based) of `needle` in `text`."""
    for n, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return n, line.index(needle) + 1
    raise AssertionError(needle)


def test_a_program_in_millimetres_warns_once_at_its_largest_length(tmp_path):
    path, result = _check(tmp_path, MM)
    assert result.exit_code == 0
    line, col = _at(MM, '(command "box" \'(-50')
    warned = result.stderr
    assert f"{path}:{line}:{col}: warning: the robot is " in warned
    assert (
        "looks like millimetres: robosim's lengths are metres; divide the lengths by 1000" in warned
    )
    # the size: the box around the drawing at q = 0; the mass: volumes at 1000 kg/m^3
    top = 200 + 700 + 100
    across = math.sqrt(200**2 + 200**2 + top**2)
    assert f"the robot is {across:.4g} m across at q = 0" in warned
    volume = math.pi * 100**2 * 200 + 100 * 100 * 700 + 40 * 40 * 100
    mantissa, exponent = f"{volume * 1000:.2e}".split("e")
    assert f"and weighs {float(mantissa):g}e{int(exponent)} kg" in warned
    assert warned.count("warning:") == 1  # the mass and the stroke follow from the size


def test_velocity_and_stroke_warnings_are_at_their_numbers(tmp_path):
    path, result = _check(tmp_path, METRES)
    assert result.exit_code == 0
    warned = result.stderr
    line, col = _at(METRES, "180)")
    assert f"{path}:{line}:{col}: warning: 'velocity' of 'arm' is 180 rad/s" in warned
    assert "looks like degrees per second" in warned
    assert f"(velocity {math.radians(180):.4g})" in warned
    line, col = _at(METRES, "(0 100)")
    assert f"{path}:{line}:{col}: warning: the limits (0 100) of prismatic joint 'slide'" in warned
    assert "(limits (0 0.1)) for millimetres, (limits (0 1)) for centimetres" in warned
    line, col = _at(METRES, "250)")
    assert f"{path}:{line}:{col}: warning: 'velocity' of 'slide' is 250 m/s" in warned
    assert "looks like millimetres per second" in warned and "(velocity 0.25)" in warned
    assert "the robot is" not in warned  # 0.66 m across: no size warning


def test_no_limit_placeholders_and_a_robot_of_no_size_give_no_stroke_warning(tmp_path):
    """Gazebo's "no limit" (+-1e16, kept by import) is not a unit mistake, and a
    robot of size 0 m is no measure of a stroke."""
    text = METRES.replace("(limits (0 100))", "(limits (-1e16 1e16))")
    _, result = _check(tmp_path, text)
    assert result.exit_code == 0
    assert "prismatic joint 'slide'" not in result.stderr, result.stderr
    bare = "(base (children (slide)))\n(slide (joint prismatic) (limits (0 100)))\n"
    _, result = _check(tmp_path, bare)
    assert result.exit_code == 0
    assert "prismatic joint 'slide'" not in result.stderr, result.stderr
    assert "size of 0 m" not in result.stderr


def test_units_checked_silences_one_warning(tmp_path):
    text = METRES.replace("  (velocity 180)\n", "  (velocity 180)\n  (units_checked (velocity))\n")
    _, result = _check(tmp_path, text)
    assert result.exit_code == 0
    assert "'velocity' of 'arm'" not in result.stderr
    assert "'velocity' of 'slide'" in result.stderr and "prismatic joint 'slide'" in result.stderr
    # the robot's size: on the object the warning is at, or on the root
    text = MM.replace("(base\n", "(base\n  (units_checked size)\n", 1)
    _, result = _check(tmp_path, text)
    assert result.exit_code == 0
    assert "warning" not in result.stderr, result.stderr


def test_units_checked_names_a_kind(tmp_path):
    text = METRES.replace("  (velocity 180)\n", "  (velocity 180)\n  (units_checked (velocty))\n")
    path, result = _check(tmp_path, text)
    assert result.exit_code == 1
    line, col = _at(text, "(velocty)")
    assert f"{path}:{line}:{col}: error: 'units_checked' of 'arm' names velocty" in result.stderr
    assert "did you mean 'velocity'" in result.stderr


def test_a_mass_in_grams(tmp_path):
    text = METRES.replace("  (velocity 180)\n", "  (mass 250000)\n")
    path, result = _check(tmp_path, text)
    assert result.exit_code == 0
    line, col = _at(text, "250000")
    assert f"{path}:{line}:{col}: warning: the robot weighs " in result.stderr
    assert "looks like grams: robosim's masses are kg" in result.stderr


def test_a_mesh_in_millimetres_is_said_at_its_call_with_a_scale(tmp_path):
    import trimesh

    trimesh.creation.box((100, 100, 300)).export(tmp_path / "part_mm.stl")
    text = """(base
  (draw (command "box" '(-0.1 -0.1 0) '(0.1 0.1 0.05)))
  (children (arm)))
(arm
  (model_point (0 0 0.05))
  (draw (mesh "part_mm.stl")))
"""
    path, result = _check(tmp_path, text)
    assert result.exit_code == 0
    line, col = _at(text, '(mesh "part_mm')
    warned = result.stderr
    assert f"{path}:{line}:{col}: warning: the robot weighs " in warned
    mass = 100 * 100 * 300 * 1000 + 0.2 * 0.2 * 0.05 * 1000  # kg, at 1000 kg/m^3
    assert f"the robot weighs {mass:.0e}".replace("e+0", "e") in warned
    assert "looks like a mesh file in millimetres" in warned
    assert '(mesh "part_mm.stl" 0.001)' in warned


@pytest.mark.parametrize("program", PROGRAMS, ids=lambda p: p.stem)
def test_bundled_programs_give_no_unit_warning(tmp_path, program):
    result = CliRunner().invoke(cli, ["check", str(program)])
    assert result.exception is None, result.output
    assert result.exit_code == 0
    assert "units_checked" not in result.stderr, result.stderr


@pytest.mark.parametrize(
    "robot", ["panda", "ur5_robot", "talos_full_v2", "solo12", "baxter", "tiago", "pr2", "go1"]
)
def test_imported_robots_give_no_unit_warning(tmp_path, robot):
    program = tmp_path / f"{robot}.lsp"
    result = CliRunner().invoke(cli, ["import", robot, "-o", str(program)])
    assert result.exception is None, result.output
    assert result.exit_code == 0
    result = CliRunner().invoke(cli, ["check", str(program)])
    assert result.exception is None, result.output
    assert result.exit_code == 0
    assert "units_checked" not in result.stderr, result.stderr


def _farthest(robot: str, frame: str, samples: int = 200) -> float:
    """The farthest the frame comes from the origin at seeded random configurations
    within the limits, by Pinocchio directly."""
    model = pin.buildModelFromUrdf(str(bundled_robots()[robot]))
    data = model.createData()
    rng = np.random.default_rng(0)
    fid = model.getFrameId(frame)
    lo = np.maximum(model.lowerPositionLimit, -np.pi)
    hi = np.minimum(model.upperPositionLimit, np.pi)
    best = 0.0
    for _ in range(samples):
        q = rng.uniform(lo, hi)
        pin.framesForwardKinematics(model, data, q)
        best = max(best, float(np.linalg.norm(data.oMf[fid].translation)))
    return best


def test_an_ik_target_in_millimetres(tmp_path):
    args = ["ik", "ur5_robot", "--frame", "tool0", "--max-iterations", "5"]
    result = CliRunner().invoke(cli, [*args, "--target", "300 300 200"])
    assert isinstance(result.exception, SystemExit) and result.exit_code == 1  # no solution
    distance = math.dist((300, 300, 200), (0, 0, 0))
    warned = result.stderr
    assert f"warning: --target: the target (300 300 200) m is {distance:.4g} m from the base" in (
        warned
    )
    assert "did you give millimetres? robosim's targets are in metres: (0.3 0.3 0.2)" in warned
    bound = float(warned.split("(at most ")[1].split(" m)")[0])
    assert _farthest("ur5_robot", "tool0") <= bound < distance / 10
    result = CliRunner().invoke(cli, [*args, "--target", "300 300 200", "--no-unit-warnings"])
    assert "did you give" not in result.stderr
    result = CliRunner().invoke(cli, [*args, "--target", "30 30 20"])
    assert "did you give centimetres? robosim's targets are in metres: (0.3 0.3 0.2)" in (
        result.stderr
    )


@pytest.mark.parametrize(
    "robot, frame, target",
    [
        ("ur5_robot", "tool0", "0.4 0.2 0.3"),
        ("panda", "panda_hand", "0.5 0 0.4"),
        ("talos_left_arm", "arm_left_7_link", "0.3 0.4 0.2"),
        ("solo12", "FL_FOOT", "0.2 0.15 -0.25"),
    ],
)
def test_targets_within_reach_give_no_unit_warning(robot, frame, target):
    args = ["ik", robot, "--frame", frame, "--target", target, "--max-iterations", "5"]
    result = CliRunner().invoke(cli, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), result.output
    assert result.exit_code in (0, 1) and "unknown" not in result.stderr, result.output
    assert "did you give" not in result.stderr, result.stderr


def test_a_batch_and_a_path_say_the_first_target_in_millimetres(tmp_path):
    batch = tmp_path / "targets.csv"
    batch.write_text("x,y,z\n0.4,0.2,0.3\n400,200,300\n")
    out = tmp_path / "q.csv"
    args = ["ik", "ur5_robot", "--frame", "tool0", "--batch", str(batch), "-o", str(out)]
    result = CliRunner().invoke(cli, [*args, "--max-iterations", "5"])
    assert f"warning: {batch}:3: the target (400 200 300) m" in result.stderr
    assert "(0.4 0.2 0.3)" in result.stderr
    args = ["path", "ur5_robot", "--frame", "tool0", "--via", "400 0 500", "--step", "1"]
    result = CliRunner().invoke(cli, args)
    assert 'warning: --via #1 "400 0 500": the target (400 0 500) m' in result.stderr
    assert "(0.4 0 0.5)" in result.stderr


# 5000 g and 3000 g written as kg, in a 0.3 x 0.3 x 0.1 box and a cylinder r 0.05 h 0.5
HEAVY = """(base
  (draw (command "box" '(-0.15 -0.15 0) '(0.15 0.15 0.1)))
  (mass 5000)
  (children (arm tip)))
(arm
  (model_point (0 0 0.3))
  (draw (command "cylinder" '(0 0 0) 0.05 0.5))
  (inertial (3000 (0 0 0) (1 0 0 1 0 1))))
(tip
  (model_point (0 0 0.1))
  (draw (command "box" '(0 0 0) '(0.001 0.001 0.001)))
  (mass 0.4))
"""


def test_a_link_denser_than_any_material_looks_like_grams(tmp_path):
    path, result = _check(tmp_path, HEAVY)
    assert result.exit_code == 0
    warned = result.stderr
    for name, slot, mass, volume in (
        ("base", "(mass 5000)", 5000, 0.3 * 0.3 * 0.1),
        ("arm", "(inertial (3000", 3000, math.pi * 0.05**2 * 0.5),
    ):
        line, col = _at(HEAVY, slot)
        col += slot.index(str(mass)) - slot.startswith("(inertial")  # at the slot's value
        assert (
            f"{path}:{line}:{col}: warning: '{name}': mass {mass} kg in {volume:.3g} m³ is "
            f"{mass / volume:,.0f} kg/m³, denser than any material"
        ) in warned, warned
        assert f"mass {mass / 1000:g} kg?" in warned
    assert warned.count("warning:") == 2  # not tip: 0.4 kg in a 1 mm cube is a placeholder
    silenced = HEAVY.replace("(mass 5000)", "(mass 5000) (units_checked (mass))")
    _, quiet = _check(tmp_path, silenced)
    assert quiet.exit_code == 0 and quiet.stderr.count("warning:") == 1


# a plate that inherits the prelude's box0 with its height in millimetres
TEMPLATE = """(base
  (draw (command "cylinder" '(0 0 0) 0.1 0.2))
  (children (plate)))
(plate
  (a-kind-of (box0))
  (width 0.5) (length 0.5)
  (height 1000)
  (model_point (0 0 0.2)))
"""


def test_a_size_drawn_by_a_prelude_template_is_said_at_the_users_slot(tmp_path):
    path, result = _check(tmp_path, TEMPLATE)
    assert result.exception is None and result.exit_code == 0, result.output
    line, col = _at(TEMPLATE, "(height 1000)")
    warned = result.stderr
    # the box from (0 0 0.2) to (0.5 0.5 1000.2) and the cylinder r 0.1 from z = 0
    across = math.sqrt(0.6**2 + 0.6**2 + 1000.2**2)
    assert f"{path}:{line}:{col + len('(height ')}: warning: the robot is {across:.4g} m" in warned
    assert "prelude.lsp" in warned and "note: in 'draw' of 'plate', inherited from 'box0'" in warned
    assert "prelude.lsp:" not in warned.split("warning:")[0]  # the warning is at the user's line


def test_a_mass_drawn_by_a_prelude_template_is_said_at_the_users_slot(tmp_path):
    text = "(base\n  (a-kind-of (box0))\n  (width 5) (length 5) (height 6))\n"
    path, result = _check(tmp_path, text)  # 5 x 5 x 6 m at 1000 kg/m³: 1.5e5 kg
    assert result.exception is None and result.exit_code == 0, result.output
    line, col = _at(text, "(height 6)")
    where = f"{path}:{line}:{col + len('(height ')}: warning: the robot weighs 1.5e5 kg"
    assert where in result.stderr, result.stderr
    assert "note: in 'draw' of 'base', inherited from 'box0'" in result.stderr
    given = text.replace("(height 6))", "(height 0.1) (mass 2e5))")  # the user's own slot
    path, result = _check(tmp_path, given)
    line, col = _at(given, "(mass 2e5)")
    assert f"{path}:{line}:{col + len('(mass ')}: warning: the robot weighs 2e5 kg" in result.stderr
    assert "note:" not in result.stderr
