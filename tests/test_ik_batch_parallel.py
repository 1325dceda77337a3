"""`robosim ik --batch` on every core: blocks of BLOCK rows, each seeded afresh, so the
rows are the same with any number of workers; in input order; checked against the
blocks solved one by one in this process and against Pinocchio run directly."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from click.testing import CliRunner

from robosim_cli.cli import cli
from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.motion import targets as T
from robosim_cli.motion.ik import IkSolver
from robosim_cli.sources.robot_source import bundled_robots, resolve_source

N = 1200  # three blocks: 500, 500, 200


def _poses(n: int):
    """Poses of tool0 at seeded configurations within the limits, by Pinocchio."""
    model = pin.buildModelFromUrdf(str(bundled_robots()["ur5_robot"]))
    data = model.createData()
    fid = model.getFrameId("tool0")
    rng = np.random.default_rng(21)
    out = []
    for _ in range(n):
        q = rng.uniform(-np.pi, np.pi, model.nq)
        pin.framesForwardKinematics(model, data, q)
        m = data.oMf[fid]
        out.append([*m.translation, *pin.Quaternion(m.rotation).coeffs()])
    return np.array(out), model, data, fid


def _run(args):
    result = CliRunner().invoke(cli, args)
    assert result.exception is None, result.output
    assert result.exit_code == 0
    return result


def test_rows_are_the_same_with_any_number_of_workers(tmp_path):
    poses, model, data, fid = _poses(N)
    np.save(tmp_path / "t.npy", poses)
    base = ["ik", "ur5_robot", "--frame", "tool0", "--batch", str(tmp_path / "t.npy")]
    _run([*base, "-o", str(tmp_path / "one.npy"), "--workers", "1"])
    _run([*base, "-o", str(tmp_path / "two.npy"), "--workers", "2"])
    _run([*base, "-o", str(tmp_path / "three.npy"), "--workers", "3"])
    one = np.load(tmp_path / "one.npy")
    assert one.shape == (N, 3 + 6)
    assert np.array_equal(one, np.load(tmp_path / "two.npy"))
    assert np.array_equal(one, np.load(tmp_path / "three.npy"))
    # in input order: each row's joint values put tool0 at that row's target
    for row, pose in zip(one, poses):
        assert row[0] == 1.0
        pin.framesForwardKinematics(model, data, row[3:])
        assert np.linalg.norm(data.oMf[fid].translation - pose[:3]) <= 1e-6


def test_blocks_are_solved_each_from_the_seed():
    poses, _, _, _ = _poses(N)
    kin = kinematics_of(resolve_source("ur5_robot", None, []))
    solver = IkSolver(kin, kin.frame_id("tool0"))
    rotations = np.array([pin.Quaternion(*q[[3, 0, 1, 2]]).matrix() for q in poses[:, 3:]])
    targets = T.Targets(poses[:, :3], rotations, None, "quat")
    seed = kin.configuration({}, limits=False)
    got = list(T.solve_blocks(solver, kin, targets, seed, workers=2))
    assert [start for start, _ in got] == [0, 500, 1000]
    for start, results in got:
        alone = T.solve_rows(solver, kin, targets, seed, range(start, start + len(results)))
        assert [r.q.tobytes() for r in results] == [r.q.tobytes() for r in alone]


def test_csv_to_standard_output_streams_in_order(tmp_path):
    poses, _, _, _ = _poses(N)
    lines = ["x,y,z"] + [",".join(repr(float(v)) for v in p[:3]) for p in poses]
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    out = _run(
        ["ik", "ur5_robot", "--frame", "tool0", "--batch", str(tmp_path / "t.csv"), "-o", "-"]
    )
    rows = [r for r in out.stdout.splitlines() if r and r[0].isdigit()]
    assert [int(r.split(",")[0]) for r in rows] == list(range(N))


def test_workers_without_a_batch_is_a_usage_error():
    result = CliRunner().invoke(
        cli, ["ik", "ur5_robot", "--frame", "tool0", "--target", "0.4 0.2 0.3", "--workers", "2"]
    )
    assert isinstance(result.exception, SystemExit)
    assert result.exit_code == 2
    assert "--workers applies to --batch only" in result.output
