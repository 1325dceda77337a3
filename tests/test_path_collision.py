"""robosim path: no collision missed between samples, closed meshes as solids, a
step IK can resolve, and the obstacles of --world drawn.

Expectations from outside robosim: the first contact of a bar swept into a thin
wall worked out by hand, coal run directly on the samples, trimesh's
watertightness, Pinocchio on the world file, the glTF validator.
"""

from __future__ import annotations

import math
import re

import coal
import numpy as np
import pinocchio as pin
import pytest
import trimesh
from conftest import assert_exit
from conftest import run_cli as run
from glb import Glb
from PIL import Image
from test_export import validate
from test_path import UR5, UR5_START, message_place, read_csv, start_q, tool_pose

# A bar 1 long, 0.05 square, from the joint (about z, at the origin, 1 rad/s) along x.
BAR_URDF = """<?xml version="1.0"?>
<robot name="bar">
  <link name="base"/>
  <link name="bar">
    <visual><origin xyz="0.5 0 0"/><geometry><box size="1 0.05 0.05"/></geometry></visual>
    <collision><origin xyz="0.5 0 0"/><geometry><box size="1 0.05 0.05"/></geometry></collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="bar"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
</robot>
"""
# A wall 1 cm thick across the bar's sweep: x in [-0.005, 0.005], y in [0.5, 0.7],
# z in [-0.1, 0.1]; and a pillar out of the bar's reach.
WALL_URDF = """<?xml version="1.0"?>
<robot name="walls">
  <link name="ground"/>
  <link name="wall"><collision><geometry><box size="0.01 0.2 0.2"/></geometry></collision></link>
  <link name="pillar"><collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
  <joint name="wall_place" type="fixed">
    <parent link="ground"/><child link="wall"/><origin xyz="0 0.6 0"/>
  </joint>
  <joint name="pillar_place" type="fixed">
    <parent link="ground"/><child link="pillar"/><origin xyz="-1.5 0.4 0.1" rpy="0 0 0.5"/>
  </joint>
</robot>
"""
HALF_WIDTH = 0.025  # the bar's
WALL_NEAR = (0.005, 0.5)  # the wall's corner the bar's leading face meets first


def first_contact_angle() -> float:
    """The bar turning anticlockwise: its leading face is the line n . p = 0.025, n =
    (-sin a, cos a); it meets the wall's corner (0.005, 0.5) first (the corner at
    y = 0.7 needs a larger angle, the bar's far end passes beyond the wall), when
    0.5 cos a - 0.005 sin a = 0.025."""
    x, y = WALL_NEAR
    return math.acos(HALF_WIDTH / math.hypot(x, y)) - math.atan2(x, y)


def bar_hits_wall(angle: float) -> bool:
    """coal, directly: the bar at `angle` against the wall."""
    bar = coal.Box(1, 0.05, 0.05)
    rotation = pin.utils.rotate("z", angle)
    bar_pose = coal.Transform3s(rotation, rotation @ np.array([0.5, 0, 0]))
    wall_pose = coal.Transform3s(np.eye(3), np.array([0, 0.6, 0]))
    result = coal.CollisionResult()
    coal.collide(
        bar, bar_pose, coal.Box(0.01, 0.2, 0.2), wall_pose, coal.CollisionRequest(), result
    )
    return result.isCollision()


@pytest.fixture
def bar(tmp_path):
    (tmp_path / "bar.urdf").write_text(BAR_URDF)
    (tmp_path / "walls.urdf").write_text(WALL_URDF)
    return tmp_path / "bar.urdf", tmp_path / "walls.urdf"


@pytest.mark.parametrize("step", ["0.5", "1.3", "1e9"])
def test_a_thin_wall_between_two_samples_is_hit_at_any_step(tmp_path, bar, step):
    urdf, world = bar
    sweep = ["--frame", "bar", "--via-joints", "j=180", "--step", step, "--max-jump", "180"]
    out = tmp_path / "p.csv"
    assert_exit(run("path", urdf, *sweep, "-o", out), 0)  # no --world: nothing to hit
    _, table = read_csv(out)
    angles = np.radians(table[:, 1])
    # the samples themselves are all clear of the wall: only the motion hits it
    assert not any(bar_hits_wall(a) for a in angles)
    contact = first_contact_angle()
    assert bar_hits_wall(contact + 1e-4) and not bar_hits_wall(contact - 1e-4)
    result = run("path", urdf, *sweep, "--world", world, "--check", "-o", tmp_path / "no.csv")
    assert_exit(result, 1)
    assert not (tmp_path / "no.csv").exists()
    assert "error: path check failed: collision at t=" in result.stderr
    assert f"link 'bar' touches obstacle 'wall' (--world {world})" in result.stderr
    t, sample = message_place(result.stderr, "collision")
    later = int(np.flatnonzero(angles > contact)[0])
    assert sample == later
    assert f"between samples {later - 1} and {later}," in result.stderr
    # j alone, at 1 rad/s: the time is the angle. Never late; early by at most the
    # gap a near miss is counted within (1/1000 of the step's motion, here up to pi m)
    assert contact - 0.01 <= t <= contact + 5e-4
    if step == "0.5":
        assert t == pytest.approx(contact, abs=2e-3)


@pytest.mark.parametrize("step", ["0.01", "1e9"])
def test_a_sweep_that_stops_short_of_the_wall_passes(bar, step):
    urdf, world = bar
    # the bar's leading face reaches the wall's corner at 86.6 deg
    stop = math.degrees(first_contact_angle()) - 1
    result = run(
        "path", urdf, "--frame", "bar", "--via-joints", f"j={stop}", "--step", step,
        "--max-jump", "180", "--world", world, "--check",
    )  # fmt: skip
    assert_exit(result, 0)
    assert "every check passed" in result.stdout


def test_the_first_contact_is_found_from_the_far_side_too(bar):
    """Swinging back, clockwise from 180 deg, the bar meets the wall's other face
    (x = -0.005): mirrored in x (the wall is symmetric), it is the sweep from 0
    anticlockwise, so the contact comes after the same time."""
    urdf, world = bar
    result = run(
        "path", urdf, "--frame", "bar", "-j", "j=180", "--via-joints", "j=0",
        "--step", "0.7", "--max-jump", "180", "--world", world, "--check",
    )  # fmt: skip
    assert_exit(result, 1)
    t, _ = message_place(result.stderr, "collision")
    assert t == pytest.approx(first_contact_angle(), abs=3e-3)


def test_a_flat_mesh_obstacle_is_hit_too(tmp_path, bar):
    """A sheet (two triangles in the plane x = 0, no convex hull to be had) across
    the sweep: the bar's leading face meets its edge x = 0 at y = 0.5 when
    0.5 cos a = 0.025."""
    urdf, _ = bar
    sheet = trimesh.Trimesh(
        [[0, 0.5, -0.1], [0, 0.7, -0.1], [0, 0.7, 0.1], [0, 0.5, 0.1]], [[0, 1, 2], [0, 2, 3]]
    )
    sheet.export(tmp_path / "sheet.stl")
    world = tmp_path / "sheet.urdf"
    world.write_text(
        '<robot name="sheets"><link name="sheet"><collision><geometry>'
        '<mesh filename="sheet.stl"/></geometry></collision></link></robot>'
    )
    result = run(
        "path", urdf, "--frame", "bar", "--via-joints", "j=180", "--step", "0.5",
        "--max-jump", "180", "--world", world, "--check",
    )  # fmt: skip
    assert_exit(result, 1)
    assert "link 'bar' touches obstacle 'sheet'" in result.stderr
    t, _ = message_place(result.stderr, "collision")
    assert t == pytest.approx(math.acos(HALF_WIDTH / 0.5), abs=2e-3)


# The arm turns about z (j, 1 rad/s) and slides along its x (slide, 0..1): a ball of
# radius 0.05 on the slider. At slide = 0.9 the ball runs on a circle of 0.9.
SLIDER_URDF = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="arm"/>
  <link name="slider"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="arm"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_a_prismatic_joint_lengthens_the_lever_of_the_joints_before_it(tmp_path):
    """The ball's lever about j is the slide's 0.9, not its own 0.05: one step of
    180 deg still meets the wall across x = 0 (from y = 0.8 to 1.0), when the
    ball's centre is 0.05 from its face x = 0.005: 0.9 cos a = 0.055."""
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(SLIDER_URDF)
    world = tmp_path / "wall.urdf"
    world.write_text(WALL_URDF.replace('xyz="0 0.6 0"', 'xyz="0 0.9 0"'))
    result = run(
        "path", urdf, "--frame", "slider", "-j", "slide=0.9", "--via-joints", "j=180",
        "--step", "1e9", "--max-jump", "180", "--world", world, "--check",
    )  # fmt: skip
    assert_exit(result, 1)
    assert "link 'slider' touches obstacle 'wall'" in result.stderr
    assert "between samples 0 and 1," in result.stderr  # one step: the ends are clear
    t, _ = message_place(result.stderr, "collision")
    contact = math.acos(0.055 / 0.9)
    assert contact - 0.01 <= t <= contact + 5e-4


# -- closed meshes are solids -------------------------------------------------------

# A ball of radius 0.1 at 0.5 along the arm, which turns about z at the origin.
BALL_URDF = """<?xml version="1.0"?>
<robot name="ball">
  <link name="base"/>
  <link name="arm">
    <collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def crate_world(shape: str) -> str:
    """A crate 0.8 on a side centred on the ball at home: the ball, 0.3 from its
    walls, stays inside while the arm turns 10 deg (its centre moves 0.087)."""
    return (
        '<?xml version="1.0"?><robot name="crates"><link name="ground"/>'
        f'<link name="crate"><collision><geometry>{shape}</geometry></collision></link>'
        '<joint name="place" type="fixed"><parent link="ground"/><child link="crate"/>'
        '<origin xyz="0.5 0 0"/></joint></robot>'
    )


def test_a_link_inside_a_closed_mesh_obstacle_touches_it(tmp_path):
    cube = trimesh.creation.box((0.8, 0.8, 0.8))
    assert cube.is_watertight
    cube.export(tmp_path / "cube.stl")
    lidless = trimesh.Trimesh(cube.vertices, cube.faces[2:])  # two triangles off
    assert not lidless.is_watertight
    lidless.export(tmp_path / "lidless.stl")
    urdf = tmp_path / "ball.urdf"
    urdf.write_text(BALL_URDF)
    results = {}
    for name, shape in [
        ("box", '<box size="0.8 0.8 0.8"/>'),
        ("mesh", '<mesh filename="cube.stl"/>'),
        ("open", '<mesh filename="lidless.stl"/>'),
    ]:
        world = tmp_path / f"{name}.urdf"
        world.write_text(crate_world(shape))
        results[name] = run(
            "path", urdf, "--frame", "arm", "--via-joints", "j=10", "--world", world, "--check"
        )
    for name in ("box", "mesh"):
        assert_exit(results[name], 1)
        assert (
            "error: path check failed: collision at t=0 s, sample 0 (the start): link 'arm' "
            "touches obstacle 'crate'"
        ) in results[name].stderr
    # the same count: every step touches
    count = re.compile(r"\((\d+) in all\)")
    assert count.findall(results["mesh"].stderr) == count.findall(results["box"].stderr)
    # an open mesh is a surface: the ball inside touches none of its triangles
    assert_exit(results["open"], 0)
    assert "every check passed" in results["open"].stdout


# base holds a shape 0.4 on a side centred at (0, 1, 0); link2's ball (radius 0.05,
# at its joint, 1 along link1) is at (1, 0, 0) at home, at (0, 1, 0) with j1 = 90.
SELF_URDF = """<?xml version="1.0"?>
<robot name="nest">
  <link name="base">
    <collision><origin xyz="0 1 0"/><geometry>{shape}</geometry></collision>
  </link>
  <link name="link1"/>
  <link name="link2"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_a_link_inside_another_links_closed_mesh_is_a_self_collision(tmp_path):
    trimesh.creation.box((0.4, 0.4, 0.4)).export(tmp_path / "shell.stl")
    results = {}
    for name, shape in [
        ("box", '<box size="0.4 0.4 0.4"/>'),
        ("mesh", '<mesh filename="shell.stl"/>'),
    ]:
        urdf = tmp_path / f"{name}.urdf"
        urdf.write_text(SELF_URDF.format(shape=shape))
        # the ball starts inside the shape and stays there (it turns about its centre)
        results[name] = run(
            "path", urdf, "--frame", "link2", "-j", "j1=90", "--via-joints", "j2=30", "--check"
        )
    for result in results.values():
        assert_exit(result, 1)
        assert (
            "error: path check failed: self-collision at t=0 s, sample 0 (the start): links "
            "'base' and 'link2' touch"
        ) in result.stderr
        assert "already touch at home" not in result.stderr  # apart at home: checked


def test_closed_is_trimeshs_watertight():
    from robosim_cli.motion.solids import is_closed

    meshes = [
        trimesh.creation.box((1, 2, 3)),
        trimesh.creation.icosphere(2),
        trimesh.creation.annulus(0.2, 0.5, 0.3),  # closed, not convex: a hole through it
        trimesh.creation.cylinder(0.3, 1.0),
    ]
    open_box = trimesh.creation.box((1, 1, 1))
    meshes.append(trimesh.Trimesh(open_box.vertices, open_box.faces[1:]))
    torn = trimesh.creation.icosphere(1)
    meshes.append(trimesh.Trimesh(torn.vertices, torn.faces[:-3]))
    verdicts = [is_closed(np.asarray(m.vertices), np.asarray(m.faces)) for m in meshes]
    assert verdicts == [m.is_watertight for m in meshes]
    assert verdicts == [True, True, True, True, False, False]


def test_inside_a_closed_mesh_that_is_not_convex(tmp_path):
    """An annulus: a point in its hole is outside it (the convex hull would hold it),
    a point in its ring inside; trimesh's `contains` agrees."""
    from robosim_cli.motion.solids import Surface

    ring = trimesh.creation.annulus(0.2, 0.5, 0.3)
    surface = Surface(np.asarray(ring.vertices, float), np.asarray(ring.faces))
    rng = np.random.default_rng(3)
    points = np.vstack(
        [[[0, 0, 0], [0.35, 0, 0], [0, -0.35, 0.1], [0.6, 0, 0]], rng.uniform(-0.6, 0.6, (200, 3))]
    )
    expected = ring.contains(points)
    assert [surface.contains(p) for p in points] == expected.tolist()
    assert expected[:4].tolist() == [False, True, True, False]


# -- a step IK can resolve ---------------------------------------------------------


def test_a_tiny_step_gives_samples_at_distinct_times(tmp_path):
    """A line of 1e-5 at --step 1e-7: 100 steps, each sample solved to within a tenth
    of the step (IK's 1e-6 would leave the frame where it was for ten samples)."""
    a = tool_pose(start_q()).translation
    b = a + np.array([1e-5, 0, 0])
    out = tmp_path / "tiny.csv"
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START,
        "--via", " ".join(repr(float(c)) for c in b), "--step", "1e-7", "-o", out,
    )  # fmt: skip
    assert_exit(result, 0)
    _, table = read_csv(out)
    assert len(table) == 101
    assert np.all(np.diff(table[:, 0]) > 0)  # no two samples share a time stamp
    # each sample where the line puts it: a + k/100 (b - a), to within 1e-8
    along = a + np.linspace(0, 1, 101)[:, None] * (b - a)
    for row, expected in zip(table, along):
        np.testing.assert_allclose(tool_pose(np.radians(row[1:7])).translation, expected, atol=1e-8)


def test_a_step_below_what_doubles_resolve_is_refused(tmp_path):
    """A robot 5 km long: a pose is known to about 1e-12 m; --step 2e-9 is too small,
    and the error says the floor (1e-12 of the size)."""
    urdf = tmp_path / "long.urdf"
    urdf.write_text(
        '<robot name="long"><link name="base"/><link name="arm"/><link name="tip"/>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="arm"/>'
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="t" type="fixed"><parent link="arm"/><child link="tip"/>'
        '<origin xyz="5000 0 0"/></joint></robot>'
    )
    move = ["--frame", "tip", "--via-joints", "j=1e-9"]  # the tip moves 8.7e-8 m
    result = run("path", urdf, *move, "--step", "2e-9")
    assert_exit(result, 1)
    size = 5000.0  # the diagonal of the box around the frame origins: (0,0,0) .. (5000,0,0)
    assert (
        f"error: --step 2e-09 is below what IK resolves on this robot (its size is "
        f"{size:.4g} m): give at least {1e-12 * size:.3g}"
    ) in result.stderr
    assert_exit(run("path", urdf, *move, "--step", "1e-8"), 0)


# -- the obstacles drawn -----------------------------------------------------------


def test_the_glb_holds_the_obstacles_named_after_their_links(tmp_path, bar):
    urdf, world = bar
    out, gltf_out = tmp_path / "p.glb", tmp_path / "p.gltf"
    result = run(
        "path", urdf, "--frame", "bar", "--via-joints", "j=60", "--world", world,
        "-o", out, "-o", gltf_out,
    )  # fmt: skip
    assert_exit(result, 0)
    assert f"the obstacles of {world} under node 'obstacles'" in result.stderr
    for report in validate(out, gltf_out):
        assert report["errors"] == 0 and report["warnings"] == 0, report
    glb = Glb(out)
    nodes = glb.json["nodes"]
    group = glb.node("obstacles")
    children = [nodes[i]["name"] for i in group["children"]]
    assert children == ["ground", "wall", "pillar"]  # the world file's links
    assert nodes.index(group) in glb.json["scenes"][0]["nodes"]
    model = pin.buildModelFromUrdf(str(world))
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    for name in ("wall", "pillar"):
        expected = data.oMf[model.getFrameId(name)].homogeneous
        np.testing.assert_allclose(glb.node_matrix(name), expected, atol=1e-6)
    # the wall's mesh is its box: 0.01 x 0.2 x 0.2 about its origin
    (prim,) = glb.primitives("wall")
    vertices = glb.accessor(prim["attributes"]["POSITION"])
    np.testing.assert_allclose(vertices.max(axis=0), [0.005, 0.1, 0.1], atol=1e-6)
    np.testing.assert_allclose(vertices.min(axis=0), [-0.005, -0.1, -0.1], atol=1e-6)
    # the robot's links are still nodes of their own, animated
    assert glb.node("bar") in nodes and "animations" in glb.json


def amber(image: np.ndarray) -> np.ndarray:
    """Pixels of the obstacles' colour (0.93, 0.69, 0.13), however shaded: red
    strong, green about three quarters of it, blue low."""
    r, g, b = (image[..., c].astype(float) for c in range(3))
    return (r > 60) & (g > 0.55 * r) & (g < 0.9 * r) & (b < 0.4 * r)


def test_the_figure_draws_the_obstacles(tmp_path, bar):
    urdf, _ = bar
    world = tmp_path / "wall.urdf"
    text = re.sub(r'\s*<link name="pillar">.*?</link>', "", WALL_URDF)
    world.write_text(re.sub(r'\s*<joint name="pillar_place".*?</joint>', "", text, flags=re.S))
    assert "pillar" not in world.read_text() and "wall_place" in world.read_text()
    with_world, without = tmp_path / "w.png", tmp_path / "nw.png"
    move = ["--frame", "bar", "--via-joints", "j=60"]
    result = run("path", urdf, *move, "--world", world, "--render", with_world)
    assert_exit(result, 0)
    assert f"with the frame's trace and the obstacles of {world}" in result.stderr
    assert_exit(run("path", urdf, *move, "--render", without), 0)
    a = np.asarray(Image.open(with_world).convert("RGB"))
    b = np.asarray(Image.open(without).convert("RGB"))
    assert a.shape == b.shape == (800, 1600, 3)
    assert not amber(b).any()
    for row in range(2):  # in every viewport of both rows
        for col in range(4):
            assert amber(a[row * 400 : (row + 1) * 400, col * 400 : (col + 1) * 400]).sum() > 20
    # the start's top view (x right, y up): the bar lies along x from the origin at
    # y = 0, the wall across x = 0 from y = 0.5 to 0.7: at the bar's left end, above it
    tile = a[:400, :400].astype(float)
    wall = np.argwhere(amber(a[:400, :400]))
    grey = (tile.std(axis=2) < 3) & (np.abs(tile.mean(axis=2) - 160) < 12)  # the bar's grey
    rod = np.argwhere(grey)
    assert len(rod) > 200
    assert abs(wall[:, 1].mean() - rod[:, 1].min()) < 6
    assert wall[:, 0].max() < rod[:, 0].min()
    height = wall[:, 0].max() - wall[:, 0].min()  # 0.2 tall against the bar's 1 long
    assert height == pytest.approx(0.2 * (rod[:, 1].max() - rod[:, 1].min()), rel=0.15)


# A bar 0.8 long, 0.05 square, from 0.2 to 1.0 along x of its joint (z, 50 rad/s), and
# a shelf whose underside (z = 0.1135 - 0.173 / 2 = 0.027) lies 2 mm over the bar's
# top (z = 0.025), across the bar's sweep at y = 0.6.
NEAR_BAR_URDF = """<robot name="near">
  <link name="base"/>
  <link name="bar"><collision><origin xyz="0.6 0 0"/><geometry><box size="0.8 0.05 0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="bar"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="50"/></joint>
</robot>
"""
SHELF_URDF = """<robot name="shelf">
  <link name="shelf"><collision><origin xyz="0 0.6 0.1135"/><geometry><box size="0.3 0.3 0.173"/></geometry></collision></link>
</robot>
"""
CLEARANCE = 0.1135 - 0.173 / 2 - 0.025


def test_a_near_miss_within_the_steps_travel_says_how_close_not_touches(tmp_path):
    urdf, world = tmp_path / "near.urdf", tmp_path / "shelf.urdf"
    urdf.write_text(NEAR_BAR_URDF)
    world.write_text(SHELF_URDF)
    assert CLEARANCE == pytest.approx(0.002)
    move = ["--frame", "bar", "--via-joints", "j1=180", "--max-jump", "200", "--world", world]
    fine = run("path", urdf, *move, "--check", "--step", "0.01")
    assert_exit(fine, 0)
    assert "every check passed" in fine.stdout
    coarse = run("path", urdf, *move, "--check", "--step", "10")
    assert_exit(coarse, 1)
    assert "touches" not in coarse.stderr
    found = re.search(
        r"link 'bar' comes within ([0-9.e+-]+) mm of obstacle 'shelf' \(--world .*\), "
        r"closer than the check can prove clear at --step 10 m \(a smaller --step decides\)",
        coarse.stderr,
    )
    assert found, coarse.stderr
    # one step of pi rad: the bar's points move at most pi * (0.6 + the half diagonal
    # of its box) over it, and a near miss within 1/1000 of that counts
    travel_gap = 1e-3 * math.pi * (0.6 + math.sqrt(0.4**2 + 2 * 0.025**2))
    distance = float(found.group(1)) * 1e-3
    assert CLEARANCE * 0.99 <= distance <= travel_gap * 1.01


def test_a_second_world_is_a_usage_error(tmp_path, bar):
    urdf, world = bar
    result = run(
        "path", urdf, "--frame", "bar", "--via-joints", "j=10", "--world", world, "--world", world
    )
    assert_exit(result, 2)
    assert "'--world'" in result.stderr and "given 2 times" in result.stderr


def test_a_world_with_no_collision_geometry_left_is_an_error(tmp_path, bar):
    urdf, _ = bar
    world = tmp_path / "broken.urdf"
    world.write_text(
        """<robot name="broken">
  <link name="shelf"><collision><geometry><mesh filename="nowhere.stl"/></geometry></collision></link>
  <link name="post"><collision><geometry><sphere radius=" "/></geometry></collision></link>
  <joint name="f" type="fixed"><parent link="shelf"/><child link="post"/></joint>
</robot>
"""
    )
    for check in (["--check"], []):
        result = run(
            "path", urdf, "--frame", "bar", "--via-joints", "j=10", "--world", world, *check
        )
        assert_exit(result, 1)
        assert "collision mesh(es) not found (link shelf: nowhere.stl)" in result.stderr
        assert "unreadable numbers left out of the collision checks: link post" in result.stderr
        assert "nothing of the world can be checked" in result.stderr
        assert "every check passed" not in result.stdout


def test_world_nodes_named_as_robot_nodes_get_a_suffix(tmp_path):
    robot = tmp_path / "arm.urdf"
    robot.write_text(BAR_URDF)  # links base and bar
    world = tmp_path / "clash.urdf"
    boxes = {"base": -0.6, "obstacles": -0.8, "trace": -1.0}
    links = "".join(
        f'<link name="{n}"><collision><origin xyz="0 {y} 0"/><geometry><box size="0.1 0.1 0.1"/>'
        "</geometry></collision></link>"
        for n, y in boxes.items()
    )
    joints = "".join(
        f'<joint name="f{n}" type="fixed"><parent link="base"/><child link="{n}"/></joint>'
        for n in ("obstacles", "trace")
    )
    world.write_text(f'<robot name="clash">{links}{joints}</robot>')
    out = tmp_path / "p.glb"
    assert_exit(
        run("path", robot, "--frame", "bar", "--via-joints", "j=10", "--world", world, "-o", out), 0
    )
    glb = Glb(out)
    names = [n.get("name") for n in glb.json["nodes"]]
    assert len(names) == len(set(names)), names
    group = glb.node("obstacles")
    children = {glb.json["nodes"][c]["name"] for c in group["children"]}
    assert children == {"base (world)", "obstacles (world)", "trace (world)"}
    assert glb.primitives("trace")[0]["mode"] == 3  # the robot's trace kept its name
    for name, y in boxes.items():  # each at its place, with its box
        matrix = glb.node_matrix(f"{name} (world)")
        (prim,) = glb.primitives(f"{name} (world)")
        centre = glb.accessor(prim["attributes"]["POSITION"]).mean(axis=0)
        assert matrix[:3, :3] @ centre + matrix[:3, 3] == pytest.approx([0, y, 0], abs=1e-6)
