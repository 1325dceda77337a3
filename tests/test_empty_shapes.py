"""Shapes of size 0 in a URDF (a <box size="0 0 0">, a <sphere radius="0">): Pinocchio
loads them and they draw nothing, so every command that draws a URDF, and the
import, leaves them out with a located warning instead of refusing the file. A
negative size stays an error at its element. Bounds are trimesh's, on the GLB."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import trimesh
from conftest import assert_exit
from conftest import run_cli as run

URDF = """<?xml version="1.0"?>
<robot name="empty">
  <link name="base">
    <visual><geometry><box size="0 0 0"/></geometry></visual>
    <collision><geometry><sphere radius="0"/></geometry></collision>
  </link>
  <link name="arm">
    <visual><origin xyz="0 0 0.5"/><geometry><box size="0.1 0.2 0.4"/></geometry></visual>
    <collision><geometry><cylinder radius="0" length="0.3"/></geometry></collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def where(text: str, needle: str) -> tuple[int, int]:
    """Line and column (1-based) of `needle` in `text`, counted here."""
    before = text[: text.index(needle)]
    return before.count("\n") + 1, len(before) - before.rfind("\n")


def write(tmp_path, text=URDF):
    path = tmp_path / "empty.urdf"
    path.write_text(text)
    pin.buildModelFromUrdf(str(path))  # Pinocchio loads it as it is
    return path


def test_export_leaves_a_shape_of_size_0_out_with_a_located_warning(tmp_path):
    path = write(tmp_path)
    out = tmp_path / "empty.glb"
    result = run("export", path, "-o", out)
    assert_exit(result, 0)
    line, col = where(URDF, '<box size="0 0 0"/>')
    assert "warning: 1 shape of size 0 left out: it draws nothing" in result.output
    assert f'{path}:{line}:{col}: note: <box size="0 0 0">' in result.output
    # only the arm's box is drawn: 0.1 x 0.2 x 0.4 centred 0.5 up
    bounds = np.asarray(trimesh.load(out, force="scene").bounds)
    np.testing.assert_allclose(bounds, [[-0.05, -0.1, 0.3], [0.05, 0.1, 0.7]], atol=1e-9)


def test_a_negative_size_is_still_an_error_at_its_element(tmp_path):
    text = URDF.replace('<box size="0 0 0"/>', '<box size="0 -1 0"/>')
    path = tmp_path / "neg.urdf"
    path.write_text(text)
    result = run("export", path, "-o", tmp_path / "neg.glb")
    assert_exit(result, 1)
    line, col = where(text, '<box size="0 -1 0"/>')
    assert (
        f"{path}:{line}:{col}: error: <box> attribute 'size' is '0 -1 0': it must be positive"
        in (result.output)
    )
    assert not (tmp_path / "neg.glb").exists()


def test_import_leaves_shapes_of_size_0_out_and_says_where(tmp_path):
    path = write(tmp_path)
    out = tmp_path / "empty.lsp"
    result = run("import", path, "-o", out)
    assert_exit(result, 0)
    for needle, shown in (
        ('<box size="0 0 0"/>', '<box size="0 0 0">'),
        ('<sphere radius="0"/>', '<sphere radius="0">'),
        ('<cylinder radius="0" length="0.3"/>', '<cylinder radius="0" length="0.3">'),
    ):
        line, col = where(URDF, needle)
        assert (
            f"{path}:{line}:{col}: warning: {shown} has a size of 0 and draws nothing: left out"
            in result.output
        )
    # the program compiles back to a URDF with the arm's box and nothing of size 0
    urdf = tmp_path / "back.urdf"
    assert_exit(run("compile", out, "-o", urdf), 0)
    root = ET.parse(urdf).getroot()
    arm = next(link for link in root.iter("link") if link.get("name") == "arm")
    (box,) = arm.findall("visual/geometry/box")
    np.testing.assert_allclose([float(v) for v in box.get("size").split()], [0.1, 0.2, 0.4])
    assert root.findall("link/collision") == []
    assert (
        next(link for link in root.iter("link") if link.get("name") == "base").find("visual")
        is None
    )


def test_import_refuses_a_negative_size_and_warns_of_no_size_it_cannot_read(tmp_path):
    for bad, message in (
        ('<box size="-1 1 1"/>', '<box size="-1 1 1">: a size must not be negative'),
        ('<box size="0.1 0.1 abc"/>', "<box> size='0.1 0.1 abc' is not 3 finite number(s)"),
    ):
        text = URDF.replace('<box size="0 0 0"/>', bad)
        path = tmp_path / "bad.urdf"
        path.write_text(text)
        out = tmp_path / "bad.lsp"
        result = run("import", path, "-o", out)
        assert_exit(result, 1)
        line, col = where(text, bad)
        assert f"{path}:{line}:{col}: error: {message}" in result.output
        # the one size of 0 the file has is still said; the unreadable one is not
        assert result.output.count("has a size of 0") == 2  # the sphere's and cylinder's
        assert not out.exists()
