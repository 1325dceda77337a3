"""`robosim check FILE.urdf` of meshes: missing and unreadable ones are said, and a
mesh whose size says it is in millimetres (or centimetres) is a warning at its
<mesh>, with the scale that fixes it. Sizes come from trimesh's own boxes."""

from __future__ import annotations

import pytest
from conftest import assert_exit, run_cli


def _robot(mesh: str) -> str:
    """base (a 0.3 m box) -> upper (a 0.4 m cylinder) -> fore (the mesh)."""
    return (
        '<?xml version="1.0"?>\n<robot name="r">\n'
        '  <link name="base"><visual><geometry><box size="0.3 0.3 0.1"/></geometry></visual>'
        "</link>\n"
        '  <link name="upper"><visual><geometry><cylinder radius="0.05" length="0.4"/>'
        "</geometry></visual></link>\n"
        f'  <link name="fore"><visual><geometry>{mesh}</geometry></visual></link>\n'
        '  <joint name="a" type="fixed"><parent link="base"/><child link="upper"/>'
        '<origin xyz="0 0 0.1"/></joint>\n'
        '  <joint name="b" type="fixed"><parent link="upper"/><child link="fore"/>'
        '<origin xyz="0 0 0.4"/></joint>\n'
        "</robot>\n"
    )


@pytest.fixture
def part_mm(tmp_path):
    """A 120 x 80 x 250 mm part, written in millimetres (as CAD exports it)."""
    import trimesh

    path = tmp_path / "part.stl"
    trimesh.creation.box((120.0, 80.0, 250.0)).export(path)
    return path


def _check(tmp_path, mesh: str):
    path = tmp_path / "robot.urdf"
    text = _robot(mesh)
    path.write_text(text)
    return path, text, run_cli("check", path)


def test_a_mesh_in_millimetres_is_a_warning_with_the_scale(tmp_path, part_mm):
    mesh = '<mesh filename="part.stl"/>'
    path, text, result = _check(tmp_path, mesh)
    assert_exit(result, 0)
    line = text[: text.index(mesh)].count("\n") + 1
    col = text.index(mesh) - text.rfind("\n", 0, text.index(mesh))
    others = (0.3 + 0.4) / 2  # the median of the other links' largest extents
    assert (
        f"{path}:{line}:{col}: warning: mesh 'part.stl' is 250 m across, "
        f"{250 / others:.0f} times the robot's other links ({others:.3g} m): it is probably "
        'in millimetres; give it scale="0.001 0.001 0.001"'
    ) in result.output
    assert "1 warning" in result.output


def test_the_fix_keeps_a_scale_already_given(tmp_path, part_mm):
    path, _, result = _check(tmp_path, '<mesh filename="part.stl" scale="2 1 1"/>')
    assert_exit(result, 0)
    assert 'give it scale="0.002 0.001 0.001"' in result.output


def test_the_mesh_scaled_to_metres_passes(tmp_path, part_mm):
    _, _, result = _check(tmp_path, '<mesh filename="part.stl" scale="0.001 0.001 0.001"/>')
    assert_exit(result, 0)
    assert "warning" not in result.output and "probably" not in result.output


def test_a_robot_all_in_millimetres_is_measured_by_its_joints(tmp_path, part_mm):
    """Every link a mesh in millimetres: they agree with each other, not with the
    joints' origins in metres."""
    mesh = '<mesh filename="part.stl"/>'
    text = _robot(mesh).replace('<box size="0.3 0.3 0.1"/>', mesh)
    text = text.replace('<cylinder radius="0.05" length="0.4"/>', mesh)
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    result = run_cli("check", path)
    assert_exit(result, 0)
    joints = (0.1 + 0.4) / 2  # the median joint offset, in m
    said = result.output.count("times its joint offsets")
    assert said == 1, result.output  # once for the one file, the other links noted
    assert "note: link 'upper' uses it too" in result.output
    assert "note: link 'fore' uses it too" in result.output
    assert f"is 250 m across, {250 / joints:.0f} times its joint offsets" in result.output


def test_missing_and_unreadable_meshes_are_said(tmp_path):
    (tmp_path / "broken.stl").write_bytes(b"\x00" * 90)  # a binary STL of the wrong size
    _, _, result = _check(tmp_path, '<mesh filename="gone.stl"/>')
    assert_exit(result, 0)
    assert "warning: 1 mesh not found (1 file: gone.stl)" in result.output
    path, text, result = _check(tmp_path, '<mesh filename="broken.stl"/>')
    assert_exit(result, 1)
    assert f"error: cannot read mesh {tmp_path / 'broken.stl'}: not a valid STL file" in (
        result.output
    )
