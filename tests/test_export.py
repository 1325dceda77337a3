"""robosim export: GLB nodes and transforms, box corners, animations, series, errors."""

from __future__ import annotations

import json
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import ROBOTS, ROOT, assert_exit, paper_robot_by_hand, urdf_joints, urdf_origin
from conftest import run_cli as run
from glb import Glb

from robosim_cli.sources.robot_source import bundled_robots

PAPER = ROBOTS / "paper_robot.lsp"
BOX_CORNERS = {"robot": (2, 3, 0.5), "arm3": (1, 5, 0.5), "arm4": (1, 5, 0.5)}


def mesh_file(urdf: Path, filename: str) -> Path:
    """A package:// mesh name of an example-robot-data URDF as the installed file:
    package://NAME/... (or package:///NAME/...) names share/NAME/..."""
    share = next(p for p in urdf.parents if p.name == "share")
    assert filename.startswith("package://"), filename
    return share / filename[len("package://") :].lstrip("/")


def corners(size) -> np.ndarray:
    sx, sy, sz = size
    return np.array([[x, y, z, 1.0] for x in (0, sx) for y in (0, sy) for z in (0, sz)])


def test_glb_nodes_are_links_posed_by_the_placement_rules(tmp_path):
    out = tmp_path / "pose.glb"
    result = run("export", PAPER, "-j", "arm1=45,arm3=-30", "-o", out)
    assert_exit(result, 0)
    glb = Glb(out)
    expected = paper_robot_by_hand(45, 0, -30)
    assert [n["name"] for n in glb.json["nodes"]] == ["robot", "arm1", "arm2", "arm3", "arm4"]
    for name, m in expected.items():
        np.testing.assert_allclose(glb.node_matrix(name), m, atol=1e-6)
    # Box vertices, posed into the world, are exactly D_O applied to the drawn corners.
    for name, size in BOX_CORNERS.items():
        (prim,) = glb.primitives(name)
        local = glb.accessor(prim["attributes"]["POSITION"]).astype(float)
        world = local @ glb.node_matrix(name)[:3, :3].T + glb.node_matrix(name)[:3, 3]
        want = (expected[name] @ corners(size).T).T[:, :3]
        assert len(world) == 8
        got = sorted(map(tuple, np.round(world, 5)))
        assert got == sorted(map(tuple, np.round(want, 5)))


def test_colours_become_materials(tmp_path, write):
    src = write(
        "(a (children (b)) (a-kind-of (box0)) (width 1) (length 1) (height 1) (color (1 0 0)))\n"
        "(b (parents (a)) (a-kind-of (sphere0)) (radius 0.5) (color (0 0 255 0.5)))"
    )
    out = tmp_path / "c.glb"
    assert run("export", src, "-o", out).exit_code == 0
    glb = Glb(out)
    mats = glb.json["materials"]
    colour = {
        n: mats[glb.primitives(n)[0]["material"]]["pbrMetallicRoughness"]["baseColorFactor"]
        for n in ("a", "b")
    }
    assert colour == {"a": [1, 0, 0, 1], "b": [0, 0, 1, 0.5]}
    assert mats[glb.primitives("b")[0]["material"]]["alphaMode"] == "BLEND"


def test_polylines_are_line_primitives_in_glb_and_left_out_of_stl(tmp_path, write):
    src = write(
        "(r (a-kind-of (rect)) (width 2) (height 1) (children (b)))\n"
        "(b (parents (r)) (a-kind-of (box0)) (width 1) (length 1) (height 1))"
    )
    out = tmp_path / "lines.glb"
    assert run("export", src, "-o", out).exit_code == 0
    glb = Glb(out)
    (prim,) = glb.primitives("r")
    assert prim["mode"] == 1  # LINES
    idx = glb.accessor(prim["indices"]).reshape(-1, 2)
    pts = glb.accessor(prim["attributes"]["POSITION"])
    assert len(idx) == 3  # Table 1's rect: an open polyline of 3 segments
    np.testing.assert_allclose(pts[0], [-1, -0.5, 0])
    result = run("export", src, "-o", tmp_path / "lines.stl")
    assert result.exit_code == 0 and "1 polyline(s) left out" in result.stderr


def test_stl_is_one_watertight_mesh(tmp_path, write):
    import trimesh

    src = write(
        "(base (a-kind-of (box0)) (width 1) (length 1) (height 0.2) (children (post)))\n"
        "(post (parents (base)) (a-kind-of (cyl)) (radius 0.1) (depth 1) (model_point (0.5 0.5 0.5))\n"
        "  (children (ball)))\n"
        "(ball (parents (post)) (a-kind-of (sphere0)) (radius 0.2) (model_point (0 0 1.5)) (children (tip)))\n"
        "(tip (parents (ball)) (a-kind-of (cone0)) (radius 0.1) (depth 0.3) (model_point (0 0 0.5)))"
    )
    for fmt in ("stl", "ply", "obj"):
        out = tmp_path / f"m.{fmt}"
        assert run("export", src, "-o", out, "--sections", "32").exit_code == 0
        mesh = trimesh.load(out, force="mesh")
        assert mesh.is_watertight, fmt
        assert len(mesh.split(only_watertight=True)) == 4
    # The box keeps its 8 corners exactly.
    mesh = trimesh.load(tmp_path / "m.stl")
    for corner in [(0, 0, 0), (1, 1, 0.2), (1, 0, 0.2)]:
        assert np.min(np.linalg.norm(mesh.vertices - corner, axis=1)) < 1e-6


def test_sections_control_tessellation(tmp_path, write):
    src = write("(a (a-kind-of (cyl)) (radius 1) (depth 1) (children (b)))\n(b (parents (a)))")
    counts = {}
    for n in (12, 96):
        out = tmp_path / f"c{n}.glb"
        assert run("export", src, "--sections", n, "-o", out).exit_code == 0
        glb = Glb(out)
        counts[n] = glb.json["accessors"][glb.primitives("a")[0]["attributes"]["POSITION"]]["count"]
    assert counts[96] > 6 * counts[12]


def test_sweep_animation_channels_and_keyframes(tmp_path):
    out = tmp_path / "sweep.glb"
    result = run(
        "export", PAPER, "--sweep", "arm1=0:90:7", "--sweep", "arm4=0:-60", "--fps", "12", "-o", out
    )
    assert result.exit_code == 0, result.output
    glb = Glb(out)
    (anim,) = glb.json["animations"]
    assert len(anim["channels"]) == 2 * 5  # translation + rotation per link
    assert {c["target"]["path"] for c in anim["channels"]} == {"translation", "rotation"}
    sampler = anim["samplers"][0]
    times = glb.accessor(sampler["input"])
    np.testing.assert_allclose(times, np.arange(7) / 12, atol=1e-7)
    # Keyframe k of arm4 is the pose at arm1 = 15k, arm4 = -10k.
    node = [n["name"] for n in glb.json["nodes"]].index("arm4")
    tr = next(c for c in anim["channels"] if c["target"] == {"node": node, "path": "translation"})
    keys = glb.accessor(anim["samplers"][tr["sampler"]]["output"])
    assert keys.shape == (7, 3)
    for k in range(7):
        np.testing.assert_allclose(
            keys[k], paper_robot_by_hand(15 * k, 0, 0, -10 * k)["arm4"][:3, 3], atol=1e-5
        )


def test_numbered_series(tmp_path):
    pattern = tmp_path / "frames" / "pose_%03d.stl"
    result = run("export", PAPER, "--sweep", "arm4=0:90:4", "-o", pattern)
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (tmp_path / "frames").iterdir()) == [
        f"pose_{k:03d}.stl" for k in range(4)
    ]


def test_part_and_from(tmp_path):
    out = tmp_path / "part.glb"
    assert run("export", PAPER, "--part", "arm3", "-j", "arm1=30", "-o", out).exit_code == 0
    glb = Glb(out)
    assert [n["name"] for n in glb.json["nodes"]] == ["arm3"]
    np.testing.assert_allclose(glb.node_matrix("arm3"), np.eye(4), atol=1e-7)  # its own frame
    out = tmp_path / "from.glb"
    assert run("export", PAPER, "--from", "arm2", "-j", "arm1=30", "-o", out).exit_code == 0
    glb = Glb(out)
    assert [n["name"] for n in glb.json["nodes"]] == ["arm2", "arm3", "arm4"]
    np.testing.assert_allclose(glb.node_matrix("arm4"), paper_robot_by_hand(30)["arm4"], atol=1e-6)


def test_urdf_robot_exports_its_real_meshes_with_colours(tmp_path):
    import trimesh

    path = bundled_robots()["talos_full_v2"]
    out = tmp_path / "talos.glb"
    result = run("export", "talos_full_v2", "-o", out)
    assert_exit(result, 0)
    glb = Glb(out)
    # What to expect, read from the installed URDF and its mesh files.
    root = ET.parse(path).getroot()
    named = {
        m.get("name"): m.find("color").get("rgba")
        for m in root.findall("material")
        if m.find("color") is not None
    }
    with_visual, meshes, colours = set(), {}, {}
    for link in root.findall("link"):
        name = link.get("name")
        for visual in link.findall("visual"):
            with_visual.add(name)
            material = visual.find("material")
            if material is not None:
                own = material.find("color")
                rgba = own.get("rgba") if own is not None else named.get(material.get("name"))
                if rgba:
                    colours.setdefault(name, set()).add(tuple(float(v) for v in rgba.split()))
            element = visual.find("geometry/mesh")
            if element is not None:
                mesh = trimesh.load(mesh_file(path, element.get("filename")), force="mesh")
                scale = [float(v) for v in (element.get("scale") or "1 1 1").split()]
                local = np.asarray(mesh.vertices) * (scale * 3 if len(scale) == 1 else scale)
                m = urdf_origin(visual.find("origin"))
                meshes.setdefault(name, []).append(local @ m[:3, :3].T + m[:3, 3])
    assert len(meshes) > 1 and colours
    nodes = {n["name"]: n for n in glb.json["nodes"] if "mesh" in n}
    assert set(nodes) == with_visual  # every link that has a visual, meshes found
    for name, parts in meshes.items():
        # The node's vertices (in the link frame) span the mesh files' vertices, placed
        # by the visual origin and scale: the real meshes, not placeholders.
        got = np.concatenate(
            [glb.accessor(p["attributes"]["POSITION"]) for p in glb.primitives(name)]
        )
        want = np.concatenate(parts)
        np.testing.assert_allclose(got.min(axis=0), want.min(axis=0), atol=1e-5, err_msg=name)
        np.testing.assert_allclose(got.max(axis=0), want.max(axis=0), atol=1e-5, err_msg=name)
    materials = glb.json["materials"]
    for name, rgba in colours.items():
        used = {
            tuple(materials[p["material"]]["pbrMetallicRoughness"]["baseColorFactor"])
            for p in glb.primitives(name)
        }
        assert used == rgba, name  # the URDF's material colour (FlatBlack, ...)


@pytest.mark.parametrize(
    "args, code, message",
    [
        (["-o", "{tmp}/x.fbx"], 1, "unknown format .fbx"),
        (["-o", "{tmp}/file.txt/x.glb"], 1, "cannot write"),
        (["--part", "arm3", "--from", "arm2", "-o", "{tmp}/x.glb"], 2, "not both"),
        (["--sweep", "arm1=0:90", "-o", "{tmp}/x.stl"], 2, "numbered name"),
        (["--sweep", "arm1=0:x", "-o", "{tmp}/x.glb"], 2, "must be finite numbers"),
        (["--sweep", "arm1=0:400", "-o", "{tmp}/x.glb"], 1, "outside its limits"),
        (["--sweep", "arm1=0:90:5", "--sweep", "arm2=0:9:6", "-o", "{tmp}/x.glb"], 1, "same steps"),
        (["-o", "{tmp}/p_%02d.glb"], 2, "needs --sweep"),
        (["--part", "arm9", "-o", "{tmp}/x.glb"], 1, "unknown link 'arm9'"),
    ],
)
def test_export_errors(tmp_path, args, code, message):
    (tmp_path / "file.txt").write_text("a file, not a folder")
    result = run("export", PAPER, *[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert result.exit_code == code, result.output
    assert message in result.output
    assert not list(tmp_path.glob("*.glb")) and not list(tmp_path.glob("*.tmp"))


def test_empty_scene_is_an_error(tmp_path, write):
    src = write("(a (children (b)))\n(b (parents (a)))")
    result = run("export", src, "-o", tmp_path / "e.glb")
    assert result.exit_code == 1 and "nothing to draw" in result.stderr
    assert not (tmp_path / "e.glb").exists()


# -- the Khronos glTF Validator --------------------------------------------------------

VALIDATOR = ROOT / "tests" / "js"


def validate(*paths: Path) -> list[dict]:
    """Reports of the Khronos glTF Validator. It is part of the suite, never skipped:
    the README's test command installs it (npm ci --prefix tests/js) first."""
    node = shutil.which("node")
    if node is None:
        pytest.fail("node is not installed; the glTF validator needs it")
    if not (VALIDATOR / "node_modules" / "gltf-validator").is_dir():
        pytest.fail(
            "the glTF validator is not installed: run the README's test command, "
            "which starts with npm ci --prefix tests/js"
        )
    out = subprocess.run(
        [node, str(VALIDATOR / "validate.js"), *map(str, paths)],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    reports = [json.loads(line) for line in out.stdout.splitlines()]
    assert [r["file"] for r in reports] == [str(p) for p in paths]
    return reports


def test_every_glb_passes_the_khronos_validator(tmp_path, write):
    lines = write(
        "(r (a-kind-of (rect)) (width 2) (height 1) (children (b)))\n"
        "(b (parents (r)) (a-kind-of (cone0)) (radius 0.3) (depth 1) (color (0 0 1 0.4)))"
    )
    ur5_first = next(
        j.get("name")
        for j in urdf_joints(bundled_robots()["ur5_robot"])
        if j.get("type") != "fixed"
    )
    files = {
        "pose.glb": [PAPER, "-j", "arm1=45"],
        "sweep.glb": [PAPER, "--sweep", "arm1=0:90:5"],
        "pose.gltf": [PAPER],
        "lines.glb": [lines],
        "talos.glb": ["talos_full_v2"],
        "ur5.glb": ["ur5_robot", "--sweep", f"{ur5_first}=0:90:4"],
        "scara.glb": [ROBOTS / "scara.lsp"],
    }
    for name, args in files.items():
        result = run("export", *args, "-o", tmp_path / name)
        assert_exit(result, 0)
    assert_exit(run("demo", "--out-dir", tmp_path / "demo"), 0)
    paths = [tmp_path / n for n in files] + [tmp_path / "demo" / "paper_robot.glb"]
    for report in validate(*paths):
        assert report["errors"] == 0, report
        assert report["warnings"] == 0, report


def test_dae_meshes_keep_their_colours(tmp_path):
    """ur5_robot's visuals are Collada files with their own materials and no URDF
    material: each link is drawn in the diffuse colours its .dae file names."""
    path = bundled_robots()["ur5_robot"]
    out = tmp_path / "ur5.glb"
    assert_exit(run("export", "ur5_robot", "-o", out), 0)
    glb = Glb(out)
    materials = glb.json["materials"]
    collada = "{http://www.collada.org/2005/11/COLLADASchema}"
    checked = 0
    for link in ET.parse(path).getroot().findall("link"):
        element = link.find("visual/geometry/mesh")
        if element is None or not element.get("filename", "").lower().endswith(".dae"):
            continue
        assert link.find("visual/material") is None  # the file's colours are the only ones
        dae = ET.parse(mesh_file(path, element.get("filename"))).getroot()
        named = [
            [float(v) for v in c.text.split()]
            for c in dae.iterfind(f".//{collada}effect//{collada}diffuse/{collada}color")
        ]
        assert named, link.get("name")
        used = [
            materials[p["material"]]["pbrMetallicRoughness"]["baseColorFactor"]
            for p in glb.primitives(link.get("name"))
        ]
        assert used, link.get("name")
        for colour in used:  # each one of the file's colours (GLB keeps them to 1/255)
            assert min(np.abs(np.subtract(colour, c)).max() for c in named) <= 1 / 255, (
                link.get("name"),
                colour,
                named,
            )
        checked += 1
    assert checked > 1


@pytest.mark.parametrize(
    "sweeps, message",
    [
        (["arm1=nan:1"], "finite numbers"),
        (["arm1=0:1:1"], "between 2 and"),
        (["arm1=0:1", "arm1=0:2"], "swept twice"),
    ],
)
def test_bad_sweeps_are_usage_errors(tmp_path, sweeps, message):
    args = [a for s in sweeps for a in ("--sweep", s)]
    result = run("export", PAPER, *args, "-o", tmp_path / "s.glb")
    assert result.exit_code == 2 and message in result.output
    result = run("export", PAPER, "--sweep", "arm1=0:1", "-j", "arm1=3", "-o", tmp_path / "s.glb")
    assert result.exit_code == 2 and "both swept and set" in result.output
    assert not (tmp_path / "s.glb").exists()
