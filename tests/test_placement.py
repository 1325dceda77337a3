"""Placement maths: URDF link frames from Pinocchio equal J_O composed by hand.

J_O = D_P · Trans(model_point) · Rz · Ry · Rx · Motion(q),  D_O = J_O · Trans(-local_point)
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import (
    ROBOTS,
    paper_robot_by_hand,
    pinocchio_placements,
    rot_axis,
    rotx,
    roty,
    rotz,
    trans,
)

from robosim_cli.model.compile import compile_file


@pytest.mark.parametrize(
    "q", [(0, 0, 0, 0), (45, 0, 0, 0), (0, 0, 0, 90), (30, -60, 120, -150), (180, 90, -90, 10)]
)
def test_paper_robot_link_frames_equal_hand_composition(q):
    compiled = compile_file(ROBOTS / "paper_robot.lsp")
    got = pinocchio_placements(
        compiled.urdf.text, {f"arm{i + 1}": np.radians(v) for i, v in enumerate(q)}
    )
    for name, expected in paper_robot_by_hand(*q).items():
        np.testing.assert_allclose(got[name], expected, atol=1e-12, err_msg=name)


PLACED = """
(base
  (a-kind-of (box0)) (width 1) (length 1) (height 1)
  (model_point (1 2 3)) (rotatez 30) (rotatey 20) (rotatex 10)
  (local_point (0.5 0.5 0))
  (children (link1)))
(link1
  (a-kind-of (box0)) (width 0.2) (length 0.2) (height 2)
  (parents (base))
  (model_point (0.1 0.2 1)) (rotatez 40) (rotatey -25) (rotatex 60)
  (local_point (0.1 0.1 0))
  (axis (1 1 0)) (limits (-90 90))
  (children (slider)))
(slider
  (a-kind-of (box0)) (width 0.1) (length 0.1) (height 0.5)
  (parents (link1))
  (model_point (0 0 2)) (rotatex -90)
  (joint prismatic) (axis (0 0 2)) (limits (0 0.8)))
"""


def placed_by_hand(q_link1_deg: float, q_slider: float) -> dict[str, np.ndarray]:
    j_base = trans(1, 2, 3) @ rotz(30) @ roty(20) @ rotx(10)
    d_base = j_base @ trans(-0.5, -0.5, 0)
    j_link1 = (
        d_base
        @ trans(0.1, 0.2, 1)
        @ rotz(40)
        @ roty(-25)
        @ rotx(60)
        @ rot_axis((1, 1, 0), q_link1_deg)
    )
    d_link1 = j_link1 @ trans(-0.1, -0.1, 0)
    j_slider = d_link1 @ trans(0, 0, 2) @ rotx(-90) @ trans(0, 0, q_slider)
    return {"base": j_base, "link1": j_link1, "slider": j_slider}


def test_root_placement_rotation_order_local_point_and_prismatic(compile_text):
    compiled = compile_text(PLACED)
    rng = np.random.default_rng(7)
    for _ in range(10):
        q1, s = rng.uniform(-90, 90), rng.uniform(0, 0.8)
        got = pinocchio_placements(compiled.urdf.text, {"link1": np.radians(q1), "slider": s})
        for name, expected in placed_by_hand(q1, s).items():
            np.testing.assert_allclose(got[name], expected, atol=1e-12, err_msg=name)


def test_placed_root_gets_a_world_link(compile_text):
    robot = compile_text(PLACED).robot
    assert robot.links[0].name == "world"
    base_joint = robot.joints[0]
    assert (base_joint.parent, base_joint.child, base_joint.type) == ("world", "base", "fixed")
    assert base_joint.xyz == (1, 2, 3)
    np.testing.assert_allclose(base_joint.rpy, np.radians([10, 20, 30]))


def test_urdf_rpy_is_rotatex_rotatey_rotatez(compile_text):
    text = compile_text(PLACED).urdf.text
    import math

    rpy = [repr(math.radians(a)) for a in (60, -25, 40)]  # shortest round-trip form
    assert f'rpy="{rpy[0]} {rpy[1]} {rpy[2]}"' in text


def test_geometry_is_drawn_in_d(compile_text, tmp_path):
    """Box corners in the world equal D_O applied to the drawn corners."""
    import yourdfpy

    compiled = compile_text(PLACED)
    link = next(link for link in compiled.robot.links if link.name == "link1")
    assert link.primitives[0].corner2 == (0.2, 0.2, 2.0)
    # The URDF visual origin is the box centre in J: (0.1 0.1 1) - local_point.
    path = tmp_path / "r.urdf"
    path.write_text(compiled.urdf.text)
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False)
    visual = urdf.link_map["link1"].visuals[0]
    np.testing.assert_allclose(visual.origin[:3, 3], [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(visual.geometry.box.size, [0.2, 0.2, 2.0])


def test_joint_defaults_and_types(compile_text):
    robot = compile_text(PLACED).robot
    link1 = robot.joint("link1")
    assert link1.type == "revolute"
    np.testing.assert_allclose(link1.axis, np.array([1, 1, 0]) / np.sqrt(2))
    np.testing.assert_allclose([link1.lower, link1.upper], np.radians([-90, 90]))
    slider = robot.joint("slider")
    assert slider.type == "prismatic" and (slider.lower, slider.upper) == (0, 0.8)
    assert slider.axis == (0, 0, 1)


def test_default_revolute_limits_are_plus_minus_180(compile_text):
    robot = compile_text("(a (children (b))) (b (parents (a)))").robot
    j = robot.joint("b")
    assert (j.type, j.axis) == ("revolute", (0, 0, 1))
    np.testing.assert_allclose([j.lower, j.upper], [-np.pi, np.pi])


def test_fixed_inherits_like_any_slot(compile_text):
    robot = compile_text(
        """(bracket (joint fixed))
           (a (children (b c)))
           (b (a-kind-of (bracket)) (parents (a)))
           (c (a-kind-of (b)) (parents (a)) (joint continuous))"""
    ).robot
    assert robot.joint("b").type == "fixed"
    assert robot.joint("c").type == "continuous"


OWN_ROBOTS = [p for p in sorted(ROBOTS.glob("*.lsp")) if not p.name.startswith("paper_table")]


@pytest.mark.parametrize("path", OWN_ROBOTS, ids=lambda p: p.stem)
def test_example_robots_agree_in_pinocchio_and_yourdfpy(path, tmp_path):
    """Two independent URDF readers give the same link frames at seeded random poses."""
    import pinocchio as pin
    import yourdfpy

    compiled = compile_file(path, out_dir=tmp_path)
    for file, data in compiled.urdf.files.items():
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_bytes(data)
    out = tmp_path / f"{path.stem}.urdf"
    out.write_text(compiled.urdf.text)
    urdf = yourdfpy.URDF.load(str(out))
    assert urdf.validate()
    model = pin.buildModelFromXML(compiled.urdf.text)
    data = model.createData()
    rng = np.random.default_rng(11)
    movable = [j for j in compiled.robot.joints if j.movable]
    for _ in range(5):
        q = pin.neutral(model)
        cfg = {}
        for j in movable:
            if j.mimic:  # set below from its driver, as yourdfpy does
                continue
            lo, hi = (j.lower, j.upper) if j.type != "continuous" else (-np.pi, np.pi)
            value = rng.uniform(lo, hi)
            cfg[j.name] = value
            idx = model.joints[model.getJointId(j.name)].idx_q
            if j.type == "continuous":
                q[idx : idx + 2] = np.cos(value), np.sin(value)
            else:
                q[idx] = value
        for j in movable:
            if j.mimic:  # Pinocchio's model keeps a follower as a joint of its own
                driver, factor, offset = j.mimic
                q[model.joints[model.getJointId(j.name)].idx_q] = factor * cfg[driver] + offset
        urdf.update_cfg(cfg)
        pin.framesForwardKinematics(model, data, q)
        for link in compiled.robot.links:
            fid = model.getFrameId(link.name, pin.FrameType.BODY)
            np.testing.assert_allclose(
                data.oMf[fid].homogeneous,
                urdf.get_transform(link.name),
                atol=1e-9,
                err_msg=f"{path.stem}:{link.name}",
            )
