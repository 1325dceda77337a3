"""robosim ik: solutions checked against Pinocchio run directly on the URDF (the
returned joint values put the frame at the target), limits, mimic joints,
continuous joints, batches equal to single solves, determinism, located errors.

The robots: a frame program of robots/, a small URDF written here (prismatic,
continuous, a mimic whose driver is on the chain and one whose driver is off
it), and robots of example-robot-data, whose chains are read from their URDF
files here to know which kinds of joint they move.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROBOTS, assert_exit, urdf_mimics
from conftest import run_cli as run

from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.motion.ik import IkSolver
from robosim_cli.motion.targets import angle_si, quaternion_matrix
from robosim_cli.sources.robot_source import bundled_robots, resolve_source

POSITION_TOL = 1e-6  # m, robosim ik's default
ANGLE_TOL = 1e-5  # rad

SMALL_URDF = """<?xml version="1.0"?>
<robot name="ikbot">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
  <link name="tip"/><link name="tcp"/><link name="side"/><link name="flag"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="l2"/><child link="l3"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="l3"/><child link="l4"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="l4"/><child link="tip"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="1" velocity="1"/>
    <mimic joint="elbow" multiplier="0.5" offset="0.1"/>
  </joint>
  <joint name="roll" type="revolute">
    <parent link="tip"/><child link="tcp"/><origin xyz="0.1 0.05 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="side_joint" multiplier="-1"/>
  </joint>
  <joint name="side_joint" type="revolute">
    <parent link="base"/><child link="side"/><origin xyz="0 0.3 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="flag_joint" type="revolute">
    <parent link="base"/><child link="flag"/><origin xyz="0 -0.3 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


# -- Pinocchio run directly, and the URDF read here ---------------------------------


def direct_model(urdf: Path | str) -> pin.Model:
    """Pinocchio's model of a URDF file or text, mimic joints as ordinary joints."""
    if isinstance(urdf, Path):
        return pin.buildModelFromUrdf(str(urdf))
    return pin.buildModelFromXML(urdf)


def q_of(model: pin.Model, joints_rad: dict[str, float]) -> np.ndarray:
    q = pin.neutral(model)
    for name, value in joints_rad.items():
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:
            q[j.idx_q], q[j.idx_q + 1] = math.cos(value), math.sin(value)
        else:
            q[j.idx_q] = value
    return q


def frame_pose(model: pin.Model, q: np.ndarray, frame: str) -> pin.SE3:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    if model.existFrame(frame, pin.FrameType.BODY):  # a link, when a joint has its name
        return data.oMf[model.getFrameId(frame, pin.FrameType.BODY)]
    return data.oMf[model.getFrameId(frame)]


def residuals(pose: pin.SE3, target: pin.SE3) -> tuple[float, float]:
    err = pose.actInv(target)
    return float(np.linalg.norm(err.translation)), float(np.linalg.norm(pin.log3(err.rotation)))


def urdf_limits(text: str) -> dict[str, tuple[str, float | None, float | None]]:
    """joint -> (type, lower, upper) from the URDF's XML (None: unbounded)."""
    out = {}
    for j in ET.fromstring(text).findall("joint"):
        kind = j.get("type")
        lim = j.find("limit")
        lo = hi = None
        if kind in ("revolute", "prismatic") and lim is not None:
            lo, hi = float(lim.get("lower", 0)), float(lim.get("upper", 0))
        out[j.get("name")] = (kind, lo, hi)
    return out


def chain_kinds(text: str, link: str) -> set[str]:
    """The types of the joints from the root of a URDF to `link`."""
    parent_joint = {j.find("child").get("link"): j for j in ET.fromstring(text).findall("joint")}
    kinds = set()
    while link in parent_joint:
        j = parent_joint[link]
        kinds.add(j.get("type"))
        link = j.find("parent").get("link")
    return kinds


def random_joints(model: pin.Model, rng, limits) -> dict[str, float]:
    """A random configuration within the URDF's limits, by joint value (radians)."""
    out = {}
    for jid in range(1, model.njoints):
        name = model.names[jid]
        kind, lo, hi = limits[name]
        if kind == "continuous":
            out[name] = rng.uniform(-math.pi, math.pi)
        elif lo is not None and hi is not None:
            out[name] = rng.uniform(lo, hi)
    return out


def with_mimics(values: dict[str, float], mimics) -> dict[str, float]:
    out = dict(values)
    for name, (driver, factor, offset) in mimics.items():
        out[name] = factor * out[driver] + offset
    return out


# -- robosim ik --------------------------------------------------------------------------


def ik_json(*args) -> dict:
    result = run("ik", *args, "--format", "json", "--rad")
    assert_exit(result, 0)
    return json.loads(result.stdout)


def pose_args(target: pin.SE3) -> list[str]:
    x, y, z = (repr(float(c)) for c in target.translation)
    qx, qy, qz, qw = (repr(float(c)) for c in pin.Quaternion(target.rotation).coeffs())
    return ["--target", f"{x} {y} {z}", "--quat", f"{qx} {qy} {qz} {qw}"]


def check_solution(text: str, model, report, frame, target, position_only=False) -> None:
    """The reported joints put the frame at the target (Pinocchio, directly), within
    the URDF's limits, mimics following their drivers."""
    joints = report["joints"]
    limits = urdf_limits(text)
    for name, value in joints.items():
        kind, lo, hi = limits[name]
        if lo is not None:
            assert lo - 1e-9 <= value <= hi + 1e-9, (name, value, lo, hi)
        if kind == "continuous":
            assert -math.pi < value <= math.pi, (name, value)
    for name, (driver, factor, offset) in urdf_mimics(text).items():
        assert joints[name] == pytest.approx(factor * joints[driver] + offset, abs=1e-12)
    pos, ang = residuals(frame_pose(model, q_of(model, joints), frame), target)
    assert pos <= POSITION_TOL
    if not position_only:
        assert ang <= ANGLE_TOL
    assert report["success"] is True
    assert report["position_error"] == pytest.approx(pos, abs=1e-12)


def reachable_targets(text, model, frame, n, seed):
    rng = np.random.default_rng(seed)
    limits = urdf_limits(text)
    mimics = urdf_mimics(text)
    out = []
    for _ in range(n):
        values = with_mimics(random_joints(model, rng, limits), mimics)
        out.append(frame_pose(model, q_of(model, values), frame).copy())
    return out


@pytest.fixture
def small_urdf(tmp_path) -> Path:
    path = tmp_path / "ikbot.urdf"
    path.write_text(SMALL_URDF)
    return path


def test_program_solutions_fk_back_to_their_targets():
    program = ROBOTS / "six_axis.lsp"
    compiled = run("compile", program, "-o", "-")
    assert_exit(compiled, 0)
    text = compiled.stdout
    model = direct_model(text)
    for target in reachable_targets(text, model, "tcp", 4, seed=1):
        report = ik_json(program, "--frame", "tcp", *pose_args(target))
        check_solution(text, model, report, "tcp", target)


def test_urdf_with_prismatic_continuous_and_mimic_joints(small_urdf):
    text = SMALL_URDF
    assert chain_kinds(text, "tcp") >= {"prismatic", "continuous", "revolute"}
    model = direct_model(small_urdf)
    for target in reachable_targets(text, model, "tcp", 4, seed=2):
        report = ik_json(small_urdf, "--frame", "tcp", *pose_args(target), "-j", "flag_joint=0.5")
        check_solution(text, model, report, "tcp", target)
        # side_joint drives `roll` on the chain: it is solved for; flag_joint stays.
        assert "side_joint" in report["solved"] and "flag_joint" not in report["solved"]
        assert report["joints"]["flag_joint"] == 0.5
        assert set(report["mimics"]) == {"wrist", "roll"}


@pytest.mark.parametrize(
    ("robot", "frame", "kinds"),
    [
        ("ur5_robot", "tool0", {"revolute"}),
        ("kinova", "j2s6s200_end_effector", {"continuous"}),
        ("pr2", "r_gripper_palm_link", {"prismatic", "continuous"}),
    ],
)
def test_bundled_robots_solutions_fk_back(robot, frame, kinds):
    path = bundled_robots()[robot]
    text = path.read_text()
    assert chain_kinds(text, frame) >= kinds  # the joint kinds the chain moves, from the file
    model = direct_model(path)
    for target in reachable_targets(text, model, frame, 3, seed=3):
        report = ik_json(robot, "--frame", frame, *pose_args(target))
        check_solution(text, model, report, frame, target)


def test_position_only_is_implied_and_said():
    path = bundled_robots()["ur5_robot"]
    model = direct_model(path)
    target = pin.SE3(np.eye(3), np.array([0.3, 0.25, 0.4]))
    result = run("ik", "ur5_robot", "--frame", "tool0", "--target", "0.3 0.25 0.4", "--rad")
    assert_exit(result, 0)
    assert "solving for the position only" in result.stderr
    spec = re.search(r"^-j (\S+)$", result.stdout, re.M).group(1)
    joints = {k: float(v) for k, v in (p.split("=") for p in spec.split(","))}
    pos, _ = residuals(frame_pose(model, q_of(model, joints), "tool0"), target)
    assert pos <= POSITION_TOL
    assert "position only" in result.stdout
    report = ik_json("ur5_robot", "--frame", "tool0", "--target", "0.3 0.25 0.4")
    assert report["position_only"] is True and "angle_error" not in report


def test_degrees_by_default_and_the_table_says_units():
    rad = ik_json("ur5_robot", "--frame", "tool0", "--target", "0.3 0.25 0.4", "--rpy", "180 0 0")
    result = run(
        "ik", "ur5_robot", "--frame", "tool0", "--target", "0.3 0.25 0.4", "--rpy", "180 0 0"
    )
    assert_exit(result, 0)
    rows = [line.split() for line in result.stdout.splitlines()[1:7]]
    for name, value, unit in rows:
        assert unit == "deg"
        assert float(value) == pytest.approx(math.degrees(rad["joints"][name]), abs=1e-6)
    assert "angle error" in result.stdout and " deg;" in result.stdout
    deg = json.loads(
        run(
            "ik", "ur5_robot", "--frame", "tool0", "--target", "0.3 0.25 0.4",
            "--rpy", "180 0 0", "--format", "json",
        ).stdout
    )  # fmt: skip
    assert deg["units"]["angle_error"] == "deg" and rad["units"]["angle_error"] == "rad"
    assert deg["units"]["joints"]["elbow_joint"] == "deg"
    # --rpy is URDF's fixed-axis roll, pitch, yaw in degrees: roll 180 turns z down.
    model = direct_model(bundled_robots()["ur5_robot"])
    pose = frame_pose(model, q_of(model, rad["joints"]), "tool0")
    np.testing.assert_allclose(pose.rotation[:, 2], [0, 0, -1], atol=1e-5)


def test_unreachable_target_exits_1_with_its_best_residual():
    # 1.1 m from the UR5's shoulder: out of reach, but within the loose bound of its
    # offsets at full length, so it is searched and the best it found is reported.
    path = bundled_robots()["ur5_robot"]
    model = direct_model(path)
    result = run("ik", "ur5_robot", "--frame", "tool0", "--target", "1.1 0 0.1", "--rad")
    assert_exit(result, 1)
    message = result.stderr
    assert "no solution" in message
    assert "it stopped improving" in message
    error = float(re.search(r"position error (\S+) m", message).group(1))
    spec = re.search(r"at -j (\S+)", message).group(1)
    assert f"at -j {spec} (joint values in radians)" in message  # --rad: the unit is said
    joints = {k: float(v) for k, v in (p.split("=") for p in spec.split(","))}
    p = frame_pose(model, q_of(model, joints), "tool0").translation
    # The joints given reach that residual, and it is no more than the distance from
    # the shoulder less the arm's reach (sampled: the farthest of 5000 poses).
    assert np.linalg.norm(p - [1.1, 0, 0.1]) == pytest.approx(error, rel=1e-2)
    shoulder = model.jointPlacements[1].translation
    rng = np.random.default_rng(3)
    data = model.createData()
    far = 0.0
    for _ in range(5000):
        pin.framesForwardKinematics(model, data, rng.uniform(-np.pi, np.pi, model.nq))
        far = max(
            far, float(np.linalg.norm(data.oMf[model.getFrameId("tool0")].translation - shoulder))
        )
    gap = np.linalg.norm(np.array([1.1, 0, 0.1]) - shoulder) - far
    assert gap > 0.05 and error <= gap + 1e-3
    assert result.stdout == ""


def test_target_beyond_the_reach_bound_is_said_at_once():
    path = bundled_robots()["ur5_robot"]
    model = direct_model(path)
    result = run("ik", "ur5_robot", "--frame", "tool0", "--target", "4 0 0.1")
    assert_exit(result, 1)
    shoulder = model.jointPlacements[1].translation
    distance = np.linalg.norm(np.array([4, 0, 0.1]) - shoulder)
    # every offset after the shoulder joint, and the tool frame's, at full length
    bound = sum(np.linalg.norm(model.jointPlacements[j].translation) for j in range(2, 7))
    bound += np.linalg.norm(model.frames[model.getFrameId("tool0")].placement.translation)
    assert (
        f"no solution: the target is {distance:.4g} m from shoulder_pan_joint, the first "
        f"joint that moves tool0, beyond the chain's reach: every offset after it at full "
        f"length comes to {bound:.4g} m"
    ) in result.stderr
    assert result.stdout == ""


def test_limits_are_respected_on_a_robot_with_tight_limits():
    """Panda: joints 4 and 6 have half ranges; every solution stays within them."""
    path = bundled_robots()["panda"]
    text = path.read_text()
    model = direct_model(path)
    for target in reachable_targets(text, model, "panda_hand", 4, seed=4):
        report = ik_json("panda", "--frame", "panda_hand", *pose_args(target))
        check_solution(text, model, report, "panda_hand", target)
        # The fingers do not move the hand: they stay at the seed (home, 0).
        assert report["joints"]["panda_finger_joint1"] == 0.0


def test_a_seed_outside_the_limits_is_refused():
    result = run(
        "ik", "panda", "--frame", "panda_hand", "--target", "0.4 0 0.4", "-j", "panda_joint4=10"
    )
    assert_exit(result, 1)
    assert "outside its limits" in result.stderr


def test_continuous_joints_are_reported_in_the_half_open_interval():
    assert angle_si(kinematics_of(resolve_source("kinova", None, [])).joints[0], -math.pi) == (
        math.pi
    )
    path = bundled_robots()["kinova"]
    text = path.read_text()
    model = direct_model(path)
    limits = urdf_limits(text)
    continuous = [n for n, (kind, _, _) in limits.items() if kind == "continuous"]
    assert continuous
    for target in reachable_targets(text, model, "j2s6s200_end_effector", 4, seed=5):
        deg = json.loads(
            run(
                "ik", "kinova", "--frame", "j2s6s200_end_effector", *pose_args(target),
                "--format", "json",
            ).stdout
        )  # fmt: skip
        for name in continuous:
            assert -180 < deg["joints"][name] <= 180


def test_mimic_relation_kept_by_the_solver_api(small_urdf):
    """IkSolver directly: the chain rule moves the mimics' drivers; q holds the relation."""
    kin = kinematics_of(resolve_source(str(small_urdf), None, []))
    model = direct_model(small_urdf)
    solver = IkSolver(kin, kin.frame_id("tcp"))
    assert set(solver.names) == {"slide", "spin", "shoulder", "elbow", "side_joint"}
    for target in reachable_targets(SMALL_URDF, model, "tcp", 3, seed=6):
        result = solver.solve(target, pin.neutral(kin.model))
        assert result.success
        elbow = result.q[model.joints[model.getJointId("elbow")].idx_q]
        wrist = result.q[model.joints[model.getJointId("wrist")].idx_q]
        side = result.q[model.joints[model.getJointId("side_joint")].idx_q]
        roll = result.q[model.joints[model.getJointId("roll")].idx_q]
        assert wrist == pytest.approx(0.5 * elbow + 0.1, abs=1e-12)
        assert roll == pytest.approx(-side, abs=1e-12)
        pos, ang = residuals(frame_pose(model, result.q, "tcp"), target)
        assert pos <= POSITION_TOL and ang <= ANGLE_TOL
        assert result.position_error == pytest.approx(pos, abs=1e-12)


def test_solver_is_deterministic_and_restarts_are_seeded():
    kin = kinematics_of(resolve_source("panda", None, []))
    model = direct_model(bundled_robots()["panda"])
    text = bundled_robots()["panda"].read_text()
    solver = IkSolver(kin, kin.frame_id("panda_hand"))
    mid = pin.neutral(kin.model)
    for jid in range(1, model.njoints):
        i = model.joints[jid].idx_q
        mid[i] = (model.lowerPositionLimit[i] + model.upperPositionLimit[i]) / 2
    restarted = 0
    for target in reachable_targets(text, model, "panda_hand", 40, seed=7):
        a = solver.solve(target, mid)
        b = IkSolver(kin, kin.frame_id("panda_hand")).solve(target, mid)
        assert a.success and np.array_equal(a.q, b.q)
        assert (a.iterations, a.restarts) == (b.iterations, b.restarts)
        restarted += a.restarts > 0
        other = IkSolver(kin, kin.frame_id("panda_hand"), seed=1).solve(target, mid)
        assert other.success
    assert restarted  # some of these targets needed restarts, drawn the same each time


def test_two_runs_print_the_same():
    args = ["ik", "panda", "--frame", "panda_hand", "--target", "0.3 -0.4 0.2", "--rpy", "90 20 10"]
    first, second = run(*args), run(*args)
    assert_exit(first, 0)
    assert first.stdout == second.stdout and first.stdout


def write_targets(path: Path, targets: list[pin.SE3]) -> None:
    rows = ["x,y,z,qx,qy,qz,qw"]
    for t in targets:
        rows.append(
            ",".join(repr(float(c)) for c in (*t.translation, *pin.Quaternion(t.rotation).coeffs()))
        )
    path.write_text("\n".join(rows) + "\n")


def test_batch_rows_equal_single_solves(tmp_path):
    path = bundled_robots()["ur5_robot"]
    text = path.read_text()
    model = direct_model(path)
    targets = reachable_targets(text, model, "tool0", 4, seed=8)
    batch = tmp_path / "targets.csv"
    write_targets(batch, targets)
    out = tmp_path / "q.csv"
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out, "--rad")
    assert_exit(result, 0)
    assert "4 of 4 targets solved" in result.stderr
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    names = [n for n in rows[0] if n.endswith("_joint")]
    seed: list[str] = []
    for row, target in zip(rows, targets):
        single = ik_json("ur5_robot", "--frame", "tool0", *pose_args(target), *seed)
        assert row["success"] == "1"
        for name in names:
            assert float(row[name]) == single["joints"][name]
        assert float(row["position_error"]) == single["position_error"]
        check_solution(text, model, single, "tool0", target)
        seed = ["-j", ",".join(f"{n}={row[n]}" for n in names)]  # the next row's seed
    # The .npy batch (N x 7 in, SI out) gives the same joint values.
    arr = np.array([[*t.translation, *pin.Quaternion(t.rotation).coeffs()] for t in targets])
    np.save(tmp_path / "t.npy", arr)
    result = run(
        "ik",
        "ur5_robot",
        "--frame",
        "tool0",
        "--batch",
        tmp_path / "t.npy",
        "-o",
        tmp_path / "q.npy",
    )
    assert_exit(result, 0)
    got = np.load(tmp_path / "q.npy")
    assert got.shape == (4, 3 + 6)
    np.testing.assert_array_equal(got[:, 0], 1.0)
    np.testing.assert_array_equal(got[:, 3:], [[float(r[n]) for n in names] for r in rows])


def test_a_dense_line_of_targets_gives_a_smooth_joint_sequence(tmp_path):
    batch = tmp_path / "line.csv"
    ys = np.linspace(-0.2, 0.2, 41)
    batch.write_text(
        "x,y,z,roll,pitch,yaw\n" + "".join(f"0.4,{float(y)!r},0.3,180,0,0\n" for y in ys)
    )
    out = tmp_path / "q.npy"
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out)
    assert_exit(result, 0)
    q = np.load(out)
    assert (q[:, 0] == 1).all()
    step = np.abs(np.diff(q[:, 3:], axis=0)).max()
    assert step < math.radians(5)  # 1 cm steps: no branch flip between rows
    model = direct_model(bundled_robots()["ur5_robot"])
    for y, row in zip(ys, q):
        pose = frame_pose(model, row[3:], "tool0")
        np.testing.assert_allclose(pose.translation, [0.4, y, 0.3], atol=1e-6)


def test_batch_failures_are_counted_said_and_strict_exits_1(tmp_path):
    batch = tmp_path / "t.csv"
    batch.write_text("x,y,z\n0.3,0.2,0.3\n5,0,0\n0.3,-0.2,0.3\n")
    out = tmp_path / "q.csv"
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out)
    assert_exit(result, 0)
    assert "2 of 3 targets solved" in result.stderr
    assert f"1 of 3 targets have no solution: {batch}:3" in result.stderr
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [r["success"] for r in rows] == ["1", "0", "1"]
    assert float(rows[1]["position_error"]) > 3
    assert "angle_error" not in rows[0]  # positions only: no angle column
    strict = run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out, "--strict")
    assert_exit(strict, 1)
    batch.write_text("x,y,z\n5,0,0\n")
    assert_exit(run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out), 1)


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["--frame", "tool9", "--target", "0.3 0 0.3"], 1, "unknown frame 'tool9'"),
        (["--frame", "tool0", "--target", "0.3 0"], 2, "'--target': expected 3 numbers"),
        (["--frame", "tool0", "--target", "0.3 0 nan"], 2, "'--target': 'nan' is not a finite"),
        (["--frame", "tool0", "--target", "0.3 0 inf"], 2, "'--target': 'inf' is not a finite"),
        (["--frame", "tool0", "--target", "0 0 0.3", "--rpy", "1 2"], 2, "'--rpy': expected 3"),
        (["--frame", "tool0", "--target", "0 0 0.3", "--quat", "0 0 0 0"], 2, "'--quat'"),
        (["--frame", "tool0", "--target", "0 0 0.3", "--quat", "a b c d"], 2, "'--quat'"),
        (
            ["--frame", "tool0", "--target", "0 0 0.3", "--rpy", "0 0 0", "--quat", "0 0 0 1"],
            2,
            "--rpy or --quat, not both",
        ),
        (["--frame", "tool0"], 2, "give --target"),
        (["--frame", "world", "--target", "0 0 0.3"], 1, "no joint moves frame 'world'"),
    ],
)
def test_errors(args, code, message):
    result = run("ik", "ur5_robot", *args)
    assert_exit(result, code)
    assert message in result.output
    if "unknown frame" in message:
        assert "valid frames" in result.output and "tool0" in result.output


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        ("x,y,z\n0.3,0.1,0.2\n0.3,oops,0.2\n", ":3:5:", "'oops' is not a finite number"),
        ("x,y,z\n0.3,0.1\n", ":2:1:", "row has 2 values"),
        ("x,y,w\n0.3,0.1,0.2\n", ":1:5:", "unknown column 'w'"),
        ("x,y,z,qx,qy,qz\n0.3,0.1,0.2,0,0,0\n", ":1:1:", "lacks column qw"),
        ("x,y,z,qx,qy,qz,qw\n0.3,0.1,0.2,0,0,0,0\n", ":2:13:", "length zero"),
        ("x,y,z,roll,pitch,yaw,qx,qy,qz,qw\n", ":1:1:", "not both"),
        # r,p,y only as x,y,z,r,p,y exactly: otherwise which y is the yaw is a guess
        ("r,p,y,x,y,z\n0,0,0,0.4,0.1,0.3\n", ":1:1:", "column 'r': r, p, y stand for"),
        ("x,y,z,y,p,r\n0.4,0.1,0.3,0,0,0\n", ":1:7:", "column 'y' is named twice (r, p, y"),
        ("x,y,z,roll,pitch,y\n0.4,0.1,0.3,0,0,0\n", ":1:18:", "column 'y' is named twice"),
    ],
)
def test_bad_batch_rows_are_located(tmp_path, text, where, message):
    batch = tmp_path / "t.csv"
    batch.write_text(text)
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", tmp_path / "q.csv")
    assert_exit(result, 1)
    assert f"{batch}{where} error: " in result.stderr and message in result.stderr
    assert not (tmp_path / "q.csv").exists()


def test_bad_npy_batches_and_batch_usage(tmp_path):
    np.save(tmp_path / "a.npy", np.zeros((3, 4)))
    out = tmp_path / "q.npy"
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", tmp_path / "a.npy", "-o", out)
    assert_exit(result, 1)
    assert "expected an N x 3 (x y z) or N x 7" in result.stderr
    bad = np.zeros((2, 3))
    bad[1, 2] = np.nan
    np.save(tmp_path / "b.npy", bad)
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", tmp_path / "b.npy", "-o", out)
    assert_exit(result, 1)
    assert "row 2, column 3 (z) is nan" in result.stderr
    assert_exit(run("ik", "ur5_robot", "--frame", "tool0", "--batch", tmp_path / "b.npy"), 2)
    result = run(
        "ik", "ur5_robot", "--frame", "tool0", "--batch", tmp_path / "b.npy",
        "--target", "0 0 0", "-o", out,
    )  # fmt: skip
    assert_exit(result, 2)
    assert not out.exists()


def test_r_p_y_header_reads_as_roll_pitch_yaw(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    a.write_text("x,y,z,r,p,y\n0.4,0.1,0.3,180,0,30\n")
    b.write_text("x,y,z,roll,pitch,yaw\n0.4,0.1,0.3,180,0,30\n")
    outs = []
    for batch in (a, b):
        out = batch.with_suffix(".out.csv")
        assert_exit(run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out), 0)
        outs.append(out.read_text())
    assert outs[0] == outs[1]
    rows = list(csv.DictReader(io.StringIO(outs[0])))
    assert rows[0]["success"] == "1" and "angle_error" in rows[0]


def test_quaternion_matrix_matches_pinocchio():
    rng = np.random.default_rng(9)
    for _ in range(20):
        q = rng.normal(size=4)
        expected = pin.Quaternion(q / np.linalg.norm(q)).toRotationMatrix()  # x y z w order
        np.testing.assert_allclose(quaternion_matrix(q), expected, atol=1e-12)


def test_help_has_examples():
    result = run("ik", "--help")
    assert_exit(result, 0)
    assert "Examples:" in result.output and "--batch" in result.output


@pytest.mark.parametrize(
    ("kind", "limit"),
    [
        ("revolute", '<limit lower="-1" upper="1" effort="1" velocity="1"/>'),
        ("prismatic", '<limit lower="-0.2" upper="0.2" effort="1" velocity="1"/>'),
        ("continuous", ""),
    ],
)
def test_a_robot_with_one_velocity_coordinate(tmp_path, kind, limit):
    # Pinocchio's frame Jacobian is 1-D when nv == 1 (it crashed the solver)
    urdf = tmp_path / "one.urdf"
    text = f"""<robot name="one"><link name="base"/><link name="l1"/><link name="tip"/>
      <joint name="a" type="{kind}"><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/>{limit}</joint>
      <joint name="t" type="fixed"><parent link="l1"/><child link="tip"/>
        <origin xyz="0.5 0 0"/></joint></robot>"""
    urdf.write_text(text)
    model = direct_model(urdf)
    assert model.nv == 1
    q = q_of(model, {"a": 0.1 if kind == "prismatic" else 0.5})
    target = frame_pose(model, q, "tip")
    report = ik_json(urdf, "--frame", "tip", *pose_args(target))
    check_solution(text, model, report, "tip", target)


def test_a_program_with_one_joint(tmp_path):
    program = tmp_path / "onej.lsp"
    program.write_text(
        "(base (a-kind-of (box0)) (width 0.2) (length 0.2) (height 0.1) (children (arm)))\n"
        "(arm (a-kind-of (cyl)) (parents (base)) (radius 0.02) (depth 0.5)"
        " (model_point (0 0 0.1)) (rotatey 90) (velocity 1))\n"
    )
    result = run("ik", program, "--frame", "arm", "--target", "0 0 0.1")
    assert_exit(result, 0)
    assert "-j arm=" in result.output


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["--target", "1e308 1e308 0"], "'--target'"),
        (["--target", "1e308 0 0"], "'--target'"),
        (["--target", "0.4 0 0.4", "--seed", str(10**23)], "'--seed'"),
        (["--target", "0.4 0 0.4", "--seed", "-1"], "'--seed'"),
        (["--target", "0.4 0 0.4", "--tolerance", "1e300"], "'--tolerance'"),
        (["--target", "0.4 0 0.4", "--tolerance", "nan"], "'--tolerance'"),
        (["--target", "0.4 0 0.4", "--angle-tolerance", "nan"], "'--angle-tolerance'"),
        (["--target", "0.4 0 0.4", "--angle-tolerance", "inf"], "'--angle-tolerance'"),
        (["--target", "0.4 0 0.4", "--rpy", "1e300 0 0"], "'--rpy'"),
        (["--target", "0.4 0 0.4", "--quat", "1e300 0 0 1"], "'--quat'"),
    ],
)
def test_out_of_range_numbers_are_usage_errors(args, option):
    result = run("ik", "ur5_robot", "--frame", "tool0", *args)
    assert_exit(result, 2)
    assert option in result.output


def test_o_refuses_unknown_extensions_and_inputs(tmp_path):
    victim = tmp_path / "victim.lsp"
    victim.write_text("(a (a-kind-of (box0)))\n")
    for extra in ([], ["--format", "json"]):
        result = run(
            "ik", "ur5_robot", "--frame", "tool0", "--target", "0.4 0 0.4", "-o", victim, *extra
        )
        assert_exit(result, 2)
        assert "'-o'" in result.output and ".txt (table), .json or .csv" in result.output
        assert victim.read_text() == "(a (a-kind-of (box0)))\n"
    batch = tmp_path / "t.csv"
    batch.write_text("x,y,z\n0.4,0,0.4\n")
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", batch)
    assert_exit(result, 1)
    assert "is an input of this command" in result.output
    assert batch.read_text() == "x,y,z\n0.4,0,0.4\n"
    result = run("ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", tmp_path / "q.txt")
    assert_exit(result, 2)
    assert "'-o'" in result.output


def help_examples(command: str) -> list[list[str]]:
    """The commands of `robosim COMMAND --help`'s Examples, continuation lines joined
    and a trailing comment (after 3 or more spaces) dropped."""
    import shlex

    result = run(command, "--help")
    assert_exit(result, 0)
    text = re.sub(r"\\\n\s*", " ", result.output.split("Examples:")[1])
    lines = [line.strip() for line in text.splitlines() if line.strip().startswith("robosim ")]
    return [shlex.split(re.split(r"\s{3,}", line)[0])[1:] for line in lines]


def test_every_help_example_runs(tmp_path, monkeypatch):
    # the six_axis example named a frame 'tool' and a joint 'j1' it does not have
    monkeypatch.chdir(tmp_path)
    (tmp_path / "robots").symlink_to(ROBOTS)
    (tmp_path / "targets.csv").write_text("x,y,z\n0.4,0.2,0.3\n0.4,0.1,0.3\n")
    model = pin.buildModelFromUrdf(str(bundled_robots()["ur5_robot"]))
    rng = np.random.default_rng(3)
    poses = []
    for _ in range(2):
        q = rng.uniform(-1, 1, model.nq)
        pose = frame_pose(model, q, "tool0")
        poses.append([*pose.translation, *pin.Quaternion(pose.rotation).coeffs()])
    np.save(tmp_path / "poses.npy", np.array(poses))
    examples = help_examples("ik")
    assert any("robots/six_axis.lsp" in args for args in examples)
    for args in examples:
        assert_exit(run(*args), 0)


# -- frames with fewer degrees of freedom than the target asks for ----------------------

COMPONENT_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")  # world axes; roll turns about x


def frame_id(model: pin.Model, frame: str) -> int:
    if model.existFrame(frame, pin.FrameType.BODY):
        return model.getFrameId(frame, pin.FrameType.BODY)
    return model.getFrameId(frame)


def direct_freedom(model: pin.Model, frame: str, seed: int = 11) -> tuple[int, list[str]]:
    """The rank of the frame's 6 x nv Jacobian (Pinocchio's getFrameJacobian,
    LOCAL_WORLD_ALIGNED) at the most of 8 random configurations within the
    limits, and the world components whose row is not zero in any of them."""
    data = model.createData()
    fid = frame_id(model, frame)
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -math.pi)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, math.pi)
    ranks, rows = [], np.zeros(6)
    for _ in range(8):
        q = rng.uniform(lo, hi)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED).reshape(6, -1)
        ranks.append(np.linalg.matrix_rank(jac))
        rows = np.maximum(rows, np.abs(jac).max(axis=1))
    return max(ranks), [n for n, r in zip(COMPONENT_NAMES, rows) if r > 1e-9]


def degrees_text(rad: float) -> str:
    """A roll or pitch as the message writes it (rounded to 1e-9 deg, %.12g)."""
    return f"{round(math.degrees(rad), 9) + 0.0:.12g}"


@pytest.fixture(scope="module")
def scara():
    """robots/scara.lsp compiled, and Pinocchio's model of the URDF."""
    compiled = run("compile", ROBOTS / "scara.lsp", "-o", "-")
    assert_exit(compiled, 0)
    return compiled.stdout, direct_model(compiled.stdout)


def scara_pose(scara, seed: int) -> pin.SE3:
    text, model = scara
    return reachable_targets(text, model, "tool", 1, seed=seed)[0]


def test_a_scara_given_a_full_orientation_says_what_it_can_match(scara):
    text, model = scara
    dof, moving = direct_freedom(model, "tool")
    assert (dof, moving) == (4, ["x", "y", "z", "yaw"])  # Pinocchio: roll and pitch rows are 0
    roll, pitch, _ = pin.rpy.matrixToRpy(frame_pose(model, pin.neutral(model), "tool").rotation)
    r, p = degrees_text(roll), degrees_text(pitch)
    target = scara_pose(scara, seed=12)  # a position it reaches
    x, y, z = (repr(float(c)) for c in target.translation)
    result = run(
        "ik", ROBOTS / "scara.lsp", "--frame", "tool", "--target", f"{x} {y} {z}",
        "--rpy", "10 20 30",
    )  # fmt: skip
    assert_exit(result, 1)
    assert result.stdout == ""
    assert result.stderr == (
        f"error: no solution: tool has {dof} degrees of freedom (x, y, z and yaw about z) "
        f"and the target asks for a pose it never takes: its roll and pitch are always {r} "
        f"and {p} deg (the "
        f'target\'s: 10 and 20 deg); ask for only what it can match: --rpy "{r} {p} YAW" '
        "(degrees, any yaw) or --position-only for the position alone\n"
    )
    # A quaternion target says the roll and pitch it stands for.
    turned = pin.Quaternion(rpy_of(0, 90, 0)).coeffs()
    result = run(
        "ik", ROBOTS / "scara.lsp", "--frame", "tool", "--target", f"{x} {y} {z}",
        "--quat", " ".join(repr(float(c)) for c in turned),
    )  # fmt: skip
    assert_exit(result, 1)
    assert "(the target's: 0 and 90 deg)" in result.stderr


def rpy_of(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's rpy in degrees as a matrix, by Pinocchio."""
    return pin.rpy.rpyToMatrix(math.radians(roll), math.radians(pitch), math.radians(yaw))


def test_what_the_message_offers_solves_the_target(scara):
    """--rpy "R P YAW" with the roll and pitch it keeps, and --position-only: solved."""
    text, model = scara
    target = scara_pose(scara, seed=13)
    x, y, z = (repr(float(c)) for c in target.translation)
    _, _, yaw = pin.rpy.matrixToRpy(target.rotation)
    for yaw_deg in (math.degrees(yaw), 30.0):
        report = ik_json(
            ROBOTS / "scara.lsp", "--frame", "tool", "--target", f"{x} {y} {z}",
            "--rpy", f"0 0 {yaw_deg!r}",
        )  # fmt: skip
        wanted = pin.SE3(rpy_of(0, 0, yaw_deg), target.translation)
        check_solution(text, model, report, "tool", wanted)
    report = ik_json(
        ROBOTS / "scara.lsp", "--frame", "tool", "--target", f"{x} {y} {z}", "--position-only"
    )
    check_solution(text, model, report, "tool", target, position_only=True)


def test_an_orientation_it_can_take_out_of_reach_is_a_plain_no_solution(scara):
    """Roll and pitch 0 are the tool's; below the quill's stroke there is no solution,
    and the message says so without blaming the degrees of freedom."""
    text, model = scara
    limits = urdf_limits(text)
    _, _, stroke = limits["quill"]
    lowest = float(frame_pose(model, q_of(model, {"quill": stroke}), "tool").translation[2])
    result = run(
        "ik", ROBOTS / "scara.lsp", "--frame", "tool", "--target", f"0.3 0.2 {lowest - 0.05!r}",
        "--rpy", "0 0 30", "--max-iterations", "200",
    )  # fmt: skip
    assert_exit(result, 1)
    assert "no solution: tool did not come within" in result.stderr
    assert "degrees of freedom" not in result.stderr
    best = float(re.search(r"position error (\S+) m", result.stderr).group(1))
    assert best == pytest.approx(0.05, rel=1e-2)  # the stroke's end, straight above


def test_fewer_degrees_than_the_fixed_values_explain_adds_the_count(scara):
    """The quill has arm1, arm2 and its own stroke: 3 degrees of freedom, its yaw
    following its position. A pose with its roll and pitch but a yaw of another
    configuration is searched for, and the failure gives the count."""
    text, model = scara
    dof, moving = direct_freedom(model, "quill")
    assert (dof, moving) == (3, ["x", "y", "z", "yaw"])
    position = reachable_targets(text, model, "quill", 1, seed=14)[0].translation
    x, y, z = (repr(float(c)) for c in position)
    result = run(
        "ik", ROBOTS / "scara.lsp", "--frame", "quill", "--target", f"{x} {y} {z}",
        "--rpy", "0 0 123", "--max-iterations", "200",
    )  # fmt: skip
    assert_exit(result, 1)
    assert result.stderr.startswith("error: no solution: quill did not come within")
    assert result.stderr.endswith(
        f"; quill has {dof} degrees of freedom (at most {dof} of x, y, z and yaw about z at "
        "once) and the target asks for 4 (x, y, z and yaw about z; the 2 others match what "
        "quill keeps), so most such targets are out of its reach "
        "(--position-only solves for the position alone)\n"
    )
    # A roll it never has is refused at once, with only --position-only to offer
    # (--rpy "0 0 YAW" asks for 4 numbers the quill cannot set apart).
    result = run(
        "ik", ROBOTS / "scara.lsp", "--frame", "quill", "--target", f"{x} {y} {z}",
        "--rpy", "5 0 123",
    )  # fmt: skip
    assert_exit(result, 1)
    assert result.stderr.endswith(
        "(the target's: 5 and 0 deg); ask for only what it can match: --position-only for "
        "the position alone\n"
    )


GANTRY_URDF = """<robot name="gantry">
  <link name="base"/><link name="cx"/><link name="cy"/><link name="cz"/><link name="tool"/>
  <joint name="sx" type="prismatic"><parent link="base"/><child link="cx"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="sy" type="prismatic"><parent link="cx"/><child link="cy"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="sz" type="prismatic"><parent link="cy"/><child link="cz"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="mount" type="fixed"><parent link="cz"/><child link="tool"/>
    <origin xyz="0 0 -0.1" rpy="0.3 -0.2 1.1"/></joint>
</robot>
"""


def test_a_frame_that_never_turns_keeps_its_whole_orientation(tmp_path):
    urdf = tmp_path / "gantry.urdf"
    urdf.write_text(GANTRY_URDF)
    model = direct_model(urdf)
    dof, moving = direct_freedom(model, "tool")
    assert (dof, moving) == (3, ["x", "y", "z"])
    home = frame_pose(model, pin.neutral(model), "tool").rotation
    r, p, y = (degrees_text(a) for a in pin.rpy.matrixToRpy(home))
    result = run("ik", urdf, "--frame", "tool", "--target", "0.5 0.5 0.1", "--rpy", "0 0 10")
    assert_exit(result, 1)
    assert result.stderr == (
        "error: no solution: tool has 3 degrees of freedom (x, y and z) and the target asks "
        f"for a pose it never takes: its roll, pitch and yaw are always {r} {p} {y} deg (the target's: 0 0 10 "
        f'deg); ask for only what it can match: --rpy "{r} {p} {y}" (degrees) or --position-only for '
        "the position alone\n"
    )
    report = ik_json(urdf, "--frame", "tool", "--target", "0.5 0.5 0.1", "--rpy", f"{r} {p} {y}")
    check_solution(GANTRY_URDF, model, report, "tool", pin.SE3(home, np.array([0.5, 0.5, 0.1])))


PLANAR_URDF = """<robot name="planar">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tip"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>
"""


def test_a_planar_arm_keeps_its_height_for_a_position_alone(tmp_path):
    urdf = tmp_path / "planar.urdf"
    urdf.write_text(PLANAR_URDF)
    model = direct_model(urdf)
    dof, moving = direct_freedom(model, "tip")
    assert (dof, moving) == (2, ["x", "y", "yaw"])
    height = float(frame_pose(model, pin.neutral(model), "tip").translation[2])
    result = run("ik", urdf, "--frame", "tip", "--target", "0.3 0.2 0.3")
    assert_exit(result, 1)
    assert result.stderr.endswith(
        "error: no solution: the origin of tip has 2 degrees of freedom (x and y) and the "
        f"target asks for a position it never takes: its z is always {height:.6g} m (the target's: 0.3 m)\n"
    )
    assert_exit(run("ik", urdf, "--frame", "tip", "--target", f"0.3 0.2 {height!r}"), 0)
    # With an orientation: no option can ask for x, y and yaw alone (2 of them at once).
    result = run("ik", urdf, "--frame", "tip", "--target", "0.3 0.2 0.3", "--rpy", "0 0 30")
    assert_exit(result, 1)
    assert result.stderr == (
        "error: no solution: tip has 2 degrees of freedom (at most 2 of x, y and yaw about z "
        "at once) and the target asks for a pose it never takes: its z is always "
        f"{height:.6g} m (the target's: 0.3 m)\n"
    )


TILTED_URDF = """<robot name="tilted">
  <link name="base"/><link name="l1"/><link name="tip"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l1"/><child link="tip"/>
    <origin xyz="0.5 0 0"/></joint>
</robot>
"""


def test_an_axis_off_the_world_axes_is_named(tmp_path):
    urdf = tmp_path / "tilted.urdf"
    urdf.write_text(TILTED_URDF)
    model = direct_model(urdf)
    dof, _ = direct_freedom(model, "tip")
    assert dof == 1
    axis = np.array([0, 0.6, 0.8])
    home = frame_pose(model, pin.neutral(model), "tip")
    target = pin.SE3(rpy_of(40, 0, 0), np.array([0.1, 0.2, 0.3]))
    off = abs(axis @ (target.translation - home.translation))  # along the axis it never moves
    a, b = home.rotation.T @ axis, target.rotation.T @ axis  # the axis seen from the frame
    angle = math.degrees(math.acos(np.clip(a @ b, -1, 1)))
    result = run("ik", urdf, "--frame", "tip", "--target", "0.1 0.2 0.3", "--rpy", "40 0 0")
    assert_exit(result, 1)
    assert result.stderr.startswith(
        "error: no solution: tip has 1 degree of freedom and the target asks for a pose it "
        "never takes: its origin stays on a plane through (0.5 0 0) m with normal (0 0.6 0.8), "
        f"{off:.3g} m from the target; it turns about (0 0.6 0.8) only, and the target's "
        "orientation is "
    )
    shown = float(re.search(r"orientation is (\S+) deg off", result.stderr).group(1))
    assert shown == pytest.approx(angle, abs=1e-6)


def test_batch_rows_beyond_the_frame_are_not_searched_and_said(tmp_path, scara):
    text, model = scara
    a, c = scara_pose(scara, seed=15), scara_pose(scara, seed=16)
    tilted = pin.SE3(rpy_of(10, 0, 0) @ a.rotation, a.translation)  # a roll the tool never has
    batch = tmp_path / "t.csv"
    write_targets(batch, [a, tilted, c])
    out = tmp_path / "q.csv"
    args = ["ik", ROBOTS / "scara.lsp", "--frame", "tool", "--batch", batch, "-o", out, "--rad"]
    result = run(*args)
    assert_exit(result, 0)
    explained = (
        f". Of these, {batch}:3 asks for what tool cannot match and was not searched: "
        "tool has 4 degrees of freedom (x, y, z and yaw about "
        "z) and its targets ask for poses it never takes: its roll and pitch are always 0 and 0 deg; ask for only "
        "what it can match: roll,pitch columns of 0,0 (degrees, any yaw) or --position-only for the "
        "position alone\n"
    )
    assert f"warning: 1 of 3 targets have no solution: {batch}:3 (success 0" in result.stderr
    assert result.stderr.endswith(explained)
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [r["success"] for r in rows] == ["1", "0", "1"]
    names = ["arm1", "arm2", "quill", "tool"]
    first = {n: float(rows[0][n]) for n in names}
    assert {n: float(rows[1][n]) for n in names} == first  # the seed: the row before's answer
    pos, ang = residuals(frame_pose(model, q_of(model, first), "tool"), tilted)
    assert float(rows[1]["position_error"]) == pytest.approx(pos, abs=1e-9)
    assert float(rows[1]["angle_error"]) == pytest.approx(ang, abs=1e-9)  # rad, about 10 deg
    for row, target in zip((rows[0], rows[2]), (a, c)):
        joints = {n: float(row[n]) for n in names}
        pos, ang = residuals(frame_pose(model, q_of(model, joints), "tool"), target)
        assert pos <= POSITION_TOL and ang <= ANGLE_TOL
    strict = run(*args, "--strict")
    assert_exit(strict, 1)
    assert f"error: 1 of 3 targets have no solution: {batch}:3 (their rows" in strict.stderr
    assert strict.stderr.endswith(explained)


@pytest.mark.parametrize(
    ("source", "frame"),
    [
        ("scara.lsp", "tool"),
        ("scara.lsp", "quill"),
        ("paper_robot.lsp", "arm4"),
        ("six_axis.lsp", "tcp"),
        ("ur5_robot", "tool0"),
        ("panda", "panda_hand"),
    ],
)
def test_the_solvers_degrees_of_freedom_are_pinocchios_rank(source, frame):
    if source.endswith(".lsp"):
        compiled = run("compile", ROBOTS / source, "-o", "-")
        assert_exit(compiled, 0)
        model, name = direct_model(compiled.stdout), str(ROBOTS / source)
    else:
        model, name = direct_model(bundled_robots()[source]), source
    dof, moving = direct_freedom(model, frame)
    kin = kinematics_of(resolve_source(name, None, []))
    freedom = IkSolver(kin, kin.frame_id(frame)).freedom(pin.neutral(kin.model))
    assert freedom.dof == dof
    if len(moving) == dof:  # every component it moves, it moves apart
        assert freedom.moves() == tuple(moving)


def test_only_the_components_that_do_not_match_are_listed(scara):
    """arm1 turns about z only, its origin fixed: a target at its x and y but
    another height lists the z alone."""
    text, model = scara
    dof, moving = direct_freedom(model, "arm1")
    assert (dof, moving) == (1, ["yaw"])
    home = frame_pose(model, pin.neutral(model), "arm1").translation
    x, y, z = (float(c) for c in home)
    result = run(
        "ik", ROBOTS / "scara.lsp", "--frame", "arm1", "--target", f"{x!r} {y!r} {z + 0.1!r}",
        "--rpy", "0 0 30",
    )  # fmt: skip
    assert_exit(result, 1)
    assert result.stderr == (
        "error: no solution: arm1 has 1 degree of freedom (yaw about z) and the target asks "
        f"for a pose it never takes: its z is always {z:.6g} m (the target's: {z + 0.1:.6g} "
        'm); ask for only what it can match: --rpy "0 0 YAW" (degrees, any yaw)\n'
    )


def noise_free(v: np.ndarray) -> str:
    """A vector as the messages write it: entries below 1e-12 as 0, %.6g."""
    return " ".join(f"{(0.0 if abs(c) < 1e-12 else float(c)) + 0.0:.6g}" for c in v)


SLIDE_URDF = """<robot name="slide">
  <link name="base"/><link name="l1"/><link name="tip"/>
  <joint name="s" type="prismatic"><parent link="base"/><child link="l1"/>
    <origin xyz="0.2 0.1 0.3" rpy="1.5707963267948966 0 0"/><axis xyz="0.6 0.8 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l1"/><child link="tip"/></joint>
</robot>
"""

TURNED_URDF = """<robot name="turned">
  <link name="base"/><link name="l1"/><link name="tip"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
    <origin rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l1"/><child link="tip"/>
    <origin xyz="0.5 0.3 0"/></joint>
</robot>
"""


def test_a_line_gives_its_direction_and_a_plane_its_normal_without_noise(tmp_path):
    """A slide along a tilted axis: the line's point and direction, as Pinocchio's
    joint axis in the world. A joint turned a quarter about x: its axis is the
    world's -y up to rounding (Pinocchio's placement), its origin on the plane y = 0
    up to rounding: both written without the noise."""
    urdf = tmp_path / "slide.urdf"
    urdf.write_text(SLIDE_URDF)
    model = direct_model(urdf)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    joint = data.oMi[model.getJointId("s")]
    direction = joint.rotation @ np.array([0.6, 0.8, 0.0])
    direction *= np.sign(direction[np.abs(direction).argmax()])
    point = frame_pose(model, pin.neutral(model), "tip").translation
    target = np.array([0.1, 0.2, 0.3])
    gap = target - point
    off = np.linalg.norm(gap - direction * (direction @ gap))
    result = run("ik", urdf, "--frame", "tip", "--target", "0.1 0.2 0.3")
    assert_exit(result, 1)
    assert result.stderr.endswith(
        "error: no solution: the origin of tip has 1 degree of freedom and the target asks "
        f"for a position it never takes: its origin stays on a line through ({noise_free(point)}) m "
        f"along ({noise_free(direction)}), {off:.3g} m from the target\n"
    )
    assert "e-1" not in result.stderr  # no rounding noise
    urdf = tmp_path / "turned.urdf"
    urdf.write_text(TURNED_URDF)
    model = direct_model(urdf)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    axis = data.oMi[model.getJointId("a")].rotation @ np.array([0.0, 0.0, 1.0])
    assert 0 < np.abs(axis[[0, 2]]).max() < 1e-12  # Pinocchio's axis has the noise
    axis *= np.sign(axis[np.abs(axis).argmax()])
    height = frame_pose(model, pin.neutral(model), "tip").translation[1]  # the plane's y
    assert 0 < abs(height) < 1e-12
    result = run("ik", urdf, "--frame", "tip", "--target", "0.1 0.2 0.3", "--rpy", "40 0 0")
    assert_exit(result, 1)
    assert result.stderr.startswith(
        "error: no solution: tip has 1 degree of freedom (at most 1 of x, z and pitch about y "
        f"at once) and the target asks for a pose it never takes: its y is always "
        f"{noise_free([height])} m (the target's: 0.2 m); it turns about ({noise_free(axis)}) "
        "only, and the target's orientation is "
    )
    assert noise_free(axis) == "0 1 0"


def test_a_path_to_a_pose_beyond_the_frame_says_why(scara):
    """robosim path's waypoint with a roll and pitch the SCARA's tool never has: the
    failure names its degrees of freedom and the roll and pitch it keeps."""
    text, model = scara
    dof, moving = direct_freedom(model, "tool")
    assert (dof, moving) == (4, ["x", "y", "z", "yaw"])
    roll, pitch, _ = pin.rpy.matrixToRpy(frame_pose(model, pin.neutral(model), "tool").rotation)
    result = run(
        "path", ROBOTS / "scara.lsp", "--frame", "tool", "-j", "arm2=60",
        "--via", "0.3 0.2 0.15 10 20 30",
    )  # fmt: skip
    assert_exit(result, 1)
    assert result.stderr.endswith(
        f"): tool has {dof} degrees of freedom (x, y, z and yaw about z) and the waypoint "
        f"asks for a pose it never takes: its roll and pitch are always "
        f"{degrees_text(roll)} and {degrees_text(pitch)} deg (the waypoint's: 10 and 20 deg)\n"
    )
    assert "the waypoint itself has no solution either" in result.stderr
    # A waypoint it can take is no such failure.
    plain = run(
        "path", ROBOTS / "scara.lsp", "--frame", "tool", "-j", "arm2=60",
        "--via", "0.3 0.2 0.15 0 0 30", "-o", "-",
    )  # fmt: skip
    assert "degrees of freedom" not in plain.stderr


def test_a_refused_rows_residuals_are_its_own_seeds(tmp_path, scara):
    """Refused rows (a roll the tool never has) hold their seed's residuals for their
    own target, by Pinocchio: the first row's seed is -j's, a later one's the last
    solution; in the CSV and the .npy alike."""
    text, model = scara
    a, c = scara_pose(scara, seed=17), scara_pose(scara, seed=18)
    roll = rpy_of(10, 0, 0)
    first = pin.SE3(roll @ c.rotation, c.translation)
    later = pin.SE3(roll @ a.rotation, c.translation)  # not row 2's position
    batch = tmp_path / "t.csv"
    write_targets(batch, [first, a, later])
    seed = {"arm1": math.radians(20), "arm2": math.radians(40), "quill": 0.05, "tool": 0.0}
    common = ["ik", ROBOTS / "scara.lsp", "--frame", "tool", "--batch", batch, "--rad"]
    joints = ",".join(f"{n}={v!r}" for n, v in seed.items())
    result = run(*common, "-o", tmp_path / "q.csv", "-j", joints)
    assert_exit(result, 0)
    rows = list(csv.DictReader(io.StringIO((tmp_path / "q.csv").read_text())))
    assert [r["success"] for r in rows] == ["0", "1", "0"]
    names = ["arm1", "arm2", "quill", "tool"]
    solved = {n: float(rows[1][n]) for n in names}
    result = run(*common, "-o", tmp_path / "q.npy", "-j", joints)
    assert_exit(result, 0)
    table = np.load(tmp_path / "q.npy")
    for i, (target, q) in enumerate(((first, seed), (later, solved))):
        row = rows[2 * i]
        assert {n: float(row[n]) for n in names} == pytest.approx(q, abs=1e-12)
        pos, ang = residuals(frame_pose(model, q_of(model, q), "tool"), target)
        assert float(row["position_error"]) == pytest.approx(pos, rel=1e-9, abs=1e-12)
        assert float(row["angle_error"]) == pytest.approx(ang, rel=1e-9)
        assert table[2 * i, :3] == pytest.approx([0.0, pos, ang], rel=1e-9, abs=1e-12)
    assert float(rows[2]["position_error"]) > 1e-3  # its own, not row 2's ~0
