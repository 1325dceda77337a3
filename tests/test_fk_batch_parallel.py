"""`robosim fk --batch` on every core: the pool's poses are bit for bit those of
this process (--workers 1) and of Pinocchio's framesForwardKinematics run here
directly (np.array_equal, not allclose); the CSV output is byte for byte the same.

Pool tests run under test_parallel's generous alarm, which checks that no worker
is left over."""

from __future__ import annotations

import io
import json
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_exit
from conftest import run_cli as run
from test_parallel import alarm, no_children  # noqa: F401 - the fixture, autouse

from robosim_cli.kinematics import batch
from robosim_cli.sources.robot_source import bundled_robots

N = 3 * batch.MIN_ROWS + 17  # several chunks, the last one uneven


def ur5():
    model = pin.buildModelFromUrdf(str(bundled_robots()["ur5_robot"]))
    rng = np.random.default_rng(24)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    return model, rng.uniform(lo, hi, size=(N, model.nq))


def pinocchio_poses(model, qs, frames):
    """framesForwardKinematics over the rows, as a user would write it."""
    data = model.createData()
    ids = [model.getFrameId(f) for f in frames]
    out = np.empty((len(qs), len(ids), 4, 4))
    for i, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, q)
        for k, fid in enumerate(ids):
            out[i, k] = data.oMf[fid].homogeneous
    return out


def fk_batch(tmp_path, q_path, out_name, *extra):
    out = tmp_path / out_name
    result = run("fk", "ur5_robot", "--rad", "--batch", q_path, "-o", out, *extra)
    assert_exit(result, 0)
    return out, result


@pytest.mark.parametrize("frames", [["tool0"], ["tool0", "wrist_1_link", "base_link"]])
def test_pool_equals_one_process_and_pinocchio(tmp_path, frames):
    model, qs = ur5()
    # .npy columns are `robosim joints` order: for the UR5, Pinocchio's q layout
    joints = run("joints", "ur5_robot", "--format", "json")
    assert_exit(joints, 0)
    names = [j["name"] for j in json.loads(joints.stdout)]
    assert names == [model.names[j] for j in range(1, model.njoints)]
    q_path = tmp_path / "q.npy"
    np.save(q_path, qs)
    frame_args = [a for f in frames for a in ("--frame", f)]
    one, r1 = fk_batch(tmp_path, q_path, "one.npy", *frame_args, "--workers", "1")
    two, r2 = fk_batch(tmp_path, q_path, "two.npy", *frame_args, "--workers", "2")
    a, b = np.load(one), np.load(two)
    assert a.shape == (N, len(frames), 4, 4)
    assert np.array_equal(a, b)
    expected = pinocchio_poses(model, qs, frames)
    assert np.array_equal(b, expected)
    saved = io.BytesIO()
    np.save(saved, expected)
    assert two.read_bytes() == one.read_bytes() == saved.getvalue()  # np.save's bytes
    assert r1.stderr.replace("one.npy", "two.npy") == r2.stderr  # the same summary line


def test_csv_output_is_the_same_bytes(tmp_path):
    _, qs = ur5()
    q_path = tmp_path / "q.npy"
    rows = 2 * batch.MIN_ROWS + 5  # two chunks: the pool
    np.save(q_path, qs[:rows])
    one, _ = fk_batch(tmp_path, q_path, "one.csv", "--workers", "1")
    two, _ = fk_batch(tmp_path, q_path, "two.csv", "--workers", "2")
    assert one.read_bytes() == two.read_bytes()
    root = ET.parse(bundled_robots()["ur5_robot"]).getroot()
    parents = {j.find("parent").get("link") for j in root.findall("joint")}
    leaves = [link.get("name") for link in root.findall("link") if link.get("name") not in parents]
    lines = one.read_text().splitlines()
    assert len(lines) == 1 + rows * len(leaves)  # the header, then each leaf link per row
    assert {r.split(",")[1] for r in lines[1:]} == set(leaves)


def test_batch_poses_in_process_and_pooled():
    model, qs = ur5()
    ids = [model.getFrameId("tool0"), model.getFrameId("forearm_link")]
    expected = pinocchio_poses(model, qs, ["tool0", "forearm_link"])
    for workers in (1, 2, 3, None):
        seen: list[int] = []
        got = batch.batch_poses(model, qs, ids, workers=workers, progress=seen.append)
        assert np.array_equal(got, expected), workers
        assert seen == sorted(seen) and seen[-1] == N  # rows done, in order, to the end


@pytest.mark.parametrize("frames", [["tool0"], ["tool0", "forearm_link"]])
@pytest.mark.parametrize("per_update", [0, 30, 10_000])  # frame by frame, or all frames
@pytest.mark.parametrize("part_by_part", [False, True])
def test_each_way_of_computing_gives_the_same(monkeypatch, frames, per_update, part_by_part):
    """updateFramePlacement per frame or framesForwardKinematics; the placement
    copied as one block of 12 numbers or (the fallback) its two parts."""
    model, qs = ur5()
    ids = [model.getFrameId(f) for f in frames]
    expected = pinocchio_poses(model, qs[:2500], frames)
    monkeypatch.setattr(batch, "WORTH_ROWS", 10**9)  # row by row, no copies of the robot
    monkeypatch.setattr(batch, "FRAMES_PER_UPDATE", per_update)
    if part_by_part:
        monkeypatch.setattr(batch, "joined", lambda data, fid: None)
    assert np.array_equal(batch.batch_poses(model, qs[:2500], ids), expected)


def test_joined_view_follows_pinocchio():
    model, qs = ur5()
    data = model.createData()
    fid = model.getFrameId("tool0")
    view = batch.joined(data, fid)
    assert view is not None  # this Pinocchio lays a placement out as one block
    pin.forwardKinematics(model, data, qs[0])
    placement = pin.updateFramePlacement(model, data, fid)
    assert np.array_equal(view[:9].reshape(3, 3).T, placement.rotation)
    assert np.array_equal(view[9:], placement.translation)


def test_empty_and_tiny_batches():
    model, qs = ur5()
    ids = [model.getFrameId("tool0")]
    assert batch.batch_poses(model, qs[:0], ids, workers=2).shape == (0, 1, 4, 4)
    assert np.array_equal(
        batch.batch_poses(model, qs[:3], ids, workers=2), pinocchio_poses(model, qs[:3], ["tool0"])
    )


def test_workers_needs_a_batch():
    result = run("fk", "ur5_robot", "--workers", "2")
    assert_exit(result, 2)
    assert "--workers applies to --batch only" in result.output
    result = run("fk", "ur5_robot", "--workers", "0")
    assert_exit(result, 2)


def random_rows(model, n, seed):
    """n random configurations: within the limits, continuous joints as cos, sin."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(model.lowerPositionLimit, -np.pi)
    hi = np.minimum(model.upperPositionLimit, np.pi)
    qs = rng.uniform(lo, hi, size=(n, model.nq))
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq == 2 and joint.nv == 1:  # continuous: a unit (cos, sin)
            angle = rng.uniform(-np.pi, np.pi, n)
            qs[:, joint.idx_q], qs[:, joint.idx_q + 1] = np.cos(angle), np.sin(angle)
    return qs


@pytest.mark.parametrize(
    "robot, frames",
    [
        ("ur5_robot", ["tool0", "base_link", "universe"]),
        ("panda", ["panda_hand", "panda_leftfinger"]),
        ("kinova", ["j2s6s200_end_effector"]),  # continuous joints: q holds cos, sin
    ],
)
def test_several_rows_per_call_are_the_same_bits(robot, frames):
    from robosim_cli.kinematics.replicas import Replicas

    model = pin.buildModelFromUrdf(str(bundled_robots()[robot]))
    ids = [model.getFrameId(f) for f in frames]
    qs = random_rows(model, 2 * batch.MIN_ROWS + 1, 5)  # odd: the last call is padded
    side = Replicas.of(model, ids)
    assert side is not None and side.copies >= 2
    buf = np.empty((len(qs), len(ids), 12))
    side.placements(qs, buf)
    got = np.empty((len(qs), len(ids), 4, 4))
    batch.homogeneous(buf, got)
    expected = pinocchio_poses(model, qs, frames)
    assert got.tobytes() == expected.tobytes()  # bit for bit, signed zeros included
    pooled = batch.batch_poses(model, qs, ids, workers=2)  # two chunks: the pool
    assert pooled.tobytes() == expected.tobytes()


def test_no_copies_where_they_would_not_pay_or_cannot_be_made(monkeypatch):
    from robosim_cli.kinematics import replicas

    model, _ = ur5()
    ids = [model.getFrameId("tool0")]
    assert replicas.Replicas.of(model, []) is None
    chain = pin.Model()  # 30 joints: one copy is already a big Data
    for j in range(30):
        chain.addJoint(j, pin.JointModelRZ(), pin.SE3.Identity(), f"j{j}")
    assert replicas.Replicas.of(chain, [0]) is None
    monkeypatch.setattr(replicas, "OWN_Q_JOINTS", ("JointModelMimic",))  # none of the UR5's
    assert replicas.Replicas.of(model, ids) is None
    qs = ur5()[1][:2500]  # and then the row-by-row way, the same poses
    assert np.array_equal(batch.batch_poses(model, qs, ids), pinocchio_poses(model, qs, ["tool0"]))
