"""`robosim joints`: every axis shown as it is, reversed and zero-width limits shown,
warned about and enforced the same way by every value check.

Axes are compared with the URDF's own numbers normalised here; poses with
Pinocchio run directly and with rotations composed by hand."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pinocchio as pin
from conftest import assert_exit as exited
from conftest import rot_axis
from conftest import run_cli as run

AXES = """<robot name="axes">
  <link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
  <joint name="wheel" type="continuous"><parent link="l0"/><child link="l1"/>
    <axis xyz="0 0 -1"/></joint>
  <joint name="tilt" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="l2"/><child link="l3"/>
    <axis xyz="0 0 -2"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="roll" type="revolute"><parent link="l3"/><child link="l4"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""

URDF_AXES = {"wheel": (0, 0, -1), "tilt": (0, 1, 1), "slide": (0, 0, -2), "roll": (1, 0, 0)}


def test_every_axis_is_shown(tmp_path):
    path = tmp_path / "axes.urdf"
    path.write_text(AXES)
    rows = {r["name"]: r for r in json.loads(run("joints", path, "--format", "json").stdout)}
    for name, axis in URDF_AXES.items():
        unit = np.asarray(axis, float) / np.linalg.norm(axis)
        np.testing.assert_allclose(rows[name]["axis"], unit, atol=1e-15, err_msg=name)
    table = run("joints", path)
    exited(table, 0)
    lines = {ln.split()[0]: ln for ln in table.stdout.splitlines()[1:]}
    assert re.search(r"continuous\s+0 0 -1\s+unbounded", lines["wheel"])
    assert re.search(r"revolute\s+0 0\.707107 0\.707107\s+", lines["tilt"])
    assert re.search(r"prismatic\s+0 0 -1\s+0 \.\. 0\.5\s+m", lines["slide"])
    assert " - " not in table.stdout


def test_a_minus_z_continuous_joint_turns_the_other_way(tmp_path):
    path = tmp_path / "axes.urdf"
    path.write_text(AXES)
    got = json.loads(run("fk", path, "-j", "wheel=30", "--frame", "l1", "--format", "json").stdout)
    np.testing.assert_allclose(got["links"]["l1"]["matrix"], rot_axis((0, 0, -1), 30), atol=1e-12)
    assert got["joints"]["wheel"] == 30.0


LIMITS = """<robot name="lim">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="rev" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.5" upper="-0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="flat" type="revolute"><parent link="b"/><child link="c"/>
    <axis xyz="1 0 0"/>
    <limit effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_reversed_and_zero_width_limits_are_shown_and_warned(tmp_path):
    path = tmp_path / "lim.urdf"
    path.write_text(LIMITS)
    result = run("joints", path, "--format", "json")
    exited(result, 0)
    rows = {r["name"]: r for r in json.loads(result.stdout)}
    assert rows["rev"]["limits"] == [math.degrees(0.5), math.degrees(-0.5)]
    assert rows["rev"]["limits_problem"] == "reversed"
    assert rows["flat"]["limits"] == [0.0, 0.0] and rows["flat"]["limits_problem"] == "zero width"
    lines = LIMITS.splitlines()
    rev_line = next(i for i, ln in enumerate(lines, 1) if 'lower="0.5"' in ln)
    flat_line = next(i for i, ln in enumerate(lines, 1) if '<limit effort="1"' in ln)
    assert f"{path}:{rev_line}:5: warning: joint 'rev' has lower 0.5 rad > upper -0.5 rad" in (
        result.stderr
    )
    assert (
        f"{path}:{flat_line}:5: warning: joint 'flat' has limits 0 .. 0 deg (URDF's default: "
        "its <limit> gives no lower and upper)"
    ) in result.stderr
    assert "'rev' has lower 0.5 rad > upper -0.5 rad: its limits are reversed" in result.stderr
    assert result.stderr.count("are reversed") == 1, result.stderr
    table = run("joints", path, "--rad").stdout
    assert "0.5 .. -0.5 (reversed)" in table and "0 .. 0 (zero width)" in table
    assert "unbounded" not in table


def test_values_are_checked_against_the_limits_as_shown(tmp_path):
    path = tmp_path / "lim.urdf"
    path.write_text(LIMITS)
    result = run("fk", path, "-j", "rev=0")
    exited(result, 1)
    assert "rev = 0 deg is outside its limits" in result.stderr and "reversed" in result.stderr
    assert "--no-limits" in result.stderr
    result = run("fk", path, "-j", "flat=10")
    exited(result, 1)
    assert "zero width" in result.stderr and "only 0 is within them" in result.stderr
    exited(run("fk", path, "-j", "flat=0"), 0)
    # The batch check says the same as the single one.
    batch = tmp_path / "q.csv"
    batch.write_text("flat\n0\n10\n")
    result = run("fk", path, "--batch", batch, "-o", tmp_path / "p.npy")
    exited(result, 1)
    assert f"{batch}:3:1: error: row 2: flat = 10 deg is outside its limits [0, 0] deg" in (
        result.stderr
    )
    assert not (tmp_path / "p.npy").exists()


def test_no_limits_uses_such_joints_like_pinocchio(tmp_path):
    path = tmp_path / "lim.urdf"
    path.write_text(LIMITS)
    result = run(
        "fk", path, "--rad", "-j", "rev=0.2,flat=-0.7", "--no-limits", "--frame", "c",
        "--format", "json",
    )  # fmt: skip
    exited(result, 0)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = pin.neutral(model)
    q[model.joints[model.getJointId("rev")].idx_q] = 0.2
    q[model.joints[model.getJointId("flat")].idx_q] = -0.7
    pin.framesForwardKinematics(model, data, q)
    expected = data.oMf[model.getFrameId("c", pin.FrameType.BODY)].homogeneous
    np.testing.assert_allclose(json.loads(result.stdout)["links"]["c"]["matrix"], expected)


def test_ordinary_limits_warn_nothing(tmp_path):
    path = tmp_path / "axes.urdf"
    path.write_text(AXES)
    result = run("joints", path)
    exited(result, 0)
    assert "warning" not in result.stderr
