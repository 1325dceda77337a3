"""Closed loops in the MJCF (issue 22): `robosim compile four.urdf -o four.xml` turns each
`<robosim:closure>` into site-based equality constraints, and MuJoCo, loading the file
from disk, simulates the mechanism.

The four-bar crank-rocker is hand-written: ground (fixed to the world), crank a = 0.1 m
(revolute z at the origin, driven), coupler b = 0.35 m (revolute z at the crank's end),
rocker c = 0.3 m (revolute z at the ground point (d, 0, 0), d = 0.4 m), the closure
joining the coupler's end to the rocker's end. It is drawn closed at crank angle 60 deg
(the joint origins' yaw from the closed form), or 3 deg open for the keyframe test.

Tolerances. The closure is soft in MuJoCo (its equalities are stiff, solref two
timesteps and solimp 0.99..0.999, as the MJCF says, not exact), and the gap grows with
the timestep: driving a full crank turn in a simulated second, the loop stays closed to
2.5e-4 m at MuJoCo's default 2 ms and to 1.2e-4 m at 1 ms (the MJCF built with
a 1 ms timestep, as `robosim sim --timestep 0.001` builds it). The drive is checked at
1 ms, closed to 1e-4 m. The rocker angle is then
checked against Freudenstein's equation at the crank angle MuJoCo has (not the servo's
target): a gap g at the joint between coupler and rocker turns the rocker by at most
about g / (c sin mu), mu the transmission angle (at least 54 deg for these lengths), so
1e-4 m allows 4e-4 rad; the test allows 1e-3 rad.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
from conftest import assert_exit
from conftest import run_cli as run

from robosim_cli.simulation.mjcf import MjcfOptions, build_mjcf
from robosim_cli.sources.robot_source import resolve_source

A, B, C, D = 0.1, 0.35, 0.3, 0.4  # crank, coupler, rocker, ground (m)
THETA0 = math.radians(60.0)  # the crank angle the four-bar is drawn at


def freudenstein(theta2: float, theta4_near: float) -> float:
    """The rocker's angle (from the ground line, rad) at crank angle theta2: Freudenstein's
    K1 cos t4 - K2 cos t2 + K3 = cos(t2 - t4) solved in closed form (the half-angle
    tangent's quadratic); of its two assemblies, the one nearer theta4_near."""
    k1, k2, k3 = D / A, D / C, (A * A - B * B + C * C + D * D) / (2 * A * C)
    a = math.cos(theta2) - k1 - k2 * math.cos(theta2) + k3
    b = -2 * math.sin(theta2)
    c = k1 - (k2 + 1) * math.cos(theta2) + k3
    root = math.sqrt(b * b - 4 * a * c)
    both = [2 * math.atan2(-b + s * root, 2 * a) for s in (1, -1)]
    return min(both, key=lambda t: abs(math.remainder(t - theta4_near, 2 * math.pi)))


def coupler_angle(theta2: float, theta4: float) -> float:
    """The coupler's direction (rad) from the crank's end to the rocker's end."""
    px, py = A * math.cos(theta2), A * math.sin(theta2)
    qx, qy = D + C * math.cos(theta4), C * math.sin(theta4)
    return math.atan2(qy - py, qx - px)


def _link(name: str, length: float, mass: float = 0.5) -> str:
    w, h = 0.02, 0.01
    ixx = mass * (w * w + h * h) / 12
    iyy = mass * (length * length + h * h) / 12
    izz = mass * (length * length + w * w) / 12
    box = f'<origin xyz="{length / 2} 0 0"/><geometry><box size="{length} {w} {h}"/></geometry>'
    return f"""
  <link name="{name}">
    <inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>
    <visual>{box}</visual>
    <collision>{box}</collision>
  </link>"""


def _joint(name: str, parent: str, xyz: str, yaw: float) -> str:
    return f"""
  <joint name="{name}" type="continuous">
    <parent link="{parent}"/><child link="{name}"/>
    <origin xyz="{xyz}" rpy="0 0 {yaw!r}"/><axis xyz="0 0 1"/>
  </joint>"""


def fourbar(kind: str = "revolute", open_deg: float = 0.0) -> str:
    """The four-bar's URDF, drawn at crank angle THETA0 (the rocker turned open_deg more)."""
    t4 = freudenstein(THETA0, math.radians(90.0))
    t3 = coupler_angle(THETA0, t4)
    axis = '<robosim:axis xyz="0 0 1"/>' if kind == "revolute" else ""
    return f"""<?xml version="1.0"?>
<robot name="four" xmlns:robosim="urn:robosim:urdf:1">
  <link name="world"/>
  <link name="ground"/>
  <joint name="ground_fixed" type="fixed"><parent link="world"/><child link="ground"/></joint>
  {_link("crank", A)}{_link("coupler", B)}{_link("rocker", C)}
  {_joint("crank", "ground", "0 0 0", THETA0)}
  {_joint("coupler", "crank", f"{A} 0 0", t3 - THETA0)}
  {_joint("rocker", "ground", f"{D} 0 0", t4 + math.radians(open_deg))}
  <robosim:closure name="rocker_closes_coupler" type="{kind}">
    <robosim:parent link="coupler" xyz="{B} 0 0"/>
    <robosim:child link="rocker" xyz="{C} 0 0"/>
    {axis}
  </robosim:closure>
  <robosim:driven joint="crank"/>
</robot>
"""


def _compile(tmp_path: Path, urdf: str) -> tuple[mujoco.MjModel, str]:
    src, out = tmp_path / "four.urdf", tmp_path / "four.xml"
    src.write_text(urdf)
    result = run("compile", src, "-o", out)
    assert_exit(result, 0)
    text = out.read_text()
    return mujoco.MjModel.from_xml_path(str(out)), text


DRIVE_TIMESTEP = 0.001  # s


def _built(tmp_path: Path, urdf: str) -> mujoco.MjModel:
    """The MJCF at a 1 ms timestep (build_mjcf, as `robosim sim --timestep` builds it),
    loaded by MuJoCo from its text."""
    src = tmp_path / "four.urdf"
    src.write_text(urdf)
    mjcf = build_mjcf(resolve_source(str(src)), tmp_path, MjcfOptions(timestep=DRIVE_TIMESTEP))
    m = mujoco.MjModel.from_xml_string(mjcf.xml())
    assert m.opt.timestep == DRIVE_TIMESTEP
    return m


def _id(m, kind, name: str) -> int:
    i = mujoco.mj_name2id(m, kind, name)
    assert i >= 0, name
    return i


def _qpos(m, d, joint: str) -> float:
    return float(d.qpos[m.jnt_qposadr[_id(m, mujoco.mjtObj.mjOBJ_JOINT, joint)]])


def _gap(m, d, name: str) -> float:
    s1 = _id(m, mujoco.mjtObj.mjOBJ_SITE, f"{name}_parent")
    s2 = _id(m, mujoco.mjtObj.mjOBJ_SITE, f"{name}_child")
    return float(np.linalg.norm(d.site_xpos[s1] - d.site_xpos[s2]))


def _drive_one_turn(m) -> tuple[float, float, float]:
    """The crank's servo taken through one turn in a simulated second (starting and
    ending at rest); the largest closure gap (m), the largest rocker-angle error against
    Freudenstein (rad) and the crank's travel (rad)."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    t4_drawn = freudenstein(THETA0, math.radians(90.0))
    worst_gap = worst_angle = 0.0
    steps = round(1.0 / m.opt.timestep)
    for k in range(1, steps + 1):
        t = k * m.opt.timestep
        d.ctrl[0] = 2 * math.pi * t - math.sin(2 * math.pi * t)
        mujoco.mj_step(m, d)
        crank = THETA0 + _qpos(m, d, "crank")
        rocker = t4_drawn + _qpos(m, d, "rocker")
        worst_gap = max(worst_gap, _gap(m, d, "rocker_closes_coupler"))
        expected = freudenstein(crank, rocker)
        worst_angle = max(worst_angle, abs(math.remainder(rocker - expected, 2 * math.pi)))
    return worst_gap, worst_angle, _qpos(m, d, "crank")


def test_a_revolute_closure_is_two_site_connects_and_the_four_bar_follows_freudenstein(
    tmp_path,
):
    m, text = _compile(tmp_path, fourbar())
    connects = [i for i in range(m.neq) if m.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT]
    assert len(connects) == 2
    assert all(m.eq_objtype[i] == mujoco.mjtObj.mjOBJ_SITE for i in connects)
    assert {m.eq(i).name for i in connects} == {
        "rocker_closes_coupler",
        "rocker_closes_coupler_axis",
    }
    assert m.nkey == 0  # drawn closed: MuJoCo starts from qpos0, already assembled
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert _gap(m, d, "rocker_closes_coupler") < 1e-12
    # the axis pair: 10 % of the loop's size along z on both bodies, coinciding at q = 0
    a1, a2 = (
        _id(m, mujoco.mjtObj.mjOBJ_SITE, f"rocker_closes_coupler_{s}_axis")
        for s in ("parent", "child")
    )
    assert np.allclose(d.site_xpos[a1], d.site_xpos[a2], atol=1e-12)
    assert d.site_xpos[a1][2] > 1e-3
    assert "rocker_closes_coupler (revolute): two connects" in text
    gap, angle, travel = _drive_one_turn(_built(tmp_path, fourbar()))
    assert travel > 2 * math.pi - 0.05  # the crank made its turn
    assert gap < 1e-4
    assert angle < 1e-3


def test_passive_joints_get_no_actuator(tmp_path):
    m, text = _compile(tmp_path, fourbar())
    assert m.nu == 1
    assert m.actuator_trnid[0][0] == _id(m, mujoco.mjtObj.mjOBJ_JOINT, "crank")
    assert "Passive (no actuator): coupler, rocker." in text


def test_a_ball_closure_is_one_connect_and_closes_the_loop(tmp_path):
    m, text = _compile(tmp_path, fourbar("ball"))
    assert [m.eq_type[i] for i in range(m.neq)] == [mujoco.mjtEq.mjEQ_CONNECT]
    assert m.eq_objtype[0] == mujoco.mjtObj.mjOBJ_SITE
    gap, angle, _ = _drive_one_turn(_built(tmp_path, fourbar("ball")))
    assert gap < 1e-4
    assert angle < 1e-3


def test_a_four_bar_drawn_open_gets_an_assembled_home_keyframe(tmp_path):
    """Drawn with the rocker 3 deg off: qpos0 is open, the keyframe 'home' closes it at the
    crank angle drawn (the rocker at Freudenstein's angle, in the mode drawn)."""
    m, text = _compile(tmp_path, fourbar(open_deg=3.0))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert _gap(m, d, "rocker_closes_coupler") > 0.01  # c * 3 deg = 0.0157 m
    assert m.nkey == 1 and m.key(0).name == "home"
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    assert _gap(m, d, "rocker_closes_coupler") < 1e-10
    assert abs(_qpos(m, d, "crank")) < 1e-12  # the driven joint is not moved
    rocker = freudenstein(THETA0, math.radians(90.0)) + math.radians(3.0) + _qpos(m, d, "rocker")
    assert abs(rocker - freudenstein(THETA0, math.radians(90.0))) < 1e-9
    assert "keyframe 'home'" in text


WELDED = """<?xml version="1.0"?>
<robot name="welded" xmlns:robosim="urn:robosim:urdf:1">
  <link name="world"/>
  <link name="arm">
    <inertial><origin xyz="0 0.1 0"/><mass value="1"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.003"/></inertial>
    <visual><origin xyz="0 0.1 0"/><geometry><box size="0.02 0.2 0.02"/></geometry></visual>
  </link>
  <joint name="arm" type="continuous">
    <parent link="world"/><child link="arm"/>
    <origin xyz="0 0 0.5" rpy="0.3 0 0"/><axis xyz="1 0 0"/>
  </joint>
  <robosim:closure name="arm_welded" type="weld">
    <robosim:parent link="world" xyz="0 PY PZ"/>
    <robosim:child link="arm" xyz="0 0.2 0"/>
  </robosim:closure>
</robot>
"""


def test_a_weld_closure_holds_the_drawn_pose_under_gravity(tmp_path):
    """An arm on a hinge about x, drawn turned 0.3 rad, its end welded to the world point
    it has at q = 0: gravity (which would swing it down) leaves it at q = 0, and the two
    site frames coincide, which they do only if the world's site is turned 0.3 rad."""
    py, pz = 0.2 * math.cos(0.3), 0.5 + 0.2 * math.sin(0.3)
    m, _ = _compile(tmp_path, WELDED.replace("PY", repr(py)).replace("PZ", repr(pz)))
    assert [m.eq_type[i] for i in range(m.neq)] == [mujoco.mjtEq.mjEQ_WELD]
    assert m.nu == 0  # the arm's joint is inside the loop and not driven
    d = mujoco.MjData(m)
    for _ in range(500):
        mujoco.mj_step(m, d)
    assert abs(_qpos(m, d, "arm")) < 1e-3
    s1, s2 = (_id(m, mujoco.mjtObj.mjOBJ_SITE, f"arm_welded_{s}") for s in ("parent", "child"))
    assert np.allclose(d.site_xmat[s1], d.site_xmat[s2], atol=1e-3)
    assert np.linalg.norm(d.site_xpos[s1] - d.site_xpos[s2]) < 1e-4
