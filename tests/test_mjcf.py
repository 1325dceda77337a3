"""`robosim compile SOURCE -o robot.xml`: MJCF, verified against MuJoCo itself (issue 21).

For the programs of robots/ and example-robot-data's panda, ur5_robot, talos and
solo12, the file robosim writes is loaded by MuJoCo from disk (as a user loads it), and
compared with Pinocchio run directly on the source's URDF:
- every body's pose after mj_kinematics at 20 seeded random configurations (1e-9 m);
- the total mass, and every body's mass, centre and inertia tensor against the URDF's
  <inertial> (1e-9 relative);
- mj_fullM against Pinocchio's CRBA, and qfrc_bias at rest against the gravity torques
  `robosim dyn` prints (1e-8 relative);
and a mimic follower stays at multiplier x driver + offset while MuJoCo simulates.
"""

from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_exit
from conftest import run_cli as run

from robosim_cli.sources.robot_source import resolve_source

REPO = Path(__file__).resolve().parent.parent
PROGRAMS = ["paper_robot", "scara", "six_axis", "mobile_lift"]  # paper_table2 and 4 have errors
BUNDLED = ["panda", "ur5_robot", "talos_full_v2", "solo12"]
SOURCES = [str(REPO / "robots" / f"{p}.lsp") for p in PROGRAMS] + BUNDLED


def _compiled(tmp_path: Path, source: str, *extra: str) -> tuple[mujoco.MjModel, str]:
    out = tmp_path / "robot.xml"
    result = run("compile", source, "-o", out, *extra)
    assert_exit(result, 0)
    return mujoco.MjModel.from_xml_path(str(out)), resolve_source(source).urdf_text


def _random_q(pm, m, rng) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    """A configuration for Pinocchio and the same one for MuJoCo (by joint name)."""
    q, qm, values = pin.neutral(pm), m.qpos0.copy(), {}
    for jid in range(1, pm.njoints):
        j, name = pm.joints[jid], pm.names[jid]
        lo, hi = pm.lowerPositionLimit[j.idx_q], pm.upperPositionLimit[j.idx_q]
        if j.nq == 2 or not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
            lo, hi = -np.pi, np.pi
        v = float(rng.uniform(lo, hi))
        q[j.idx_q : j.idx_q + j.nq] = [np.cos(v), np.sin(v)] if j.nq == 2 else [v]
        qm[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = v
        values[name] = v
    return q, qm, values


def _dofs(pm, m) -> list[int]:
    """MuJoCo's dof of each of Pinocchio's joints, in Pinocchio's order."""
    return [
        int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, pm.names[j])])
        for j in range(1, pm.njoints)
    ]


@pytest.mark.parametrize("source", SOURCES, ids=lambda s: Path(s).stem)
def test_mujoco_loads_it_and_its_kinematics_and_dynamics_are_pinocchios(tmp_path, source):
    m, urdf = _compiled(tmp_path, source)
    d = mujoco.MjData(m)
    pm = pin.buildModelFromXML(urdf)
    pd = pm.createData()
    assert m.nv == pm.nv
    dofs = _dofs(pm, m)
    rng = np.random.default_rng(21)
    for _ in range(20):
        q, qm, _ = _random_q(pm, m, rng)
        d.qpos[:], d.qvel[:] = qm, 0
        mujoco.mj_forward(m, d)
        pin.framesForwardKinematics(pm, pd, q)
        for b in range(1, m.nbody):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b)
            pose = pd.oMf[pm.getFrameId(name, pin.FrameType.BODY)]
            np.testing.assert_allclose(d.xpos[b], pose.translation, rtol=0, atol=1e-9)
            np.testing.assert_allclose(d.xmat[b].reshape(3, 3), pose.rotation, rtol=0, atol=1e-9)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        crba = pin.crba(pm, pd, q)
        crba = np.triu(crba) + np.triu(crba, 1).T
        scale = np.abs(crba).max()
        np.testing.assert_allclose(full[np.ix_(dofs, dofs)], crba, rtol=0, atol=1e-8 * scale)
    assert sum(m.body_mass) == pytest.approx(sum(i.mass for i in pm.inertias), rel=1e-12)


@pytest.mark.parametrize("source", ["ur5_robot", str(REPO / "robots" / "six_axis.lsp")])
def test_qfrc_bias_at_rest_is_dyns_gravity_torque(tmp_path, source):
    m, urdf = _compiled(tmp_path, source)
    d = mujoco.MjData(m)
    pm = pin.buildModelFromXML(urdf)
    rng = np.random.default_rng(5)
    for _ in range(3):
        _, qm, values = _random_q(pm, m, rng)
        given = ",".join(f"{n}={v!r}" for n, v in values.items())
        result = run("dyn", source, "--rad", "-j", given, "--format", "json")
        assert_exit(result, 0)
        torque = json.loads(result.stdout)["gravity_torque"]
        d.qpos[:], d.qvel[:] = qm, 0
        mujoco.mj_forward(m, d)
        expected = np.array([torque[pm.names[j]] for j in range(1, pm.njoints)])
        got = d.qfrc_bias[_dofs(pm, m)]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8 * np.abs(expected).max())


def _urdf_inertials(urdf: str) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """Each link's (mass, centre, tensor about the centre in the link frame), read
    from the URDF's text here, independent of robosim."""
    out = {}
    for link in ET.fromstring(urdf).iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        origin = inertial.find("origin")
        xyz = [
            float(x)
            for x in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()
        ]
        rpy = [
            float(x)
            for x in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()
        ]
        i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        tensor = np.array(
            [
                [i["ixx"], i["ixy"], i["ixz"]],
                [i["ixy"], i["iyy"], i["iyz"]],
                [i["ixz"], i["iyz"], i["izz"]],
            ]
        )
        rot = pin.rpy.rpyToMatrix(*rpy)
        mass = float(inertial.find("mass").get("value"))
        out[link.get("name")] = (mass, np.array(xyz), rot @ tensor @ rot.T)
    return out


@pytest.mark.parametrize("source", ["panda", "talos_full_v2", str(REPO / "robots" / "scara.lsp")])
def test_every_bodys_inertial_is_the_urdfs(tmp_path, source):
    m, urdf = _compiled(tmp_path, source)
    for name, (mass, com, tensor) in _urdf_inertials(urdf).items():
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        assert b >= 0, name
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, m.body_iquat[b])
        rot = rot.reshape(3, 3)
        got = rot @ np.diag(m.body_inertia[b]) @ rot.T
        assert m.body_mass[b] == pytest.approx(mass, rel=1e-12, abs=0)
        np.testing.assert_allclose(m.body_ipos[b], com, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            got, tensor, rtol=0, atol=1e-9 * max(np.abs(tensor).max(), 1e-12)
        )


def test_every_link_is_a_body_and_every_joint_a_joint_of_its_name(tmp_path):
    m, urdf = _compiled(tmp_path, "panda")
    root = ET.fromstring(urdf)
    links = {el.get("name") for el in root.iter("link")}
    bodies = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, m.nbody)}
    assert bodies == links  # none merged away, the fixed ones welded
    moving = {el.get("name") for el in root.iter("joint") if el.get("type") != "fixed"}
    assert {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)} == moving
    # the base is fixed to the world, as the URDF's root
    root_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "panda_link0")
    assert m.body_parentid[root_body] == 0 and m.body_jntnum[root_body] == 0


def test_a_mimic_follower_stays_at_multiplier_times_driver_plus_offset(tmp_path):
    m, urdf = _compiled(tmp_path, "panda")
    mimic = next(el for el in ET.fromstring(urdf).iter("joint") if el.find("mimic") is not None)
    follower, driver = mimic.get("name"), mimic.find("mimic").get("joint")
    multiplier = float(mimic.find("mimic").get("multiplier", 1))
    offset = float(mimic.find("mimic").get("offset", 0))
    d = mujoco.MjData(m)
    actuator = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, driver)
    f_adr = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, follower)]
    d_adr = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, driver)]
    # the arm held at the panda's ready pose: at qpos0 (joint6 at 0) the hand folds
    # against link5, which the opening fingers would touch
    for name, value in (("panda_joint4", -2.356), ("panda_joint6", 1.571)):
        d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = value
        d.ctrl[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)] = value
    worst = 0.0
    widest = 0.0
    for step in range(2000):  # 4 s: the fingers open to 3 cm and close, twice, smoothly
        t = step * m.opt.timestep
        d.ctrl[actuator] = 0.015 * (1 - np.cos(2 * np.pi * t / 2))
        mujoco.mj_step(m, d)
        worst = max(worst, abs(d.qpos[f_adr] - (multiplier * d.qpos[d_adr] + offset)))
        widest = max(widest, d.qpos[d_adr])
    assert widest > 0.025  # it moved
    assert worst < 1e-4


FIXED_UP = """<?xml version="1.0"?>
<robot name="fixups">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="point"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="empty"/>
  <link name="odd"><inertial><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.01"/></inertial></link>
  <link name="locked"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j_point" type="revolute"><parent link="base"/><child link="point"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <joint name="j_empty" type="revolute"><parent link="point"/><child link="empty"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <joint name="j_odd" type="revolute"><parent link="base"/><child link="odd"/><origin xyz="0 0.2 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <joint name="j_locked" type="revolute"><parent link="base"/><child link="locked"/><origin xyz="0 -0.2 0"/><axis xyz="1 0 0"/><limit lower="0.5" upper="0.5" effort="5" velocity="1"/></joint>
</robot>
"""


def test_what_mujoco_refuses_is_fixed_with_a_warning_at_its_element(tmp_path):
    """A point mass that moves, a moving link of no mass, a tensor against the
    triangle inequality, a joint of no range: Pinocchio loads them, MuJoCo refuses
    them; the MJCF gets the nearest thing MuJoCo takes, each warned at its element."""
    urdf = tmp_path / "fixups.urdf"
    urdf.write_text(FIXED_UP)
    out = tmp_path / "fixups.xml"
    result = run("compile", urdf, "-o", out)
    assert_exit(result, 0)
    lines = FIXED_UP.splitlines()

    def at(needle: str) -> str:
        k = next(n for n, line in enumerate(lines) if needle in line)
        return f"{urdf}:{k + 1}:"

    assert at('<link name="point">') in result.output and "is a point mass" in result.output
    assert "link 'empty' moves but has no mass" in result.output
    assert "link 'odd': its inertia is no body's" in result.output
    assert at('name="j_locked"') in result.output and "has no range" in result.output
    m = mujoco.MjModel.from_xml_path(str(out))
    odd = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "odd")
    a, b, c = sorted(m.body_inertia[odd])
    assert c <= a + b * (1 + 1e-9)  # a body's moments now
    assert m.body_mass[odd] == pytest.approx(0.2)


def test_every_listed_robot_compiles_to_an_mjcf_mujoco_loads(tmp_path):
    from robosim_cli.sources.catalog import catalog

    names = [e.name for e in catalog() if e.problem is None]
    assert len(names) >= 60
    failed = []
    for name in names:
        out = tmp_path / f"{name.replace('/', '_')}.xml"
        result = run("compile", name, "-o", out)
        if result.exit_code != 0:
            failed.append((name, result.output[-300:]))
            continue
        mujoco.MjModel.from_xml_path(str(out))
    assert failed == []


def _floor_contacts(m: mujoco.MjModel, d: mujoco.MjData) -> list[float]:
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    return [c.dist for c in d.contact[: d.ncon] if floor in (c.geom1, c.geom2)]


@pytest.mark.parametrize("source", ["solo12", "talos_reduced"])
def test_a_floating_robot_in_a_scene_starts_resting_on_the_floor(tmp_path, source):
    """With --floating --scene the free base starts lifted so that, at qpos0 (every joint
    at 0), MuJoCo's own collision finds the robot touching the floor but not in it: no
    floor contact deeper than 1e-6 m, and lowered by 1 mm it is in the floor."""
    m, _ = _compiled(tmp_path, source, "--floating", "--scene")
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert m.qpos0[2] > 0.1  # lifted: both stand more than 10 cm tall
    assert all(dist > -1e-6 for dist in _floor_contacts(m, d))
    d.qpos[2] -= 1e-3
    mujoco.mj_forward(m, d)
    assert min(_floor_contacts(m, d)) < -0.9e-3
    text = (tmp_path / "robot.xml").read_text()
    assert f"The free base starts {m.qpos0[2]:.6g} m up" in text


@pytest.mark.parametrize("source", ["panda", "solo12"])
def test_no_two_links_collide_at_home(tmp_path, source):
    """Pairs whose collision meshes overlap at home (panda's link5/link7 and hand, solo12's
    base and upper legs) are excluded, as `robosim path` leaves them out: MuJoCo run on
    the file finds no contact at home (every joint at 0 within its range)."""
    m, _ = _compiled(tmp_path, source)
    d = mujoco.MjData(m)
    for j in range(m.njnt):
        if m.jnt_limited[j]:
            d.qpos[m.jnt_qposadr[j]] = np.clip(0.0, *m.jnt_range[j])
    mujoco.mj_forward(m, d)
    assert d.ncon == 0
    assert (
        "Not colliding (their collision geometries touch at home"
        in (tmp_path / "robot.xml").read_text()
    )


def test_the_panda_holds_its_home_pose_with_its_gravity_torque(tmp_path):
    """At home the panda's link5 and link7 (and its hand) overlap in their collision
    meshes; MuJoCo pushed them apart against joint6's motor, which reached its effort
    at 3 ms. Excluded (as `path` leaves them out), the servos hold the pose, and the
    torque they end with is Pinocchio's gravity torque at the simulated pose (a joint
    off its limits)."""
    out = tmp_path / "run.csv"
    result = run("sim", "panda", "--hold", "--format", "json", "-o", out)
    assert_exit(result, 0)
    doc = json.loads(result.stdout)
    assert doc["contacts"] == []
    assert all(r["exceeded_at"] is None for r in doc["joints"])
    rows = list(csv.reader(out.open()))
    last = dict(zip(rows[0], (float(x) for x in rows[-1]), strict=True))
    model = pin.buildModelFromXML(resolve_source("panda").urdf_text)
    q = pin.neutral(model)
    for j in range(1, model.njoints):
        unit = "m" if "finger" in model.names[j] else "rad"
        q[model.joints[j].idx_q] = last[f"{model.names[j]} [{unit}]"]
    gravity = pin.computeGeneralizedGravity(model, model.createData(), q)
    for j in range(1, 8):  # joint4 rests on its upper limit (home clamped): the limit helps
        name, at = model.names[j], model.joints[j].idx_q
        if min(q[at] - model.lowerPositionLimit[at], model.upperPositionLimit[at] - q[at]) < 0.01:
            continue
        assert abs(last[f"{name} torque [N m]"] - gravity[model.joints[j].idx_v]) < 1e-3, name
