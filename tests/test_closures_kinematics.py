"""Closed loops in kinematics (robosim_cli/kinematics/loops.py, closing.py) on a
four-bar URDF built from its lengths (tests/closed_forms.py), checked against
Freudenstein's equation and a hand-derived Lagrangian, not against robosim."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from closed_forms import four_bar_points, four_bar_urdf, freudenstein
from conftest import assert_exit
from conftest import run_cli as run

from robosim_cli.errors import JointValueError, LoopError
from robosim_cli.kinematics.dyn import dynamics_report
from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.sources.robot_source import resolve_source

A, B, C, D = 0.1, 0.35, 0.3, 0.4
ROBOTS = (
    Path(__file__).resolve().parent.parent / "robots"
)  # Grashof crank-rocker: the crank turns fully


def _kin(tmp_path, **kw):
    text, phi0, psi0 = four_bar_urdf(A, B, C, D, **kw)
    path = tmp_path / "four.urdf"
    path.write_text(text)
    return kinematics_of(resolve_source(str(path))), phi0, psi0, path


def _angle(kin, q, name):
    return float(q[kin.joint_info(name).idx_q])


def test_rocker_follows_freudenstein_at_36_crank_angles(tmp_path):
    kin, phi0, psi0 = _kin(tmp_path)[:3]
    assert [j.name for j in kin.settable] == ["crank_j"]  # coupler and rocker are passive
    branch = 0  # drawn on the first solution's branch at home
    assert freudenstein(0.0, A, B, C, D)[branch] == pytest.approx(psi0)
    for k in range(36):
        theta = math.radians(10.0 * k)
        q = kin.configuration({"crank_j": 10.0 * k})
        psi = psi0 + _angle(kin, q, "rocker_j")
        expected = freudenstein(theta, A, B, C, D)[branch]
        assert abs(math.remainder(psi - expected, 2 * math.pi)) < 1e-9, k
        assert kin.loops.loops.residual(q) < 1e-10
        # the coupler's end is at the rocker's end, from Pinocchio's own fk
        model, data = kin.model, kin.model.createData()
        pin.framesForwardKinematics(model, data, q)
        end = data.oMf[model.getFrameId("coupler")].act(np.array([B, 0.0, 0.0]))
        _, big_b = four_bar_points(theta, expected, A, C, D)
        assert np.allclose(end[:2], big_b, atol=1e-9)


def test_a_crank_angle_past_a_full_turn_is_reached_by_continuation(tmp_path):
    kin, _, psi0 = _kin(tmp_path)[:3]
    q = kin.configuration({"crank_j": 710.0})  # within the joint's +-20 rad
    expected = freudenstein(math.radians(710.0), A, B, C, D)[0]
    assert abs(math.remainder(psi0 + _angle(kin, q, "rocker_j") - expected, 2 * math.pi)) < 1e-9


def test_a_drawing_open_at_home_is_assembled_with_a_note(tmp_path):
    kin, _, psi0 = _kin(tmp_path, drawn_open=0.05)[:3]
    notes = []
    kin.notify = notes.append
    q = kin.configuration({"crank_j": 40.0})
    expected = freudenstein(math.radians(40.0), A, B, C, D)[0]
    assert abs(psi0 + 0.05 + _angle(kin, q, "rocker_j") - expected) < 1e-9
    gap = 2 * C * math.sin(0.05 / 2)  # the rocker's end turned 0.05 rad about its pivot
    assert len(notes) == 1 and "drawn open" in notes[0]
    assert f"{gap:.6g} m" in notes[0]


def test_a_passive_joint_takes_no_value(tmp_path):
    kin = _kin(tmp_path)[0]
    with pytest.raises(JointValueError) as info:
        kin.configuration({"rocker_j": 10.0})
    assert "passive" in info.value.message and "crank_j" in info.value.message


def test_a_non_grashof_crank_cannot_turn_fully_and_says_the_gap(tmp_path):
    # a = 0.3, b = 0.35, c = 0.3, d = 0.4: s + l = 0.7 > p + q = 0.6, no full turn
    text, _, psi0 = four_bar_urdf(0.3, B, C, D)
    path = tmp_path / "triple.urdf"
    path.write_text(text)
    kin = kinematics_of(resolve_source(str(path)))
    with pytest.raises(LoopError) as info:
        kin.configuration({"crank_j": 180.0})
    message = info.value.message
    assert "cannot close at crank_j = 180 deg" in message
    # the crank stops where the coupler and rocker line up: |O4 A| = b + c
    limit = math.degrees(math.acos((0.3**2 + D**2 - (B + C) ** 2) / (2 * 0.3 * D)))
    reached = float(message.rsplit("crank_j = ", 1)[1].split()[0])
    assert reached == pytest.approx(limit, abs=0.01)
    # at 180 deg the points stay |O4 A| - (b + c) apart at best: 0.7 - 0.65
    assert info.value.gap == pytest.approx(0.3 + D - (B + C), abs=1e-6)
    result = run("fk", str(path), "-j", "crank_j=180")
    assert_exit(result, 1)
    assert "cannot close" in result.output
    assert isinstance(result.exception, SystemExit)  # robosim's error, not a crash


def test_two_driven_joints_in_a_one_dof_loop_are_an_error(tmp_path):
    kin = _kin(tmp_path, driven=("crank_j", "rocker_j"))[0]
    with pytest.raises(LoopError) as info:
        kin.home()
    assert "1 degree of freedom but 2 driven joints (crank_j, rocker_j)" in info.value.message


def test_no_driven_joint_in_a_loop_is_an_error(tmp_path):
    kin = _kin(tmp_path, driven=())[0]
    with pytest.raises(LoopError) as info:
        kin.home()
    assert "1 degree of freedom but 0 driven joints" in info.value.message


def test_fk_json_gives_passive_values_too(tmp_path):
    path = _kin(tmp_path)[3]
    result = run("fk", str(path), "-j", "crank_j=30", "--format", "json")
    assert_exit(result, 0)
    joints = json.loads(result.output)["joints"]
    assert set(joints) == {"crank_j", "coupler_j", "rocker_j"}


def _potential_and_inertia(theta, masses, izz, psi0, phi0):
    """The four-bar's potential (gravity along the ground's -y) and its kinetic
    energy's coefficient (1/2 M(theta) theta_dot^2), from the closed form."""

    def state(t):
        psi = freudenstein(t, A, B, C, D)[0]
        big_a, big_b = four_bar_points(t, psi, A, C, D)
        phi = math.atan2(big_b[1] - big_a[1], big_b[0] - big_a[0])
        centres = [big_a / 2, (big_a + big_b) / 2, (np.array([D, 0.0]) + big_b) / 2]
        return centres, [t, phi, psi]

    h = 1e-5
    (cp, ap), (cm, am) = state(theta + h), state(theta - h)
    potential = lambda cs: sum(m * 9.81 * cc[1] for m, cc in zip(masses, cs))  # noqa: E731
    torque = (potential(cp) - potential(cm)) / (2 * h)
    inertia = 0.0
    for k in range(3):
        velocity = (cp[k] - cm[k]) / (2 * h)
        spin = (ap[k] - am[k]) / (2 * h)
        inertia += masses[k] * velocity.dot(velocity) + izz[k] * spin**2
    return torque, inertia


def test_dyn_projects_through_the_loop_as_the_lagrangian_says(tmp_path):
    masses, izz = (0.7, 1.3, 0.9), (0.002, 0.015, 0.008)
    kin, phi0, psi0, _ = _kin(tmp_path, masses=masses, izz=izz, vertical=True)
    for deg in (0.0, 35.0, 120.0, 250.0):
        q = kin.configuration({"crank_j": deg})
        report = dynamics_report(kin, q)
        assert report["joints"] == ["crank_j"]
        torque, inertia = _potential_and_inertia(math.radians(deg), masses, izz, psi0, phi0)
        assert report["gravity_torque"]["crank_j"] == pytest.approx(torque, rel=1e-6, abs=1e-9)
        assert report["mass_matrix"][0][0] == pytest.approx(inertia, rel=1e-6)


def test_ik_moves_the_crank_and_keeps_the_loop_closed(tmp_path):
    from robosim_cli.motion.ik import IkSolver

    kin = _kin(tmp_path)[0]
    fid = kin.frame_id("rocker")
    solver = IkSolver(kin, fid, seed=3)
    assert solver.names == ["crank_j"]  # the rocker's chain is passive: the crank drives it
    rng = np.random.default_rng(7)
    for theta in rng.uniform(-math.pi, math.pi, 8):
        psi = freudenstein(theta, A, B, C, D)[0]
        # the rocker link's frame (turned by psi0 at home) turned to psi at its pivot
        target = pin.SE3(pin.utils.rotate("z", psi), np.array([D, 0.0, 0.0]))
        result = solver.solve(target, kin.home())
        assert result.success
        assert kin.loops.loops.residual(result.q) < 1e-10
        crank = float(result.q[kin.joint_info("crank_j").idx_q])
        # Freudenstein: the crank found puts the rocker at psi (one of two crank angles)
        got = freudenstein(crank, A, B, C, D)[0]
        assert abs(math.remainder(got - psi, 2 * math.pi)) <= solver.angle_tolerance


def test_joints_lists_passive_joints_and_the_loop(tmp_path):
    path = _kin(tmp_path)[3]
    result = run("joints", str(path))
    assert_exit(result, 0)
    assert "passive: coupler_j (solved by loop 'loop', takes no value)" in result.output
    assert "passive: rocker_j" in result.output
    assert "joints crank_j (driven), coupler_j (passive), rocker_j (passive)" in result.output
    assert "1 degree of freedom" in result.output
    rows = json.loads(run("joints", str(path), "--format", "json").output)
    assert [(r["name"], r.get("driven"), r.get("passive")) for r in rows] == [
        ("crank_j", True, None),
        ("coupler_j", None, True),
        ("rocker_j", None, True),
    ]


def test_fk_reports_each_closure_closed(tmp_path):
    path = _kin(tmp_path)[3]
    result = run("fk", str(path), "-j", "crank_j=77", "--format", "json")
    assert_exit(result, 0)
    loops = json.loads(result.output)["loops"]
    assert loops["passive"] == ["coupler_j", "rocker_j"]
    assert loops["closures"]["loop"]["gap"] < 1e-10
    table = run("fk", str(path), "-j", "crank_j=77")
    assert_exit(table, 0)
    assert "(loops closed: loop (gap" in table.output


def test_path_keeps_the_loop_closed_in_joint_space(tmp_path):
    path = _kin(tmp_path)[3]
    out = tmp_path / "p.csv"
    result = run(
        "path",
        str(path),
        "--frame",
        "rocker",
        "--via-joints",
        "crank_j=200",
        "--check",
        "-o",
        str(out),
    )
    assert_exit(result, 0)
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    kin, _, psi0, _ = _kin(tmp_path)
    for row in rows[:: max(1, len(rows) // 20)]:
        theta, qz, qw = math.radians(row[1]), row[7], row[8]
        rocker = 2 * math.atan2(qz, qw)  # the rocker frame turns about z only
        expected = freudenstein(theta, A, B, C, D)[0]
        assert abs(math.remainder(rocker - expected, 2 * math.pi)) < 1e-9


def test_check_and_compile_refuse_a_loop_without_its_driven_joint(tmp_path):
    text = (ROBOTS / "fourbar.lsp").read_text().replace("(driven t)", "")
    program = tmp_path / "loose.lsp"
    program.write_text(text)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "(closes" in t)
    for args in (
        ["check", str(program)],
        ["compile", str(program), "-o", str(tmp_path / "x.urdf")],
    ):
        result = run(*args)
        assert_exit(result, 1)
        assert f"loose.lsp:{line}:" in result.output
        assert "1 degree of freedom but 0 driven joints" in result.output
    assert not (tmp_path / "x.urdf").exists()


def test_check_locates_a_urdf_loop_that_cannot_close_and_gives_the_gap(tmp_path):
    text, _, _ = four_bar_urdf(A, B, C, D)
    # the rocker's point 0.1 from its pivot, the coupler's 0.05 from the crank's end:
    # 0.15 m of reach for the 0.3 m from the crank's end to the rocker's pivot
    text = text.replace(
        f'<robosim:parent link="rocker" xyz="{C!r} 0 0"/>',
        '<robosim:parent link="rocker" xyz="0.1 0 0"/>',
    )
    text = text.replace(
        f'<robosim:child link="coupler" xyz="{B!r} 0 0"/>',
        '<robosim:child link="coupler" xyz="0.05 0 0"/>',
    )
    text = text.replace("<robosim:closure", "\n<robosim:closure")
    path = tmp_path / "short.urdf"
    path.write_text(text)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "<robosim:closure" in t)
    result = run("check", str(path))
    assert_exit(result, 1)
    assert f"short.urdf:{line}:1: error: loop 'loop' cannot close at home" in result.output
    gap = (D - A) - (0.1 + 0.05)  # the crank's end to the pivot, less both reaches
    assert f"stay {gap:.6g} m apart" in result.output


def test_the_viewer_keeps_the_loop_closed_and_says_where_it_cannot(tmp_path):
    from robosim_cli.drawing.viewer import ViewerScene

    text, _, psi0 = four_bar_urdf(0.3, B, C, D)  # non-Grashof: the crank stops near 136 deg
    path = tmp_path / "triple.urdf"
    path.write_text(text)
    src = resolve_source(str(path))
    kin = kinematics_of(src)
    scene = ViewerScene(src, kin)
    assert [s.joint for s in scene.sliders()] == ["crank_j"]  # passive joints get none
    q = scene.configuration({"crank_j": 60.0})
    assert scene.loop_note is None and kin.loops.loops.residual(q) < 1e-10
    expected = freudenstein(math.radians(60.0), 0.3, B, C, D)[0]
    assert abs(psi0 + _angle(kin, q, "rocker_j") - expected) < 1e-9
    q = scene.configuration({"crank_j": 170.0})
    assert "cannot close at crank_j = 170 deg" in scene.loop_note
    assert kin.loops.loops.residual(q) < 1e-10  # drawn where it last closed, not open


def test_a_welded_four_bar_is_rigid_even_drawn_at_a_singular_pose(tmp_path):
    # drawn with the crank's end, the coupler and the rocker's pivot on one line, a
    # four-bar's Jacobian loses a rank there: counted at home alone, a weld (rigid)
    # would look like it moves
    text = (
        (ROBOTS / "fourbar.lsp")
        .read_text()
        .replace("(close_joint revolute))", "(close_joint weld))")
    )
    program = tmp_path / "weld.lsp"
    program.write_text(text)
    result = run("check", str(program))
    assert_exit(result, 1)
    assert "has 0 degrees of freedom but 1 driven joint (crank); remove (driven t)" in (
        result.output
    )


def test_a_driven_mark_naming_no_joint_says_so(tmp_path):
    text, _, _ = four_bar_urdf(A, B, C, D)
    path = tmp_path / "typo.urdf"
    path.write_text(
        text.replace('<robosim:driven joint="crank_j"/>', '<robosim:driven joint="crnk_j"/>')
    )
    result = run("fk", str(path))
    assert_exit(result, 1)
    assert "driven joint 'crnk_j' is no moving joint of the robot" in result.output
