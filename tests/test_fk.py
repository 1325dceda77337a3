"""robosim fk / joints / robots against Pinocchio run directly and by-hand transforms."""

from __future__ import annotations

import csv
import importlib.metadata
import io
import json
import math
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import (
    ONE_DOF,
    ROBOTS,
    assert_exit,
    paper_robot_by_hand,
    rot_axis,
    urdf_joints,
    urdf_mimics,
)
from conftest import run_cli as run

from robosim_cli.kinematics.transforms import quaternions
from robosim_cli.sources.robot_source import bundled_robots


def fk_json(*args) -> dict:
    result = run("fk", *args, "--format", "json")
    assert_exit(result, 0)
    return json.loads(result.stdout)


def pinocchio_quaternion(rotation: np.ndarray) -> np.ndarray:
    """x y z w of a rotation matrix by Pinocchio, in robosim's sign convention w >= 0."""
    q = np.array(pin.Quaternion(rotation).coeffs())  # x y z w
    return -q if q[3] < 0 else q


def direct_model(name: str):
    path = bundled_robots()[name]
    return pin.buildModelFromUrdf(str(path))


def random_q(model, rng):
    """A random configuration within limits; continuous joints by angle."""
    values = {}
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        name = model.names[jid]
        if j.nq == 2:  # continuous: (cos, sin)
            values[name] = rng.uniform(-math.pi, math.pi)
        else:
            values[name] = rng.uniform(
                model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
            )
    return values


def mimic_tags(robot: str) -> dict:
    """<mimic> of the URDF, read here independently: joint -> (driver, multiplier, offset)."""
    return urdf_mimics(bundled_robots()[robot].read_text())


@pytest.mark.parametrize("robot", ["ur5_robot", "panda", "tiago_no_hand", "kinova"])
def test_bundled_robot_fk_equals_pinocchio_directly(robot):
    model = direct_model(robot)
    data = model.createData()
    rng = np.random.default_rng(2024)
    mimics = mimic_tags(robot)  # read from the installed URDF, whatever its version has
    for _ in range(3):
        values = random_q(model, rng)
        for name, (driver, factor, offset) in mimics.items():
            values[name] = factor * values[driver] + offset
        spec = ",".join(f"{k}={v!r}" for k, v in values.items() if k not in mimics)
        got = fk_json(robot, "--rad", "-j", spec)
        q = pin.neutral(model)
        for name, v in values.items():
            j = model.joints[model.getJointId(name)]
            if j.nq == 2:
                q[j.idx_q : j.idx_q + 2] = math.cos(v), math.sin(v)
            else:
                q[j.idx_q] = v
        pin.framesForwardKinematics(model, data, q)
        bodies = [f for f in model.frames if f.type == pin.FrameType.BODY]
        assert list(got["links"]) == [f.name for f in bodies]
        for f in bodies:
            fid = model.getFrameId(f.name, pin.FrameType.BODY)
            np.testing.assert_allclose(
                got["links"][f.name]["matrix"],
                data.oMf[fid].homogeneous,
                atol=1e-9,
                err_msg=f"{robot}:{f.name}",
            )
        for name, v in values.items():
            assert got["joints"][name] == pytest.approx(v)


def test_continuous_joint_takes_one_value_in_degrees():
    continuous = [
        j for j in urdf_joints(bundled_robots()["tiago_no_hand"]) if j.get("type") == "continuous"
    ]
    assert continuous, "tiago_no_hand has no continuous joint (its wheels) to test with"
    joint, link = continuous[0].get("name"), continuous[0].find("child").get("link")
    got = fk_json("tiago_no_hand", "-j", f"{joint}=90", "--frame", link)
    model = direct_model("tiago_no_hand")
    data = model.createData()
    q = pin.neutral(model)
    j = model.joints[model.getJointId(joint)]
    q[j.idx_q : j.idx_q + 2] = 0.0, 1.0  # (cos, sin) of 90 degrees
    pin.framesForwardKinematics(model, data, q)
    fid = model.getFrameId(link, pin.FrameType.BODY)
    np.testing.assert_allclose(got["links"][link]["matrix"], data.oMf[fid].homogeneous, atol=1e-12)
    assert got["joints"][joint] == pytest.approx(90)


@pytest.mark.parametrize("q", [(45, 0, 0, 0), (10, -20, 30, -40), (-170, 90, 135, 60)])
def test_paper_robot_fk_equals_hand_composition(q):
    spec = ",".join(f"arm{i + 1}={v}" for i, v in enumerate(q))
    got = fk_json(ROBOTS / "paper_robot.lsp", "-j", spec)
    for name, m in paper_robot_by_hand(*q).items():
        np.testing.assert_allclose(got["links"][name]["matrix"], m, atol=1e-12)
        np.testing.assert_allclose(got["links"][name]["xyz"], m[:3, 3], atol=1e-12)


def test_urdf_file_source(tmp_path):
    out = tmp_path / "paper.urdf"
    assert run("compile", ROBOTS / "paper_robot.lsp", "-o", out).exit_code == 0
    got = fk_json(out, "-j", "arm1=45", "--frame", "arm4")
    np.testing.assert_allclose(
        got["links"]["arm4"]["matrix"], paper_robot_by_hand(45)["arm4"], atol=1e-12
    )


def test_pose_fields_are_consistent():
    got = fk_json(ROBOTS / "paper_robot.lsp", "-j", "arm1=30,arm2=-50,arm3=70,arm4=20")
    for link in got["links"].values():
        m = np.array(link["matrix"])
        r, p, y = np.radians(link["rpy"])
        # URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)
        rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
        ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
        rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
        np.testing.assert_allclose(rz @ ry @ rx, m[:3, :3], atol=1e-9)
        x, yq, z, w = link["quat"]
        q_mat = np.array(
            [
                [1 - 2 * (yq * yq + z * z), 2 * (x * yq - z * w), 2 * (x * z + yq * w)],
                [2 * (x * yq + z * w), 1 - 2 * (x * x + z * z), 2 * (yq * z - x * w)],
                [2 * (x * z - yq * w), 2 * (yq * z + x * w), 1 - 2 * (x * x + yq * yq)],
            ]
        )
        np.testing.assert_allclose(q_mat, m[:3, :3], atol=1e-9)


def test_table_and_csv_formats():
    table = run("fk", ROBOTS / "paper_robot.lsp", "-j", "arm1=45")
    assert table.exit_code == 0
    rows = table.stdout.splitlines()
    assert rows[0].split() == ["link", "x", "y", "z", "roll", "pitch", "yaw"]
    arm1 = rows[2].split()
    assert arm1[0] == "arm1" and float(arm1[3]) == 1.0 and float(arm1[6]) == 45.0
    result = run("fk", ROBOTS / "paper_robot.lsp", "-j", "arm1=45", "--format", "csv")
    parsed = list(csv.DictReader(io.StringIO(result.stdout)))
    assert [r["link"] for r in parsed] == ["robot", "arm1", "arm2", "arm3", "arm4"]
    expected = paper_robot_by_hand(45)["arm4"][:3, 3]
    arm4 = parsed[-1]
    np.testing.assert_allclose([float(arm4[k]) for k in "xyz"], expected, atol=1e-12)


def test_jacobian_matches_finite_differences():
    got = fk_json(
        ROBOTS / "paper_robot.lsp", "-j", "arm1=20,arm2=30", "--jacobian", "arm4", "--frame", "arm4"
    )
    jac = np.array(got["jacobian"]["matrix"])
    assert jac.shape == (6, 4) and got["jacobian"]["columns"] == ["arm1", "arm2", "arm3", "arm4"]
    h = 1e-6
    base = paper_robot_by_hand(20, 30)["arm4"]
    for k in range(4):
        q = [20.0, 30.0, 0.0, 0.0]
        q[k] += math.degrees(h)
        moved = paper_robot_by_hand(*q)["arm4"]
        np.testing.assert_allclose(jac[:3, k], (moved[:3, 3] - base[:3, 3]) / h, atol=1e-5)
        skew = (moved[:3, :3] - base[:3, :3]) / h @ base[:3, :3].T  # world angular velocity
        np.testing.assert_allclose(jac[3:, k], [skew[2, 1], skew[0, 2], skew[1, 0]], atol=1e-5)


# -- errors --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, code, message",
    [
        (
            ["-j", "armm1=10"],
            1,
            "unknown joint 'armm1' (did you mean 'arm1'?); valid joints, closest first: arm1,",
        ),
        (["-j", "arm1=200"], 1, "arm1 = 200 deg is outside its limits [-180, 180] deg"),
        (["-j", "arm1=ten"], 1, "'ten' is not a finite number"),
        (["-j", "arm1"], 2, "expected NAME=VALUE"),
        (["--frame", "hand"], 1, "unknown frame 'hand'"),
        (["--batch", ROBOTS / "paper_robot.lsp"], 2, "--batch needs -o"),
    ],
)
def test_fk_errors(args, code, message):
    result = run("fk", ROBOTS / "paper_robot.lsp", *args)
    assert_exit(result, code)
    assert message in result.output


def test_value_for_a_fixed_joint_is_an_error():
    result = run("fk", ROBOTS / "six_axis.lsp", "-j", "tool_flange=5")
    assert result.exit_code == 1 and "'tool_flange' is fixed and takes no value" in result.stderr


def test_unknown_robot_suggests_and_a_nameless_urdf_reports_why(tmp_path):
    assert "ur5_robto" not in bundled_robots()
    result = run("fk", "ur5_robto")
    assert_exit(result, 1)
    assert "did you mean 'ur5_robot'" in result.stderr
    nameless = tmp_path / "nameless.urdf"
    nameless.write_text('<robot><link name="a"/></robot>')
    result = run("fk", nameless)
    assert_exit(result, 1)
    assert "No name given for the robot" in result.stderr  # urdfdom's reason
    # Bundled URDFs without a robot name (ur3 in example-robot-data 6.0.0), found here.
    for name, path in bundled_robots().items():
        if not ET.parse(path).getroot().get("name"):
            result = run("fk", name)
            assert_exit(result, 1)
            assert "No name given for the robot" in result.stderr, name


def test_malformed_urdf_reason_is_shown(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(
        '<robot name="r"><link name="a"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="missing"/></joint></robot>'
    )
    result = run("fk", bad)
    assert result.exit_code == 1
    assert "Pinocchio cannot load this URDF" in result.stderr
    assert "does not specify limits" in result.stderr  # urdfdom's reason, from C stderr


# -- joints and robots ---------------------------------------------------------------------


def test_joints_lists_movable_joints_in_order():
    result = run("joints", "tiago_no_hand", "--format", "json")
    assert_exit(result, 0)
    rows = json.loads(result.stdout)
    model = direct_model("tiago_no_hand")
    assert [r["name"] for r in rows] == list(model.names)[1:]
    # Each row against the installed URDF, read here.
    urdf = {j.get("name"): j for j in urdf_joints(bundled_robots()["tiago_no_hand"])}
    for row in rows:
        j = urdf[row["name"]]
        kind = j.get("type")
        assert row["type"] == kind, row
        axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
        np.testing.assert_allclose(row["axis"], axis / np.linalg.norm(axis), atol=1e-12)
        if kind == "continuous":
            assert row["limits"] is None, row
            continue
        limit = [float(j.find("limit").get(k)) for k in ("lower", "upper")]
        if kind == "revolute":
            assert row["unit"] == "deg" and row["limits"] == pytest.approx(np.degrees(limit)), row
        else:
            assert row["unit"] == "m" and row["limits"] == pytest.approx(limit), row
    kinds = {row["type"] for row in rows}
    assert {"prismatic", "revolute", "continuous"} <= kinds, "tiago no longer has every kind"
    table = run("joints", ROBOTS / "scara.lsp").stdout
    assert table.splitlines()[0].split() == ["joint", "type", "axis", "limits", "unit"]


def installed_urdfs() -> dict[str, Path]:
    """Every URDF example-robot-data installed (its own file list), by the name robosim
    should give it: the file's stem, or PACKAGE/STEM where two stems collide."""
    dist = importlib.metadata.distribution("example-robot-data")
    paths = [Path(str(dist.locate_file(f))) for f in dist.files or () if f.suffix == ".urdf"]
    stems = Counter(p.stem for p in paths)
    names = {}
    for p in paths:
        package = p.parts[p.parts.index("example-robot-data") + 2]  # .../robots/PACKAGE/...
        names[p.stem if stems[p.stem] == 1 else f"{package}/{p.stem}"] = p
    return names


def test_robots_lists_every_installed_urdf_with_its_dof():
    result = run("robots", "--format", "json")
    assert_exit(result, 0)
    entries = {e["name"]: e for e in json.loads(result.stdout)}
    installed = installed_urdfs()
    assert installed and sorted(entries) == sorted(installed)
    refused = []
    for name, path in installed.items():
        entry = entries[name]
        assert Path(entry["file"]).resolve() == path.resolve(), name
        try:
            pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError):
            refused.append(name)
            assert not entry["loads"] and entry["problem"], name
            if not ET.parse(path).getroot().get("name"):
                assert "No name given for the robot" in entry["problem"], name
            continue
        assert entry["loads"], name
        # DoF from the URDF: one per revolute, continuous or prismatic joint, mimics too.
        assert entry["dof"] == sum(ONE_DOF[j.get("type")] for j in urdf_joints(path)), name
    text = run("robots").stdout
    if refused:
        assert f"Left out, {len(refused)} that Pinocchio cannot load" in text
        assert all(f"  {name}: " in text for name in refused)
    else:
        assert "Left out" not in text
    assert f"{len(installed) - len(refused)} robots load in Pinocchio." in text


# -- batches -------------------------------------------------------------------------


def test_batch_npy_equals_single_poses(tmp_path):
    rng = np.random.default_rng(5)
    values = rng.uniform(-170, 170, size=(6, 4))  # degrees, for the single poses' -j
    batch = tmp_path / "q.npy"
    np.save(batch, np.radians(values))  # arrays are SI: radians
    out = tmp_path / "poses.npy"
    result = run(
        "fk",
        ROBOTS / "paper_robot.lsp",
        "--batch",
        batch,
        "-o",
        out,
        "--frame",
        "arm4",
        "--frame",
        "arm2",
    )
    assert result.exit_code == 0, result.output
    poses = np.load(out)
    assert poses.shape == (6, 2, 4, 4)
    for i, row in enumerate(values):
        single = fk_json(
            ROBOTS / "paper_robot.lsp",
            "-j",
            ",".join(f"arm{k + 1}={float(v)!r}" for k, v in enumerate(row)),
        )
        np.testing.assert_allclose(poses[i, 0], single["links"]["arm4"]["matrix"], atol=1e-12)
        np.testing.assert_allclose(poses[i, 1], single["links"]["arm2"]["matrix"], atol=1e-12)


def test_batch_csv_subset_of_joints_to_csv(tmp_path):
    batch = tmp_path / "q.csv"
    # (10, 25): Pinocchio's own quaternion of that pose has w < 0, robosim's w > 0
    batch.write_text("arm3,arm1\n10,25\n-30,45\n\n0,0\n")
    out = tmp_path / "poses.csv"
    result = run("fk", ROBOTS / "paper_robot.lsp", "--batch", batch, "-o", out, "-j", "arm2=15")
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [r["frame"] for r in rows] == ["arm4"] * 3  # the leaf link by default
    for row, (q3, q1) in zip(rows, [(10, 25), (-30, 45), (0, 0)]):
        expected = paper_robot_by_hand(q1, 15, q3)["arm4"]
        np.testing.assert_allclose([float(row[k]) for k in "xyz"], expected[:3, 3], atol=1e-12)
        quat = [float(row[k]) for k in ("qx", "qy", "qz", "qw")]
        want = pinocchio_quaternion(expected[:3, :3])
        assert want[3] > 1e-6  # w clear of 0: the sign is defined by w >= 0
        np.testing.assert_allclose(quat, want, atol=1e-12)


def test_batch_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("arm1,arm2\n10,20\n30,abc\n")
    result = run("fk", ROBOTS / "paper_robot.lsp", "--batch", bad, "-o", tmp_path / "o.npy")
    assert (
        result.exit_code == 1 and f"{bad}:3:4: error: 'abc' is not a finite number" in result.stderr
    )
    limits = tmp_path / "lim.csv"
    limits.write_text("arm1\n10\n20\n190\n200\n")
    result = run("fk", ROBOTS / "paper_robot.lsp", "--batch", limits, "-o", tmp_path / "o.npy")
    assert result.exit_code == 1
    assert f"{limits}:4:1: error: row 3: arm1 = 190 deg is outside its limits" in result.stderr
    assert not (tmp_path / "o.npy").exists()
    result = run(
        "fk", ROBOTS / "paper_robot.lsp", "--batch", limits, "-o", tmp_path / "o.npy", "--no-limits"
    )
    assert result.exit_code == 0 and np.load(tmp_path / "o.npy").shape == (4, 1, 4, 4)
    shape = tmp_path / "s.npy"
    np.save(shape, np.zeros((3, 2)))
    result = run("fk", ROBOTS / "paper_robot.lsp", "--batch", shape, "-o", tmp_path / "o2.npy")
    assert (
        result.exit_code == 1
        and "expected an N x 4 array" in result.stderr
        and "arm1, arm2, arm3, arm4" in result.stderr
    )
    result = run("fk", ROBOTS / "paper_robot.lsp", "--batch", shape, "-o", tmp_path / "o.txt")
    assert result.exit_code == 2


def test_quaternions_match_pinocchio():
    rng = np.random.default_rng(0)
    angles = np.concatenate([rng.uniform(-180, 180, 200), [179.9, -179.9, 0.0, 1e-7]])
    mats = np.array([rot_axis(rng.normal(size=3), a)[:3, :3] for a in angles])
    ours = quaternions(mats)
    for m, q in zip(mats, ours):
        np.testing.assert_allclose(q, pinocchio_quaternion(m), atol=1e-12)
    # Half turns: w = 0, so both signs keep w >= 0; the rotation must still be right.
    for m in (np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1]), np.diag([-1.0, -1, 1])):
        (q,) = quaternions(m[None])
        ref = np.array(pin.Quaternion(m).coeffs())
        assert q[3] == pytest.approx(0, abs=1e-12)
        assert np.allclose(q, ref, atol=1e-12) or np.allclose(q, -ref, atol=1e-12)


def test_progress_shows_only_on_a_terminal_after_a_second(monkeypatch, capsys):
    import robosim_cli.progress as progress_module

    class Tty(io.StringIO):
        def isatty(self):
            return True

    fake = Tty()
    monkeypatch.setattr(progress_module.sys, "stderr", fake)
    p = progress_module.Progress(100, "fk")
    p(50)
    assert fake.getvalue() == ""  # under a second: silent
    p.start -= 2
    p(100)
    assert "fk: 100/100 (100%)" in fake.getvalue()


def test_mimic_joints_follow_their_driver(write):
    src = write(
        "(r (a-kind-of (box0)) (width 1) (length 1) (height 1) (children (c d)))\n"
        "(c (parents (r)) (a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.1))\n"
        "(d (parents (r)) (a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.1) (mimic (c 2 5)))\n"
    )
    got = fk_json(src, "-j", "c=10")
    assert got["joints"]["d"] == pytest.approx(25)
    np.testing.assert_allclose(got["links"]["d"]["rpy"], [0, 0, 25], atol=1e-9)
    result = run("fk", src, "-j", "d=10")
    assert (
        result.exit_code == 1 and "mimics 'c' (d = 2 * c + 5 deg); set 'c' instead" in result.stderr
    )
    rows = json.loads(run("joints", src, "--format", "json").stdout)
    assert [r["name"] for r in rows] == ["c"]  # the .npy batch columns: drivers only
    batch = write("c\n10\n-20\n", "q.csv")
    out = batch.parent / "p.npy"
    assert run("fk", src, "--batch", batch, "-o", out, "--frame", "d").exit_code == 0
    yaw = [np.degrees(np.arctan2(m[1, 0], m[0, 0])) for m in np.load(out)[:, 0]]
    np.testing.assert_allclose(yaw, [25, -35], atol=1e-9)


def test_mimic_of_a_mimic_is_an_error(errors_of):
    errs = errors_of(
        "(r (children (a b c)))\n(a (parents (r)))\n(b (parents (r)) (mimic a))\n(c (parents (r)) (mimic b))\n"
    )
    assert any("which is itself a mimic" in m for _, _, m in errs)


@pytest.mark.parametrize(
    "args, code, message",
    [
        (["-j", "arm1=1", "-j", "arm1=2"], 2, "joint 'arm1' is given twice"),
        (["-j", "arm1=1_0"], 1, "is not a finite number"),
        (["-j", "arm1=inf"], 1, "is not a finite number"),
        (["-j", "arm1=nan"], 1, "is not a finite number"),
        (["--jacobian", "arm4", "--format", "csv"], 2, "--jacobian needs"),
        (["-o", "{tmp}/x.npy"], 2, "needs --batch"),
        (["--root", "robot"], 0, ""),
    ],
)
def test_fk_ambiguous_or_malformed_input(tmp_path, args, code, message):
    result = run(
        "fk", ROBOTS / "paper_robot.lsp", *[str(a).replace("{tmp}", str(tmp_path)) for a in args]
    )
    assert result.exit_code == code, result.output
    assert message in result.output


def test_root_is_for_programs_only():
    result = run("fk", "ur5_robot", "--root", "base_link")
    assert (
        result.exit_code == 2
        and "--root chooses the root object of a .lsp program" in result.output
    )


def test_batch_rejects_non_finite_and_odd_arrays(tmp_path):
    for name, array in (
        ("nan.npy", np.full((2, 4), np.nan)),
        ("c.npy", np.ones((2, 4), complex)),
        ("inf.npy", np.array([[0, 0, np.inf, 0]])),
    ):
        np.save(tmp_path / name, array)
        result = run(
            "fk",
            ROBOTS / "paper_robot.lsp",
            "--batch",
            tmp_path / name,
            "-o",
            tmp_path / "o.npy",
            "--no-limits",
        )
        assert result.exit_code == 1, name
        assert "not a finite number" in result.stderr or "expected real numbers" in result.stderr
    (tmp_path / "junk.npy").write_bytes(b"\x93NUMPY garbage" * 10)
    result = run(
        "fk", ROBOTS / "paper_robot.lsp", "--batch", tmp_path / "junk.npy", "-o", tmp_path / "o.npy"
    )
    assert result.exit_code == 1 and "not a .npy array of numbers" in result.stderr
    dup = tmp_path / "dup.csv"
    dup.write_text("arm1,arm1\n1,2\n")
    result = run("fk", ROBOTS / "paper_robot.lsp", "--batch", dup, "-o", tmp_path / "o.npy")
    assert result.exit_code == 1 and "named twice in the header" in result.stderr
    bom = tmp_path / "bom.csv"
    bom.write_bytes("\ufeffarm1\n10\n".encode())
    assert (
        run("fk", ROBOTS / "paper_robot.lsp", "--batch", bom, "-o", tmp_path / "b.npy").exit_code
        == 0
    )
    assert not (tmp_path / "o.npy").exists()


def test_malformed_xml_is_located(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    result = run("fk", bad)
    assert result.exit_code == 1
    assert result.stderr.startswith(f"{bad}:3:3: error: not well-formed XML: mismatched tag")
