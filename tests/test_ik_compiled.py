"""The compiled start of the IK search (motion/_lm.c through ik_kernel.py) against the
Python loop it replaces, step for step, and the reasons a search ends (IkResult.stop):
the reach bound and a search that stopped improving. Answers are checked by
Pinocchio run here on the returned configuration."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.motion import ik_kernel
from robosim_cli.motion.ik import IkSolver
from robosim_cli.motion.ik_search import Stop
from robosim_cli.sources.robot_source import resolve_source

# (robot, frame): arms, a mimic finger on the chain (panda_rightfinger follows
# panda_finger_joint1), continuous joints (double_pendulum_continuous), a planar base
# held at the seed (mobile_base.lsp), a prismatic joint (scara.lsp).
CASES = [
    ("panda", "panda_link8"),
    ("ur5_robot", "tool0"),
    ("kinova", "j2s6s200_end_effector"),
    ("panda", "panda_rightfinger"),
    ("double_pendulum_continuous", None),
    ("robots/mobile_base.lsp", None),
    ("robots/scara.lsp", None),
]


def _kin(name: str):
    return kinematics_of(resolve_source(name, None, []))


def _deepest_frame(model) -> int:
    return max(
        range(model.nframes), key=lambda f: (len(model.supports[model.frames[f].parentJoint]), f)
    )


def _targets(solver: IkSolver, seed: np.ndarray, n: int, rng_seed: int):
    """Poses of the frame at configurations uniform within the limits (Pinocchio, here)."""
    rng = np.random.default_rng(rng_seed)
    lo, span = solver._restart_box(np.zeros(len(solver.unknowns)).clip(solver.lower, solver.upper))
    data = solver.model.createData()
    out = []
    for _ in range(n):
        q = solver.configuration(seed, lo + span * rng.random(len(lo)))
        pin.framesForwardKinematics(solver.model, data, q)
        out.append(data.oMf[solver.frame_id].copy())
    return out


def test_extension_is_built():
    # The install builds it (pyproject's ext-modules); a missing build would silently
    # fall back to the Python loop and every speed figure would be wrong.
    assert ik_kernel._lm is not None


@pytest.mark.parametrize("position_only", [False, True])
@pytest.mark.parametrize("name,frame", CASES)
def test_compiled_loop_is_the_python_loop(name, frame, position_only):
    kin = _kin(name)
    fid = kin.model.getFrameId(frame) if frame else _deepest_frame(kin.model)
    fast = IkSolver(kin, fid, position_only=position_only)
    slow = IkSolver(kin, fid, position_only=position_only, compiled=False)
    assert fast._chain is not None and slow._chain is None
    seed = kin.q_home.copy() if hasattr(kin, "q_home") else pin.neutral(kin.model)
    data = kin.model.createData()
    for target in _targets(fast, seed, 25, 7):
        a, b = fast.solve(target, seed), slow.solve(target, seed)
        assert (a.success, a.iterations, a.restarts, a.stop) == (
            b.success,
            b.iterations,
            b.restarts,
            b.stop,
        )
        assert np.allclose(a.q, b.q, rtol=0, atol=1e-8)
        if a.success:  # Pinocchio agrees with the claim
            pin.framesForwardKinematics(kin.model, data, a.q)
            err = data.oMf[fid].actInv(target)
            assert np.linalg.norm(err.translation) <= fast.tolerance
            if not position_only:
                assert np.linalg.norm(pin.log3(err.rotation)) <= fast.angle_tolerance


def test_closed_loops_use_the_python_loop():
    kin = _kin("robots/fourbar.lsp")
    solver = IkSolver(kin, _deepest_frame(kin.model))
    assert solver._chain is None


def _ur5():
    kin = _kin("ur5_robot")
    fid = kin.model.getFrameId("tool0")
    return kin, fid, IkSolver(kin, fid)


def test_reach_bound_holds_over_sampled_poses():
    kin, fid, solver = _ur5()
    reach = solver.reach
    # The first moving joint's origin, by Pinocchio: the shoulder pan joint's placement.
    jid = kin.model.getJointId("shoulder_pan_joint")
    assert reach.joint == jid
    origin = kin.model.jointPlacements[jid].translation
    seed = pin.neutral(kin.model)
    far = max(
        float(np.linalg.norm(t.translation - origin)) for t in _targets(solver, seed, 3000, 3)
    )
    assert far <= reach.bound
    # ...and not absurdly loose: the UR5 stretched out is about 0.95 m from the shoulder.
    assert reach.bound < 1.5 * far


def test_beyond_reach_is_said_without_a_search():
    kin, fid, solver = _ur5()
    origin = kin.model.jointPlacements[kin.model.getJointId("shoulder_pan_joint")].translation
    target = pin.SE3(np.eye(3), origin + np.array([0.0, 0.0, solver.reach.bound + 0.01]))
    seed = pin.neutral(kin.model)
    result = solver.solve(target, seed)
    assert (result.success, result.stop, result.iterations) == (False, Stop.BEYOND_REACH, 0)
    distance, bound = solver.beyond_reach(target, seed)
    assert math.isclose(distance, bound + 0.01, rel_tol=1e-12)
    # just inside the bound (plus the tolerance) it is searched
    inside = pin.SE3(np.eye(3), origin + np.array([0.0, 0.0, solver.reach.bound]))
    assert solver.beyond_reach(inside, seed) is None


def test_unreachable_within_the_bound_stops_improving():
    # 1.02 x the farthest of 3000 sampled poses, inside the loose bound: only the
    # search can tell, and it gives up because its starts stopped improving.
    kin, fid, solver = _ur5()
    origin = kin.model.jointPlacements[kin.model.getJointId("shoulder_pan_joint")].translation
    seed = pin.neutral(kin.model)
    samples = _targets(solver, seed, 3000, 4)
    far = max(float(np.linalg.norm(t.translation - origin)) for t in samples)
    assert 1.02 * far < solver.reach.bound
    rng = np.random.default_rng(5)
    for _ in range(5):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        target = pin.SE3(pin.exp3(rng.normal(size=3)), origin + 1.02 * far * d)
        result = solver.solve(target, seed)
        assert not result.success
        assert result.stop == Stop.STALLED
        # ...said at a cap: no target is given up before its caps (a rule that did so
        # lost reachable targets that needed many short starts)
        assert result.iterations == solver.max_iterations or result.restarts == solver.max_restarts


def test_reasons_of_the_caps():
    kin, fid, solver = _ur5()
    seed = pin.neutral(kin.model)
    target = _targets(solver, seed, 1, 9)[0]
    capped = IkSolver(kin, fid, max_iterations=1)
    assert capped.solve(target, seed).stop == Stop.ITERATIONS
    no_restarts = IkSolver(kin, fid, max_restarts=0, tolerance=1e-300, angle_tolerance=1e-300)
    assert no_restarts.solve(target, seed).stop == Stop.RESTARTS
    assert solver.solve(target, seed).stop == Stop.SOLVED


@pytest.mark.parametrize("degrees", [True, False])
@pytest.mark.parametrize("name", ["panda", "double_pendulum_continuous", "robots/mobile_base.lsp"])
def test_batch_seed_is_the_shown_values_configuration(name, degrees):
    # canonical_seed's fast path: bit for bit Kinematics.configuration of the joint
    # values a solution shows, in degrees or radians (what typing its -j line gives a
    # single solve).
    from robosim_cli.motion.targets import canonical_seed, joint_si

    kin = _kin(name)
    rng = np.random.default_rng(11)
    settable = {j.name: j for j in kin.settable}
    for _ in range(60):
        q = kin.home().copy()
        for j in kin.settable:
            v = rng.uniform(-3, 3)
            if j.kind == "continuous":
                q[j.idx_q], q[j.idx_q + 1] = math.cos(v), math.sin(v)
            else:
                q[j.idx_q] = v
        kin.apply_mimics(q[None, :])
        shown = {
            n: settable[n].user_value(v, degrees)
            for n, v in joint_si(kin, q).items()
            if n in settable
        }
        # the shown values as text and back, as a user types them
        typed = {n: float(repr(v)) for n, v in shown.items()}
        expected = kin.configuration(typed, degrees=degrees, limits=False)
        for j in kin.joints:
            if j.kind == "other":
                expected[j.idx_q : j.idx_q + j.nq] = q[j.idx_q : j.idx_q + j.nq]
        assert np.array_equal(canonical_seed(kin, q, degrees), expected)


def test_shown_radians_is_user_values_round_trip():
    from robosim_cli.motion.targets import shown_radians

    info = _kin("ur5_robot").settable[0]
    rng = np.random.default_rng(12)
    for scale in (1e-6, 1e-3, 0.1, 1.0, 3.0, 100.0):
        for si in rng.uniform(-scale, scale, 3000):
            assert shown_radians(info, float(si)) == math.radians(info.user_value(float(si), True))
