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
    from robosim_cli.sources import packages as sources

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
    from robosim_cli.sources.packages import PACKAGE_DEPTH

    deep = tmp_path / "deep"
    package(deep.joinpath(*[f"l{i}" for i in range(PACKAGE_DEPTH + 1)]), "mypkg", (1.0, 1, 1))
    result = run("export", urdf, "--package-dir", deep, "-o", tmp_path / "m.glb")
    exited(result, 1)
    assert f"{PACKAGE_DEPTH} levels" in result.stderr


def test_a_file_uri_is_percent_decoded(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    size = (0.2, 0.1, 0.3)
    box_stl(tmp_path / "my meshes" / "test.stl", size)
    path = tmp_path / "robot" / "m.urdf"
    path.parent.mkdir()
    # %20 a space, %74 a 't': as ROS's resource retriever decodes file:// URLs
    uri = f"file://{tmp_path}/my%20meshes/tes%74.stl"
    path.write_text(URDF.replace("package://mypkg/meshes/part.stl", uri))
    out = tmp_path / "m.glb"
    result = run("export", path, "-o", out)
    exited(result, 0)
    assert "warning" not in result.stderr
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)
    # and the file is an input: -o may not overwrite it
    result = run("export", path, "-o", tmp_path / "my meshes" / "test.stl")
    exited(result, 1)
    assert "is an input of this command" in result.stderr


def test_a_file_uri_that_names_no_file_gets_no_empty_fix(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    path = tmp_path / "m.urdf"
    text = URDF.replace("package://mypkg/meshes/part.stl", "file://")
    path.write_text(text)
    result = run("export", path, "-o", tmp_path / "m.glb")
    exited(result, 1)  # nothing else to draw
    line = mesh_line(text)
    assert f"{path}:{line}:" in result.stderr and "has no file name" in result.stderr
    assert 'filename=""' not in result.stderr and "--package-dir" not in result.stderr


def mesh_line(text: str, nth: int = 0) -> int:
    lines = [i for i, ln in enumerate(text.splitlines(), 1) if "<mesh" in ln]
    return lines[nth]


def mesh_col(text: str, nth: int = 0) -> int:
    return text.splitlines()[mesh_line(text, nth) - 1].index("<mesh") + 1


def one_mesh(filename: str) -> str:
    """A box on 'base' and one mesh on 'arm'."""
    return URDF.replace(
        '<visual><geometry><mesh filename="package://mypkg/meshes/part.stl"/>',
        '<visual><geometry><box size="0.1 0.1 0.1"/>',
        1,
    ).replace("package://mypkg/meshes/part.stl", filename)


@pytest.mark.parametrize(
    "filename, summary, note",
    [
        (
            "http://example.com/x.stl",
            "1 mesh not read (1 file: http://example.com/x.stl); robosim reads file:// "
            "and package:// names and plain paths; left out",
            "robosim reads file:// and package:// names and plain paths; "
            "'http://example.com/x.stl' is left out",
        ),
        (
            "model://arm/meshes/x.dae",
            "1 mesh not read (1 file: model://arm/meshes/x.dae)",
            "robosim reads file:// and package:// names and plain paths; "
            "'model://arm/meshes/x.dae' is left out",
        ),
        ("", "1 mesh without a file name; left out", "a <mesh> without a file name"),
        (" ", "1 mesh without a file name; left out", "a <mesh> without a file name"),
        (
            "meshes/gone.stl",
            "1 mesh not found (1 file: meshes/gone.stl); relative names looked for in {dir}",
            "mesh 'meshes/gone.stl' not found",
        ),
        (
            "package://mypkg/gone.stl",
            "1 mesh not found (1 file: package://mypkg/gone.stl); package:// names looked for",
            "mesh 'package://mypkg/gone.stl' not found",
        ),
        (
            "file:///nonexistent/a%20b.stl",
            "1 mesh not found (1 file: file:///nonexistent/a%20b.stl); "
            "file:///nonexistent/a%20b.stl names the path /nonexistent/a b.stl",
            "mesh 'file:///nonexistent/a%20b.stl' not found",
        ),
    ],
)
def test_meshes_left_out_are_located_at_their_mesh_element(
    tmp_path, monkeypatch, filename, summary, note
):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    path = tmp_path / "m.urdf"
    text = one_mesh(filename)
    path.write_text(text)
    for command, out in (("export", "m.glb"), ("render", "m.png")):
        result = run(command, path, "-o", tmp_path / out)
        exited(result, 0)
        err = result.stderr
        assert err.count("warning: ") == 1, err
        assert f"warning: {summary.format(dir=tmp_path)}" in err
        located = f"{path}:{mesh_line(text)}:{mesh_col(text)}: note: {note}"
        assert err.count(located) == 1, err
        assert f'<mesh filename="{filename}"/>' in err  # the line quoted
        assert (tmp_path / out).exists()


def test_every_mesh_left_out_is_located_up_to_a_bound(tmp_path, monkeypatch):
    from robosim_cli.sources.meshes import MAX_NOTES

    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    count = MAX_NOTES + 3
    links = "".join(
        f'<link name="l{i}"><visual><geometry>\n<mesh filename="gone{i}.stl"/>'
        "</geometry></visual></link>\n"
        for i in range(count)
    )
    joints = "".join(
        f'<joint name="j{i}" type="fixed"><parent link="l{i - 1}"/><child link="l{i}"/></joint>\n'
        for i in range(1, count)
    )
    text = f'<robot name="many">\n{links}{joints}</robot>\n'
    path = tmp_path / "many.urdf"
    path.write_text(text)
    result = run("export", path, "-o", tmp_path / "m.glb")
    exited(result, 1)  # nothing to draw
    err = result.stderr
    assert f"{count} meshes not found ({count} files: gone0.stl, gone1.stl, gone2.stl, ..." in err
    for i in range(MAX_NOTES):
        assert f"{path}:{mesh_line(text, i)}:1: note: mesh 'gone{i}.stl' not found" in err
    assert f"gone{MAX_NOTES}.stl' not found" not in err
    assert "note: ... and 3 more <mesh> elements" in err
    assert "error: nothing to draw" in err


@pytest.mark.parametrize("command", ["export", "render"])
def test_an_unreadable_mesh_is_an_error_at_its_mesh_element(tmp_path, command):
    (tmp_path / "bad.stl").write_bytes(b"not a mesh at all")
    path = tmp_path / "m.urdf"
    text = one_mesh("bad.stl")
    path.write_text(text)
    out = tmp_path / ("m.png" if command == "render" else "m.glb")
    result = run(command, path, "-o", out)
    exited(result, 1)
    head = (
        f"{path}:{mesh_line(text)}:{mesh_col(text)}: error: cannot read mesh {tmp_path / 'bad.stl'}"
    )
    assert head in result.stderr
    assert not out.exists()


# -- mesh files that are symlinks, folders, FIFOs ---------------------------------------------


def program(tmp_path, name: str):
    path = tmp_path / f"p_{len(list(tmp_path.glob('p_*.lsp')))}.lsp"
    path.write_text(f'(base (children (tip)))\n(tip (parents (base)) (draw (mesh "{name}")))\n')
    return path


def test_a_symlinked_mesh_takes_its_format_from_its_own_name(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    size = (0.3, 0.2, 0.1)
    box_stl(tmp_path / "real.stl", size)
    (tmp_path / "real.stl").rename(tmp_path / "blob")  # as git-annex, DVC, Bazel keep files
    (tmp_path / "link.stl").symlink_to("blob")
    (tmp_path / "real.stl").symlink_to(tmp_path / "blob")
    # a program: the same picture as through any other name of the file
    outs = []
    for name in ("link.stl", "real.stl"):
        out = tmp_path / f"{name}.glb"
        exited(run("export", program(tmp_path, name), "-o", out), 0)
        outs.append(bounds_of(out))
    np.testing.assert_array_equal(outs[0], outs[1])
    np.testing.assert_allclose(outs[0][1] - outs[0][0], size, atol=1e-9)
    # a URDF
    path = tmp_path / "m.urdf"
    path.write_text(URDF.replace("package://mypkg/meshes/part.stl", "link.stl"))
    out = tmp_path / "m.glb"
    result = run("export", path, "-o", out)
    exited(result, 0)
    assert "warning" not in result.stderr
    np.testing.assert_allclose(bounds_of(out), expected_bounds(size), atol=1e-9)
    # the name as written decides: a file without suffix is still refused in a program
    result = run("export", program(tmp_path, "blob"), "-o", tmp_path / "b.glb")
    exited(result, 1)
    assert "mesh file 'blob' is not one of .stl, .obj" in result.stderr


@pytest.mark.parametrize("what", ["folder", "fifo"])
def test_a_mesh_that_is_no_regular_file_is_said_to_be_what_it_is(tmp_path, monkeypatch, what):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    target = tmp_path / f"{what}.stl"
    if what == "folder":
        target.mkdir()
        said = "is a folder"
    else:
        os.mkfifo(target)
        said = "is not a regular file"
    result = run("export", program(tmp_path, target.name), "-o", tmp_path / "p.glb")
    exited(result, 1)
    assert f':2:29: error: mesh file "{target.name}" {said}: {target}' in result.stderr
    assert "not found" not in result.stderr
    path = tmp_path / "m.urdf"
    text = one_mesh(target.name)
    path.write_text(text)
    result = run("export", path, "-o", tmp_path / "m.glb")
    exited(result, 0)  # the box is drawn; the mesh is left out
    note = f"{path}:{mesh_line(text)}:{mesh_col(text)}: note: mesh '{target.name}': {target} {said}"
    assert note in result.stderr
    assert f"1 mesh not read (1 file: {target.name}); {target} {said}; left out" in result.stderr
