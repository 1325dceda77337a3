"""Planar and floating joints (issue 22): the language, the URDF, fk's -j values
against Pinocchio and transforms written out with numpy."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
from conftest import assert_exit, rotx, roty, rotz, trans
from conftest import run_cli as run

from robosim_cli.kinematics import multidof

ROBOTS = Path(__file__).resolve().parent.parent / "robots"

PROGRAM = """
(base (a-kind-of (basedraw)) (children (arm)) (joint {kind})
  (draw (command "box" (list -0.25 -0.2 0) (list 0.25 0.2 0.2))))
(arm (a-kind-of (basedraw)) (parents (base)) (model_point (0.1 0 0.2)) (axis (0 1 0))
  (draw (command "cylinder" (list 0 0 0) 0.03 0.5)))
"""


def urdf_of(path: Path) -> str:
    result = run("compile", path, "-o", "-")
    assert_exit(result, 0)
    return result.stdout


def joint_element(text: str, name: str) -> ET.Element:
    return next(j for j in ET.fromstring(text).iter("joint") if j.get("name") == name)


def fk_json(*args) -> dict:
    result = run("fk", *args, "--format", "json")
    assert_exit(result, 0)
    return json.loads(result.stdout)


def matrix(link: dict) -> np.ndarray:
    return np.array(link["matrix"], float).reshape(4, 4)


def test_planar_and_floating_urdf(write):
    planar = urdf_of(write(PROGRAM.format(kind="planar"), "planar.lsp"))
    j = joint_element(planar, "base")
    assert j.get("type") == "planar" and j.find("parent").get("link") == "world"
    assert j.find("axis").get("xyz") == "0 0 1"
    limit = j.find("limit")  # velocity and effort only: URDF has no limits for planar
    assert limit is not None and limit.get("lower") is None and limit.get("effort") == "100"
    floating = urdf_of(write(PROGRAM.format(kind="floating"), "floating.lsp"))
    j = joint_element(floating, "base")
    assert j.get("type") == "floating"
    assert j.find("axis") is None and j.find("limit") is None
    kinds = {text: pin.buildModelFromXML(text).joints[1].shortname() for text in (planar, floating)}
    assert kinds == {planar: "JointModelPlanar", floating: "JointModelFreeFlyer"}


def test_planar_axis_other_than_z_is_an_error(write):
    text = PROGRAM.format(kind="planar").replace("(joint planar)", "(joint planar) (axis (1 0 0))")
    result = run("compile", write(text), "-o", "-")
    assert_exit(result, 1)
    assert "robot.lsp:2:" in result.stderr and "axis is (0 0 1)" in result.stderr


def test_limits_of_a_planar_joint_are_a_warning(write):
    text = PROGRAM.format(kind="planar").replace("(joint planar)", "(joint planar) (limits (0 1))")
    result = run("compile", write(text), "-o", "-")
    assert_exit(result, 0)
    assert "warning:" in result.stderr and "planar joint: its limits are ignored" in result.stderr


def test_planar_fk_against_numpy(write):
    path = write(PROGRAM.format(kind="planar"))
    rng = np.random.default_rng(22)
    for _ in range(5):
        x, y, theta, a = (float(v) for v in rng.uniform([-2, -2, -180, -90], [2, 2, 180, 90]))
        report = fk_json(path, "-j", f"base={x!r} {y!r} {theta!r}", "-j", f"arm={a!r}")
        assert report["joints"]["base"] == [x, y, theta]
        assert report["units"]["joints"]["base"] == "m m deg"
        base = trans(x, y, 0) @ rotz(theta)
        assert np.allclose(matrix(report["links"]["base"]), base, atol=1e-12)
        arm = base @ trans(0.1, 0, 0.2) @ roty(a)
        assert np.allclose(matrix(report["links"]["arm"]), arm, atol=1e-12)


def test_floating_fk_against_numpy(write):
    path = write(PROGRAM.format(kind="floating"))
    rng = np.random.default_rng(7)
    for _ in range(5):
        xyz = rng.uniform(-1, 1, 3)
        r, p, y = rng.uniform(-170, 170), rng.uniform(-80, 80), rng.uniform(-170, 170)
        value = " ".join(repr(float(v)) for v in (*xyz, r, p, y))
        report = fk_json(path, "-j", f"base={value}")
        expected = trans(*xyz) @ rotz(y) @ roty(p) @ rotx(r)  # URDF's fixed-axis rpy
        assert np.allclose(matrix(report["links"]["base"]), expected, atol=1e-12)
        assert np.allclose(report["joints"]["base"], [*xyz, r, p, y], atol=1e-12)
    rad = fk_json(path, "-j", "base=0 0 0 0 0 0.5", "--rad")
    assert np.allclose(matrix(rad["links"]["base"])[:3, :3], rotz(math.degrees(0.5))[:3, :3])


def test_multidof_q_against_pinocchio():
    """to_q and from_q are inverses, and q is Pinocchio's: the placement of a free
    flyer and a planar joint at q is the pose the values say."""
    rng = np.random.default_rng(3)
    free = pin.Model()
    free.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "f")
    planar = pin.Model()
    planar.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "p")
    for _ in range(20):
        v = (*rng.uniform(-1, 1, 3), *rng.uniform(-170, 170, 1), *rng.uniform(-80, 80, 1), 40.0)
        q = multidof.to_q("floating", v)
        data = free.createData()
        pin.forwardKinematics(free, data, q)
        expected = trans(*v[:3]) @ rotz(v[5]) @ roty(v[4]) @ rotx(v[3])
        assert np.allclose(data.oMi[1].homogeneous, expected, atol=1e-12)
        assert np.allclose(multidof.from_q("floating", q), v, atol=1e-9)
        w = (*rng.uniform(-1, 1, 2), float(rng.uniform(-179, 179)))
        q = multidof.to_q("planar", w)
        data = planar.createData()
        pin.forwardKinematics(planar, data, q)
        assert np.allclose(data.oMi[1].homogeneous, trans(w[0], w[1], 0) @ rotz(w[2]))
        assert np.allclose(multidof.from_q("planar", q), w, atol=1e-9)


def test_wrong_values_are_clear_errors(write):
    path = write(PROGRAM.format(kind="planar"))
    result = run("fk", path, "-j", "base=0.1 0.2")
    assert_exit(result, 1)
    assert "a planar joint takes 3 numbers, x y (m) theta (deg), got 2" in result.stderr
    result = run("fk", path, "-j", "base=0.1 0.2 x")
    assert_exit(result, 1)
    assert "'x' is not a finite number" in result.stderr
    result = run("fk", path, "-j", "arm=1 2")
    assert_exit(result, 1)
    assert "joint 'arm' is revolute and takes one number (an angle), got 2" in result.stderr
    floating = write(PROGRAM.format(kind="floating"), "floating.lsp")
    result = run("fk", floating, "-j", "base=1")
    assert_exit(result, 1)
    assert "takes 6 numbers, x y z (m) roll pitch yaw (deg), got 1" in result.stderr


def test_joints_lists_planar_with_its_value():
    result = run("joints", ROBOTS / "mobile_base.lsp")
    assert_exit(result, 0)
    (line,) = [ln for ln in result.stdout.splitlines() if ln.startswith("base:")]
    assert (
        "planar joint" in line
        and 'fk, dyn, render and export take -j base="x y theta": x y (m) theta (deg)' in line
    )


def test_mobile_base_fk_by_hand():
    """robots/mobile_base.lsp: the base's x, y, theta, then the turret, shoulder and
    elbow, written out as transforms."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        low, high = [-3, -3, -180, -170, -90, -150], [3, 3, 180, 170, 90, 150]
        x, y, theta, q1, q2, q3 = (float(v) for v in rng.uniform(low, high))
        report = fk_json(
            ROBOTS / "mobile_base.lsp",
            "-j",
            f"base={x!r} {y!r} {theta!r}",
            "-j",
            f"turret={q1!r},upper_arm={q2!r},forearm={q3!r}",
        )
        base = trans(x, y, 0) @ rotz(theta)
        turret = base @ trans(0.15, 0, 0.20) @ rotz(q1)
        upper = turret @ trans(0, 0, 0.10) @ roty(q2)
        fore = upper @ trans(0, 0, 0.40) @ roty(q3)
        tool = fore @ trans(0, 0, 0.30)
        for name, expected in (("base", base), ("turret", turret), ("tool", tool)):
            assert np.allclose(matrix(report["links"][name]), expected, atol=1e-12), name


# -- MJCF: MuJoCo's poses are Pinocchio's ----------------------------------------------


def mujoco_and_pinocchio(tmp_path: Path, source: Path):
    import mujoco

    out = tmp_path / "robot.xml"
    result = run("compile", source, "-o", out)
    assert_exit(result, 0)
    urdf = urdf_of(source)
    return mujoco.MjModel.from_xml_path(str(out)), pin.buildModelFromXML(urdf)


def mujoco_qpos(m, pm, q: np.ndarray) -> np.ndarray:
    """MuJoCo's qpos of Pinocchio's q, joint by joint: a planar joint's x, y and angle
    to its slides and hinge NAME_x, NAME_y, NAME_theta; a free flyer's xyz and
    quaternion (Pinocchio x y z w, MuJoCo w x y z); 1-dof joints by name."""
    import mujoco

    def adr(name: str) -> int:
        return int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)])

    qm = m.qpos0.copy()
    for jid in range(1, pm.njoints):
        j, name, part = (
            pm.joints[jid],
            pm.names[jid],
            q[pm.joints[jid].idx_q :][: pm.joints[jid].nq],
        )
        kind = j.shortname()
        if kind == "JointModelPlanar":
            for suffix, v in zip(("x", "y", "theta"), (*part[:2], math.atan2(part[3], part[2]))):
                qm[adr(f"{name}_{suffix}")] = v
        elif kind == "JointModelFreeFlyer":
            qm[adr(name) : adr(name) + 7] = [*part[:3], part[6], *part[3:6]]
        elif j.nq == 2:
            qm[adr(name)] = math.atan2(part[1], part[0])
        else:
            qm[adr(name)] = part[0]
    return qm


def random_q(pm, rng) -> np.ndarray:
    """A seeded random q: a planar joint x, y in +-2 m and any angle, a free flyer
    xyz in +-2 m and a random unit quaternion, 1-dof joints within +-pi."""
    q = pin.neutral(pm)
    for j in pm.joints[1:]:
        a = j.idx_q
        if j.nq == 4:
            t = rng.uniform(-math.pi, math.pi)
            q[a : a + 4] = [*rng.uniform(-2, 2, 2), math.cos(t), math.sin(t)]
        elif j.nq == 7:
            quat = rng.normal(size=4)
            q[a : a + 7] = [*rng.uniform(-2, 2, 3), *(quat / np.linalg.norm(quat))]
        elif j.nq == 2:
            t = rng.uniform(-math.pi, math.pi)
            q[a : a + 2] = [math.cos(t), math.sin(t)]
        else:
            q[a] = rng.uniform(-math.pi, math.pi)
    return q


def test_mjcf_poses_are_pinocchios_for_planar_and_floating_bases(tmp_path, write):
    import mujoco

    floating = write(PROGRAM.format(kind="floating"), "floating.lsp")
    rng = np.random.default_rng(2022)
    for source in (ROBOTS / "mobile_base.lsp", floating):
        m, pm = mujoco_and_pinocchio(tmp_path, source)
        assert m.nv == pm.nv
        d, pd = mujoco.MjData(m), pm.createData()
        for _ in range(10):
            q = random_q(pm, rng)
            d.qpos[:] = mujoco_qpos(m, pm, q)
            mujoco.mj_kinematics(m, d)
            pin.framesForwardKinematics(pm, pd, q)
            for b in range(1, m.nbody):
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b)
                pose = pd.oMf[pm.getFrameId(name, pin.FrameType.BODY)]
                assert np.allclose(d.xpos[b], pose.translation, atol=1e-9), name
                assert np.allclose(d.xmat[b].reshape(3, 3), pose.rotation, atol=1e-9), name


def test_mjcf_refuses_a_floating_joint_below_the_root(write, tmp_path):
    text = PROGRAM.format(kind="revolute").replace("(axis (0 1 0))", "(joint floating)")
    result = run("compile", write(text), "-o", tmp_path / "robot.xml")
    assert_exit(result, 1)
    assert "joint 'arm' is floating, and MuJoCo frees only a body whose parent is the world" in (
        result.stderr
    )
    assert "robot.lsp:4:" in result.stderr  # at the program's (joint floating)
    assert not (tmp_path / "robot.xml").exists()


# -- ball joints: three continuous joints in the URDF, one ball in MJCF and import ------

BALL = """
(base (a-kind-of (basedraw)) (children (arm {extra}))
  (draw (command "box" (list -0.25 -0.2 0) (list 0.25 0.2 0.2))))
(arm (a-kind-of (basedraw)) (parents (base)) (model_point (0.1 0 0.2)) (joint ball)
  (rotatex 10) (damping 0.5)
  (draw (command "cylinder" (list 0 0 0) 0.03 0.5)))
"""


def test_ball_urdf_is_three_continuous_joints_and_an_element(write):
    text = urdf_of(write(BALL.format(extra="")))
    root = ET.fromstring(text)
    joints = {j.get("name"): j for j in root.iter("joint")}
    chain = [("arm_ball_z", "base", "0 0 1"), ("arm_ball_y", "arm_ball_z", "0 1 0")]
    chain.append(("arm_ball_x", "arm_ball_y", "1 0 0"))
    for name, parent, axis in chain:
        j = joints[name]
        assert j.get("type") == "continuous" and j.find("parent").get("link") == parent
        assert j.find("axis").get("xyz") == axis and j.find("limit") is None
        assert j.find("dynamics").get("damping") == "0.5"
    assert joints["arm_ball_x"].find("child").get("link") == "arm"
    assert joints["arm_ball_z"].find("origin").get("xyz") == "0.1 0 0.2"
    assert joints["arm_ball_y"].find("origin").get("xyz") == "0 0 0"
    links = {lk.get("name"): lk for lk in root.iter("link")}
    assert len(links["arm_ball_z"]) == len(links["arm_ball_y"]) == 0  # massless, empty
    (ball,) = root.iter("{urn:robosim:urdf:1}ball")
    assert ball.get("joint") == "arm" and ball.get("joints") == "arm_ball_x arm_ball_y arm_ball_z"
    model = pin.buildModelFromXML(text)
    assert model.nq == 6 and model.nv == 3


def test_ball_names_are_free(write):
    program = BALL.format(extra="arm_ball_z") + "(arm_ball_z (a-kind-of (marker)) (parents (base)))"
    text = urdf_of(write(program))
    names = [j.get("name") for j in ET.fromstring(text).iter("joint")]
    assert len(names) == len(set(names)) and "arm_ball_z_" in names


def test_ball_fk_against_numpy(write):
    path = write(BALL.format(extra=""))
    rng = np.random.default_rng(31)
    for _ in range(5):
        r, p, y = (float(v) for v in rng.uniform(-170, 170, 3))
        report = fk_json(path, "-j", f"arm={r!r} {p!r} {y!r}", "--frame", "arm")
        expected = trans(0.1, 0, 0.2) @ rotx(10) @ rotz(y) @ roty(p) @ rotx(r)
        assert np.allclose(matrix(report["links"]["arm"]), expected, atol=1e-12)
        assert report["joints"]["arm"] == [r, p, y]
        assert report["units"]["joints"]["arm"] == "deg deg deg"
    result = run("fk", path, "-j", "arm=10 20")
    assert_exit(result, 1)
    assert "a ball joint takes 3 numbers, roll pitch yaw (deg), got 2" in result.stderr


def test_ball_mjcf_is_one_ball_joint_with_pinocchios_poses(write, tmp_path):
    import mujoco

    path = write(BALL.format(extra=""))
    m, pm = mujoco_and_pinocchio(tmp_path, path)
    assert m.njnt == 1 and m.jnt_type[0] == mujoco.mjtJoint.mjJNT_BALL and m.nbody == 3
    assert m.dof_damping.tolist() == [0.5, 0.5, 0.5]
    d, pd = mujoco.MjData(m), pm.createData()
    rng = np.random.default_rng(5)
    for _ in range(10):
        r, p, y = rng.uniform(-math.pi, math.pi, 3)
        q = np.array([f(a) for a in (y, p, r) for f in (math.cos, math.sin)])  # z, y, x
        rot = rotz(math.degrees(y)) @ roty(math.degrees(p)) @ rotx(math.degrees(r))
        xyzw = pin.Quaternion(rot[:3, :3]).coeffs()
        d.qpos[:] = [xyzw[3], xyzw[0], xyzw[1], xyzw[2]]
        mujoco.mj_kinematics(m, d)
        pin.framesForwardKinematics(pm, pd, q)
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "arm")
        pose = pd.oMf[pm.getFrameId("arm", pin.FrameType.BODY)]
        assert np.allclose(d.xpos[b], pose.translation, atol=1e-12)
        assert np.allclose(d.xmat[b].reshape(3, 3), pose.rotation, atol=1e-12)


def test_ball_import_reads_it_back_as_one_joint(write, tmp_path):
    path = write(BALL.format(extra=""))
    first = tmp_path / "first.urdf"
    assert_exit(run("compile", path, "-o", first), 0)
    again = tmp_path / "again.lsp"
    result = run("import", first, "-o", again)
    assert_exit(result, 0)
    assert "left out" not in result.stderr
    program = again.read_text()
    assert "(joint ball)" in program and "arm_ball" not in program
    assert urdf_of(again).replace("again", "robot") == first.read_text().replace("first", "robot")


def test_planar_and_floating_import_round_trip(write, tmp_path):
    for kind in ("planar", "floating"):
        first = tmp_path / f"{kind}.urdf"
        assert_exit(run("compile", write(PROGRAM.format(kind=kind)), "-o", first), 0)
        again = tmp_path / f"{kind}_again.lsp"
        result = run("import", first, "-o", again)
        assert_exit(result, 0)
        assert f"(joint {kind})" in again.read_text()
        back = urdf_of(again)
        assert joint_element(back, "base").get("type") == kind
        assert pin.buildModelFromXML(back).nq == pin.buildModelFromXML(first.read_text()).nq


def test_dyn_render_and_export_take_a_planar_base_value(tmp_path):
    from conftest import ROBOTS, assert_exit, run_cli

    base = ROBOTS / "mobile_base.lsp"
    moved = run_cli("dyn", base, "-j", "base=1 2 90", "--format", "json")
    assert_exit(moved, 0)
    still = run_cli("dyn", base, "--format", "json")
    assert_exit(still, 0)
    import json

    a, b = json.loads(moved.output), json.loads(still.output)
    # the base moved the centre of mass by (1, 2) in the plane; its mass is the same
    assert a["mass"] == b["mass"]
    assert abs(a["com"][0] - 1.0 - (-b["com"][1])) < 1e-9  # turned 90 deg: x' = -y
    assert abs(a["com"][1] - 2.0 - b["com"][0]) < 1e-9  # y' = x
    out = tmp_path / "p.png"
    assert_exit(run_cli("render", base, "-j", "base=1 2 90", "-o", out), 0)
    assert out.stat().st_size > 0
    glb = tmp_path / "p.glb"
    assert_exit(run_cli("export", base, "-j", "base=0.5 0 30", "-o", glb), 0)
    bad = run_cli("dyn", base, "-j", "base=1 2")
    assert_exit(bad, 1)
    assert "a planar joint takes 3 numbers" in bad.output
