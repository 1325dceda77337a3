"""The closed-chain examples in robots/ against their closed forms, not robosim:
the parallel gripper's fingers translate on the crank's circle without turning,
and the delta's platform sits, parallel to the base, where three spheres meet."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROBOTS, assert_exit, run_cli

from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.sources.robot_source import resolve_source

GRIPPER = ROBOTS / "parallel_gripper.lsp"
DELTA = ROBOTS / "delta.lsp"


def _frames(kin, q, *names):
    model, data = kin.model, kin.model.createData()
    pin.framesForwardKinematics(model, data, q)
    return [data.oMf[model.getFrameId(name, pin.BODY)] for name in names]


def _turn(rotation) -> float:
    """The angle (rad) of a rotation matrix away from the identity."""
    return float(np.linalg.norm(pin.log3(rotation)))


# -- the parallel gripper ---------------------------------------------------------------

BAR, INNER, FINGER_Z = 0.05, 0.015, 0.005  # robots/parallel_gripper.lsp's numbers


def test_gripper_fingers_stay_parallel_and_follow_the_crank_circle():
    kin = kinematics_of(resolve_source(str(GRIPPER)))
    assert [j.name for j in kin.settable] == ["crank_l"]  # one actuator; crank_r mimics it
    worst_turn = worst_gap = 0.0
    for deg in np.linspace(-45.0, 45.0, 31):
        q = kin.configuration({"crank_l": float(deg)})
        assert kin.loops.loops.residual(q) < 1e-10
        left, right = _frames(kin, q, "finger_l", "finger_r")
        # the cranks stand along +y at home: the left turns to 90 + deg, the right
        # (mimic factor -1) to 90 - deg, each about its pivot at -+INNER
        t_left, t_right = math.radians(90.0 + deg), math.radians(90.0 - deg)
        expected_left = [-INNER + BAR * math.cos(t_left), BAR * math.sin(t_left), FINGER_Z]
        expected_right = [INNER + BAR * math.cos(t_right), BAR * math.sin(t_right), FINGER_Z]
        worst_gap = max(
            worst_gap,
            np.abs(left.translation - expected_left).max(),
            np.abs(right.translation - expected_right).max(),
        )
        # drawn in the palm's orientation at home, the fingers never turn
        worst_turn = max(worst_turn, _turn(left.rotation), _turn(right.rotation))
    assert worst_turn < 1e-9
    assert worst_gap < 1e-9


def test_gripper_joints_lists_its_loops_with_one_driven_crank():
    result = run_cli("joints", GRIPPER)
    assert_exit(result, 0)
    assert "mimic: crank_r = -1 * crank_l" in result.output
    for name in ("finger_l", "finger_r", "link_l", "link_r"):
        assert f"passive: {name}" in result.output
    # the mimic ties the two loops into one group: one line, one degree of freedom
    assert result.output.count("1 degree of freedom") == 1
    assert "passive: finger_r (solved by loop 'finger_r_closes_link_r'" in result.output


# -- the delta robot --------------------------------------------------------------------

# robots/delta.lsp's numbers: base radius, arm, rod (forearm), platform radius
BASE_R, ARM, ROD, PLATFORM_R = 0.1, 0.2, 0.45, 0.04
LEGS = [math.radians(a) for a in (0.0, 120.0, 240.0)]


def _out(phi: float) -> np.ndarray:
    return np.array([math.cos(phi), math.sin(phi), 0.0])


def _elbow(phi: float, theta: float) -> np.ndarray:
    """The elbow of the leg at azimuth phi, its arm turned down by theta (rad)."""
    return (BASE_R + ARM * math.cos(theta)) * _out(phi) - np.array([0, 0, ARM * math.sin(theta)])


def delta_platform(thetas) -> np.ndarray:
    """The platform's centre: the lower meeting point of three spheres of radius ROD
    about each elbow moved in by the platform's radius (trilateration)."""
    c1, c2, c3 = (_elbow(p, t) - PLATFORM_R * _out(p) for p, t in zip(LEGS, thetas))
    d = np.linalg.norm(c2 - c1)
    ex = (c2 - c1) / d
    i = ex.dot(c3 - c1)
    ey = c3 - c1 - i * ex
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    j = ey.dot(c3 - c1)
    x = d / 2  # equal radii
    y = (i * i + j * j) / (2 * j) - i * x / j
    z = math.sqrt(ROD * ROD - x * x - y * y)
    candidates = [c1 + x * ex + y * ey + s * z * ez for s in (1.0, -1.0)]
    return min(candidates, key=lambda p: p[2])


def test_delta_home_is_drawn_closed_under_the_base():
    kin = kinematics_of(resolve_source(str(DELTA)))
    assert [j.name for j in kin.settable] == ["arm1", "arm2", "arm3"]
    (tool,) = _frames(kin, kin.home(), "tool")
    drop = math.sqrt(ROD**2 - (BASE_R + ARM - PLATFORM_R) ** 2)
    assert np.allclose(tool.translation, [0.0, 0.0, -drop], atol=1e-12)


def test_delta_platform_is_the_three_sphere_intersection_at_100_random_angles():
    kin = kinematics_of(resolve_source(str(DELTA)))
    rng = np.random.default_rng(22)
    worst_gap = worst_turn = 0.0
    for degs in rng.uniform(-20.0, 50.0, size=(100, 3)):
        q = kin.configuration(dict(zip(("arm1", "arm2", "arm3"), map(float, degs))))
        assert kin.loops.loops.residual(q) < 1e-10
        centre = delta_platform(np.radians(degs))
        tool, platform = _frames(kin, q, "tool", "platform")
        worst_gap = max(
            worst_gap,
            np.abs(tool.translation - centre).max(),
            # the platform's link frame is at leg 1's wrist, PLATFORM_R out along x
            np.abs(platform.translation - centre - PLATFORM_R * _out(LEGS[0])).max(),
        )
        worst_turn = max(worst_turn, _turn(tool.rotation), _turn(platform.rotation))
    assert worst_gap < 1e-9
    assert worst_turn < 1e-9  # parallel to the base


def test_delta_ik_reaches_points_of_its_workspace():
    kin = kinematics_of(resolve_source(str(DELTA)))
    offset = PLATFORM_R * _out(LEGS[0])
    for degs in ((10.0, 20.0, 30.0), (-15.0, 40.0, 5.0), (35.0, 35.0, 0.0)):
        target = delta_platform(np.radians(degs)) + offset
        result = run_cli(
            "ik",
            DELTA,
            "--frame",
            "platform",
            "--target",
            " ".join(repr(float(v)) for v in target),
            "--position-only",
            "--format",
            "json",
        )
        assert_exit(result, 0)
        answer = json.loads(result.stdout)
        assert answer["success"] and answer["solved"] == ["arm1", "arm2", "arm3"]
        found = [answer["joints"][f"arm{k}"] for k in (1, 2, 3)]
        # the arm angles found put the platform on the target, by the closed form
        reached = delta_platform(np.radians(found)) + offset
        assert np.linalg.norm(reached - target) < 1e-6
        # and by Pinocchio's fk of the closed configuration they give
        q = kin.configuration(dict(zip(("arm1", "arm2", "arm3"), found)))
        (platform,) = _frames(kin, q, "platform")
        assert np.linalg.norm(platform.translation - target) < 1e-6


def test_delta_joints_counts_three_degrees_of_freedom():
    result = run_cli("joints", DELTA)
    assert_exit(result, 0)
    assert "arm1 (driven)" in result.output and "wrist3 (passive)" in result.output
    assert "3 degrees of freedom" in result.output


def _delta_potential(thetas, g=9.81) -> float:
    """The moving links' potential energy from the closed form: each arm's centre
    halfway along it, the blocks at the elbow and the wrist, each rod's centre
    halfway between them, the platform's disc 5 mm below its centre (the tool
    marker, 1 g, on it); masses from the drawn boxes and disc at 1000 kg/m^3."""
    arm, block, rod = 0.2 * 0.02 * 0.02e3, 0.016**3 * 1e3, 0.45 * 0.01 * 0.01e3
    disc = math.pi * (PLATFORM_R + 0.01) ** 2 * 0.01e3
    z_platform = delta_platform(thetas)[2]
    energy = disc * (z_platform - 0.005) + 0.001 * z_platform
    for phi, theta in zip(LEGS, thetas):
        z_elbow = _elbow(phi, theta)[2]
        energy += arm * z_elbow / 2 + block * (z_elbow + z_platform)
        energy += rod * (z_elbow + z_platform) / 2
    return g * energy


def test_delta_gravity_torques_are_the_closed_form_potential_s_gradient():
    from robosim_cli.kinematics.dyn import dynamics_report

    kin = kinematics_of(resolve_source(str(DELTA)))
    h = 1e-6
    for degs in ((0.0, 0.0, 0.0), (10.0, 20.0, 30.0), (-15.0, 40.0, 5.0)):
        report = dynamics_report(kin, kin.configuration(dict(zip(("arm1", "arm2", "arm3"), degs))))
        thetas = np.radians(degs)
        for k, name in enumerate(("arm1", "arm2", "arm3")):
            step = h * np.eye(3)[k]
            gradient = (_delta_potential(thetas + step) - _delta_potential(thetas - step)) / (2 * h)
            assert report["gravity_torque"][name] == pytest.approx(gradient, rel=1e-6, abs=1e-9)


def test_delta_dyn_and_fk_run_on_the_closed_loops():
    result = run_cli("fk", DELTA, "-j", "arm1=10,arm2=20,arm3=30", "--format", "json")
    assert_exit(result, 0)
    assert all(c["gap"] < 1e-10 for c in json.loads(result.stdout)["loops"]["closures"].values())
    result = run_cli("dyn", DELTA, "-j", "arm1=10,arm2=20,arm3=30", "--format", "json")
    assert_exit(result, 0)
    report = json.loads(result.stdout)
    assert report["joints"] == ["arm1", "arm2", "arm3"]
    matrix = np.array(report["mass_matrix"])
    assert np.allclose(matrix, matrix.T) and np.all(np.linalg.eigvalsh(matrix) > 0)


# -- the four-bar and the slider-crank --------------------------------------------------


def test_fourbar_rocker_follows_freudenstein_at_36_crank_angles():
    from closed_forms import freudenstein

    a, b, c, d = 0.1, 0.35, 0.3, 0.4  # robots/fourbar.lsp's bars
    kin = kinematics_of(resolve_source(str(ROBOTS / "fourbar.lsp")))
    assert [j.name for j in kin.settable] == ["crank"]
    for k in range(36):
        theta = math.radians(10.0 * k)
        q = kin.configuration({"crank": 10.0 * k})
        (rocker,) = _frames(kin, q, "rocker")
        psi = math.atan2(rocker.rotation[1, 0], rocker.rotation[0, 0])  # it turns about z
        expected = freudenstein(theta, a, b, c, d)[0]  # drawn on this branch at home
        assert abs(math.remainder(psi - expected, 2 * math.pi)) < 1e-9, k
        assert np.allclose(rocker.translation, [d, 0.0, 0.0], atol=1e-12)


def test_slider_crank_slides_as_its_closed_form_says():
    r, rod = 0.1, 0.3  # robots/slider_crank.lsp's crank and rod
    kin = kinematics_of(resolve_source(str(ROBOTS / "slider_crank.lsp")))
    assert [j.name for j in kin.settable] == ["crank"]
    for k in range(36):
        t = math.radians(10.0 * k)
        q = kin.configuration({"crank": 10.0 * k})
        (slider,) = _frames(kin, q, "slider")
        x = r * math.cos(t) + math.sqrt(rod * rod - r * r * math.sin(t) ** 2)
        assert abs(slider.translation[0] - x) < 1e-9, k
        assert kin.loops.loops.residual(q) < 1e-10
