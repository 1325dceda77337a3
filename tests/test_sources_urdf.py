"""URDF sources that robosim used to refuse or report badly: namespaces in <gazebo>
blocks, urdfdom's glued reasons, Pinocchio's refusals that name no joint.

Expectations are independent of robosim: Pinocchio and yourdfpy run directly on
the same file, and line numbers are those of the text written here."""

from __future__ import annotations

import json
import re

import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_exit as exited
from conftest import run_cli as run


def line_of(text: str, needle: str, nth: int = 0) -> int:
    """1-based line of the nth occurrence of `needle` in `text`."""
    starts = [m.start() for m in re.finditer(re.escape(needle), text)]
    return text.count("\n", 0, starts[nth]) + 1


GAZEBO = """<robot name="g">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <gazebo>
    <plugin name="p" filename="libp.so"><ros:namespace>/r</ros:namespace></plugin>
  </gazebo>
  <gazebo reference="arm"><sensor:camera/></gazebo>
</robot>
"""


def test_unbound_prefix_in_gazebo_is_a_warning_and_the_robot_loads(tmp_path):
    import yourdfpy

    path = tmp_path / "g.urdf"
    path.write_text(GAZEBO)
    # The premise: Pinocchio and yourdfpy both load this file.
    model = pin.buildModelFromUrdf(str(path))
    yourdfpy.URDF.load(str(path), load_meshes=False)
    result = run("fk", path, "--rad", "-j", "j=0.3", "--frame", "arm", "--format", "json")
    exited(result, 0)
    line = line_of(GAZEBO, "<ros:namespace>")
    col = GAZEBO.splitlines()[line - 1].index("<ros:namespace>") + 1
    assert f"{path}:{line}:{col}: warning: XML namespaces: unbound prefix" in result.stderr
    data = model.createData()
    q = pin.neutral(model)
    q[model.joints[model.getJointId("j")].idx_q] = 0.3
    pin.framesForwardKinematics(model, data, q)
    expected = data.oMf[model.getFrameId("arm", pin.FrameType.BODY)].homogeneous
    np.testing.assert_allclose(json.loads(result.stdout)["links"]["arm"]["matrix"], expected)
    exited(run("joints", path), 0)
    exited(run("dyn", path), 0)


def test_not_well_formed_xml_is_still_an_error(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="b">\n<link name="a">\n</robot>\n')
    result = run("joints", path)
    exited(result, 1)
    assert f"{path}:3:3: error: not well-formed XML: mismatched tag" in result.stderr


NO_EFFORT = """<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="elbow" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <limit lower="-1" upper="1" velocity="1"/>
  </joint>
</robot>
"""


def test_urdfdom_sentences_are_split_and_located(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text(NO_EFFORT)
    result = run("fk", path)
    exited(result, 1)
    err = result.stderr
    line = line_of(NO_EFFORT, "<limit")
    col = NO_EFFORT.splitlines()[line - 1].index("<limit") + 1
    assert (
        f"{path}:{line}:{col}: error: Pinocchio cannot load this URDF: "
        "joint [elbow]: limit has no effort"
    ) in err
    # One sentence per line: the glued run-on is gone.
    for sentence in ("Could not parse limit element for joint [elbow]", "joint xml is not"):
        (hit,) = [ln for ln in err.splitlines() if sentence in ln]
        assert "limit has no effort" not in hit and hit.lstrip().startswith(("note:", str(path)))
    assert '<limit lower="-1" upper="1" velocity="1"/>' in err  # the source line quoted


def test_a_missing_child_link_is_located_at_the_joint_child(tmp_path):
    text = NO_EFFORT.replace('velocity="1"/>', 'velocity="1" effort="2"/>').replace(
        '<child link="b"/>', '<child link="c"/>'
    )
    path = tmp_path / "r.urdf"
    path.write_text(text)
    result = run("joints", path)
    exited(result, 1)
    line = line_of(text, '<child link="c"/>')
    assert re.search(
        rf"{re.escape(str(path))}:{line}:\d+: error: Pinocchio cannot load this URDF: "
        r"Failed to build tree: child link \[c\] of joint \[elbow\] not found",
        result.stderr,
    )


NEGATIVE = """<robot name="n">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <limit lower="-1" upper="1" effort="-3" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="c"/><child link="d"/>
    <limit lower="0" upper="1" effort="-0.5" velocity="1"/></joint>
</robot>
"""


def test_min_effort_refusal_names_the_joints_with_negative_effort(tmp_path):
    path = tmp_path / "n.urdf"
    path.write_text(NEGATIVE)
    with pytest.raises(ValueError, match="min_effort are greater than max_effort"):
        pin.buildModelFromUrdf(str(path))  # Pinocchio's own message names no joint
    result = run("fk", path)
    exited(result, 1)
    err = result.stderr
    for joint, effort in (("j1", "-3"), ("j3", "-0.5")):
        line = line_of(NEGATIVE, f'effort="{effort}"')
        assert re.search(
            rf"{re.escape(str(path))}:{line}:\d+: error: .*joint '{joint}': negative effort "
            rf"{re.escape(effort)}",
            err,
        ), err
    assert "'j2'" not in err and "2 errors" in err


def test_negative_velocity_is_named_too(tmp_path):
    text = NEGATIVE.replace('effort="-3" velocity="1"', 'effort="3" velocity="-2"').replace(
        'effort="-0.5"', 'effort="0.5"'
    )
    path = tmp_path / "v.urdf"
    path.write_text(text)
    result = run("joints", path)
    exited(result, 1)
    line = line_of(text, 'velocity="-2"')
    assert (
        f"{path}:{line}:" in result.stderr and "joint 'j1': negative velocity -2" in result.stderr
    )


def test_urdfdom_complaints_on_a_robot_that_loads_are_located_warnings(tmp_path):
    text = """<robot name="w">
  <link name="a">
    <inertial>
      <mass value="heavy"/>
    </inertial>
  </link>
</robot>
"""
    path = tmp_path / "w.urdf"
    path.write_text(text)
    pin.buildModelFromUrdf(str(path))  # the premise: Pinocchio loads it
    result = run("joints", path)
    exited(result, 0)
    line = line_of(text, "<mass")
    assert f"{path}:{line}:7: warning: urdfdom: Inertial: mass [heavy] is not a float" in (
        result.stderr
    )
    assert "Could not parse inertial element for Link [a]" in result.stderr


def test_a_robot_without_name_is_located_at_the_robot_element(tmp_path):
    path = tmp_path / "x.urdf"
    path.write_text('<?xml version="1.0"?>\n<robot>\n  <link name="a"/>\n</robot>\n')
    result = run("fk", path)
    exited(result, 1)
    assert f"{path}:2:1: error: Pinocchio cannot load this URDF: No name given" in result.stderr


def test_bundled_robot_refusal_keeps_its_reason_for_the_catalog():
    result = run("robots", "--format", "json")
    exited(result, 0)
    refused = [e for e in json.loads(result.stdout) if not e["loads"]]
    for entry in refused:
        assert entry["problem"] and "\n" not in entry["problem"]
    result = run("fk", "ur3")
    if any(e["name"] == "ur3" for e in refused):
        exited(result, 1)
        assert "No name given for the robot" in result.stderr
        assert re.search(r"ur3\.urdf:\d+:\d+: error: Pinocchio cannot load", result.stderr)
