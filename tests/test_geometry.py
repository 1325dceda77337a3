"""Drawing primitives become URDF geometry with the right origins and files."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from robosim_cli.primitives.cone import cone_stl

SHAPES = """
(base (children (part)))
(part
  (parents (base))
  (local_point (0 0 1))
  (draw (progn
    (command "cylinder" '(1 0 0) 0.5 2)
    (command "sphere" '(0 2 0) 0.25)
    (command "cone" '(0 0 3) 0.4 -1)
    (command "line" '(0 0 0) '(1 0 0) '(1 1 0) "c")
    (command "box" '(1 1 1) '(0 0 0)))))
"""


def visuals(urdf_text: str, link: str):
    root = ET.fromstring(urdf_text)
    node = next(n for n in root.iter("link") if n.get("name") == link)
    for v in node.iter("visual"):
        xyz = [float(c) for c in v.find("origin").get("xyz").split()]
        yield xyz, v.find("geometry")[0]


def test_primitive_origins_are_in_d(compile_text):
    compiled = compile_text(SHAPES)
    (cyl_xyz, cyl), (sph_xyz, sph), (cone_xyz, cone), (box_xyz, box) = visuals(
        compiled.urdf.text, "part"
    )
    # D = J · Trans(-local_point): every centre shifts by -(0 0 1).
    assert cyl.tag == "cylinder" and cyl_xyz == [1, 0, 0]  # base (1 0 0) + h/2 - 1
    assert (float(cyl.get("radius")), float(cyl.get("length"))) == (0.5, 2)
    assert sph.tag == "sphere" and sph_xyz == [0, 2, -1]
    assert cone.tag == "mesh" and cone_xyz == [0, 0, 2]
    assert box.tag == "box" and box_xyz == [0.5, 0.5, -0.5] and box.get("size") == "1 1 1"
    assert compiled.urdf.polylines == 1
    assert len(compiled.urdf.files) == 1


def test_cone_mesh_is_watertight_and_points_the_right_way(tmp_path):
    import trimesh

    for height in (2.0, -1.0):
        path = tmp_path / "c.stl"
        path.write_bytes(cone_stl(0.5, height, sections=64))
        mesh = trimesh.load(path)
        assert mesh.is_watertight and mesh.is_winding_consistent
        assert mesh.volume == pytest.approx(np.pi * 0.25 * abs(height) / 3, rel=0.01)
        assert mesh.volume > 0  # outward normals
        assert mesh.bounds[:, 2].tolist() == sorted([0.0, height])


def test_cone_files_are_written_beside_the_urdf(write, tmp_path):
    from conftest import assert_exit, run_cli

    src = write(SHAPES)
    out = tmp_path / "out" / "shapes.urdf"
    result = run_cli("compile", src, "-o", out)
    assert_exit(result, 0)
    ((_, mesh),) = [v for v in visuals(out.read_text(), "part") if v[1].tag == "mesh"]
    assert (out.parent / mesh.get("filename")).is_file()
    assert "1 polyline(s) have no URDF form" in result.stderr


def test_mesh_reference_resolves_from_the_output_folder(write, tmp_path):
    import yourdfpy

    mesh_file = tmp_path / "parts" / "tip.stl"
    mesh_file.parent.mkdir()
    mesh_file.write_bytes(cone_stl(0.1, 0.3))
    src = write(
        "(base (children (tip)))\n"
        '(tip (parents (base)) (draw (mesh "../parts/tip.stl" (1 1 2))) (color (0 128 255)))',
        "prog/robot.lsp",
    )
    from robosim_cli.model.compile import compile_file

    out_dir = tmp_path / "build"
    out_dir.mkdir()
    compiled = compile_file(src, out_dir=out_dir)
    out = out_dir / "robot.urdf"
    out.write_text(compiled.urdf.text)
    ((_, mesh),) = visuals(compiled.urdf.text, "tip")
    assert mesh.get("scale") == "1 1 2"
    assert (out_dir / mesh.get("filename")).resolve() == mesh_file.resolve()
    urdf = yourdfpy.URDF.load(str(out))
    assert urdf.validate()
    assert len(urdf.scene.geometry) == 1


def test_missing_mesh_is_located(errors_of):
    ((line, col, msg),) = errors_of('(a (children (b)))\n(b (parents (a)) (draw (mesh "no.stl")))')
    assert (line, col) == (2, 24) and "mesh file not found" in msg


@pytest.mark.parametrize(
    "command, message",
    [
        ('(command "box" \'(0 0 0))', "two opposite corners"),
        ('(command "cylinder" \'(0 0 0) -1 2)', "radius must be a positive number"),
        ("(command \"line\" '(0 0 0) '(1 0 0))", 'must end with ""'),
        ('(command "sphere" "x" 1)', "expects a point"),
    ],
)
def test_bad_drawing_commands(errors_of, command, message):
    ((line, col, msg),) = errors_of(f"(a (children (b)))\n(b (parents (a)) (draw {command}))")
    assert (line, col) == (2, 24) and message in msg


def test_draw_that_is_not_a_drawing_suggests(errors_of):
    ((_, _, msg),) = errors_of('(a (children (b)))\n(b (parents (a)) (draw (comand "box")))')
    assert "did you mean 'command'" in msg
