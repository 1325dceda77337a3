"""Mimic chains, walked in one place (robosim_cli/kinematics/mimic.py), and what the
commands that use the walk do with them: the composition written out by hand,
the order the viewer names followers in, multiplier 0, cycles; IK's unknowns
(a follower of multiplier 0 does not bound its driver) checked with Pinocchio's
own forward kinematics; and ik's first error when two inputs are wrong."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from conftest import assert_exit
from conftest import run_cli as run

from robosim_cli.kinematics import mimic
from robosim_cli.kinematics.layer import kinematics_of
from robosim_cli.motion.ik import IkSolver
from robosim_cli.sources.robot_source import resolve_source

# g follows f1, f1 follows d (g is listed first, as in a URDF that names it first)
CHAIN = {"g": ("f1", 0.5, 0.25), "f1": ("d", -2.0, 0.1)}


def test_a_chain_composes_to_one_affine_function_of_its_driver():
    # g = 0.5 * f1 + 0.25 and f1 = -2 * d + 0.1, so g = -1 * d + 0.3
    assert mimic.chain(CHAIN, "g") == ("d", 0.5 * -2.0, 0.5 * 0.1 + 0.25)
    assert mimic.chain(CHAIN, "f1") == ("d", -2.0, 0.1)
    assert mimic.chain(CHAIN, "d") == ("d", 1.0, 0.0)  # no mimic: its own driver
    # a stop ends the walk there (the workspace stops at its sampled joints)
    assert mimic.chain(CHAIN, "g", stop={"f1"}) == ("f1", 0.5, 0.25)


def test_followers_come_nearest_first_through_the_chain():
    found = mimic.followers(CHAIN, "d")
    assert list(found) == ["f1", "g"]  # the viewer names the last one that narrows
    assert found["f1"] == (-2.0, 0.1)
    assert found["g"] == (0.5 * -2.0, 0.5 * 0.1 + 0.25)
    # the walk does not go on past a joint in stop, which is still a follower
    assert list(mimic.followers(CHAIN, "d", stop={"f1"})) == ["f1"]
    assert mimic.followers(CHAIN, "g") == {}


def test_a_cycle_ends_the_walk():
    cycle = {"a": ("b", 1.0, 0.0), "b": ("a", 1.0, 0.0)}
    assert mimic.chain(cycle, "a")[0] in ("a", "b")
    assert set(mimic.followers(cycle, "a")) == {"b"}


def test_driver_range_keeps_the_follower_within_its_limits():
    # follower = -2 * driver + 0.1 within [-0.3, 0.5]: driver in [-0.2, 0.2]
    lo, hi = mimic.driver_range(-0.3, 0.5, -2.0, 0.1)
    assert math.isclose(lo, -0.2) and math.isclose(hi, 0.2)
    assert mimic.driver_range(0.0, 1.0, 0.0, 0.5) == (-math.inf, math.inf)
    lo, hi = mimic.driver_range(0.1, 0.2, 0.0, 0.5)  # the follower is never within
    assert lo > hi


# a revolute a, a prismatic b, and c following b with multiplier 0 at an offset
# outside c's own limits
ZERO_MIMIC = """<?xml version="1.0"?>
<robot name="zero">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/><link name="c_link"/>
  <joint name="a" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="b" type="prismatic">
    <parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0.1 0 0"/>
  </joint>
  <joint name="c" type="prismatic">
    <parent link="l2"/><child link="c_link"/><axis xyz="0 0 1"/>
    <limit lower="0.1" upper="0.2" effort="1" velocity="1"/>
    <mimic joint="b" multiplier="0" offset="0.5"/>
  </joint>
</robot>
"""


def test_a_follower_of_multiplier_zero_does_not_bound_its_driver(tmp_path):
    path = tmp_path / "zero.urdf"
    path.write_text(ZERO_MIMIC)
    kin = kinematics_of(resolve_source(str(path)))
    fid = kin.frame_id("tip")
    solver = IkSolver(kin, fid, position_only=True)
    assert solver.names == ["a", "b"]  # b is solved for, within its own limits
    assert list(solver.lower) == [-3.0, 0.0] and list(solver.upper) == [3.0, 0.4]
    # a target that needs b moved: Pinocchio's fk at a = 0.7, b = 0.25
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = pin.neutral(model)
    q[model.joints[model.getJointId("a")].idx_q] = 0.7
    q[model.joints[model.getJointId("b")].idx_q] = 0.25
    pin.framesForwardKinematics(model, data, q)
    target = data.oMf[model.getFrameId("tip")].copy()
    result = solver.solve(target, pin.neutral(kin.model))
    assert result.success
    pin.framesForwardKinematics(model, data, result.q)
    reached = data.oMf[model.getFrameId("tip")].translation
    assert np.linalg.norm(reached - target.translation) <= 1e-6


def test_an_unknown_frame_is_ik_s_first_error(tmp_path):
    path = tmp_path / "zero.urdf"
    path.write_text(ZERO_MIMIC)
    for joint in ("a=9999", "zz=1"):  # a value outside its limits, an unknown joint
        result = run("ik", path, "--frame", "nosuch", "--target", "0 0 0", "-j", joint)
        assert_exit(result, 1)
        assert "error: unknown frame 'nosuch'" in result.output
        assert "outside its limits" not in result.output
        assert "unknown joint" not in result.output
