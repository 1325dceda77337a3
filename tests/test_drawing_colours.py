"""A colour and a name per drawing command: `(color (r g b [a]) DRAWING ...)` and
`(named "NAME" DRAWING)` (issue 20). Checked against Pinocchio's own reading of the
compiled URDF (the colour of each visual geometry) and the XML itself (the names),
and through the import round trip of a URDF whose link has visuals of several
colours, one without a material, and named visuals and collisions."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
from conftest import assert_exit
from conftest import run_cli as run
from glb import Glb

PROGRAM = """(base
  (color (0 1 0))
  (draw (progn
    (color (1 0 0) (named "red box" (command "box" (0 0 0) (1 1 1))))
    (command "sphere" (0 0 2) 0.5)
    (named "blue" (color (0 0 255 0.5) (place (0 0 3) (0 0 90) (command "box" (0 0 0) (1 2 1)))))
    (color (1 1 0) (progn (color (0 0 0) (command "sphere" (3 0 0) 0.2))
                          (command "sphere" (4 0 0) 0.2)))))
  (collision (named "hit" (command "box" (0 0 0) (1 1 1)))))
"""

RED, GREEN, BLUE_HALF = [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.5]
BLACK, YELLOW = [0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 0.0, 1.0]
PIN_DEFAULT = [0.9, 0.9, 0.9, 1.0]  # Pinocchio's colour of a visual without a material


def colours(urdf: Path, kind=pin.GeometryType.VISUAL) -> list[tuple[str, list[float]]]:
    model = pin.buildModelFromUrdf(str(urdf))
    geom = pin.buildGeomFromUrdf(model, str(urdf), kind)
    return [
        (model.frames[g.parentFrame].name, [float(c) for c in g.meshColor])
        for g in geom.geometryObjects
    ]


def names(urdf: Path, tag: str) -> list[str | None]:
    return [el.get("name") for el in ET.parse(urdf).getroot().iter(tag)]


def test_each_drawing_command_keeps_its_own_colour_and_name(tmp_path):
    program = tmp_path / "c.lsp"
    program.write_text(PROGRAM)
    urdf = tmp_path / "c.urdf"
    assert_exit(run("compile", program, "-o", urdf), 0)
    got = [c for _, c in colours(urdf)]
    # the inner colour wins; a command with none takes the link's (color ...) slot;
    # 0..255 is read as colour pickers give it
    assert got == [RED, GREEN, BLUE_HALF, BLACK, YELLOW]
    assert names(urdf, "visual") == ["red box", None, "blue", None, None]
    assert names(urdf, "collision") == ["hit"]
    # the placed, named, coloured box is where (place ...) puts it
    blue = ET.parse(urdf).getroot().findall(".//visual")[2]
    xyz = [float(x) for x in blue.find("origin").get("xyz").split()]
    np.testing.assert_allclose(xyz, [-1.0, 0.5, 3.5], atol=1e-12)


def test_show_prints_the_forms_and_export_draws_the_colours(tmp_path):
    program = tmp_path / "c.lsp"
    program.write_text(PROGRAM)
    result = run("show", program, "base", "--format", "json")
    assert_exit(result, 0)
    assert '"name": "hit"' in result.output
    out = tmp_path / "c.glb"
    assert_exit(run("export", program, "-o", out), 0)
    factors = {
        tuple(m["pbrMetallicRoughness"]["baseColorFactor"]) for m in Glb(out).json["materials"]
    }
    for rgba in (RED, GREEN, BLUE_HALF, BLACK, YELLOW):
        assert tuple(rgba) in factors


def _error_at(tmp_path, text: str, needle: str, message: str) -> None:
    program = tmp_path / "bad.lsp"
    program.write_text(text)
    result = run("check", program)
    assert_exit(result, 1)
    before = text[: text.index(needle)]
    line, col = before.count("\n") + 1, len(before) - before.rfind("\n")
    assert f"{program}:{line}:{col}: error: {message}" in result.output, result.output


def test_a_bad_colour_or_name_is_a_located_error(tmp_path):
    _error_at(
        tmp_path,
        '(base\n  (draw (color (1 2.5 0) (command "box" (0 0 0) (1 1 1)))))\n',
        "(color (1 2.5 0)",  # at the call, as a command's bad argument is
        "color (1 2.5 0): r g b are either all in 0..1 or all whole numbers in 0..255",
    )
    _error_at(
        tmp_path,
        "(base\n  (draw (color (1 0 0))))\n",
        "(color (1 0 0))",
        "color takes a colour (r g b [a]) and what to draw",
    )
    _error_at(
        tmp_path,
        '(base\n  (draw (named "two" (progn (command "sphere" (0 0 0) 1)'
        ' (command "sphere" (3 0 0) 1)))))\n',
        '(named "two"',
        "named takes a name and one drawing command",
    )
    _error_at(
        tmp_path,
        '(base\n  (draw (named nil (command "sphere" (0 0 0) 1))))\n',
        "(named nil",
        "named takes a name and one drawing command",
    )
    _error_at(
        tmp_path,
        '(base\n  (draw (named "x" (named "y" (command "sphere" (0 0 0) 1)))))\n',
        '(named "x"',
        '"x" names a drawing already named "y"',
    )
    _error_at(
        tmp_path,
        '(base\n  (draw (named "edge" (command "line" (0 0 0) (1 0 0) ""))))\n',
        '(named "edge"',
        '"edge" names a line, which has no URDF form (no <visual> to name)',
    )


MULTI = """<?xml version="1.0"?>
<robot name="multi">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base">
    <visual name="body"><origin xyz="0 0 0.1"/><geometry><box size="0.2 0.2 0.2"/></geometry><material name="red"/></visual>
    <visual name="lamp"><origin xyz="0 0 0.3" rpy="0 0.5 0"/><geometry><sphere radius="0.05"/></geometry><material name="blue"><color rgba="0 0 1 0.5"/></material></visual>
    <visual><geometry><cylinder radius="0.02" length="0.5"/></geometry></visual>
    <collision name="body_hull"><origin xyz="0 0 0.1"/><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
    <collision><geometry><cylinder radius="0.02" length="0.5"/></geometry></collision>
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="arm">
    <visual name="arm_v"><geometry><box size="0.1 0.1 0.4"/></geometry><material name="red"/></visual>
    <visual name="arm_tip"><origin xyz="0 0 0.2"/><geometry><sphere radius="0.05"/></geometry><material name="red"/></visual>
    <collision name="arm &quot;c&quot; &lt;1&gt;"><geometry><box size="0.1 0.1 0.4"/></geometry></collision>
    <inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
</robot>
"""


def test_import_keeps_every_visual_colour_and_every_name(tmp_path):
    original = tmp_path / "multi.urdf"
    original.write_text(MULTI)
    program = tmp_path / "out" / "multi.lsp"
    result = run("import", original, "-o", program)
    assert_exit(result, 0)
    assert "warning" not in result.output, result.output  # nothing is left out
    compiled = tmp_path / "out" / "back.urdf"
    assert_exit(run("compile", program, "-o", compiled), 0)
    expected = colours(original)
    assert expected == [
        ("base", RED),
        ("base", BLUE_HALF),
        ("base", PIN_DEFAULT),
        ("arm", RED),
        ("arm", RED),
    ]
    assert colours(compiled) == expected
    for tag in ("visual", "collision"):
        assert names(compiled, tag) == names(original, tag)
    assert names(original, "collision") == ["body_hull", None, 'arm "c" <1>']
    # one colour for all of a link's visuals stays the link's `color` slot
    text = program.read_text()
    arm = text[text.index("(arm\n") :]
    assert "(color (1 0 0 1))" in arm and "(color (1 0 0 1) (" not in arm
