"""A FILE.xacro as the SOURCE of every command (fk, dyn, joints, export, ...): the
commands read xacro's expansion, not the xacro text (fk compared with Pinocchio
on the URDF xacro's own API makes of the file, dyn's mass with the sum of that
URDF's masses); --arg NAME:=VALUE on every command; an arg without a value is a
located error that says to give it; `check --package-dir`; a mesh that names no
file (filename="", file:///, package://) is an error at the <mesh> for import as
for check, left out with a warning by the drawing commands; the warning of
a program's missing mesh is said by compile and check, not by fk or dyn."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import assert_exit, run_cli
from tests.test_import_xacro import STL  # a tetrahedron

DOCS = Path(__file__).resolve().parent.parent / "docs" / "commands" / "import.md"


def docs_xacro() -> str:
    """The robot.urdf.xacro of the import page's "From xacro" example."""
    text = DOCS.read_text(encoding="utf-8")
    found = re.search(r"\$ cat robot\.urdf\.xacro\n(.*?</robot>\n)", text, re.S)
    assert found is not None
    return found.group(1)


def xacro_urdf(path: Path, mappings: dict[str, str]) -> str:
    """The URDF xacro itself makes of the file (its API, run directly)."""
    import xacro

    return xacro.process_file(str(path), mappings=dict(mappings)).toxml()


def pinocchio_poses(urdf: str, degrees: dict[str, float]) -> dict[str, np.ndarray]:
    """Each link's 4x4 world placement, by Pinocchio, at the joint values (degrees)."""
    import pinocchio as pin

    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    q = pin.neutral(model)
    for name, value in degrees.items():
        q[model.joints[model.getJointId(name)].idx_q] = math.radians(value)
    pin.framesForwardKinematics(model, data, q)
    links = [link.get("name") for link in ET.fromstring(urdf).iter("link")]
    return {n: data.oMf[model.getFrameId(n, pin.BODY)].homogeneous for n in links}


@pytest.mark.parametrize("args", [{}, {"reach": "0.7"}])
def test_fk_of_the_docs_xacro_is_pinocchio_on_xacros_own_expansion(tmp_path, args):
    path = tmp_path / "robot.urdf.xacro"
    path.write_text(docs_xacro())
    given = [a for k, v in args.items() for a in ("--arg", f"{k}:={v}")]
    joints = {"upper_joint": 25.0, "lower_joint": -40.0}
    spec = ",".join(f"{k}={v}" for k, v in joints.items())
    result = run_cli("fk", path, *given, "-j", spec, "--format", "json")
    assert_exit(result, 0)
    links = json.loads(result.stdout)["links"]
    expected = pinocchio_poses(xacro_urdf(path, args), joints)
    assert set(links) == set(expected) == {"base", "upper", "lower"}
    for name, pose in expected.items():
        np.testing.assert_allclose(np.array(links[name]["matrix"]), pose, atol=1e-9)
    # the expansion, not the xacro text: upper_joint sits at the arg's length
    reach = float(args.get("reach", "0.5"))
    assert math.isclose(links["upper"]["xyz"][2], reach, rel_tol=1e-12)


MASSES = """<?xml version="1.0"?>
<robot name="heavy" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="payload" default="1.5"/>
  <xacro:macro name="part" params="name parent mass">
    <link name="${name}">
      <inertial><mass value="${mass}"/>
        <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
      <visual><geometry><box size="0.1 0.1 0.2"/></geometry></visual>
    </link>
    <joint name="${name}_joint" type="revolute">
      <parent link="${parent}"/><child link="${name}"/>
      <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
      <limit lower="-1" upper="1" effort="10" velocity="2"/>
    </joint>
  </xacro:macro>
  <link name="base"/>
  <xacro:part name="upper" parent="base" mass="${2*1.25}"/>
  <xacro:part name="lower" parent="upper" mass="$(arg payload)"/>
</robot>
"""


@pytest.mark.parametrize("args", [{}, {"payload": "4"}])
def test_dyn_of_a_xacro_weighs_the_masses_of_its_expansion(tmp_path, args):
    path = tmp_path / "heavy.urdf.xacro"
    path.write_text(MASSES)
    given = [a for k, v in args.items() for a in ("--arg", f"{k}:={v}")]
    result = run_cli("dyn", path, *given, "--format", "json")
    assert_exit(result, 0)
    urdf = ET.fromstring(xacro_urdf(path, args))
    expected = sum(float(m.get("value")) for m in urdf.iter("mass"))
    assert expected > 0
    assert math.isclose(json.loads(result.stdout)["mass"], expected, rel_tol=1e-12)


def test_joints_and_export_read_the_expansion(tmp_path, monkeypatch):
    path = tmp_path / "robot.urdf.xacro"
    path.write_text(docs_xacro())
    result = run_cli("joints", path)
    assert_exit(result, 0)
    urdf = ET.fromstring(xacro_urdf(path, {}))
    for joint in urdf.iter("joint"):
        assert joint.get("name") in result.stdout
    monkeypatch.chdir(tmp_path)
    result = run_cli("export", path)  # no `${width}` read as a number
    assert_exit(result, 0)
    assert (tmp_path / "robot.glb").is_file()  # robot.urdf.xacro -> robot.glb


NEEDS_ARG = """<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="base"/>
  <link name="tip"><visual><geometry><box size="0.1 0.1 $(arg reach)"/></geometry></visual></link>
  <joint name="j" type="fixed"><parent link="base"/><child link="tip"/></joint>
</robot>
"""


@pytest.mark.parametrize("command", ["fk", "dyn", "joints", "check", "import"])
def test_an_arg_without_a_value_is_a_located_error_that_says_to_give_it(tmp_path, command):
    path = tmp_path / "arm.urdf.xacro"
    path.write_text(NEEDS_ARG)
    result = run_cli(command, path)
    assert_exit(result, 1)
    col = NEEDS_ARG.splitlines()[3].index("$(arg reach)") + 1
    assert f"{path}:4:{col}: error: xacro: $(arg reach) has no value" in result.stderr
    assert "--arg reach:=VALUE" in result.stderr
    given = run_cli(command, path, "--arg", "reach:=0.3", *(["-o", "-"] * (command == "import")))
    assert_exit(given, 0)


def test_an_arg_declared_without_a_default_is_a_located_error_not_a_crash(tmp_path):
    path = tmp_path / "arm.urdf.xacro"
    path.write_text(NEEDS_ARG.replace('<link name="base"/>', '<xacro:arg name="reach"/>\n'))
    result = run_cli("fk", path)
    assert_exit(result, 1)
    assert f"{path}: error: xacro:" in result.stderr and "'default'" in result.stderr


@pytest.mark.parametrize("command", ["fk", "dyn", "export"])
def test_arg_for_a_source_that_is_no_xacro_is_a_usage_error(tmp_path, command):
    path = tmp_path / "arm.urdf"
    path.write_text(xacro_urdf(_written(tmp_path, docs_xacro()), {}))
    result = run_cli(command, path, "--arg", "reach:=0.3")
    assert_exit(result, 2)
    assert "--arg is a xacro argument" in result.output


def _written(folder: Path, text: str, name: str = "robot.urdf.xacro") -> Path:
    (folder / name).write_text(text)
    return folder / name


FINDS = """<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="$(find my_pkg)/parts.xacro"/>
  <link name="base"/>
  <xacro:part name="arm"/>
</robot>
"""

PARTS = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="part" params="name">
    <link name="${name}">
      <inertial><mass value="2"/>
        <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
      <visual><geometry><mesh filename="package://my_pkg/meshes/part.stl"/></geometry></visual>
    </link>
    <joint name="${name}_joint" type="revolute">
      <parent link="base"/><child link="${name}"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/>
    </joint>
  </xacro:macro>
</robot>
"""


def test_check_takes_package_dir_for_find_and_package_meshes(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    package = tmp_path / "pkgs" / "my_pkg"
    (package / "meshes").mkdir(parents=True)
    (package / "parts.xacro").write_text(PARTS)
    (package / "meshes" / "part.stl").write_text(STL)
    robot = tmp_path / "robot" / "find.urdf.xacro"
    robot.parent.mkdir()
    robot.write_text(FINDS)
    without = run_cli("check", robot)
    assert_exit(without, 1)
    assert "$(find my_pkg)" in without.stderr and "--package-dir" in without.stderr
    result = run_cli("check", robot, "--package-dir", tmp_path / "pkgs")
    assert_exit(result, 0)
    assert "not found" not in result.stderr  # the package:// mesh is found there too
    assert f"{robot}: ok, 2 links, 1 joint (1 revolute)" in result.stderr
    # a URDF's package:// mesh, found through --package-dir alone
    urdf = tmp_path / "robot" / "arm.urdf"
    urdf.write_text(_expanded(robot, tmp_path / "pkgs"))
    assert "package://my_pkg" in urdf.read_text()
    missing = run_cli("check", urdf)
    assert_exit(missing, 0)
    assert "not found" in missing.stderr
    found = run_cli("check", urdf, "--package-dir", tmp_path / "pkgs")
    assert_exit(found, 0)
    assert "not found" not in found.stderr


@pytest.mark.parametrize("how", ["--package-dir", "ROS_PACKAGE_PATH"])
def test_a_relative_package_folder_is_read_from_the_current_folder(tmp_path, monkeypatch, how):
    """`check other/find.urdf.xacro --package-dir ws` run from the folder that holds
    ws/: ws is that folder's, not other/'s, for $(find my_pkg) and package:// alike;
    import's program names the mesh where it is."""
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    package = tmp_path / "ws" / "my_pkg"
    (package / "meshes").mkdir(parents=True)
    (package / "parts.xacro").write_text(PARTS)
    (package / "meshes" / "part.stl").write_text(STL)
    (tmp_path / "other").mkdir()
    _written(tmp_path / "other", FINDS, "find.urdf.xacro")
    monkeypatch.chdir(tmp_path)
    given = ["--package-dir", "ws"]
    if how == "ROS_PACKAGE_PATH":
        monkeypatch.setenv("ROS_PACKAGE_PATH", "ws")
        given = []
    result = run_cli("check", "other/find.urdf.xacro", *given)
    assert_exit(result, 0)
    assert "not found" not in result.stderr and "warning" not in result.stderr
    assert "other/find.urdf.xacro: ok, 2 links, 1 joint (1 revolute)" in result.stderr
    imported = run_cli("import", "other/find.urdf.xacro", *given, "-o", "out/arm.lsp")
    assert_exit(imported, 0)
    named = re.findall(r'\(mesh "([^"]+)"', (tmp_path / "out" / "arm.lsp").read_text())
    assert named and all(
        (tmp_path / "out" / n).resolve() == (package / "meshes" / "part.stl").resolve()
        for n in named
    ), named


def _expanded(path: Path, packages: Path) -> str:
    """xacro's own expansion, its $(find my_pkg) answered with the package's folder."""
    text = path.read_text().replace("$(find my_pkg)", str(packages / "my_pkg"))
    written = path.with_name("plain.urdf.xacro")
    written.write_text(text)
    return xacro_urdf(written, {})


NO_FILE_NAME = """<?xml version="1.0"?>
<robot name="r">
  <link name="base"><visual><geometry><mesh filename="{name}"/></geometry></visual></link>
  <link name="tip"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <joint name="j" type="fixed"><parent link="base"/><child link="tip"/></joint>
</robot>
"""

# a name that names no file, and what is said of it
NO_FILE_NAMES = [
    ("", "a <mesh> without a file name"),
    ("file://", "mesh 'file://' has no file name (file:///ABSOLUTE/PATH names one)"),
    ("file:///", "mesh 'file:///' has no file name (file:///ABSOLUTE/PATH names one)"),
    ("file://localhost/", "mesh 'file://localhost/' has no file name"),
    ("package://", "mesh 'package://' has no file name (package://NAME/PATH names one)"),
]


@pytest.mark.parametrize("name, said", NO_FILE_NAMES)
def test_a_mesh_naming_no_file_is_one_finding_everywhere(tmp_path, monkeypatch, name, said):
    """check and import: an error at the <mesh>; the drawing commands: left out with
    a warning that it has no file name, without advice about --package-dir."""
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    text = NO_FILE_NAME.format(name=name)
    path = tmp_path / "r.urdf"
    path.write_text(text)
    at = f"{path}:3:{text.splitlines()[2].index('<mesh') + 1}"
    checked = run_cli("check", path)
    assert_exit(checked, 1)
    assert f"{at}: error: {said}" in checked.stderr
    assert "import refuses it, and the drawing commands leave it out" in checked.stderr
    imported = run_cli("import", path, "-o", tmp_path / "r.lsp")
    assert_exit(imported, 1)
    assert f"{at}: error: {said}" in imported.stderr and "cannot be imported" in imported.stderr
    assert not (tmp_path / "r.lsp").exists()
    drawn = run_cli("export", path, "-o", tmp_path / "r.glb")
    assert_exit(drawn, 0)
    assert "warning: 1 mesh without a file name; left out" in drawn.stderr
    assert f"{at}: note: {said}" in drawn.stderr
    assert "--package-dir" not in drawn.stderr and "None" not in drawn.stderr


def test_a_mesh_naming_no_file_alone_gets_no_package_dir_advice(tmp_path):
    """Nothing else to draw: the error says there is no file name, and gives no
    --package-dir advice (no folder finds a file of no name)."""
    path = tmp_path / "r.urdf"
    path.write_text(
        '<robot name="r"><link name="base"><visual><geometry><mesh filename="file:///"/>'
        "</geometry></visual></link></robot>\n"
    )
    drawn = run_cli("export", path, "-o", tmp_path / "r.glb")
    assert_exit(drawn, 1)
    assert "error: nothing to draw: 1 mesh without a file name" in drawn.stderr
    assert "--package-dir" not in drawn.stderr


MISSING_MESH = """(base
  (draw (mesh "nothere.stl"))
  (collision nil)
  (inertial nil))
(arm (parents (base)) (limits (-90 90))
  (draw (command "box" '(0 0 0) '(0.1 0.1 0.1))))
"""


def test_a_programs_missing_mesh_is_said_by_compile_and_check_only(tmp_path):
    path = tmp_path / "mm.lsp"
    path.write_text(MISSING_MESH)
    said = "mesh file not found"
    for command in ("compile", "check"):
        result = run_cli(command, path, *(["-o", tmp_path / "mm.urdf"] * (command == "compile")))
        assert_exit(result, 0)
        assert said in result.stderr and "the drawing commands leave it out" in result.stderr
    for command in ("fk", "dyn", "joints"):
        result = run_cli(command, path)
        assert_exit(result, 0)
        assert "warning" not in result.stderr, result.stderr
    drawn = run_cli("export", path, "-o", tmp_path / "mm.glb")  # its own warning, once
    assert_exit(drawn, 0)
    assert drawn.stderr.count("nothere.stl") >= 1
    assert said not in drawn.stderr and "1 mesh not found" in drawn.stderr
