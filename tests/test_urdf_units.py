"""`robosim check FILE.urdf` warns where a number looks like the wrong unit, as
the program it imports to does (the same rules, model/units.py), each warning at
the URDF element with the fix in URDF terms; a limit that is a placeholder for
"no limit" (Gazebo's 1e16) and a robot of no size give none; the robots bundled
with robosim give none."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from click.testing import CliRunner
from test_unit_warnings import MM as MM_PROGRAM
from test_unit_warnings import _at
from test_unit_warnings import _check as check

from robosim_cli.cli.app import cli
from robosim_cli.sources.robot_source import resolve_source
from robosim_cli.sources.urdf_diagnostics import UrdfText
from robosim_cli.sources.urdf_units import unit_diagnostics

INERTIA = '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'


def _link(name: str, mass: float, box: str = "0.1 0.1 0.2") -> str:
    return (
        f'<link name="{name}"><visual><geometry><box size="{box}"/></geometry></visual>'
        f'<inertial><mass value="{mass}"/>{INERTIA}</inertial></link>'
    )


def _joint(name: str, kind: str, child: str, z: float, limit: str) -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="base"/><child link="{child}"/>\n'
        f'<origin xyz="0 0 {z}"/><axis xyz="0 0 1"/>\n<limit {limit}/></joint>'
    )


# the review's robot: drawn in millimetres, 2000 kg and 500 kg, a velocity in deg/s
MM = f"""<robot name="mm">
{_link("base", 2000, "100 100 200")}
{_link("arm", 500, "100 100 200")}
{_joint("j1", "revolute", "arm", 200, 'lower="-1" upper="1" effort="10" velocity="180"')}
</robot>
"""


def _check(tmp_path: Path, text: str):
    return check(tmp_path, text, "r.urdf")


def test_a_urdf_in_millimetres_warns_at_its_elements(tmp_path):
    path, result = _check(tmp_path, MM)
    assert result.exit_code == 0
    warned = result.stderr
    # the box around both boxes at q = 0: x, y -50..50, z -100..(200 + 100)
    across = math.sqrt(100**2 + 100**2 + 400**2)
    line, col = _at(MM, '<box size="100')
    assert f"{path}:{line}:{col}: warning: the robot is {across:.4g} m across at q = 0" in warned
    diagonal = math.sqrt(100**2 + 100**2 + 200**2)
    assert f"the <box> of link 'base', is {diagonal:.4g} m: looks like centimetres" in warned
    line, col = _at(MM, "<limit")
    assert f"{path}:{line}:{col}: warning: velocity of joint 'j1' is 180 rad/s" in warned
    fixed = f'velocity="{math.radians(180):.6g}"'
    assert f"looks like degrees per second; a turning joint's velocity is rad/s: {fixed}" in warned
    assert "the robot weighs" not in warned  # 2500 kg is a robot's mass


def test_the_urdf_and_its_program_say_the_same(tmp_path):
    path, urdf = _check(tmp_path, MM)
    program = tmp_path / "mm.lsp"
    imported = CliRunner().invoke(cli, ["import", str(path), "-o", str(program)])
    assert imported.exception is None and imported.exit_code == 0, imported.output
    checked = CliRunner().invoke(cli, ["check", str(program)])
    assert checked.exception is None and checked.exit_code == 0, checked.output
    across = math.sqrt(100**2 + 100**2 + 400**2)
    for out in (urdf.stderr, checked.stderr):
        assert f"the robot is {across:.4g} m across at q = 0" in out
        assert "is 180 rad/s (1719 turns a minute): looks like degrees per second" in out


def test_a_mass_in_grams_is_said_at_the_heaviest_mass(tmp_path):
    text = MM.replace('"100 100 200"', '"0.1 0.1 0.2"').replace('xyz="0 0 200"', 'xyz="0 0 0.2"')
    text = text.replace('velocity="180"', 'velocity="2"').replace('value="2000"', 'value="200000"')
    text = text.replace('value="500"', 'value="5000"')  # 205000 kg in all
    path, result = _check(tmp_path, text)
    assert result.exit_code == 0
    line, col = _at(text, '<mass value="200000"')
    assert (
        f"{path}:{line}:{col}: warning: the robot weighs 2.05e5 kg (link 'base' 2e5 kg): "
        'looks like grams: URDF\'s masses are kg; divide by 1000 (value="200")'
    ) in result.stderr
    assert result.stderr.count("warning:") == 1


def test_a_stroke_in_millimetres_and_a_placeholder_for_none(tmp_path):
    slide = _joint(
        "slide", "prismatic", "arm", 0.2, 'lower="0" upper="500" effort="1" velocity="1"'
    )
    text = f'<robot name="s">{_link("base", 1)}\n{_link("arm", 1)}\n{slide}\n</robot>\n'
    path, result = _check(tmp_path, text)
    assert result.exit_code == 0
    line, col = _at(text, "<limit")
    assert (
        f'{path}:{line}:{col}: warning: the limits lower="0" upper="500" of prismatic joint '
        "'slide' reach 500 m"
    ) in result.stderr
    assert 'lower="0" upper="0.5" for millimetres, lower="0" upper="5" for centimetres' in (
        result.stderr
    )
    # Gazebo's "no limit": not a unit
    gazebo = text.replace('lower="0" upper="500"', 'lower="-1e16" upper="1e16"')
    _, result = _check(tmp_path, gazebo)
    assert result.exit_code == 0 and "warning" not in result.stderr, result.stderr


@pytest.mark.parametrize(
    "robot",
    [
        "panda",
        "ur5_robot",
        "talos_full_v2",
        "solo12",
        "anymal_c_simple_description/anymal",
        "romeo",
        "icub",
        "baxter",
        "tiago",
        "iris",
        "a1",
        "pr2",
        "tiago_pro",
        "centauro",
        "tiago_dual",
        "tiago_no_hand",
        "g1_29dof_rev_1_0",
        "go1",
        "b1",
        "laikago",
        "talos_left_arm",
    ],
)
def test_bundled_robots_give_no_unit_warning(robot):
    src = resolve_source(robot, programs=False)
    assert unit_diagnostics(UrdfText(src.urdf_text, src.urdf_file, src.name)) == []


def test_no_unit_warnings_leaves_out_the_unit_findings_only(tmp_path):
    """check --no-unit-warnings: a URDF's and a program's unit findings left out,
    the other findings kept (a continuous joint with limits, a reversed limit)."""
    other = _joint("j2", "continuous", "arm2", 200, 'lower="-1" upper="1" effort="10" velocity="1"')
    text = MM.replace("</robot>", f"{_link('arm2', 1)}\n{other}\n</robot>")
    path = tmp_path / "r.urdf"
    path.write_text(text)
    program = tmp_path / "mm.lsp"
    program.write_text(MM_PROGRAM.replace("(limits (0 100))", "(limits (100 0))"))
    for source in (path, program):
        loud = CliRunner().invoke(cli, ["check", str(source)])
        quiet = CliRunner().invoke(cli, ["check", str(source), "--no-unit-warnings"])
        for result in (loud, quiet):
            assert result.exception is None and result.exit_code == 0, result.output
        assert "looks like" in loud.stderr
        assert "looks like" not in quiet.stderr and "the robot is" not in quiet.stderr
        kept = [line for line in loud.stderr.splitlines() if "warning:" in line]
        kept = [line for line in kept if "looks like" not in line and "across" not in line]
        assert kept and all(line in quiet.stderr for line in kept)


# the review's robot: 1.2 m tall, 10 tonnes in all (under the 1e5 kg of the total's
# rule), each link's mass in grams; a 0.4 kg link in a 1 mm cube is a placeholder
HEAVY = f"""<robot name="heavy">
{_link("base", 5000, "0.3 0.3 0.1")}
<link name="arm"><visual><geometry><cylinder radius="0.05" length="0.5"/></geometry></visual>
<inertial><mass value="3000"/>{INERTIA}</inertial></link>
<link name="hand"><visual><geometry><sphere radius="0.05"/></geometry></visual>
<collision><geometry><sphere radius="0.1"/></geometry></collision>
<inertial><mass value="2000"/>{INERTIA}</inertial></link>
{_link("marker", 0.4, "0.001 0.001 0.001")}
{_joint("j1", "revolute", "arm", 0.3, 'lower="-1" upper="1" effort="10" velocity="1"')}
<joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/>
<origin xyz="0 0 0.6"/><axis xyz="0 1 0"/>
<limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
{_joint("j3", "fixed", "marker", 0.1, 'effort="1" velocity="1"')}
</robot>
"""


def test_a_link_denser_than_any_material_looks_like_grams(tmp_path):
    path, result = _check(tmp_path, HEAVY)
    assert result.exit_code == 0
    warned = result.stderr
    volumes = {  # each link's own geometry (the larger of visual and collision)
        "base": 0.3 * 0.3 * 0.1,
        "arm": math.pi * 0.05**2 * 0.5,
        "hand": 4 / 3 * math.pi * 0.1**3,
    }
    for name, mass in (("base", 5000), ("arm", 3000), ("hand", 2000)):
        line, col = _at(HEAVY, f'<mass value="{mass}"/>')
        density = mass / volumes[name]
        assert (
            f"{path}:{line}:{col}: warning: link '{name}': mass {mass} kg in "
            f"{volumes[name]:.3g} m³ is {density:,.0f} kg/m³, denser than any material"
        ) in warned
        assert f"looks like grams; mass {mass / 1000:g} kg?" in warned
    assert warned.count("warning:") == 3  # not the marker: 0.4 kg is a real mass
    assert "the robot weighs" not in warned
