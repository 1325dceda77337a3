"""robosim path: straight lines, timing by velocity limits, self-collisions and
obstacles at the right sample, GLB/CSV/npy outputs, located errors.

Expectations come from outside robosim: Pinocchio run directly on the URDF
files, velocity limits read from their XML, contact angles of spheres and boxes
worked out by hand.
"""

from __future__ import annotations

import csv
import io
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT, assert_exit
from conftest import run_cli as run
from glb import Glb
from test_export import validate

from robosim_cli.sources.robot_source import bundled_robots

UR5 = "ur5_robot"
# A pose of the UR5 away from its singularities (wrist_2 = 0 aligns the wrist axes).
UR5_START = "shoulder_lift_joint=-60,elbow_joint=60,wrist_1_joint=-90,wrist_2_joint=45"
UR5_JOINTS = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
]


def ur5_model() -> tuple[pin.Model, pin.Data]:
    model = pin.buildModelFromUrdf(str(bundled_robots()[UR5]))
    return model, model.createData()


def ur5_q(values_deg: dict[str, float]) -> np.ndarray:
    model, _ = ur5_model()
    q = pin.neutral(model)
    for name, deg in values_deg.items():
        q[model.joints[model.getJointId(name)].idx_q] = math.radians(deg)
    return q


def start_q() -> np.ndarray:
    return ur5_q({k: float(v) for k, v in (p.split("=") for p in UR5_START.split(","))})


def tool_pose(q: np.ndarray) -> pin.SE3:
    model, data = ur5_model()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId("tool0")].copy()


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(io.StringIO(path.read_text())))
    return rows[0], np.array([[float(c) for c in r] for r in rows[1:]])


def distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    d = b - a
    s = min(1.0, max(0.0, float((p - a) @ d / (d @ d))))
    return float(np.linalg.norm(p - (a + s * d)))


# -- straight lines ---------------------------------------------------------------------


def test_a_straight_segment_stays_on_the_line_with_slerped_orientation(tmp_path):
    start = tool_pose(start_q())
    a = start.translation
    b = a + np.array([-0.15, 0.2, -0.1])
    turn = pin.exp3(np.array([0.2, -0.3, 0.25]))  # about 25 degrees
    r_b = start.rotation @ turn
    rpy_b = np.degrees(pin.rpy.matrixToRpy(r_b))
    out = tmp_path / "line.npy"
    step, tolerance = 0.004, 1e-5
    via = " ".join(repr(float(c)) for c in b) + " " + " ".join(repr(float(x)) for x in rpy_b)
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START, "--via", via,
        "--step", step, "--tolerance", tolerance, "--check", "-o", out,
    )  # fmt: skip
    assert_exit(result, 0)
    table = np.load(out)
    assert table.shape[1] == 1 + 6 + 7
    model, data = ur5_model()
    fid = model.getFrameId("tool0")
    w = pin.log3(start.rotation.T @ r_b)
    # a rotation counts as its angle times the robot's size: the diagonal of the box
    # around every frame origin at home
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    origins = np.array([m.translation for m in data.oMf])
    size = np.linalg.norm(origins.max(axis=0) - origins.min(axis=0))
    length = max(np.linalg.norm(b - a), np.linalg.norm(w) * size)
    positions = []
    for row in table:
        q = row[1:7]  # ur5's q is its six joints in file order, radians
        pin.framesForwardKinematics(model, data, q)
        pose = data.oMf[fid]
        positions.append(pose.translation.copy())
        assert distance_to_segment(pose.translation, a, b) <= tolerance
        # the orientation is the slerp at the fraction of the way travelled
        s = float((pose.translation - a) @ (b - a) / ((b - a) @ (b - a)))
        expected = start.rotation @ pin.exp3(w * s)
        assert np.linalg.norm(pin.log3(expected.T @ pose.rotation)) < 1e-4
        # the pose columns are the frame's pose at that sample
        np.testing.assert_allclose(row[7:10], pose.translation, atol=1e-12)
    positions = np.array(positions)
    gaps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    assert gaps.max() <= step + 1e-6  # sampled every --step (or a little less)
    assert len(table) - 1 == math.ceil(length / step)
    np.testing.assert_allclose(positions[0], a, atol=1e-12)
    np.testing.assert_allclose(positions[-1], b, atol=1e-6)
    end = pin.SE3(r_b, b)
    pin.framesForwardKinematics(model, data, table[-1, 1:7])
    assert np.linalg.norm(pin.log6(data.oMf[fid].actInv(end)).vector) < 1e-5


def test_position_only_waypoints_and_a_deviation_halfway_between_samples(tmp_path):
    """A coarse --step: the samples are on the line, but q moving linearly between
    them bows the frame off it; the first point beyond --tolerance is reported."""
    a = tool_pose(start_q()).translation
    b = a + np.array([0.0, -0.4, -0.2])
    out = tmp_path / "coarse.npy"
    args = [
        "--via",
        " ".join(repr(float(c)) for c in b),
        "--step",
        "0.15",
        "--tolerance",
        "1e-4",
        "--max-jump",
        "90",
    ]
    result = run("path", UR5, "--frame", "tool0", "-j", UR5_START, *args, "-o", out)
    assert_exit(result, 0)
    assert "deviation at t=" in result.stderr and "halfway" in result.stderr
    table = np.load(out)
    model, data = ur5_model()
    fid = model.getFrameId("tool0")
    # the first interval whose midpoint is off the line by more than the tolerance
    first = None
    for k in range(1, len(table)):
        pin.framesForwardKinematics(model, data, table[k, 1:7])
        assert distance_to_segment(data.oMf[fid].translation, a, b) <= 1e-4
        mid = (table[k - 1, 1:7] + table[k, 1:7]) / 2
        pin.framesForwardKinematics(model, data, mid)
        d = distance_to_segment(data.oMf[fid].translation, a, b)
        if d > 1e-4 and first is None:
            first = (k, (table[k - 1, 0] + table[k, 0]) / 2, d)
    assert first is not None
    k, t, d = first
    assert f"deviation at t={t:.4g} s, sample {k}," in result.stderr
    assert f"is {d:.4g} m from the straight line" in result.stderr
    result = run("path", UR5, "--frame", "tool0", "-j", UR5_START, *args, "--check")
    assert_exit(result, 1)
    assert f"path check failed: deviation at t={t:.4g} s, sample {k}," in result.stderr


# -- timing -------------------------------------------------------------------------


TIMED_URDF = """<?xml version="1.0"?>
<robot name="timed">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="c"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="d"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"/>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1.5"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="a"/><child link="b"/><origin xyz="0.5 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="0.25"/>
  </joint>
  <joint name="wheel" type="continuous">
    <parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit effort="1" velocity="4"/>
  </joint>
  <joint name="follow" type="revolute">
    <parent link="c"/><child link="d"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-10" upper="10" effort="1" velocity="2"/>
    <mimic joint="turn" multiplier="3"/>
  </joint>
  <joint name="to_tip" type="fixed">
    <parent link="d"/><child link="tip"/><origin xyz="0.2 0 0"/>
  </joint>
</robot>
"""


def velocity_limits(urdf_text: str) -> dict[str, float]:
    root = ET.fromstring(urdf_text)
    return {
        j.get("name"): float(j.find("limit").get("velocity"))
        for j in root.findall("joint")
        if j.find("limit") is not None
    }


@pytest.mark.parametrize("speed", [1.0, 0.4])
def test_timing_respects_every_velocity_limit(tmp_path, speed):
    urdf = tmp_path / "timed.urdf"
    urdf.write_text(TIMED_URDF)
    limits = velocity_limits(TIMED_URDF)
    out = tmp_path / "timed.csv"
    result = run(
        "path", urdf, "--frame", "tip",
        "--via-joints", "turn=60,slide=0.3",
        "--via-joints", "wheel=400",  # more than a turn: linear in the value, never wrapped
        "--via-joints", "turn=-30,wheel=390,slide=0.8",
        "--speed", speed, "--check", "-o", out,
    )  # fmt: skip
    assert_exit(result, 0)
    header, table = read_csv(out)
    assert header[:4] == ["t [s]", "turn [deg]", "slide [m]", "wheel [deg]"]
    assert "follow" not in ",".join(header)  # a mimic follows its driver: no column
    t = table[:, 0]
    q = {
        "turn": np.radians(table[:, 1]),
        "slide": table[:, 2],
        "wheel": np.radians(table[:, 3]),
    }
    q["follow"] = 3 * q["turn"]  # the mimic moves three times as fast as its driver
    assert table[-1, 3] == pytest.approx(390) and table[:, 3].max() == pytest.approx(400)
    dt = np.diff(t)
    assert (dt > 0).all()
    ratios = np.array([np.abs(np.diff(q[n])) / dt / (limits[n] * speed) for n in limits]).T
    assert ratios.max() <= 1 + 1e-9  # no joint faster than its limit times --speed
    # and no slower than it could be: in every step some joint runs at its limit
    np.testing.assert_allclose(ratios.max(axis=1), 1.0, rtol=1e-9)
    # the mimic is the slowest joint while turn moves (3 x 1.5 rad/s > its own 2 rad/s)
    moving = np.abs(np.diff(q["turn"])) > 0
    assert (ratios[moving].argmax(axis=1) == list(limits).index("follow")).any()


def test_a_zero_velocity_limit_is_a_velocity_violation(tmp_path):
    urdf = tmp_path / "stuck.urdf"
    urdf.write_text(TIMED_URDF.replace('velocity="0.25"', 'velocity="0"'))
    move = ["--via-joints", "slide=0.5", "--step", "0.01"]  # 50 samples
    result = run("path", urdf, "--frame", "tip", *move)
    assert_exit(result, 0)
    # timed at 1 m/s (the rule for a zero limit), which breaks the limit at every step
    assert "warning: path: velocity limit at t=0..0.01 s, between samples 0 and 1" in (
        result.stderr
    )
    assert "slide moves at 1 m/s, over its limit 0 m/s (50 in all)" in result.stderr
    result = run("path", urdf, "--frame", "tip", *move, "--check")
    assert_exit(result, 1)
    assert "error: path check failed: velocity limit at t=0..0.01 s" in result.stderr


# -- collisions ----------------------------------------------------------------------

INERTIAL = '<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'

# A planar arm: a ball of radius 0.1 on the base at the origin; joint j1 (about z)
# at the origin; joint j2 (about z) 1 along link1's x; on link2 a ball of radius
# 0.1 at 0.9 along its x. base and link2 are not parent and child, so they are
# checked; at home the balls are 1.9 apart.
ARM_URDF = f"""<?xml version="1.0"?>
<robot name="arm">
  <link name="base">{INERTIAL}
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <link name="link1">{INERTIAL}</link>
  <link name="link2">{INERTIAL}
    <collision><origin xyz="0.9 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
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


def message_place(stderr: str, kind: str) -> tuple[float, int]:
    """(t, sample) of a violation: at a sample, or between two (the later one)."""
    match = re.search(
        rf"{kind} at t=([0-9.e+-]+) s, (?:sample ([0-9]+)|between samples [0-9]+ and ([0-9]+))",
        stderr,
    )
    assert match, stderr
    return float(match.group(1)), int(match.group(2) or match.group(3))


def test_folding_the_arm_into_itself_is_a_self_collision_at_the_right_sample(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(ARM_URDF)
    # link2's ball centre is at (1 + 0.9 cos q2, 0.9 sin q2): it touches the base's
    # ball when that is 0.2 from the origin, 1 + 0.81 + 1.8 cos q2 = 0.04.
    contact = math.degrees(math.acos((0.04 - 1.81) / 1.8))
    out = tmp_path / "fold.csv"
    fold = ["--via-joints", "j2=180"]
    result = run("path", urdf, "--frame", "link2", *fold, "-o", out)
    assert_exit(result, 0)
    _, table = read_csv(out)
    q2 = table[:, 2]
    first = int(np.flatnonzero(q2 > contact)[0])
    assert q2[first - 1] < contact < q2[first]
    t, sample = message_place(result.stderr, "self-collision")
    # found between the samples, at the time j2 (1 rad/s, alone) reaches the contact
    assert sample == first and t == pytest.approx(math.radians(contact), abs=1e-3)
    assert f"between samples {first - 1} and {first}," in result.stderr
    assert "links 'base' and 'link2' touch" in result.stderr
    assert f"({len(table) - first} in all)" in result.stderr
    result = run("path", urdf, "--frame", "link2", *fold, "--check", "-o", tmp_path / "no.csv")
    assert_exit(result, 1)
    assert "error: path check failed: self-collision at" in result.stderr
    assert message_place(result.stderr, "self-collision")[1] == first
    assert not (tmp_path / "no.csv").exists()  # a failed check writes nothing


def test_parent_and_child_links_are_not_checked(tmp_path):
    """j2's links overlap at its joint all the time (two boxes meeting there): no report."""
    box = '<collision><origin xyz="{x} 0 0"/><geometry><box size="1.2 0.2 0.2"/></geometry></collision>'
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        ARM_URDF.replace(f'<link name="link1">{INERTIAL}</link>', f'<link name="link1">{INERTIAL}{box.format(x=0.5)}</link>')
        .replace('<origin xyz="0.9 0 0"/><geometry><sphere radius="0.1"/>', '<origin xyz="0.5 0 0"/><geometry><box size="1.2 0.2 0.2"/>')
    )  # fmt: skip
    result = run("path", urdf, "--frame", "link2", "--via-joints", "j2=90", "--check")
    assert_exit(result, 0)
    assert "every check passed" in result.stdout


def test_pairs_touching_at_home_are_left_out_and_said(tmp_path):
    """base's ball grown to radius 2 holds link2's ball at home (1.9 away): the pair
    is not checked, and a note names it."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(ARM_URDF.replace('<sphere radius="0.1"/>', '<sphere radius="2"/>', 1))
    result = run("path", urdf, "--frame", "link2", "--via-joints", "j2=180", "--check")
    assert_exit(result, 0)
    assert (
        "note: 1 link pair(s) already touch at home and are not checked for "
        "self-collision: base/link2"
    ) in result.stderr


# An obstacle box 0.2 wide whose near face is the plane x = 0.1, for y from 1.8 to
# 2.0: link2's ball (centre 1.9 from the origin when j2 = 0) first touches that
# face when its centre is at x = 0.2, at j1 = acos(0.2 / 1.9).
WORLD_URDF = f"""<?xml version="1.0"?>
<robot name="world">
  <link name="ground"/>
  <link name="box">{INERTIAL}
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
  </link>
  <joint name="place" type="fixed">
    <parent link="ground"/><child link="box"/><origin xyz="0 1.9 0"/>
  </joint>
</robot>
"""
WORLD_PROGRAM = """
(box (a-kind-of (box0)) (width 0.2) (length 0.2) (height 0.2) (model_point (-0.1 1.8 -0.1)))
"""


@pytest.mark.parametrize("world_name", ["world.urdf", "world.lsp"])
def test_an_obstacle_in_the_way_is_found(tmp_path, world_name):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(ARM_URDF)
    world = tmp_path / world_name
    world.write_text(WORLD_URDF if world_name.endswith(".urdf") else WORLD_PROGRAM)
    contact = math.degrees(math.acos(0.2 / 1.9))
    out = tmp_path / "swing.csv"
    swing = ["--via-joints", "j1=120", "--world", world]
    result = run("path", urdf, "--frame", "link2", *swing, "-o", out)
    assert_exit(result, 0)
    _, table = read_csv(out)
    first = int(np.flatnonzero(table[:, 1] > contact)[0])
    t, sample = message_place(result.stderr, "collision")
    # j1 alone at its limit of 1 rad/s: the time is the angle in radians
    assert sample == first and t == pytest.approx(math.radians(contact), abs=1e-3)
    assert f"link 'link2' touches obstacle 'box' (--world {world})" in result.stderr
    result = run("path", urdf, "--frame", "link2", *swing, "--check")
    assert_exit(result, 1)
    assert "path check failed: collision at" in result.stderr


def test_a_ur5_line_through_a_box_hits_it(tmp_path):
    a = tool_pose(start_q()).translation
    b = a + np.array([0.0, -0.4, 0.0])
    middle = (a + b) / 2
    world = tmp_path / "table.lsp"
    lo = middle - 0.05
    world.write_text(
        f"(block (a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.1) "
        f"(model_point ({float(lo[0])!r} {float(lo[1])!r} {float(lo[2])!r})))"
    )
    out = tmp_path / "line.csv"
    via = " ".join(repr(float(c)) for c in b)
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START, "--via", via, "--world", world,
        "-o", out,
    )  # fmt: skip
    assert_exit(result, 0)
    _, table = read_csv(out)
    inside = np.flatnonzero(np.all(np.abs(table[:, 7:10] - middle) < 0.05, axis=1))
    t, sample = message_place(result.stderr, "collision")
    assert 0 < sample <= inside[0]  # found no later than the tool's origin enters it
    assert "touches obstacle 'block'" in result.stderr


# -- outputs -------------------------------------------------------------------------


def test_glb_is_valid_and_animated_with_the_trace(tmp_path):
    a = tool_pose(start_q()).translation
    via = " ".join(repr(float(c)) for c in a + np.array([-0.1, 0.1, -0.1]))
    glb_path, csv_path, gltf_path = tmp_path / "p.glb", tmp_path / "p.csv", tmp_path / "p.gltf"
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START, "--via", via,
        "--via-joints", "shoulder_pan_joint=20", "-o", glb_path, "-o", csv_path, "-o", gltf_path,
    )  # fmt: skip
    assert_exit(result, 0)
    for report in validate(glb_path, gltf_path):
        assert report["errors"] == 0 and report["warnings"] == 0, report
    _, table = read_csv(csv_path)
    glb = Glb(glb_path)
    (anim,) = glb.json["animations"]
    times = glb.accessor(anim["samplers"][0]["input"])
    np.testing.assert_allclose(times, table[:, 0], rtol=1e-6, atol=1e-6)
    # the trace: one LINE_STRIP through the frame's positions
    (prim,) = glb.primitives("trace")
    assert prim["mode"] == 3
    np.testing.assert_allclose(
        glb.accessor(prim["attributes"]["POSITION"]), table[:, 7:10], atol=1e-6
    )
    # a link's animated translation at every sample is its pose by Pinocchio
    model, data = ur5_model()
    node = next(i for i, n in enumerate(glb.json["nodes"]) if n["name"] == "wrist_3_link")
    channel = next(
        c for c in anim["channels"] if c["target"] == {"node": node, "path": "translation"}
    )
    moved = glb.accessor(anim["samplers"][channel["sampler"]]["output"])
    fid = model.getFrameId("wrist_3_link")
    for k in (0, len(table) // 2, len(table) - 1):
        pin.framesForwardKinematics(model, data, np.radians(table[k, 1:7]))
        np.testing.assert_allclose(moved[k], data.oMf[fid].translation, atol=1e-6)


def test_csv_and_npy_parse_back_and_agree(tmp_path):
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START,
        "--via-joints", "shoulder_pan_joint=30,wrist_3_joint=-45",
        "-o", tmp_path / "p.csv", "-o", tmp_path / "p.npy", "--render", tmp_path / "p.png",
    )  # fmt: skip
    assert_exit(result, 0)
    header, table = read_csv(tmp_path / "p.csv")
    assert header == [
        "t [s]",
        *(f"{n} [deg]" for n in UR5_JOINTS),
        "frame x [m]", "frame y [m]", "frame z [m]",
        "frame qx", "frame qy", "frame qz", "frame qw",
    ]  # fmt: skip
    npy = np.load(tmp_path / "p.npy")
    assert npy.shape == table.shape
    np.testing.assert_allclose(npy[:, 0], table[:, 0], rtol=0, atol=0)
    np.testing.assert_allclose(np.degrees(npy[:, 1:7]), table[:, 1:7], rtol=1e-15, atol=1e-12)
    np.testing.assert_allclose(npy[:, 7:], table[:, 7:], rtol=0, atol=0)
    assert table[0, 1:7].tolist() == [0, -60, 60, -90, 45, 0]  # the start as given
    assert table[-1, 1] == 30 and table[-1, 6] == -45
    # the quaternion is the frame's rotation, w >= 0
    assert (table[:, 13] >= 0).all()
    for row in table[:: max(1, len(table) // 5)]:
        pose = tool_pose(np.radians(row[1:7]))
        x, y, z, w = row[10:14]
        np.testing.assert_allclose(
            pin.Quaternion(w, x, y, z).toRotationMatrix(), pose.rotation, atol=1e-12
        )
    png = (tmp_path / "p.png").read_bytes()
    assert png.startswith(b"\x89PNG") and int.from_bytes(png[16:20], "big") == 1600
    result = run(
        "path", UR5, "--frame", "tool0", "--via-joints", "shoulder_pan_joint=30", "-o", "-"
    )
    assert_exit(result, 0)
    assert result.stdout.startswith("t [s],shoulder_pan_joint [deg],")
    result = run(
        "path",
        UR5,
        "--frame",
        "tool0",
        "--rad",
        "--via-joints",
        "shoulder_pan_joint=0.5",
        "-o",
        "-",
    )
    assert_exit(result, 0)
    assert result.stdout.startswith("t [s],shoulder_pan_joint [rad],")
    assert result.stdout.splitlines()[-1].split(",")[1] == "0.5"


def test_waypoints_keep_their_command_line_order(tmp_path):
    a = tool_pose(start_q()).translation
    via = " ".join(repr(float(c)) for c in a + np.array([0, 0.05, 0]))
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START,
        "--via-joints", "shoulder_pan_joint=10", "--via", via, "--via-joints", "shoulder_pan_joint=0",
    )  # fmt: skip
    assert_exit(result, 0)
    labels = re.findall(r"^(waypoint \d \(--via[-a-z]* #\d)", result.stdout, re.M)
    assert labels == [
        "waypoint 1 (--via-joints #1",
        "waypoint 2 (--via #1",
        "waypoint 3 (--via-joints #2",
    ]


def test_joint_limits_along_the_path(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(ARM_URDF.replace('lower="-3.2" upper="3.2"', 'lower="-1" upper="1"', 1))
    out = tmp_path / "over.csv"
    result = run("path", urdf, "--frame", "link2", "--rad", "--via-joints", "j1=1.5", "-o", out)
    assert_exit(result, 0)
    _, table = read_csv(out)
    first = int(np.flatnonzero(table[:, 1] > 1 + 1e-9)[0])
    t, sample = message_place(result.stderr, "joint limit")
    assert sample == first
    assert "j1 = " in result.stderr and "is outside its limits [-1, 1] rad" in result.stderr


def test_a_program_robot_whose_cone_hits_the_base(tmp_path, write):
    """A program's cone exists only as a generated mesh: it is checked too. arm2's
    cone (apex 1.5 above its joint, 1 above the base's top face at z = 0.2) turns
    about x; its apex, the lowest point once it leans down, reaches the face when
    1 + 1.5 cos a = 0.2."""
    program = write(
        '(base (a-kind-of (basedraw)) (children (arm1)) (draw (command "box" (-2 -2 0) (2 2 0.2))))\n'
        "(arm1 (a-kind-of (sphere0)) (parents (base)) (children (arm2)) (radius 0.05)"
        " (model_point (0 0 1)))\n"
        "(arm2 (a-kind-of (cone0)) (parents (arm1)) (children ()) (radius 0.2) (depth 1.5)"
        " (axis (1 0 0)))",
        "cone.lsp",
    )
    out = tmp_path / "c.csv"
    result = run("path", program, "--frame", "arm2", "--via-joints", "arm2=170", "-o", out)
    assert_exit(result, 0)
    assert "collision mesh" not in result.stderr  # the generated cone was found
    _, table = read_csv(out)
    t, sample = message_place(result.stderr, "self-collision")
    assert "links 'base' and 'arm2' touch" in result.stderr
    contact = math.degrees(math.acos(-0.8 / 1.5))
    step = table[1, 2] - table[0, 2]
    # the cone is a mesh of facets around: its apex is exact, the rest within a facet
    assert table[sample, 2] == pytest.approx(contact, abs=step + 0.5)


# -- errors ---------------------------------------------------------------------------


def test_unknown_frame_lists_the_frames():
    result = run("path", UR5, "--frame", "tool", "--via", "0.4 0 0.4")
    assert_exit(result, 1)
    assert "unknown frame 'tool' (did you mean 'tool0'?)" in result.stderr


@pytest.mark.parametrize(
    "option, text, expected",
    [
        ("--via", "0.4 0 0.4 90", "'--via': #2 '0.4 0 0.4 90': expected \"x y z\""),
        ("--via", "0.4 zero 0.4", "'--via': #2 '0.4 zero 0.4'"),
        ("--via", "nan 0 0.4", "'--via': #2 'nan 0 0.4'"),
        ("--via-joints", "elbow_joint", "'--via-joints': #1 'elbow_joint': expected NAME=VALUE"),
        (
            "--via-joints",
            "elbow_joint=ten",
            "'--via-joints': #1 'elbow_joint=ten': elbow_joint=ten",
        ),
    ],
)
def test_a_malformed_waypoint_is_a_usage_error(tmp_path, option, text, expected):
    out = tmp_path / "p.csv"
    result = run("path", UR5, "--frame", "tool0", "--via", "0.4 0 0.4", option, text, "-o", out)
    assert_exit(result, 2)
    assert expected in result.stderr
    assert not out.exists()


def test_no_waypoint_and_bad_options_are_usage_errors(tmp_path):
    assert_exit(run("path", UR5, "--frame", "tool0"), 2)
    assert_exit(run("path", UR5, "--via", "0 0 1"), 2)  # --frame is required
    for extra in (["--speed", "0"], ["--speed", "1.5"], ["--step", "-1"], ["--tolerance", "nan"]):
        assert_exit(run("path", UR5, "--frame", "tool0", "--via", "0.4 0 0.4", *extra), 2)
    result = run("path", UR5, "--frame", "tool0", "--via", "0.4 0 0.4", "-o", tmp_path / "p.txt")
    assert_exit(result, 2)
    assert "'-o'" in result.stderr


def test_unknown_joint_in_a_waypoint_names_the_waypoint():
    result = run("path", UR5, "--frame", "tool0", "--via-joints", "elbow=10")
    assert_exit(result, 1)
    assert "unknown joint 'elbow'" in result.stderr
    assert '(in waypoint 1 (--via-joints #1 "elbow=10"))' in result.stderr


def test_no_solution_at_a_waypoint_names_it_with_its_residual(tmp_path):
    out = tmp_path / "p.csv"
    a = tool_pose(start_q()).translation
    near = " ".join(repr(float(c)) for c in a + np.array([0, 0.02, 0]))
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START, "--via", near, "--via", "3 0 0.5",
        "--step", "0.05", "-o", out,
    )  # fmt: skip
    assert_exit(result, 1)
    message = result.stderr
    assert "error: waypoint 2 (--via #2 \"3 0 0.5\"): no IK solution for frame 'tool0'" in message
    # the line leaves the reachable space at some sample, and the waypoint itself is
    # far out of reach (3 m away; the UR5 reaches under 1 m from its shoulder)
    found = re.search(
        r"at sample ([0-9]+) of ([0-9]+) of the straight line \(.*?, at (.*?) m\)", message
    )
    assert found, message
    # the sample's position, in metres: k/n of the way from waypoint 1 to waypoint 2
    k, n = int(found.group(1)), int(found.group(2))
    first = a + np.array([0, 0.02, 0])
    expected = first + k / n * (np.array([3.0, 0.0, 0.5]) - first)
    shown = [float(c) for c in found.group(3).split()]
    np.testing.assert_allclose(shown, expected, rtol=1e-5, atol=1e-6)
    residual = re.search(
        r"the waypoint itself has no solution either \(best position error ([0-9.e+-]+) m", message
    )
    assert residual and float(residual.group(1)) > 1.5
    assert not out.exists()
    # a single sample: the waypoint itself
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START, "--via", "3 0 0.5", "--step", "10"
    )
    assert_exit(result, 1)
    assert (
        "waypoint 1 (--via #1 \"3 0 0.5\"): no IK solution for frame 'tool0' at the waypoint itself; best position error"
        in result.stderr
    )


def test_rad_is_for_joint_values_roll_pitch_yaw_stay_degrees(tmp_path):
    """As ik's --rpy: --via's roll pitch yaw are degrees with or without --rad."""
    start = tool_pose(start_q())
    rpy = np.degrees(pin.rpy.matrixToRpy(start.rotation @ pin.exp3(np.array([0, 0, 0.2]))))
    via = " ".join(repr(float(c)) for c in (*(start.translation + [0, 0.05, 0]), *rpy))
    start_rad = ",".join(
        f"{k}={math.radians(float(v))!r}" for k, v in (p.split("=") for p in UR5_START.split(","))
    )
    deg, rad = tmp_path / "deg.npy", tmp_path / "rad.npy"
    assert_exit(run("path", UR5, "--frame", "tool0", "-j", UR5_START, "--via", via, "-o", deg), 0)
    result = run("path", UR5, "--frame", "tool0", "--rad", "-j", start_rad, "--via", via, "-o", rad)
    assert_exit(result, 0)
    np.testing.assert_allclose(np.load(rad), np.load(deg), atol=1e-12)


@pytest.mark.parametrize("robot", ["ur5_robot", "panda"])
def test_the_collision_model_is_pinocchios_own(robot):
    """The objects robosim builds from the <collision> elements are those of
    pin.buildGeomFromUrdf (same frames, same placements), and they collide at the
    same seeded random configurations."""
    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.motion.collision import collision_scene
    from robosim_cli.sources.meshes import resolve_mesh_path
    from robosim_cli.sources.robot_source import resolve_source

    src = resolve_source(robot)
    kin = kinematics_of(src)
    scene = collision_scene(kin, src, lambda f: resolve_mesh_path(f, src), print)
    urdf = bundled_robots()[robot]
    model = pin.buildModelFromUrdf(str(urdf))
    share = next(p for p in urdf.parents if p.name == "share")
    geom = pin.buildGeomFromUrdf(
        model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(share)]
    )

    def key(o):
        return (o.parentJoint, o.parentFrame, tuple(np.round(o.placement.homogeneous.ravel(), 9)))

    assert sorted(map(key, geom.geometryObjects)) == sorted(
        map(key, scene.geometry.geometryObjects)
    )
    for pair in scene.geometry.collisionPairs:  # the same pairs, on Pinocchio's objects
        a, b = (scene.geometry.geometryObjects[i] for i in (pair.first, pair.second))
        ids = [
            next(k for k, o in enumerate(geom.geometryObjects) if key(o) == key(x)) for x in (a, b)
        ]
        geom.addCollisionPair(pin.CollisionPair(*ids))
    gdata, data = pin.GeometryData(geom), model.createData()
    rng = np.random.default_rng(7)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    hits = 0
    for _ in range(100):
        q = rng.uniform(lo, hi)
        pin.computeCollisions(model, data, geom, gdata, q, False)
        expected = any(r.isCollision() for r in gdata.collisionResults)
        assert bool(scene.contacts(q)) == expected
        hits += expected
    assert 0 < hits < 100  # both kinds of configuration were tried


def test_a_robot_with_one_joint_follows_a_via(tmp_path):
    # Pinocchio's frame Jacobian is 1-D when nv == 1 (it crashed path --via)
    urdf = tmp_path / "one.urdf"
    urdf.write_text(
        '<robot name="one"><link name="base"/><link name="l1"/><link name="tip"/>'
        '<joint name="a" type="prismatic"><parent link="base"/><child link="l1"/>'
        '<axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        '<joint name="t" type="fixed"><parent link="l1"/><child link="tip"/>'
        '<origin xyz="0 0 0.5"/></joint></robot>'
    )
    out = tmp_path / "p.csv"
    result = run("path", urdf, "--frame", "tip", "--via", "0.3 0 0.5", "-o", out)
    assert_exit(result, 0)
    header, rows = read_csv(out)
    assert rows[-1][header.index(next(h for h in header if h.startswith("a ")))] == (
        pytest.approx(0.3, abs=1e-6)
    )


def test_a_huge_step_still_reaches_the_waypoint(tmp_path):
    # ceil(length / step - 1e-9) was 0 for --step 1e9: the waypoint was dropped
    out = tmp_path / "p.csv"
    start = ["-j", UR5_START, "--frame", "tool0"]
    result = run("path", UR5, *start, "--via", "0.4 0.1 0.4", "--step", "1e9", "-o", out)
    assert_exit(result, 0)
    header, rows = read_csv(out)
    assert len(rows) == 2
    q = ur5_q({j: rows[-1][header.index(f"{j} [deg]")] for j in UR5_JOINTS})
    assert np.linalg.norm(tool_pose(q).translation - [0.4, 0.1, 0.4]) <= 1e-6


@pytest.mark.parametrize("option", ["--via", "--via-joints"])
def test_a_repeated_waypoint_adds_no_sample_at_the_same_time(tmp_path, option):
    out = tmp_path / "p.csv"
    via = "0.4 0.1 0.4" if option == "--via" else "elbow_joint=80"
    result = run(
        "path", UR5, "-j", UR5_START, "--frame", "tool0", option, via, option, via,
        "--step", "0.05", "-o", out,
    )  # fmt: skip
    assert_exit(result, 0)
    header, rows = read_csv(out)
    assert header[0] == "t [s]"
    assert np.all(np.diff(rows[:, 0]) > 0)


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["--step", "1e-320"], "'--step'"),
        (["--step", "2e9"], "'--step'"),
        (["--step", "nan"], "'--step'"),
        (["--via", "1e300 0 0.5"], "'--via'"),
        (["--via-joints", "elbow_joint=1e300"], "'--via-joints'"),
        (["--tolerance", "1e300"], "'--tolerance'"),
        (["--tolerance", "nan"], "'--tolerance'"),
        (["--max-jump", "inf"], "'--max-jump'"),
        (["--speed", "5e-324"], "'--speed'"),  # gave infinite times
        (["--speed", "nan"], "'--speed'"),
    ],
)
def test_out_of_range_numbers_are_usage_errors(tmp_path, args, option):
    out = tmp_path / "p.csv"
    result = run("path", UR5, "--frame", "tool0", "--via", "0.4 0 0.5", *args, "-o", out)
    assert_exit(result, 2)
    assert option in result.stderr
    assert not out.exists()


def test_a_malformed_collision_primitive_is_left_out_with_a_warning(tmp_path):
    urdf = tmp_path / "bad.urdf"
    urdf.write_text(
        ARM_URDF.replace('<sphere radius="0.1"/>', '<sphere radius=" "/>', 1).replace(
            '<sphere radius="0.1"/>', '<box size="0.1 0.1"/>', 1
        )
    )
    result = run("path", urdf, "--frame", "link2", "--via-joints", "j1=10")
    assert_exit(result, 0)
    assert (
        "warning: 2 collision object(s) with unreadable numbers left out of the collision "
        "checks: link base (<sphere> radius), link link2 (<box> size)"
    ) in result.stderr
    assert "0 collision object(s)" in result.output


def test_a_joint_without_a_velocity_limit_is_timed_at_1_and_flagged(tmp_path):
    # Pinocchio gives a continuous joint without <limit> an infinite limit: the
    # path took 0 s
    urdf = tmp_path / "free.urdf"
    urdf.write_text(TIMED_URDF.replace('<limit effort="1" velocity="4"/>', ""))
    assert math.isinf(pin.buildModelFromUrdf(str(urdf)).velocityLimit[2])
    out = tmp_path / "p.csv"
    move = ["--via-joints", "wheel=90", "--step", "0.01", "-o", out]
    result = run("path", urdf, "--frame", "tip", *move)
    assert_exit(result, 0)
    header, rows = read_csv(out)
    assert rows[-1, 0] == pytest.approx(math.pi / 2, rel=1e-9)  # 90 deg at 1 rad/s
    assert np.all(np.diff(rows[:, 0]) > 0)
    assert (
        "wheel moves at 57.2958 deg/s, with no velocity limit in the source (timed at 1 "
        "rad/s, as for a limit of 0)"
    ) in result.stderr
    assert_exit(run("path", urdf, "--frame", "tip", *move[:-2], "--check"), 1)


def test_a_continuous_joint_starts_from_its_unwrapped_value(tmp_path):
    # -j wheel=400 was read back as 40: a move to 390 went 350 deg the long way
    urdf = tmp_path / "timed.urdf"
    urdf.write_text(TIMED_URDF)
    out = tmp_path / "p.csv"
    result = run(
        "path", urdf, "--frame", "tip", "-j", "wheel=400", "--via-joints", "wheel=390",
        "-o", out,
    )  # fmt: skip
    assert_exit(result, 0)
    header, rows = read_csv(out)
    wheel = rows[:, header.index("wheel [deg]")]
    assert wheel[0] == pytest.approx(400) and wheel[-1] == pytest.approx(390)
    assert np.all(np.diff(wheel) < 0)
    assert rows[-1, 0] == pytest.approx(math.radians(10) / velocity_limits(TIMED_URDF)["wheel"])


def test_joints_named_x_y_z_do_not_collide_with_the_frame_columns(tmp_path):
    urdf = tmp_path / "xyz.urdf"
    joints = "".join(
        f'<joint name="{n}" type="prismatic"><parent link="{a}"/><child link="{b}"/>'
        f'<axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for n, a, b, axis in (
            ("x", "base", "l1", "1 0 0"),
            ("y", "l1", "l2", "0 1 0"),
            ("z", "l2", "l3", "0 0 1"),
        )
    )
    urdf.write_text(
        '<robot name="xyz"><link name="base"/><link name="l1"/><link name="l2"/>'
        f'<link name="l3"/>{joints}</robot>'
    )
    out = tmp_path / "p.csv"
    result = run("path", urdf, "--frame", "l3", "--via-joints", "x=0.5,y=-0.2", "-o", out)
    assert_exit(result, 0)
    header, rows = read_csv(out)
    assert len(set(header)) == len(header)
    assert header[1:4] == ["x [m]", "y [m]", "z [m]"]
    np.testing.assert_allclose(rows[:, 1:4], rows[:, 4:7], atol=1e-12)  # l3 at (x, y, z)


def test_every_help_example_runs(tmp_path, monkeypatch):
    from test_ik import help_examples

    monkeypatch.chdir(tmp_path)
    (tmp_path / "robots").symlink_to(ROOT / "robots")
    # the table of docs/commands/path.md: the panda's hand reaches down through it (--check: exit 1)
    (tmp_path / "table.lsp").write_text(
        "(table (a-kind-of (box0)) (width 0.6) (length 1) (height 0.05)"
        " (model_point (0.3 -0.5 -0.06)))\n"
    )
    examples = help_examples("path")
    assert len(examples) >= 6
    for args in examples:
        assert_exit(run(*args), 1 if "table.lsp" in args else 0)
    assert (tmp_path / "path.csv").exists() and (tmp_path / "path.glb").exists()


def test_every_number_of_the_summary_and_the_step_error_says_its_unit():
    result = run(
        "path", UR5, "--frame", "tool0", "-j", UR5_START, "--via", "0.4 0 0.5",
        "--speed", "0.5", "--step", "0.05",
    )  # fmt: skip
    assert_exit(result, 0)
    summary = result.stdout.strip().splitlines()[-1]
    assert re.search(
        r"samples, [0-9.]+ s at 0\.5 times the velocity limits, step 0\.05 m;", summary
    )
    many = run("path", UR5, "--frame", "tool0", "--via", "0.4 0 0.5", "--step", "1e-7")
    assert_exit(many, 1)
    assert re.search(r"samples at --step 1e-07 m; a path holds at most", many.stderr), many.stderr
