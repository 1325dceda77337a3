"""robosim import FILE.xacro [--arg NAME:=VALUE]: the program compiles back to the
URDF xacro itself makes of the file (xacro's API run directly here, both URDFs
loaded by yourdfpy and compared joint by joint and visual by visual), and xacro's
errors are robosim's: located, exit 1; a malformed --arg is a usage error."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import assert_exit, run_cli

# an arg with a default (reach), one the test gives (limit_deg), a property, a
# macro from an included file, and a mesh named relative to the xacro file
ROBOT = """<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="reach" default="0.5"/>
  <xacro:arg name="limit_deg" default="90"/>
  <xacro:property name="width" value="0.1"/>
  <xacro:include filename="INCLUDE"/>
  <link name="base">
    <visual><geometry><box size="${2*width} ${2*width} ${width}"/></geometry></visual>
  </link>
  <xacro:segment name="upper" parent="base" length="$(arg reach)" turn="${pi/4}"/>
  <xacro:segment name="lower" parent="upper" length="${$(arg reach)/2}" turn="0.3"/>
  <link name="tip">
    <visual><geometry><mesh filename="meshes/tip.stl" scale="0.5 0.5 0.5"/></geometry></visual>
  </link>
  <joint name="tip_joint" type="prismatic">
    <parent link="lower"/><child link="tip"/>
    <origin xyz="0 0 ${$(arg reach)/2}" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="${width}" effort="5" velocity="0.25"/>
  </joint>
</robot>
"""

PARTS = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="segment" params="name parent length turn">
    <link name="${name}">
      <visual>
        <origin xyz="0 0 ${length/2}" rpy="0 0 0"/>
        <geometry><box size="${width} ${width} ${length}"/></geometry>
      </visual>
    </link>
    <joint name="${name}_joint" type="revolute">
      <parent link="${parent}"/><child link="${name}"/>
      <origin xyz="0 0 ${length}" rpy="0 ${turn} 0"/>
      <axis xyz="0 1 0"/>
      <limit lower="${-radians($(arg limit_deg))}" upper="${radians($(arg limit_deg))}"
             effort="10" velocity="2"/>
    </joint>
  </xacro:macro>
</robot>
"""

# a tetrahedron, ASCII STL
STL = """solid tip
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 0.1 0
  vertex 0.1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0.1 0 0
  vertex 0 0 0.1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 0.1
  vertex 0 0.1 0
 endloop
endfacet
facet normal 0.577 0.577 0.577
 outer loop
  vertex 0.1 0 0
  vertex 0 0.1 0
  vertex 0 0 0.1
 endloop
endfacet
endsolid tip
"""


def _robot(folder: Path, include: str = "parts.xacro", parts: str = PARTS) -> Path:
    """robot.urdf.xacro in `folder`, with parts.xacro beside it and its mesh."""
    (folder / "meshes").mkdir(parents=True, exist_ok=True)
    (folder / "meshes" / "tip.stl").write_text(STL)
    (folder / "parts.xacro").write_text(parts)
    path = folder / "robot.urdf.xacro"
    path.write_text(ROBOT.replace("INCLUDE", include))
    return path


def _xacro_urdf(path: Path, mappings: dict[str, str], out: Path) -> Path:
    """The URDF xacro's own API makes of the file, written to `out` as xacro's
    command writes it (two-space indents)."""
    import xacro

    doc = xacro.process_file(str(path), mappings=dict(mappings))
    out.write_text(doc.toprettyxml(indent="  "))
    return out


def _load(urdf: Path):
    import yourdfpy

    return yourdfpy.URDF.load(str(urdf), build_scene_graph=False, load_meshes=False)


def _origin(element) -> np.ndarray:
    return np.eye(4) if element.origin is None else np.asarray(element.origin)


def _mesh_file(urdf: Path, filename: str) -> Path:
    return (urdf.parent / filename).resolve()


def _assert_same_robot(expected: Path, actual: Path) -> None:
    """Joints (type, links, origin, axis, limits) and visuals (origin, box size,
    mesh file and scale) of two URDFs, as yourdfpy reads them."""
    a, b = _load(expected), _load(actual)
    assert sorted(a.joint_map) == sorted(b.joint_map)
    for name, ja in a.joint_map.items():
        jb = b.joint_map[name]
        assert (ja.type, ja.parent, ja.child) == (jb.type, jb.parent, jb.child), name
        np.testing.assert_allclose(_origin(jb), _origin(ja), rtol=0, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(jb.axis, ja.axis, rtol=0, atol=1e-12, err_msg=name)
        for field in ("lower", "upper", "effort", "velocity"):
            assert getattr(jb.limit, field) == pytest.approx(getattr(ja.limit, field), abs=1e-12)
    assert sorted(a.link_map) == sorted(b.link_map)
    for name, la in a.link_map.items():
        lb = b.link_map[name]
        assert len(la.visuals) == len(lb.visuals), name
        for va, vb in zip(la.visuals, lb.visuals, strict=True):
            np.testing.assert_allclose(_origin(vb), _origin(va), rtol=0, atol=1e-12)
            if va.geometry.box is not None:
                np.testing.assert_allclose(vb.geometry.box.size, va.geometry.box.size, atol=1e-12)
            else:
                ma, mb = va.geometry.mesh, vb.geometry.mesh
                assert _mesh_file(actual, mb.filename) == _mesh_file(expected, ma.filename)
                np.testing.assert_allclose(mb.scale, ma.scale, atol=1e-12)


def test_a_xacro_file_imports_and_compiles_back_to_what_xacro_makes(tmp_path):
    path = _robot(tmp_path / "description")
    (tmp_path / "out").mkdir()
    program = tmp_path / "out" / "arm.lsp"
    result = run_cli("import", path, "--arg", "limit_deg:=45", "-o", program)
    assert_exit(result, 0)
    first = program.read_text().splitlines()[0]
    assert first == f'; robosim import of "{path.resolve()}" --arg limit_deg:=45'

    compiled = tmp_path / "out" / "arm.urdf"
    assert_exit(run_cli("compile", program, "-o", compiled), 0)
    # xacro next to the file, so meshes/tip.stl names the same file as from the program
    expected = _xacro_urdf(path, {"limit_deg": "45"}, path.parent / "expected.urdf")
    _assert_same_robot(expected, compiled)
    # the arg given and the default taken, written out
    joints = _load(compiled).joint_map
    assert joints["upper_joint"].limit.upper == pytest.approx(math.radians(45), abs=1e-12)
    np.testing.assert_allclose(_origin(joints["lower_joint"])[:3, 3], [0, 0, 0.25], atol=1e-12)


def test_without_args_the_defaults_are_taken_and_the_default_output_is_robot_lsp(tmp_path):
    path = _robot(tmp_path)
    assert_exit(run_cli("import", path), 0)
    program = tmp_path / "robot.lsp"  # not robot.urdf.lsp
    assert program.read_text().splitlines()[0] == f'; robosim import of "{path.resolve()}"'
    assert_exit(run_cli("compile", program, "-o", tmp_path / "back.urdf"), 0)
    expected = _xacro_urdf(path, {}, tmp_path / "expected.urdf")
    _assert_same_robot(expected, tmp_path / "back.urdf")
    upper = _load(tmp_path / "back.urdf").joint_map["upper_joint"].limit.upper
    assert upper == pytest.approx(math.radians(90), abs=1e-12)
    # a second import replaces the first (its first line says robosim wrote it)
    assert_exit(run_cli("import", path, "--arg", "reach:=0.7"), 0)
    assert program.read_text().splitlines()[0].endswith(" --arg reach:=0.7")


def test_find_resolves_from_package_dir(tmp_path):
    package = tmp_path / "ws" / "src" / "arm_description"
    (package / "urdf").mkdir(parents=True)
    (package / "package.xml").write_text(
        "<package format='3'><name>arm_description</name></package>"
    )
    (package / "urdf" / "parts.xacro").write_text(PARTS)
    path = _robot(tmp_path / "robot", include="$(find arm_description)/urdf/parts.xacro")
    program = tmp_path / "robot" / "robot.lsp"
    args = ("import", path, "-o", program, "--package-dir", tmp_path / "ws")
    assert_exit(run_cli(*args), 0)
    assert_exit(run_cli("compile", program, "-o", tmp_path / "back.urdf"), 0)
    # xacro itself, with the package's folder written in
    plain = path.with_name("plain.urdf.xacro")
    plain.write_text(path.read_text().replace("$(find arm_description)", str(package)))
    expected = _xacro_urdf(plain, {}, tmp_path / "robot" / "expected.urdf")
    _assert_same_robot(expected, tmp_path / "back.urdf")


def _line_col(path: Path, needle: str) -> tuple[int, int]:
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if needle in line:
            return number, line.index(needle) + 1
    raise AssertionError(f"{needle!r} not in {path}")


def test_an_undefined_property_is_located_in_the_macro_file(tmp_path):
    path = _robot(tmp_path, parts=PARTS.replace("${width} ${width}", "${width} ${widht}"))
    result = run_cli("import", path, "-o", tmp_path / "out.lsp")
    assert_exit(result, 1)
    parts = tmp_path / "parts.xacro"
    line, col = _line_col(parts, "widht")
    assert f"{parts}:{line}:{col}: error: xacro: 'widht' is no property" in result.output
    assert "when instantiating macro 'segment'" in result.output
    assert isinstance(result.exception, SystemExit)  # a located error, no crash
    assert not (tmp_path / "out.lsp").exists()


def test_a_missing_include_is_located_at_the_include(tmp_path):
    path = _robot(tmp_path, include="nothere.xacro")
    result = run_cli("import", path, "-o", "-")
    assert_exit(result, 1)
    line, col = _line_col(path, "nothere.xacro")
    assert f"{path}:{line}:{col}: error: xacro: cannot read " in result.output
    assert "nothere.xacro: No such file or directory" in result.output


def test_an_unknown_package_says_how_to_find_it(tmp_path):
    path = _robot(tmp_path, include="$(find no_such_description)/urdf/parts.xacro")
    result = run_cli("import", path, "-o", "-")
    assert_exit(result, 1)
    line, col = _line_col(path, "$(find no_such_description")
    assert f"{path}:{line}:{col}: error: $(find no_such_description): no ROS package" in (
        result.output
    )
    assert "--package-dir DIR" in result.output


def test_malformed_xml_is_located(tmp_path):
    path = tmp_path / "robot.urdf.xacro"
    path.write_text('<robot name="a">\n  <link name="a">\n</robot>\n')
    result = run_cli("import", path, "-o", "-")
    assert_exit(result, 1)
    assert f"{path}:3:3: error: not well-formed XML: mismatched tag" in result.output


def test_a_missing_xacro_file_is_an_error(tmp_path):
    result = run_cli("import", tmp_path / "none.urdf.xacro", "-o", "-")
    assert_exit(result, 1)
    assert f"{tmp_path / 'none.urdf.xacro'}: error: no such file" in result.output


@pytest.mark.parametrize("bad", ["reach", "reach=0.7", ":=0.7", " reach:=1"])
def test_a_malformed_arg_is_a_usage_error(tmp_path, bad):
    path = _robot(tmp_path)
    result = run_cli("import", path, "--arg", bad, "-o", "-")
    assert_exit(result, 2)
    assert "is not NAME:=VALUE" in result.output


def test_arg_without_a_xacro_file_is_a_usage_error(tmp_path):
    urdf = tmp_path / "robot.urdf"
    urdf.write_text('<robot name="a"><link name="a"/></robot>')
    result = run_cli("import", urdf, "--arg", "reach:=1", "-o", "-")
    assert_exit(result, 2)
    assert "--arg is a xacro argument" in result.output


def test_help_shows_a_xacro_example():
    result = run_cli("import", "--help")
    assert_exit(result, 0)
    assert "robosim import robot.urdf.xacro --arg reach:=0.7" in result.output
    assert "--arg NAME:=VALUE" in result.output


def test_what_the_language_cannot_say_is_located_in_the_expanded_text(tmp_path):
    path = _robot(tmp_path, parts=PARTS.replace('type="revolute"', 'type="planar"'))
    result = run_cli("import", path, "-o", "-")
    assert_exit(result, 1)
    # the line of the joint in the text xacro's API makes (xacro's command prints it)
    expanded = _xacro_urdf(path, {}, tmp_path / "expanded.urdf")
    line, col = _line_col(expanded, '<joint name="upper_joint"')
    # a planar joint about another axis than z (Pinocchio's planar joints ignore the axis)
    where = (
        f"{path} (as xacro expands it):{line}:{col}: error: cannot be imported (link 'upper' "
        "and joint 'upper_joint'): a planar joint moves in the x-y plane"
    )
    assert where in result.output


def test_an_arg_the_file_never_names_is_a_warning(tmp_path):
    path = _robot(tmp_path)
    program = tmp_path / "robot.lsp"
    result = run_cli("import", path, "--arg", "reahc:=0.7", "--arg", "limit_deg:=30", "-o", program)
    assert_exit(result, 0)
    assert f'{path}: warning: --arg reahc:=...: no <xacro:arg name="reahc">' in result.output
    assert "(did you mean 'reach'?)" in result.output
    assert "limit_deg" not in result.output  # used in the included parts.xacro
    assert_exit(run_cli("compile", program, "-o", tmp_path / "back.urdf"), 0)
    expected = _xacro_urdf(path, {"limit_deg": "30"}, tmp_path / "expected.urdf")
    _assert_same_robot(expected, tmp_path / "back.urdf")


def _xacro_of(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "e.xacro"
    path.write_text(
        f'<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n{body}\n</robot>\n'
    )
    return path


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("<xacro:nomacro/>", "xacro: unknown macro name: xacro:nomacro"),
        (
            '<xacro:macro name="m"><xacro:m/></xacro:macro><xacro:m/>',
            "xacro: recursion too deep (a macro that instantiates itself without end?)",
        ),
    ],
    ids=["unknown macro", "recursion"],
)
def test_other_xacro_errors_are_at_the_file(tmp_path, body, message):
    path = _xacro_of(tmp_path, body)
    result = run_cli("import", path, "-o", "-")
    assert_exit(result, 1)
    assert result.output.splitlines()[0] == f"{path}: error: {message}"


def test_an_arg_without_a_value_says_to_give_it_at_its_place(tmp_path):
    path = _xacro_of(tmp_path, '<link name="$(arg nope)"/>')
    result = run_cli("import", path, "-o", "-")
    assert_exit(result, 1)
    lines = path.read_text().splitlines()
    line = next(i for i, ln in enumerate(lines, 1) if "$(arg nope)" in ln)
    col = lines[line - 1].index("$(arg nope)") + 1
    assert f"{path}:{line}:{col}: error: xacro: $(arg nope) has no value" in result.stderr
    assert "--arg nope:=VALUE" in result.stderr
    assert_exit(run_cli("import", path, "-o", "-", "--arg", "nope:=base"), 0)


def test_an_arg_declared_without_default_is_an_error_not_a_crash(tmp_path):
    path = _xacro_of(tmp_path, '<xacro:arg name="reach"/><link name="base"/>')
    result = run_cli("import", path, "-o", "-")
    assert_exit(result, 1)
    assert f"{path}: error: xacro:" in result.stderr and "'default'" in result.stderr
