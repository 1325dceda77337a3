"""Meshes whose files are missing are kept as references (issue 20): import keeps the
URDF's names with one warning, compile writes them unchanged, what must read a mesh
(mass from geometry, drawing) says so."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_exit
from conftest import run_cli as run

URDF = """<?xml version="1.0"?>
<robot name="refs">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://refs_description/meshes/base.stl" scale="0.001 0.001 0.001"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="meshes/base_collision.stl"/></geometry>
    </collision>
  </link>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.2" ixy="0.001" ixz="0" iyy="0.2" iyz="0" izz="0.05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0.5 0"/>
      <geometry><mesh filename="../shared/upper.dae" scale="2 1 1"/></geometry>
    </visual>
    <visual>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </visual>
  </link>
  <link name="fore">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://refs_description/meshes/fore.stl"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="file:///nowhere/fore.mesh"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <joint name="elbow" type="prismatic">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.02 0 0.4" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.3" effort="20" velocity="0.5"/>
  </joint>
</robot>
"""


def _meshes(urdf_text: str) -> list[tuple[str, str, str | None]]:
    """(visual or collision, filename, scale) of every <mesh>, in file order."""
    root = ET.fromstring(urdf_text)
    return [
        (shape.tag, mesh.get("filename", ""), mesh.get("scale"))
        for link in root.iter("link")
        for shape in link
        if shape.tag in ("visual", "collision")
        for mesh in shape.iter("mesh")
    ]


def _scale(text: str | None) -> tuple[float, ...]:
    return tuple(float(x) for x in (text or "1 1 1").split())


@pytest.fixture
def imported(tmp_path: Path) -> tuple[Path, Path, str]:
    """The URDF (its meshes absent), its program and the import's output."""
    urdf = tmp_path / "refs.urdf"
    urdf.write_text(URDF)
    program = tmp_path / "refs.lsp"
    result = run("import", urdf, "-o", program)
    assert_exit(result, 0)
    return urdf, program, result.output


def test_missing_meshes_import_with_one_warning_saying_where_it_looked(imported, tmp_path):
    urdf, program, output = imported
    assert output.count("warning:") == 1, output
    (line,) = [x for x in output.splitlines() if "warning:" in x]
    # at the first <mesh> element
    at = next(k for k, x in enumerate(URDF.splitlines(), 1) if "<mesh" in x)
    col = URDF.splitlines()[at - 1].index("<mesh") + 1
    assert line.startswith(f"{urdf}:{at}:{col}: warning: "), line
    assert "5 meshes not found" in line and "5 files" in line  # (one an Ogre .mesh)
    assert "kept as references" in line
    assert f"relative names looked for in {tmp_path}" in line
    assert "package:// names looked for in" in line and str(tmp_path) in line
    text = program.read_text()
    # the names as the URDF writes them (the program shares the URDF's folder)
    assert '(mesh "package://refs_description/meshes/base.stl" 0.001)' in text
    assert '(mesh "meshes/base_collision.stl")' in text
    assert '(mesh "../shared/upper.dae" (2 1 1))' in text
    assert '(mesh "file:///nowhere/fore.mesh")' in text


def test_compile_writes_the_references_unchanged(imported, tmp_path):
    urdf, program, _ = imported
    out = tmp_path / "compiled.urdf"
    result = run("compile", program, "-o", out)
    assert_exit(result, 0)
    # the relative files not found are said once, at the first (mesh ...) call
    assert result.output.count("warning: mesh file not found") == 1, result.output
    original, compiled = _meshes(URDF), _meshes(out.read_text())
    assert [(t, f) for t, f, _ in compiled] == [(t, f) for t, f, _ in original]
    assert [_scale(s) for _, _, s in compiled] == [_scale(s) for _, _, s in original]


def test_fk_of_the_compiled_urdf_is_pinocchios_of_the_original(imported, tmp_path):
    import pinocchio as pin

    _, program, _ = imported
    out = tmp_path / "compiled.urdf"
    assert_exit(run("compile", program, "-o", out), 0)
    a = pin.buildModelFromXML(URDF)
    b = pin.buildModelFromXML(out.read_text())
    da, db = a.createData(), b.createData()
    rng = np.random.default_rng(20)
    for _ in range(10):
        q = rng.uniform(a.lowerPositionLimit, a.upperPositionLimit)
        qb = np.zeros(b.nq)
        for name in ("shoulder", "elbow"):
            qb[b.joints[b.getJointId(name)].idx_q] = q[a.joints[a.getJointId(name)].idx_q]
        pin.forwardKinematics(a, da, q)
        pin.forwardKinematics(b, db, qb)
        for name in ("shoulder", "elbow"):
            ma = da.oMi[a.getJointId(name)]
            mb = db.oMi[b.getJointId(name)]
            assert np.allclose(ma.homogeneous, mb.homogeneous, atol=1e-12)
        # the inertias are the URDF's own: no mesh was read for them
        for name in ("shoulder", "elbow"):
            ia, ib = a.inertias[a.getJointId(name)], b.inertias[b.getJointId(name)]
            assert np.allclose(ia.matrix(), ib.matrix(), rtol=1e-9, atol=1e-15)


PROGRAM = """(base (children (arm)))
(arm (parents (base)) (model_point (0 0 0.1)) (axis (0 0 1)) (limits (-90 90))
  (velocity 1) (effort 1){mass}
  (draw (mesh "missing.stl" 0.001)))
"""
GIVEN = "\n  (mass 2) (inertia (0.01 0 0 0.01 0 0.02)) (com (0 0 0.05))"


def test_a_mesh_the_mass_needs_is_an_error_at_the_mesh(tmp_path):
    program = tmp_path / "robot.lsp"
    program.write_text(PROGRAM.format(mass=""))
    result = run("compile", program, "-o", tmp_path / "robot.urdf")
    assert_exit(result, 1)
    errors = [x for x in result.output.splitlines() if ": error:" in x]
    assert len(errors) == 1, result.output
    assert errors[0].startswith(f"{program}:4:9: error: mesh file not found: ")
    assert str(tmp_path / "missing.stl") in errors[0]
    assert "(mass M), (inertia ...) and (com ...)" in errors[0]
    assert not (tmp_path / "robot.urdf").exists()


def test_with_mass_inertia_and_com_given_it_compiles_with_a_warning(tmp_path):
    program = tmp_path / "robot.lsp"
    program.write_text(PROGRAM.format(mass=GIVEN))
    out = tmp_path / "robot.urdf"
    result = run("compile", program, "-o", out)
    assert_exit(result, 0)
    # at the name
    assert f"{program}:5:15: warning: mesh file not found: {tmp_path / 'missing.stl'}" in (
        result.output
    )
    assert "kept as a reference" in result.output
    ((_, filename, scale), (_, collision, _)) = _meshes(out.read_text())
    assert filename == collision == "missing.stl" and _scale(scale) == (0.001,) * 3
    arm = next(x for x in ET.fromstring(out.read_text()).iter("link") if x.get("name") == "arm")
    assert arm.find("inertial/mass").get("value") == "2"
    assert arm.find("inertial/origin").get("xyz") == "0 0 0.05"
    assert float(arm.find("inertial/inertia").get("izz")) == 0.02


def test_export_warns_and_leaves_the_missing_mesh_out(tmp_path):
    import trimesh

    program = tmp_path / "robot.lsp"
    # a second, present mesh: the export holds it alone
    trimesh.creation.box((0.1, 0.2, 0.3)).export(tmp_path / "there.stl")
    program.write_text(
        PROGRAM.format(mass=GIVEN).replace(
            '(mesh "missing.stl" 0.001)', '(progn (mesh "missing.stl" 0.001) (mesh "there.stl"))'
        )
    )
    out = tmp_path / "robot.stl"
    result = run("export", program, "-o", out)
    assert_exit(result, 0)
    assert "warning: 1 mesh not found (1 file: missing.stl)" in result.output
    assert f"looked for at {tmp_path / 'missing.stl'}; left out" in result.output
    mesh = trimesh.load(out)
    assert np.allclose(mesh.extents, (0.1, 0.2, 0.3))


def test_a_package_name_in_a_program_is_found_by_the_drawing_commands(tmp_path):
    import trimesh

    package = tmp_path / "pkgs" / "demo" / "meshes"
    package.mkdir(parents=True)
    trimesh.creation.box((0.4, 0.2, 0.1)).export(package / "part.stl")
    program = tmp_path / "robot.lsp"
    program.write_text(
        PROGRAM.format(mass=GIVEN).replace(
            '"missing.stl" 0.001', '"package://demo/meshes/part.stl" 0.5'
        )
    )
    urdf = tmp_path / "robot.urdf"
    result = run("compile", program, "-o", urdf)
    assert_exit(result, 0)
    assert "mesh" not in result.output  # the compiler does not look package:// names up
    assert _meshes(urdf.read_text())[0][1:] == ("package://demo/meshes/part.stl", "0.5 0.5 0.5")
    out = tmp_path / "robot.stl"
    result = run("export", program, "-o", out)  # not found: left out, said once
    assert "package://demo/meshes/part.stl" in result.output and "left out" in result.output
    result = run("export", program, "--package-dir", tmp_path / "pkgs", "-o", out)
    assert_exit(result, 0)
    assert "not found" not in result.output
    assert np.allclose(trimesh.load(out).extents, (0.2, 0.1, 0.05))
