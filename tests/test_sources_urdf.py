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


# -- floating and planar joints --------------------------------------------------------

INERTIA = '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
MULTI_DOF = f"""<robot name="fp">
  <link name="world"/>
  <link name="base">
    <inertial><mass value="2"/>{INERTIA}</inertial>
  </link>
  <link name="cart">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/>{INERTIA}</inertial>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0 0.5"/><mass value="1.5"/>{INERTIA}</inertial>
  </link>
  <joint name="free" type="floating"><parent link="world"/><child link="base"/></joint>
  <joint name="slide" type="planar"><parent link="base"/><child link="cart"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="j" type="revolute"><parent link="cart"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


def test_floating_and_planar_joints_are_listed_with_their_coordinates(tmp_path):
    path = tmp_path / "fp.urdf"
    path.write_text(MULTI_DOF)
    model = pin.buildModelFromUrdf(str(path))
    free, slide = (model.joints[model.getJointId(n)] for n in ("free", "slide"))
    assert (free.nq, free.nv, slide.nq, slide.nv) == (7, 6, 4, 3)  # the premise
    result = run("joints", path)
    exited(result, 0)
    out = result.stdout
    assert "other" not in out and "none" not in out
    (free_line,) = [ln for ln in out.splitlines() if ln.startswith("free")]
    (slide_line,) = [ln for ln in out.splitlines() if ln.startswith("slide")]
    assert "floating" in free_line and "nq 7" in free_line and "nv 6" in free_line
    assert "planar" in slide_line and "nq 4" in slide_line and "nv 3" in slide_line
    assert 'fk, dyn, render and export take -j free="x y z roll pitch yaw"' in free_line
    assert 'fk, dyn, render and export take -j slide="x y theta"' in slide_line
    # The table itself stays the .npy batch columns: only j.
    assert [ln.split()[0] for ln in out.splitlines()[1:2]] == ["j"]
    rows = json.loads(run("joints", path, "--format", "json").stdout)
    assert [r["name"] for r in rows] == ["j"]
    result = run("fk", path, "-j", "free=1")  # a floating joint takes six numbers
    exited(result, 1)
    assert "free=1: a floating joint takes 6 numbers" in result.stderr


def test_dyn_labels_forces_in_n_and_torques_in_n_m(tmp_path):
    path = tmp_path / "fp.urdf"
    path.write_text(MULTI_DOF)
    result = run("dyn", path, "--format", "json")
    exited(result, 0)
    report = json.loads(result.stdout)
    # Pinocchio's velocity of a free flyer is (linear x y z, angular x y z) and of a
    # planar joint (linear x y, angular z): forces first, then torques.
    forces = {"free[0]", "free[1]", "free[2]", "slide[0]", "slide[1]"}
    expected = {n: "N" if n in forces else "N·m" for n in report["joints"]}
    assert report["units"]["gravity_torque"] == expected
    assert expected["j"] == "N·m" and len(expected) == 6 + 3 + 1
    # Holding the floating base up takes the whole weight, a force along z.
    total = 2 + 1 + 1.5
    assert report["gravity_torque"]["free[2]"] == pytest.approx(total * 9.81)
    model = pin.buildModelFromUrdf(str(path))
    tau = pin.computeGeneralizedGravity(model, model.createData(), pin.neutral(model))
    np.testing.assert_allclose(list(report["gravity_torque"].values()), tau, atol=1e-12)
    table = run("dyn", path).stdout
    for name, unit in expected.items():
        (line,) = [ln for ln in table.splitlines() if ln.startswith(f"  {name} ")]
        assert line.split()[-1] == unit, line  # the gravity table's line, not M's row
    assert "kg between translational" in table


# -- axes -------------------------------------------------------------------------------

ONE_JOINT = f"""<robot name="ax">
  <link name="a"/>
  <link name="b"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>{INERTIA}</inertial></link>
  <joint name="J" type="{{kind}}"><parent link="a"/><child link="b"/>
    <axis xyz="{{axis}}"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.mark.parametrize("kind", ["revolute", "continuous", "prismatic"])
@pytest.mark.parametrize("command", ["joints", "fk", "dyn", "export"])
def test_a_zero_axis_is_a_located_error(tmp_path, kind, command):
    text = ONE_JOINT.format(kind=kind, axis="0 0 0")
    path = tmp_path / "ax.urdf"
    path.write_text(text)
    pin.buildModelFromUrdf(str(path))  # the premise: Pinocchio takes it silently
    result = run(command, path, "-o", tmp_path / "out.glb") if command == "export" else None
    result = result or run(command, path)
    exited(result, 1)
    line = line_of(text, "<axis")
    col = text.splitlines()[line - 1].index("<axis") + 1
    assert f"{path}:{line}:{col}: error: joint 'J' has a zero axis" in result.stderr
    assert '<axis xyz="0 0 0"/>' in result.stderr  # the line quoted
    assert not (tmp_path / "out.glb").exists()


@pytest.mark.parametrize(
    "axis, why",
    [
        ("nan 0 1", "not a finite number"),
        ("0 inf 0", "not a finite number"),
        ("0 0 -1e999", "not a finite number"),
        ("1e-200 0 0", "too short"),
    ],
)
def test_axes_that_give_no_direction_are_located_errors(tmp_path, axis, why):
    text = ONE_JOINT.format(kind="revolute", axis=axis)
    path = tmp_path / "ax.urdf"
    path.write_text(text)
    result = run("fk", path)
    exited(result, 1)
    line = line_of(text, "<axis")
    assert f"{path}:{line}:5: error: joint 'J' has an axis" in result.stderr
    assert why in result.stderr and f'xyz="{axis}"' in result.stderr


@pytest.mark.parametrize("kind", ["revolute", "continuous", "prismatic"])
@pytest.mark.parametrize(
    "axis", ["<axis/>", '<axis rpy="0 0 1"/>', '<axis xyz=""/>', '<axis xyz=" "/>']
)
def test_an_axis_without_xyz_is_a_located_error(tmp_path, kind, axis):
    text = ONE_JOINT.format(kind=kind, axis="X").replace('<axis xyz="X"/>', axis)
    path = tmp_path / "ax.urdf"
    path.write_text(text)
    if "xyz" not in axis:
        # The premise: urdfdom leaves the axis 0 0 0, and Pinocchio's joint has no
        # direction of motion (its motion subspace is zero).
        model = pin.buildModelFromUrdf(str(path))
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        assert not np.asarray(data.joints[1].S).any()
    line = line_of(text, "<axis")
    col = text.splitlines()[line - 1].index("<axis") + 1
    for command in ("joints", "fk", "dyn", "export"):
        out = tmp_path / "out.glb"
        result = run(command, path, *(["-o", out] if command == "export" else []))
        exited(result, 1)
        head = f"{path}:{line}:{col}: error: joint 'J' has an <axis> without xyz"
        assert result.stderr.count(head) == 1, result.stderr
        assert 'e.g. <axis xyz="0 0 1"/>' in result.stderr
        assert axis in result.stderr  # the line quoted
        assert not out.exists()


def test_a_joint_without_an_axis_element_turns_about_x(tmp_path):
    text = ONE_JOINT.format(kind="revolute", axis="X").replace('<axis xyz="X"/>', "")
    path = tmp_path / "ax.urdf"
    path.write_text(text)
    rows = json.loads(run("joints", path, "--format", "json").stdout)
    assert [r["axis"] for r in rows] == [[1.0, 0.0, 0.0]]
    model = pin.buildModelFromUrdf(str(path))
    assert model.joints[1].shortname() == "JointModelRX"  # the premise: urdfdom's default


def test_the_axis_of_a_fixed_joint_is_not_read(tmp_path):
    text = ONE_JOINT.format(kind="fixed", axis="0 0 0")
    path = tmp_path / "ax.urdf"
    path.write_text(text)
    exited(run("fk", path), 0)


def test_a_bundled_robot_refused_for_its_axis_is_left_out_of_the_catalog(monkeypatch, tmp_path):
    from robosim_cli.sources import catalog
    from robosim_cli.sources import robot_source as sources

    path = tmp_path / "ax.urdf"
    path.write_text(ONE_JOINT.format(kind="revolute", axis="0 0 0"))
    monkeypatch.setattr(sources, "bundled_robots", lambda: {"ax": path})
    monkeypatch.setattr(catalog, "bundled_robots", lambda: {"ax": path})
    (entry,) = catalog.catalog()
    assert entry.problem.startswith("joint 'J' has a zero axis")


# -- files that are not UTF-8 --------------------------------------------------------------


def test_a_urdf_that_is_not_utf8_is_refused_at_the_first_bad_byte(tmp_path):
    text = ONE_JOINT.format(kind="revolute", axis="0 0 1")
    data = text.encode().replace(b'<link name="a"/>', b'<link name="\xe9a"/>')
    path = tmp_path / "latin.urdf"
    path.write_bytes(data)
    line = line_of(text, '<link name="a"/>')
    col = text.splitlines()[line - 1].index('"a"') + 2
    for command in ("joints", "fk", "dyn"):
        result = run(command, path)
        exited(result, 1)
        assert f"{path}:{line}:{col}: error: not UTF-8 text: byte 0xe9" in result.stderr


def test_a_declared_encoding_is_named(tmp_path):
    head = '<?xml version="1.0" encoding="ISO-8859-1"?>\n'
    path = tmp_path / "latin.urdf"
    path.write_bytes(head.encode() + b'<robot name="r\xe9">\n  <link name="a"/>\n</robot>\n')
    result = run("joints", path)
    exited(result, 1)
    assert f"{path}:2:15: error: not UTF-8 text: byte 0xe9" in result.stderr
    assert "ISO-8859-1" in result.stderr and "UTF-8" in result.stderr


def test_a_batch_csv_that_is_not_utf8_is_refused_at_the_first_bad_byte(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text(ONE_JOINT.format(kind="revolute", axis="0 0 1"))
    batch = tmp_path / "q.csv"
    batch.write_bytes(b"\xef\xbb\xbfJ\n10\n2\xb00\n")  # a spreadsheet's BOM, then a degree sign
    result = run("fk", path, "--batch", batch, "-o", tmp_path / "p.npy")
    exited(result, 1)
    assert f"{batch}:3:2: error: not UTF-8 text: byte 0xb0" in result.stderr
    assert not (tmp_path / "p.npy").exists()


# -- mass ------------------------------------------------------------------------------------

MASSLESS = """<robot name="ghost">
  <link name="a"/>
  <link name="b"/>
  <joint name="J" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


def test_a_robot_without_mass_has_no_centre_of_mass(tmp_path):
    path = tmp_path / "ghost.urdf"
    path.write_text(MASSLESS)
    result = run("dyn", path, "--format", "json")
    exited(result, 0)
    report = json.loads(result.stdout)
    assert report["mass"] == 0 and report["com"] is None
    assert report["moves_no_mass"] == ["J"]
    table = run("dyn", path)
    exited(table, 0)
    (com,) = [ln for ln in table.stdout.splitlines() if ln.startswith("centre of mass")]
    assert "no mass" in com and "0.000000" not in com


def test_a_joint_that_moves_no_mass_is_named(tmp_path):
    text = MASSLESS.replace(
        '<link name="a"/>', f'<link name="a"><inertial><mass value="3"/>{INERTIA}</inertial></link>'
    )
    path = tmp_path / "half.urdf"
    path.write_text(text)
    report = json.loads(run("dyn", path, "--format", "json").stdout)
    assert report["mass"] == 3 and report["com"] == [0.0, 0.0, 0.0]  # a's own centre
    assert report["moves_no_mass"] == ["J"]
    table = run("dyn", path).stdout
    assert "no mass moves with J" in table
    report = json.loads(run("dyn", "ur5_robot", "--format", "json").stdout)
    assert report["moves_no_mass"] == []


# -- reversed limits at the home pose -----------------------------------------------------

REVERSED = MASSLESS.replace('lower="-1" upper="1"', 'lower="0.5" upper="-0.5"').replace(
    '<link name="b"/>',
    '<link name="b"><visual><geometry><box size="0.1 0.2 0.3"/></geometry></visual></link>',
)


@pytest.mark.parametrize("command", ["fk", "dyn", "export", "render", "joints"])
def test_reversed_limits_are_said_once_where_home_is_used(tmp_path, command):
    path = tmp_path / "rev.urdf"
    path.write_text(REVERSED)
    args = ["-o", tmp_path / f"out.{'png' if command == 'render' else 'glb'}"]
    result = run(command, path, *(args if command in ("export", "render") else []))
    exited(result, 0)
    line = line_of(REVERSED, "<limit")
    col = REVERSED.splitlines()[line - 1].index("<limit") + 1
    head = f"{path}:{line}:{col}: warning: joint 'J' has lower 0.5 rad > upper -0.5 rad"
    assert result.stderr.count(head) == 1, result.stderr
    assert result.stderr.count("warning:") == 1, result.stderr
    (warned,) = [ln for ln in result.stderr.splitlines() if ln.startswith(head)]
    assert "reversed" in warned and "home" in warned and "0 rad" in warned
    result = run("dyn", path, "-j", "J=0")
    exited(result, 1)
    assert "J = 0 deg is outside its limits [28.64788976, -28.64788976]" in result.stderr


def test_a_planar_joint_off_the_z_axis_is_warned_at_its_axis(tmp_path):
    text = MULTI_DOF.replace('<axis xyz="0 0 1"/></joint>', '<axis xyz="1 0 0"/></joint>')
    path = tmp_path / "fp.urdf"
    path.write_text(text)
    # The premise: Pinocchio moves the joint in its frame's x-y plane all the same.
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = pin.neutral(model)
    slide = model.joints[model.getJointId("slide")]
    q[slide.idx_q : slide.idx_q + 2] = (0.3, 0.4)
    pin.forwardKinematics(model, data, q)
    moved = data.oMi[model.getJointId("slide")].translation
    np.testing.assert_allclose(moved, [0.3, 0.4, 0.0], atol=1e-15)
    result = run("joints", path)
    exited(result, 0)
    line = line_of(text, '<axis xyz="1 0 0"/>')
    col = text.splitlines()[line - 1].index("<axis") + 1
    assert f"{path}:{line}:{col}: warning: planar joint 'slide' has axis '1 0 0'" in result.stderr
    assert "x-y plane" in result.stderr
    path.write_text(MULTI_DOF)  # axis 0 0 1: the plane Pinocchio uses
    assert "warning" not in run("joints", path).stderr


# -- mimics ------------------------------------------------------------------------------

MIMICS = """<robot name="m">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>{m1}</joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <origin xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>{m2}</joint>
  <joint name="j3" type="prismatic"><parent link="c"/><child link="d"/><axis xyz="1 0 0"/>
    <origin xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>{m3}</joint>
  <joint name="other" type="{kind}"><parent link="d"/><child link="e"/>{m4}</joint>
</robot>
"""


def mimics(m1="", m2="", m3="", m4="", kind="fixed") -> str:
    return MIMICS.format(m1=m1, m2=m2, m3=m3, m4=m4, kind=kind)


@pytest.mark.parametrize(
    "text, at, message",
    [
        (mimics(m2='<mimic joint="j2"/>'), 0, "joint 'j2' mimics itself"),
        (
            mimics(m2='<mimic joint="other"/>', kind="floating"),
            0,
            "joint 'j2' mimics 'other', a floating joint",
        ),
        (
            mimics(m4='<mimic joint="j1"/>', kind="floating"),
            0,
            "joint 'other' is floating and cannot mimic 'j1'",
        ),
        (
            mimics(m4='<mimic joint="j1"/>', kind="planar"),
            0,
            "joint 'other' is planar and cannot mimic 'j1'",
        ),
        (
            mimics(m1='<mimic joint="j2"/>', m2='<mimic joint="j1"/>'),
            0,
            "joint 'j1' mimics 'j2' in a cycle of mimics (j1 -> j2 -> j1)",
        ),
        (
            mimics(m1='<mimic joint="j3"/>', m2='<mimic joint="j1"/>', m3='<mimic joint="j2"/>'),
            0,
            "joint 'j1' mimics 'j3' in a cycle of mimics (j1 -> j3 -> j2 -> j1)",
        ),
    ],
)
def test_mimics_that_cannot_be_followed_are_located_errors(tmp_path, text, at, message):
    path = tmp_path / "m.urdf"
    path.write_text(text)
    line = line_of(text, "<mimic", at)
    col = text.splitlines()[line - 1].index("<mimic") + 1
    for command in ("joints", "fk", "dyn"):
        result = run(command, path)
        exited(result, 1)
        assert result.stderr.count(": error: ") == 1, result.stderr
        assert f"{path}:{line}:{col}: error: {message}" in result.stderr


def test_a_cycle_of_mimics_notes_each_of_its_mimics(tmp_path):
    text = mimics(m1='<mimic joint="j3"/>', m2='<mimic joint="j1"/>', m3='<mimic joint="j2"/>')
    path = tmp_path / "m.urdf"
    path.write_text(text)
    result = run("fk", path)
    exited(result, 1)
    for nth, (follower, driver) in enumerate([("j2", "j1"), ("j3", "j2")], 1):
        line = line_of(text, "<mimic", nth)
        col = text.splitlines()[line - 1].index("<mimic") + 1
        assert f"{path}:{line}:{col}: note: joint '{follower}' mimics '{driver}'" in result.stderr
    # A cycle that a chain runs into is said once, not once per joint that reaches it.
    text = mimics(m1='<mimic joint="j2"/>', m2='<mimic joint="j1"/>', m3='<mimic joint="j2"/>')
    path.write_text(text)
    result = run("fk", path)
    exited(result, 1)
    assert result.stderr.count("cycle of mimics") == 1, result.stderr


def test_a_mimic_on_a_fixed_joint_is_a_located_warning_and_ignored(tmp_path):
    text = mimics(m4='<mimic joint="j1" multiplier="3"/>')
    path = tmp_path / "m.urdf"
    path.write_text(text)
    result = run("fk", path, "--rad", "-j", "j1=0.25", "--frame", "e", "--format", "json")
    exited(result, 0)
    line = line_of(text, "<mimic")
    col = text.splitlines()[line - 1].index("<mimic") + 1
    head = (
        f"{path}:{line}:{col}: warning: joint 'other' is fixed, and its <mimic> of 'j1' is ignored"
    )
    assert result.stderr.count(head) == 1, result.stderr
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = pin.neutral(model)
    q[model.joints[model.getJointId("j1")].idx_q] = 0.25
    pin.framesForwardKinematics(model, data, q)
    expected = data.oMf[model.getFrameId("e", pin.FrameType.BODY)].homogeneous
    np.testing.assert_allclose(json.loads(result.stdout)["links"]["e"]["matrix"], expected)


def test_a_chain_of_mimics_is_followed(tmp_path):
    text = mimics(
        m2='<mimic joint="j1" multiplier="2" offset="0.1"/>',
        m3='<mimic joint="j2" multiplier="0.5" offset="-0.2"/>',
    )
    path = tmp_path / "m.urdf"
    path.write_text(text)
    result = run("fk", path, "--rad", "-j", "j1=0.3", "--frame", "e", "--format", "json")
    exited(result, 0)
    assert "warning" not in result.stderr
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = pin.neutral(model)
    j2 = 2 * 0.3 + 0.1
    for name, value in (("j1", 0.3), ("j2", j2), ("j3", 0.5 * j2 - 0.2)):
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    expected = data.oMf[model.getFrameId("e", pin.FrameType.BODY)].homogeneous
    np.testing.assert_allclose(json.loads(result.stdout)["links"]["e"]["matrix"], expected)
    rows = json.loads(run("joints", path, "--format", "json").stdout)
    assert [r["name"] for r in rows] == ["j1"]


IGNORED = (
    "; the <mimic> is ignored, and 'j2' moves on its own, as Pinocchio loads it (by default; "
    "buildModelFromUrdf(..., mimic=True) refuses the file) and as import takes it"
)


@pytest.mark.parametrize(
    "mimic, message",
    [
        (
            '<mimic joint="j11" multiplier="2"/>',
            "joint 'j2' mimics unknown joint 'j11' (did you mean 'j1'?); valid joints, "
            "closest first: j1, j3",
        ),
        ('<mimic joint=""/>', "joint 'j2' has a <mimic> with an empty joint name; valid joints"),
        ('<mimic joint="other"/>', "joint 'j2' mimics 'other', a fixed joint"),
    ],
)
def test_a_mimic_of_no_moving_joint_is_a_warning_and_the_joint_moves_on_its_own(
    monkeypatch, tmp_path, mimic, message
):
    """One severity for every URDF, a user's file or a bundled robot's: Pinocchio
    loads it (reading no mimic), so every command runs, j2 taking its own value."""
    from robosim_cli.sources import robot_source as sources

    text = mimics(m2=mimic)
    path = tmp_path / "m.urdf"
    path.write_text(text)
    monkeypatch.setattr(sources, "bundled_robots", lambda: {"shipped_m": path})
    line = line_of(text, "<mimic")
    col = text.splitlines()[line - 1].index("<mimic") + 1
    head = f"{path}:{line}:{col}: warning: {message}"
    for source in (path, "shipped_m"):
        for command in ("joints", "dyn", "check"):
            result = run(command, source)
            exited(result, 0)
            assert result.stderr.count(head) == 1, result.stderr
            assert ": error: " not in result.stderr
    assert IGNORED in result.stderr
    result = run("fk", path, "--rad", "-j", "j1=0.25", "-j", "j2=-0.5", "--format", "json")
    exited(result, 0)
    assert result.stderr.count(head) == 1, result.stderr
    model = pin.buildModelFromUrdf(str(path))  # the premise: Pinocchio loads it
    data = model.createData()
    q = pin.neutral(model)
    for name, value in (("j1", 0.25), ("j2", -0.5)):
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    links = json.loads(result.stdout)["links"]
    for frame in ("c", "e"):
        expected = data.oMf[model.getFrameId(frame, pin.FrameType.BODY)].homogeneous
        np.testing.assert_allclose(links[frame]["matrix"], expected, atol=1e-12)
    assert [r["name"] for r in json.loads(run("joints", path, "--format", "json").stdout)] == [
        "j1",
        "j2",
        "j3",
    ]


def test_a_shipped_robot_is_quiet_about_mimics_on_fixed_joints(monkeypatch, tmp_path):
    from robosim_cli.sources import robot_source as sources

    path = tmp_path / "m.urdf"
    path.write_text(mimics(m4='<mimic joint="j1"/>'))
    monkeypatch.setattr(sources, "bundled_robots", lambda: {"shipped_m": path})
    result = run("joints", "shipped_m", "--format", "json")
    exited(result, 0)
    assert "warning" not in result.stderr  # the fixed joint's: quiet for a file not the user's
    assert "warning: joint 'other' is fixed" in run("joints", path).stderr
    # A cycle cannot be gone past, shipped or not.
    path.write_text(mimics(m1='<mimic joint="j2"/>', m2='<mimic joint="j1"/>'))
    result = run("joints", "shipped_m")
    exited(result, 1)
    assert "cycle of mimics" in result.stderr


def test_talos_reduced_keeps_mimics_on_fixed_joints_and_loads_quietly():
    from robosim_cli.sources.robot_source import bundled_robots
    from robosim_cli.sources.urdf_xml import urdf_root

    root = urdf_root(bundled_robots()["talos_reduced"].read_text())
    fixed = [
        j for j in root.findall("joint") if j.get("type") == "fixed" and j.find("mimic") is not None
    ]
    assert fixed  # the premise: the reduced model fixed its grippers and kept their <mimic>
    result = run("joints", "talos_reduced")
    exited(result, 0)
    assert "warning" not in result.stderr


def test_a_driver_of_no_known_type_is_left_to_urdfdom(tmp_path):
    text = mimics(m2='<mimic joint="other"/>').replace('name="other" type="fixed"', 'name="other"')
    path = tmp_path / "m.urdf"
    path.write_text(text)
    result = run("joints", path)
    exited(result, 1)
    assert "joint [other] has no type" in result.stderr
    assert "mimics" not in result.stderr


def test_a_urdf_is_recognised_by_its_content_whatever_its_name(tmp_path):
    """robot.xml whose first element is <robot> is a URDF for every command (as
    `check` takes it); a file of another kind is refused, naming what a source is."""
    from pathlib import Path

    from conftest import assert_exit

    urdf = tmp_path / "arm.urdf"
    paper = Path(__file__).parent.parent / "robots" / "paper_robot.lsp"
    assert_exit(run("compile", paper, "-o", urdf), 0)
    xml = tmp_path / "arm.xml"
    xml.write_text(urdf.read_text())
    by_suffix = run("fk", urdf, "-j", "arm1=45,arm2=-30", "--format", "json")
    by_content = run("fk", xml, "-j", "arm1=45,arm2=-30", "--format", "json")
    assert_exit(by_content, 0)
    assert by_content.stdout == by_suffix.stdout
    text = tmp_path / "notes.txt"
    text.write_text("(not a robot)\n")
    result = run("fk", text)
    assert_exit(result, 1)
    assert "a source is a .lsp program, a URDF (FILE.urdf, or a file whose first" in result.output
