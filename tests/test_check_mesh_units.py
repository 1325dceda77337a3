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


def _chain(base: str, mesh: str, offset: str) -> str:
    """base -> l1 -> l2 -> l3, each of l1..l3 drawn by `mesh`, each joint's origin
    at `offset`."""
    links = "".join(
        f'  <link name="l{k}"><visual><geometry>{mesh}</geometry></visual></link>\n'
        for k in (1, 2, 3)
    )
    joints = "".join(
        f'  <joint name="j{k}" type="fixed"><parent link="{parent}"/><child link="l{k}"/>'
        f'<origin xyz="{offset}"/></joint>\n'
        for k, parent in ((1, "base"), (2, "l1"), (3, "l2"))
    )
    return (
        f'<?xml version="1.0"?>\n<robot name="r">\n'
        f'  <link name="base"><visual><geometry>{base}</geometry></visual></link>\n'
        f"{links}{joints}</robot>\n"
    )


@pytest.fixture
def part_100mm(tmp_path):
    """A 100 x 60 x 40 mm part written in millimetres: 100 m across, read as metres."""
    import trimesh

    path = tmp_path / "mm.stl"
    trimesh.creation.box((100.0, 60.0, 40.0)).export(path)
    return path


def _located(path, text: str, mesh: str, k: int = 0) -> str:
    """FILE:LINE:COL of the k-th `mesh` in `text`."""
    index = -1
    for _ in range(k + 1):
        index = text.index(mesh, index + 1)
    line = text[:index].count("\n") + 1
    return f"{path}:{line}:{index - text.rfind(chr(10), 0, index)}"


def test_millimetre_meshes_that_are_most_of_the_links_are_measured_by_the_reach(
    tmp_path, part_100mm
):
    """A 0.1 m box and three links of one 100 m mesh: the median of the other links is
    the mesh itself, the joints 1 m apart (100 times, not more): the robot reaches
    3 m (three 1 m offsets), and a 100 m link is 33 times the whole robot."""
    mesh = '<mesh filename="mm.stl"/>'
    text = _chain('<box size="0.1 0.1 0.1"/>', mesh, "0 0 1")
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    result = run_cli("check", path)
    assert_exit(result, 0)
    reach = 1.0 + 1.0 + 1.0
    assert (
        f"{_located(path, text, mesh)}: warning: mesh 'mm.stl' is 100 m across, "
        f"{100 / reach:.0f} times the robot's reach ({reach:.3g} m, its longest chain of "
        "joint offsets): it is probably in centimetres"
    ) in result.output
    assert result.output.count("warning: mesh 'mm.stl'") == 1  # once for the file
    assert f"{_located(path, text, mesh, 2)}: note: link 'l3' uses it too" in result.output


def test_every_link_a_millimetre_mesh_is_warned_by_the_reach(tmp_path, part_100mm):
    mesh = '<mesh filename="mm.stl"/>'
    text = _chain(mesh, mesh, "0 0 1")
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    result = run_cli("check", path)
    assert_exit(result, 0)
    assert f"{_located(path, text, mesh)}: warning: mesh 'mm.stl' is 100 m across, 33 times " in (
        result.output
    )
    assert result.output.count("warning: mesh 'mm.stl'") == 1
    assert result.output.count("uses it too") == 3


def test_joints_all_at_the_root_measure_nothing_but_a_huge_mesh_is_said(tmp_path, part_100mm):
    mesh = '<mesh filename="mm.stl"/>'
    path = tmp_path / "robot.urdf"
    path.write_text(_chain(mesh, mesh, "0 0 0"))
    result = run_cli("check", path)
    assert_exit(result, 0)
    assert (
        "warning: mesh 'mm.stl' is 100 m across, while every joint offset of the robot is "
        '0 m: it is probably in millimetres; give it scale="0.001 0.001 0.001"'
    ) in result.output


def test_a_large_mesh_on_a_large_robot_and_a_file_without_joints_pass(tmp_path, part_100mm):
    """100 m links 30 m apart (a 90 m reach) fit; a lone link has nothing to be
    measured by (a building, a terrain)."""
    mesh = '<mesh filename="mm.stl"/>'
    path = tmp_path / "robot.urdf"
    path.write_text(_chain('<box size="0.1 0.1 0.1"/>', mesh, "0 0 30"))
    result = run_cli("check", path)
    assert_exit(result, 0)
    assert "probably in" not in result.output
    path.write_text(
        f'<robot name="r"><link name="hall"><visual><geometry>{mesh}</geometry></visual>'
        "</link></robot>\n"
    )
    result = run_cli("check", path)
    assert_exit(result, 0)
    assert "probably in" not in result.output


@pytest.mark.parametrize(
    "robot", ["talos_full_v2", "tiago_dual", "ur10_robot", "romeo", "go2", "allegro_left_hand"]
)
def test_bundled_robots_have_no_mesh_in_the_wrong_unit(robot):
    """Robots of every size with meshes in metres (a hand, an arm, humanoids, a
    mobile manipulator): none is said to be in millimetres."""
    result = run_cli("check", robot)
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert "no such file" not in result.output and "cannot" not in result.output
    assert "probably in" not in result.output
