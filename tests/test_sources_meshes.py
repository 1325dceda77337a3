"""package:// meshes: where robosim looks (--package-dir, ROS_PACKAGE_PATH, the
URDF's own folders), and what it says when it finds none.

The meshes are boxes written here with known sizes; the exported GLB is read
back with trimesh and its bounds compared with the box placed by hand."""

from __future__ import annotations

import os

import numpy as np
import pytest
import trimesh
from conftest import assert_exit as exited
from conftest import run_cli as run

URDF = """<robot name="m">
  <link name="base">
    <visual><geometry><mesh filename="package://mypkg/meshes/part.stl"/></geometry></visual>
  </link>
  <link name="arm">
    <visual><origin xyz="0 0 1"/>
      <geometry><mesh filename="package://mypkg/meshes/part.stl"/></geometry></visual>
  </link>
  <joint name="j" type="fixed"><parent link="base"/><child link="arm"/></joint>
</robot>
"""


def box_stl(path, size) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.creation.box(extents=size).export(path)


def package(folder, name: str, size) -> None:
    """A ROS package `name` in `folder` (the folder's own name may differ)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "package.xml").write_text(
        f'<?xml version="1.0"?>\n<package format="2">\n  <name>{name}</name>\n</package>\n'
    )
    box_stl(folder / "meshes" / "part.stl", size)


def bounds_of(glb) -> np.ndarray:
    scene = trimesh.load(glb, force="scene")
    return np.asarray(scene.bounds)


def expected_bounds(size) -> np.ndarray:
    """Two boxes of `size`, centred at the origin and 1 up along z."""
    half = np.asarray(size) / 2
    return np.array([-half, half + [0, 0, 1]])


@pytest.fixture
def urdf(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    robot = tmp_path / "robot" / "m.urdf"
    robot.parent.mkdir()
    robot.write_text(URDF)
    return robot


def test_all_meshes_missing_says_how_many_and_where_it_looked(urdf, tmp_path):
    out = tmp_path / "m.glb"
    result = run("export", urdf, "-o", out)
    exited(result, 1)
    err = result.stderr
    assert "nothing to draw: 2 meshes not found (1 file: package://mypkg/meshes/part.stl)" in err
    assert f"package:// names looked for in {urdf.parent}" in err
    assert "--package-dir DIR" in err and "ROS_PACKAGE_PATH" in err
    assert "no visual geometry" not in err
    assert not out.exists()
    result = run("render", urdf, "-o", tmp_path / "m.png")
    exited(result, 1)
    assert "2 meshes not found" in result.stderr


def test_package_dir_holding_the_package_folder(urdf, tmp_path):
    size = (0.1, 0.2, 0.3)
    box_stl(tmp_path / "share" / "mypkg" / "meshes" / "part.stl", size)
    out = tmp_path / "m.glb"
    result = run("export", urdf, "--package-dir", tmp_path / "share", "-o", out)
    exited(result, 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)


def test_package_found_below_a_folder_by_its_package_xml_name(urdf, tmp_path):
    size = (0.4, 0.1, 0.2)
    package(tmp_path / "ws" / "src" / "repo" / "mypkg_description-main", "mypkg", size)
    out = tmp_path / "m.glb"
    exited(run("export", urdf, "--package-dir", tmp_path / "ws", "-o", out), 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)


def test_ros_package_path_is_read_like_ros(urdf, tmp_path, monkeypatch):
    size = (0.3, 0.3, 0.1)
    package(tmp_path / "ws" / "src" / "thing", "mypkg", size)
    missing = tmp_path / "does-not-exist"
    paths = os.pathsep.join([str(missing), "", str(tmp_path / "ws" / "src")])
    monkeypatch.setenv("ROS_PACKAGE_PATH", paths)
    out = tmp_path / "m.glb"
    exited(run("export", urdf, "-o", out), 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)
    exited(run("render", urdf, "-o", tmp_path / "m.png"), 0)


def test_package_dir_comes_before_ros_package_path(urdf, tmp_path, monkeypatch):
    package(tmp_path / "ros" / "a", "mypkg", (1.0, 1.0, 1.0))
    package(tmp_path / "mine" / "b", "mypkg", (0.2, 0.2, 0.2))
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    out = tmp_path / "m.glb"
    exited(run("export", urdf, "--package-dir", tmp_path / "mine", "-o", out), 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds((0.2, 0.2, 0.2)), atol=1e-9)


def test_a_package_folder_above_the_urdf_by_its_package_xml_name(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    size = (0.2, 0.1, 0.1)
    pkg = tmp_path / "checkout-of-mypkg"
    package(pkg, "mypkg", size)
    (pkg / "urdf").mkdir()
    (pkg / "urdf" / "m.urdf").write_text(URDF)
    out = tmp_path / "m.glb"
    exited(run("export", pkg / "urdf" / "m.urdf", "-o", out), 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)


def test_some_meshes_missing_is_one_warning(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    box_stl(tmp_path / "meshes" / "part.stl", (0.1, 0.1, 0.1))
    text = URDF.replace("package://mypkg/meshes/part.stl", "meshes/part.stl", 1)
    path = tmp_path / "half.urdf"
    path.write_text(text)
    result = run("export", path, "-o", tmp_path / "half.glb")
    exited(result, 0)
    warnings = [ln for ln in result.stderr.splitlines() if ln.startswith("warning:")]
    assert len(warnings) == 1 and "1 mesh not found (1 file: package://mypkg" in warnings[0]


def test_package_dir_is_accepted_by_every_source_command(urdf, tmp_path):
    for command in ("fk", "joints", "dyn"):
        exited(run(command, urdf, "--package-dir", tmp_path), 0)
    result = run("joints", urdf, "--package-dir", tmp_path / "nowhere")
    exited(result, 2)


def test_an_output_that_is_a_mesh_input_is_refused(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    box_stl(tmp_path / "part.stl", (0.1, 0.1, 0.1))
    path = tmp_path / "one.urdf"
    path.write_text(
        '<robot name="one"><link name="a"><visual><geometry>'
        '<mesh filename="part.stl"/></geometry></visual></link></robot>'
    )
    before = (tmp_path / "part.stl").read_bytes()
    result = run("export", path, "-o", tmp_path / "part.stl")
    exited(result, 1)
    assert "is an input of this command" in result.stderr
    assert (tmp_path / "part.stl").read_bytes() == before


# -- file:// names ---------------------------------------------------------------------------


def test_an_absolute_file_uri_is_read(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    size = (0.1, 0.3, 0.2)
    box_stl(tmp_path / "abs" / "part.stl", size)
    path = tmp_path / "robot" / "m.urdf"
    path.parent.mkdir()
    uri = f"file://{tmp_path / 'abs' / 'part.stl'}"
    path.write_text(URDF.replace("package://mypkg/meshes/part.stl", uri))
    out = tmp_path / "m.glb"
    exited(run("export", path, "-o", out), 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)


@pytest.mark.parametrize("command", ["export", "render"])
def test_a_relative_file_uri_is_a_located_error_with_the_fix(tmp_path, monkeypatch, command):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    box_stl(tmp_path / "robot" / "meshes" / "part.stl", (0.1, 0.1, 0.1))
    monkeypatch.chdir(tmp_path / "robot")  # where a file:// name read from the cwd would be
    text = URDF.replace("package://mypkg/meshes/part.stl", "file://meshes/part.stl")
    path = tmp_path / "robot" / "m.urdf"
    path.write_text(text)
    out = tmp_path / ("m.png" if command == "render" else "m.glb")
    result = run(command, path, "-o", out)
    exited(result, 1)
    lines = text.splitlines()
    line = next(i for i, ln in enumerate(lines, 1) if "file://meshes" in ln)
    col = lines[line - 1].index("<mesh") + 1
    err = result.stderr
    assert f"{path}:{line}:{col}: error: mesh 'file://meshes/part.stl'" in err
    assert "file:// names an absolute path" in err
    assert 'filename="meshes/part.stl"' in err  # the fix: a plain relative name
    assert not out.exists()


# -- the crawl for packages below a --package-dir --------------------------------------------


def test_the_crawl_is_breadth_first_and_skips_hidden_and_package_folders(urdf, tmp_path):
    size = (0.2, 0.3, 0.4)
    ws = tmp_path / "ws"
    package(ws / ".hidden" / "x", "mypkg", (1.0, 1.0, 1.0))  # hidden: never read
    package(ws / "other", "otherpkg", (1.0, 1.0, 1.0))
    package(ws / "other" / "inner", "mypkg", (1.0, 1.0, 1.0))  # inside a package: not read
    package(ws / "z" / "found", "mypkg", size)
    out = tmp_path / "m.glb"
    exited(run("export", urdf, "--package-dir", ws, "-o", out), 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)


def test_the_crawl_is_bounded_and_says_where_it_looked(urdf, tmp_path, monkeypatch):
    from robosim_cli.kinematics import sources

    monkeypatch.setattr(sources, "MAX_CRAWLED", 12)
    sources.packages_under.cache_clear()
    big = tmp_path / "big"
    for i in range(30):
        (big / f"d{i:02d}" / "sub").mkdir(parents=True)
    package(big / "zz", "mypkg", (0.1, 0.1, 0.1))  # past the 12 folders read
    result = run("export", urdf, "--package-dir", big, "-o", tmp_path / "m.glb")
    exited(result, 1)
    err = result.stderr
    assert f"{big}/mypkg/..." in err and f"{big}/*/mypkg/..." in err
    assert "stopped after 12 folders" in err and "--package-dir" in err
    # A package folder one level down is found without the crawl, by its name.
    box_stl(big / "d05" / "mypkg" / "meshes" / "part.stl", (0.3, 0.1, 0.1))
    out = tmp_path / "m.glb"
    exited(run("export", urdf, "--package-dir", big, "-o", out), 0)
    np.testing.assert_allclose(bounds_of(out), expected_bounds((0.3, 0.1, 0.1)), atol=1e-9)
    sources.packages_under.cache_clear()


def test_the_crawl_goes_no_deeper_than_its_levels(urdf, tmp_path):
    from robosim_cli.kinematics.sources import PACKAGE_DEPTH

    deep = tmp_path / "deep"
    package(deep.joinpath(*[f"l{i}" for i in range(PACKAGE_DEPTH + 1)]), "mypkg", (1.0, 1, 1))
    result = run("export", urdf, "--package-dir", deep, "-o", tmp_path / "m.glb")
    exited(result, 1)
    assert f"{PACKAGE_DEPTH} levels" in result.stderr
