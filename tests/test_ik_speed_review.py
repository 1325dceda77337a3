"""Review of issue 24 (compiled IK loop, reach bound, `ik --batch` on every core):
each test is a problem found, with its expectation computed independently
(Pinocchio run here, the geometry of a hand-written robot)."""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
from click.testing import CliRunner

from robosim_cli.cli import cli
from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.motion.ik import IkSolver
from robosim_cli.motion.ik_search import Stop
from robosim_cli.sources.robot_source import bundled_robots, resolve_source

REPO = Path(__file__).resolve().parents[1]

# A mimic joint before the first settable joint of the frame's chain: b (prismatic
# along x) follows a, which sits on another branch; r turns the tip 0.5 m out.
MIMIC_FIRST = """<robot name="mimicfirst">
  <link name="base"/><link name="A"/><link name="B"/><link name="C"/><link name="T"/>
  <joint name="a" type="prismatic"><parent link="base"/><child link="A"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="b" type="prismatic"><parent link="base"/><child link="B"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/>
    <mimic joint="a" multiplier="1" offset="0"/></joint>
  <joint name="r" type="revolute"><parent link="B"/><child link="C"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tipj" type="fixed"><parent link="C"/><child link="T"/><origin xyz="0.5 0 0"/></joint>
</robot>
"""

# A continuous mimic with an offset (mc follows d1), and a prismatic mimic of that mimic.
MIMIC_OF_CONTINUOUS_MIMIC = """<robot name="mm">
  <link name="base"/><link name="A"/><link name="B"/><link name="C"/><link name="T"/>
  <joint name="d1" type="continuous"><parent link="base"/><child link="A"/><axis xyz="0 0 1"/></joint>
  <joint name="mc" type="continuous"><parent link="A"/><child link="B"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/><mimic joint="d1" multiplier="1" offset="0.5"/></joint>
  <joint name="mp" type="prismatic"><parent link="B"/><child link="C"/><origin xyz="0.2 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="mc" multiplier="0.1" offset="0"/></joint>
  <joint name="t" type="fixed"><parent link="C"/><child link="T"/><origin xyz="0.1 0 0"/></joint>
</robot>
"""

# A prismatic mimic of a continuous joint, multiplier 1.
PRISMATIC_MIMIC_OF_CONTINUOUS = """<robot name="cm">
  <link name="base"/><link name="A"/><link name="B"/><link name="T"/>
  <joint name="d" type="continuous"><parent link="base"/><child link="A"/><axis xyz="0 0 1"/></joint>
  <joint name="m" type="prismatic"><parent link="A"/><child link="B"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-10" upper="10" effort="1" velocity="1"/>
    <mimic joint="d" multiplier="1" offset="0"/></joint>
  <joint name="t" type="fixed"><parent link="B"/><child link="T"/><origin xyz="0.1 0 0"/></joint>
</robot>
"""


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _kin(source):
    return kinematics_of(resolve_source(str(source), None, []))


def _invoke(args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _frame_at(kin, fid: int, q: np.ndarray) -> pin.SE3:
    data = kin.model.createData()
    pin.framesForwardKinematics(kin.model, data, q)
    return data.oMf[fid].copy()


def _check_solution(kin, fid: int, q: np.ndarray, target: pin.SE3, position_only: bool) -> None:
    """Pinocchio, here, on the returned configuration: at the target, within limits."""
    m = _frame_at(kin, fid, q).actInv(target)
    assert np.linalg.norm(m.translation) <= 1e-6
    if not position_only:
        assert np.linalg.norm(pin.log3(m.rotation)) <= 1e-5
    model = kin.model
    assert np.all(q >= model.lowerPositionLimit - 1e-9)
    assert np.all(q <= model.upperPositionLimit + 1e-9)


def _same_search(kin, fid: int, target: pin.SE3, seed: np.ndarray, position_only: bool) -> None:
    """The compiled loop and the Python loop: the Python one solves (checked by Pinocchio),
    and both end the same way after the same iterations and restarts, q within rounding."""
    compiled = IkSolver(kin, fid, position_only=position_only)
    python = IkSolver(kin, fid, position_only=position_only, compiled=False)
    # (the compiled loop may decline a chain, as it does a mimic of a continuous joint:
    # then the default solver runs the Python loop; either way it must agree)
    a, b = compiled.solve(target, seed), python.solve(target, seed)
    assert b.success
    _check_solution(kin, fid, b.q, target, position_only)
    assert (a.success, a.iterations, a.restarts, a.stop) == (
        b.success,
        b.iterations,
        b.restarts,
        b.stop,
    )
    assert np.allclose(a.q, b.q, atol=1e-9)


# -- the reach bound -----------------------------------------------------------------


def test_reach_bound_counts_a_mimic_before_the_first_settable_joint(tmp_path):
    # b follows a and carries r: at a = b = 0.7, r = 0 the tip is at (1.2, 0, 0), 1.2 m
    # from r's origin at the seed (b = 0), but b moves r's origin. robosim says "beyond
    # the chain's reach: ... 0.5 m" without searching.
    path = _write(tmp_path, "mimicfirst.urdf", MIMIC_FIRST)
    kin = _kin(path)
    model = kin.model
    fid = model.getFrameId("T")
    q = np.zeros(model.nq)
    for name, value in (("a", 0.7), ("b", 0.7), ("r", 0.0)):
        q[model.joints[model.getJointId(name)].idx_q] = value
    target = _frame_at(kin, fid, q)
    assert np.allclose(target.translation, [1.2, 0, 0])  # reachable, by construction
    solver = IkSolver(kin, fid, position_only=True)
    assert solver.beyond_reach(target, kin.home()) is None
    result = solver.solve(target, kin.home())
    assert result.stop != Stop.BEYOND_REACH
    assert result.success
    _check_solution(kin, fid, result.q, target, True)
    cli_result = _invoke(["ik", path, "--frame", "T", "--target", "1.2 0 0"])
    assert cli_result.exception is None, cli_result.output
    assert cli_result.exit_code == 0, cli_result.output


def _fourbar_with_wrist(tmp_path: Path) -> Path:
    """robots/fourbar.lsp with a revolute wrist on the rocker's end (the rocker is a
    passive joint of the loop, moved by the crank)."""
    text = (REPO / "robots" / "fourbar.lsp").read_text()
    anchor = "  (limits (-180 180))\n  ; the rocker's end"
    assert anchor in text
    text = text.replace(anchor, "  (limits (-180 180))\n  (children (wrist))\n  ; the rocker's end")
    text += """
(wrist
  (a-kind-of (bar))
  (parents (rocker))
  (length 0.2)
  (model_point (list (the 'length 'rocker) 0 0.02))
  (joint revolute)
  (limits (-90 90)))
"""
    return _write(tmp_path, "fourbar_wrist.lsp", text)


def test_reach_bound_counts_a_passive_loop_joint_before_the_first_settable_joint(tmp_path):
    # The wrist frame sits on the rocker's end, which the crank moves through the loop;
    # the wrist joint (the first settable joint on the chain) is at the frame's origin,
    # so the bound is 0 m and every target but the seed's is said to be beyond reach.
    path = _fourbar_with_wrist(tmp_path)
    kin = _kin(path)
    fid = kin.frame_id("wrist")
    q = kin.configuration({"crank": math.pi / 2, "wrist": 0.0}, degrees=False)
    target = _frame_at(kin, fid, q)  # Pinocchio, at a closed configuration
    seed = kin.home()
    assert np.linalg.norm(target.translation - _frame_at(kin, fid, seed).translation) > 1e-3
    solver = IkSolver(kin, fid, position_only=True)
    assert solver.beyond_reach(target, seed) is None
    result = solver.solve(target, seed)
    assert result.stop != Stop.BEYOND_REACH
    xyz = " ".join(repr(float(c)) for c in target.translation)
    cli_result = _invoke(["ik", path, "--frame", "wrist", "--target", xyz])
    assert cli_result.exception is None, cli_result.output
    assert cli_result.exit_code == 0, cli_result.output


# -- the compiled loop against the Python loop ------------------------------------------------


def test_compiled_loop_declines_a_mimic_of_a_continuous_joint(tmp_path):
    for name, text in (
        ("mm.urdf", MIMIC_OF_CONTINUOUS_MIMIC),
        ("cm.urdf", PRISMATIC_MIMIC_OF_CONTINUOUS),
    ):
        kin = _kin(_write(tmp_path, name, text))
        assert IkSolver(kin, kin.model.getFrameId("T"))._chain is None


def test_compiled_loop_follows_a_mimic_of_a_continuous_mimic(tmp_path):
    # mp = 0.1 * mc, mc = d1 + 0.5 as a continuous angle (in (-pi, pi], as fk and
    # Kinematics.apply_mimics set it). At d1 = 2.9 rad the Python loop solves the pose;
    # the compiled loop models mp as 0.1 * (d1 + 0.5) unwrapped and gives up.
    path = _write(tmp_path, "mm.urdf", MIMIC_OF_CONTINUOUS_MIMIC)
    kin = _kin(path)
    fid = kin.model.getFrameId("T")
    q = kin.configuration({"d1": 2.9}, degrees=False)
    target = _frame_at(kin, fid, q)
    for position_only in (True, False):
        _same_search(kin, fid, target, kin.home(), position_only)


def test_compiled_loop_follows_a_prismatic_mimic_of_a_continuous_joint(tmp_path):
    # m = d (a length, multiplier 1) with d continuous: the Python loop (and fk) take d's
    # angle in (-pi, pi]; the compiled loop skips that for a multiplier of 1, so from a
    # seed at 3 rad the two searches take different paths.
    path = _write(tmp_path, "cm.urdf", PRISMATIC_MIMIC_OF_CONTINUOUS)
    kin = _kin(path)
    fid = kin.model.getFrameId("T")
    target = _frame_at(kin, fid, kin.configuration({"d": -3.0}, degrees=False))
    seed = kin.configuration({"d": 3.0}, degrees=False)
    _same_search(kin, fid, target, seed, True)


# -- messages ---------------------------------------------------------------------------------


def test_far_target_with_a_fine_tolerance_is_beyond_reach_not_an_internal_error():
    # --target within +-1e9 and --tolerance within (0, 1e9]: both valid. robosim crashed
    # (exit 3, "internal error: ValueError: max() arg is an empty sequence"): the freedom
    # test rounds 1e8 m into a position the 3-dof origin "never takes", then finds no
    # coordinate to name. The target is 1e8 m away: beyond reach, exit 1.
    result = _invoke(
        [
            "ik",
            "ur5_robot",
            "--frame",
            "tool0",
            "--target",
            "1e8 0 0",
            "--tolerance",
            "1e-9",
            "--no-unit-warnings",
        ]
    )
    assert isinstance(result.exception, SystemExit), result.output
    assert result.exit_code == 1, result.output
    assert "internal error" not in result.output
    assert "beyond the chain's reach" in result.output


def test_batch_far_row_with_a_fine_tolerance_is_not_called_unmatchable(tmp_path):
    # The same rounding in a batch: the row is listed among those tool0 "cannot match",
    # with an empty reason ("... its targets ask for positions it never takes: ").
    batch = _write(tmp_path, "far.csv", "x,y,z\n0.4,0.1,0.3\n1e8,0,0\n")
    out = tmp_path / "q.csv"
    result = _invoke(
        [
            "ik",
            "ur5_robot",
            "--frame",
            "tool0",
            "--batch",
            batch,
            "-o",
            out,
            "--tolerance",
            "1e-9",
            "--no-unit-warnings",
        ]
    )
    assert result.exception is None, result.output
    assert result.exit_code == 0, result.output
    assert "cannot match" not in result.output
    assert "never takes: \n" not in result.output


def test_batch_csv_coordinate_beyond_the_limit_is_an_error_at_its_cell(tmp_path):
    # --target refuses coordinates beyond +-1e9; a batch row of 1e300 was solved: numpy's
    # RuntimeWarnings (overflow) on stderr, position_error "inf" written, exit 0.
    batch = _write(tmp_path, "big.csv", "x,y,z\n0.4,0.1,0.3\n1e300,0,0\n")
    out = tmp_path / "q.csv"
    result = _invoke(["ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out])
    assert isinstance(result.exception, SystemExit), result.output
    assert result.exit_code == 1, result.output
    assert "RuntimeWarning" not in result.output
    assert f"{batch}:3:1: error" in result.output
    assert not out.exists()


def test_batch_npy_coordinate_beyond_the_limit_is_an_error_naming_its_row(tmp_path):
    batch = tmp_path / "big.npy"
    np.save(batch, np.array([[0.4, 0.1, 0.3], [1e300, 0.0, 0.0]]))
    out = tmp_path / "q.npy"
    result = _invoke(["ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out])
    assert isinstance(result.exception, SystemExit), result.output
    assert result.exit_code == 1, result.output
    assert "RuntimeWarning" not in result.output
    assert "row 2" in result.output
    assert not out.exists()


# -- batches --------------------------------------------------------------------------------


def _ur5_poses(n: int, seed: int) -> list[list[float]]:
    """Poses (x y z qx qy qz qw) of the UR5's tool0 at seeded configurations, by Pinocchio."""
    model = pin.buildModelFromUrdf(str(bundled_robots()["ur5_robot"]))
    data = model.createData()
    fid = model.getFrameId("tool0")
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(n):
        pin.framesForwardKinematics(model, data, rng.uniform(-np.pi, np.pi, model.nq))
        m = data.oMf[fid]
        poses.append([*m.translation, *pin.Quaternion(m.rotation).coeffs()])
    return poses


def test_batch_row_is_the_single_solve_from_the_previous_rows_printed_values(tmp_path):
    # ik.md, Determinism: "a batch row is the single solve of its target from the previous
    # row's joint values". The CSV's degrees do not read back to the radians the batch
    # seeded the next row with, so `-j` with them gives other last digits, and at some
    # rows another solution altogether (with --rad the rows are reproduced exactly).
    poses = _ur5_poses(12, 3)
    batch = tmp_path / "poses.npy"
    np.save(batch, np.array(poses))
    out = tmp_path / "q.csv"
    result = _invoke(
        ["ik", "ur5_robot", "--frame", "tool0", "--batch", batch, "-o", out, "--workers", "1"]
    )
    assert result.exception is None, result.output
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    joints = [
        name
        for name in rows[0]
        if name not in ("index", "success", "position_error", "angle_error")
    ]
    mismatched = []
    for i in range(1, len(rows)):
        assert rows[i - 1]["success"] == "1"
        single = _invoke(
            [
                "ik",
                "ur5_robot",
                "--frame",
                "tool0",
                "--target",
                " ".join(repr(float(v)) for v in poses[i][:3]),
                "--quat",
                " ".join(repr(float(v)) for v in poses[i][3:]),
                "--format",
                "csv",
                "-j",
                ",".join(f"{n}={rows[i - 1][n]}" for n in joints),
            ]
        )
        assert single.exception is None, single.output
        assert single.exit_code == 0, single.output
        line = next(r for r in csv.DictReader(io.StringIO(single.stdout)))
        if [line[n] for n in joints] != [rows[i][n] for n in joints]:
            mismatched.append(i)
    assert mismatched == []


def test_too_few_freedoms_message_counts_one_other_in_the_singular():
    # The four-bar's coupler origin moves on a circle (1 degree of freedom) in the plane
    # z = 0.01; a target in that plane off the circle (inside it: within the reach bound)
    # is searched and fails with "(x and y; the 1 others match what coupler keeps)".
    result = _invoke(
        ["ik", REPO / "robots" / "fourbar.lsp", "--frame", "coupler", "--target", "0.05 0 0.01"]
    )
    assert isinstance(result.exception, SystemExit), result.output
    assert result.exit_code == 1, result.output
    assert "1 degree of freedom" in result.output
    assert "the 1 others" not in result.output


def test_batch_to_a_terminal_keeps_progress_out_of_the_csv_rows(tmp_path):
    # `-o -` on a terminal: the progress line ("\rik: 2000/16000 (12%) 1.1 s", no newline)
    # and the streamed rows share the screen, so a row is glued to the progress text
    # ("... 1.1 s2000,1,1.4e-10,..."). Run in a pseudo-terminal, both streams on it.
    import os
    import pty
    import subprocess
    import sys

    poses = _ur5_poses(16000, 8)
    batch = tmp_path / "poses.npy"
    np.save(batch, np.array(poses))
    main, side = pty.openpty()
    args = ["ik", "ur5_robot", "--frame", "tool0", "--batch", str(batch), "-o", "-"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "robosim_cli.cli", *args, "--workers", "2"],
        stdin=subprocess.DEVNULL,
        stdout=side,
        stderr=side,
    )
    os.close(side)
    chunks = []
    while True:
        try:
            chunk = os.read(main, 1 << 16)
        except OSError:  # the terminal's other side closed
            break
        if not chunk:
            break
        chunks.append(chunk)
    assert proc.wait() == 0
    os.close(main)
    screen = b"".join(chunks).decode()
    # a progress text followed on the same line by anything but the end of the line
    glued = re.findall(r"ik: \d+/\d+ \(\s*\d+%\)\s+[\d.]+ s[^\r\n]+", screen)
    assert glued == []
