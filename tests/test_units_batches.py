""".npy batches are SI (radians, metres) in and out, --deg reads degrees; CSV
batches follow --joint (degrees unless --rad); JSON says its units and echoes
joint values without conversion noise.

Poses are compared with the paper robot composed by hand (conftest) and with
Pinocchio run directly."""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROBOTS, paper_robot_by_hand
from conftest import assert_exit as exited
from conftest import run_cli as run

PAPER = ROBOTS / "paper_robot.lsp"


def test_npy_batch_is_radians(tmp_path):
    rng = np.random.default_rng(11)
    values = rng.uniform(-3.0, 3.0, size=(5, 4))  # radians, within ±180°
    batch, out = tmp_path / "q.npy", tmp_path / "p.npy"
    np.save(batch, values)
    result = run("fk", PAPER, "--batch", batch, "-o", out, "--frame", "arm4")
    exited(result, 0)
    assert "q.npy read in radians" in result.stderr and "metres" in result.stderr
    poses = np.load(out)
    for i, row in enumerate(values):
        expected = paper_robot_by_hand(*np.degrees(row))["arm4"]
        np.testing.assert_allclose(poses[i, 0], expected, atol=1e-12)


def test_npy_batch_with_deg_is_degrees(tmp_path):
    rng = np.random.default_rng(12)
    values = rng.uniform(-170, 170, size=(4, 4))
    batch, out = tmp_path / "q.npy", tmp_path / "p.npy"
    np.save(batch, values)
    result = run("fk", PAPER, "--batch", batch, "--deg", "-o", out, "--frame", "arm4")
    exited(result, 0)
    assert "q.npy read in degrees" in result.stderr
    for i, row in enumerate(values):
        np.testing.assert_allclose(
            np.load(out)[i, 0], paper_robot_by_hand(*row)["arm4"], atol=1e-12
        )


def test_npy_degrees_without_deg_are_out_of_limits(tmp_path):
    batch = tmp_path / "q.npy"
    np.save(batch, np.array([[45.0, 0, 0, 0]]))
    result = run("fk", PAPER, "--batch", batch, "-o", tmp_path / "p.npy")
    exited(result, 1)
    assert "arm1 = 45 rad is outside its limits" in result.stderr


def test_csv_batch_follows_joint_units(tmp_path):
    deg = tmp_path / "deg.csv"
    deg.write_text("arm1,arm3\n30,-45\n")
    rad = tmp_path / "rad.csv"
    rad.write_text(f"arm1,arm3\n{math.radians(30)!r},{math.radians(-45)!r}\n")
    expected = paper_robot_by_hand(30, 0, -45)["arm4"]
    for batch, flags, unit in ((deg, [], "degrees"), (rad, ["--rad"], "radians")):
        out = tmp_path / f"{batch.stem}.csv.out.csv"
        result = run("fk", PAPER, "--batch", batch, *flags, "-o", out)
        exited(result, 0)
        assert f"{batch.name} read in {unit}" in result.stderr
        (row,) = csv.DictReader(io.StringIO(out.read_text()))
        np.testing.assert_allclose([float(row[k]) for k in "xyz"], expected[:3, 3], atol=1e-12)


def test_prismatic_columns_are_metres(tmp_path):
    batch = tmp_path / "q.npy"
    np.save(batch, np.array([[0.0, 0.0, 0.05, 0.0]]))  # scara: arm1 arm2 quill tool
    result = run("fk", ROBOTS / "scara.lsp", "--batch", batch, "-o", tmp_path / "p.npy")
    exited(result, 0)
    assert "read in radians and metres" in result.stderr


def test_rad_and_deg_together_is_a_usage_error(tmp_path):
    batch = tmp_path / "q.npy"
    np.save(batch, np.zeros((1, 4)))
    exited(run("fk", PAPER, "--batch", batch, "--rad", "--deg", "-o", tmp_path / "p.npy"), 2)


def test_help_names_the_units():
    text = run("fk", "--help").output
    assert "SI: radians" in text and "degrees with --deg" in text and "metres" in text


# -- JSON units and echoed values ---------------------------------------------------


def test_fk_json_carries_units_and_echoes_values_as_typed():
    result = run("fk", PAPER, "-j", "arm1=30,arm2=0.1,arm3=-12.3", "--format", "json")
    exited(result, 0)
    report = json.loads(result.stdout)
    assert report["units"]["joints"] == {f"arm{k}": "deg" for k in range(1, 5)}
    assert report["units"]["xyz"] == "m" and report["units"]["rpy"].startswith("deg")
    assert report["joints"] == {"arm1": 30.0, "arm2": 0.1, "arm3": -12.3, "arm4": 0.0}
    assert '"arm1": 30.0' in result.stdout  # as typed, not 29.999999999999996
    rad = json.loads(run("fk", PAPER, "--rad", "-j", "arm1=0.5", "--format", "json").stdout)
    assert rad["units"]["joints"]["arm1"] == "rad" and rad["joints"]["arm1"] == 0.5


def test_fk_json_jacobian_units():
    report = json.loads(run("fk", PAPER, "--jacobian", "arm4", "--format", "json").stdout)
    assert "per rad" in report["units"]["jacobian"]


def test_a_mimic_follower_is_echoed_without_noise(write):
    src = write(
        "(r (a-kind-of (box0)) (width 1) (length 1) (height 1) (children (c d)))\n"
        "(c (parents (r)) (a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.1))\n"
        "(d (parents (r)) (a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.1)"
        " (mimic (c 2 5)))\n"
    )
    report = json.loads(run("fk", src, "-j", "c=10", "--format", "json").stdout)
    assert report["joints"] == {"c": 10.0, "d": 25.0}


def test_dyn_json_carries_units_and_the_pose():
    result = run("dyn", ROBOTS / "scara.lsp", "-j", "arm1=30,quill=0.1", "--format", "json")
    exited(result, 0)
    report = json.loads(result.stdout)
    assert report["values"]["arm1"] == 30.0 and report["values"]["quill"] == 0.1
    units = report["units"]
    assert units["values"]["arm1"] == "deg" and units["values"]["quill"] == "m"
    assert units["gravity_torque"] == {"arm1": "N·m", "arm2": "N·m", "quill": "N", "tool": "N·m"}
    assert units["mass"] == "kg" and units["com"].startswith("m")
    assert report["gravity"] == [0.0, 0.0, -9.81]


def test_joints_rows_say_their_unit_and_limits_read_back(tmp_path):
    from robosim_cli.sources.robot_source import bundled_robots

    rows = json.loads(run("joints", "ur5_robot", "--format", "json").stdout)
    model = pin.buildModelFromUrdf(str(bundled_robots()["ur5_robot"]))
    for row in rows:
        j = model.joints[model.getJointId(row["name"])]
        assert row["unit"] == "deg"
        lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
        assert [math.radians(v) for v in row["limits"]] == [lo, hi]  # exactly


@pytest.mark.parametrize("flag", [[], ["--rad"]])
def test_table_says_its_units(flag):
    result = run("fk", PAPER, *flag)
    exited(result, 0)
    assert "x y z in m; roll pitch yaw in degrees" in result.stdout.splitlines()[-1]
