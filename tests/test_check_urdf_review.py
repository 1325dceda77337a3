"""The review of issue 20's `check`: one severity for a mimic of a missing joint,
a mimic of a mimic, a moving link without mass, a zero mesh scale, reversed
limits said once in the file's units, and a millimetre mesh said once per file.

Expected values come from Pinocchio run on the same file, from the file's own
numbers, and from lines and columns found in the test's own text.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_exit, run_cli

LIMIT = '<limit lower="{}" upper="{}" effort="1" velocity="1"/>'
INERTIAL = (
    '<inertial><mass value="1"/>'
    '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
)


def at(text: str, needle: str, nth: int = 0) -> tuple[int, int]:
    """(line, column), 1-based, of the nth (0-based) `needle` in the text."""
    i = -1
    for _ in range(nth + 1):
        i = text.index(needle, i + 1)
    return text.count("\n", 0, i) + 1, i - (text.rfind("\n", 0, i) + 1) + 1


def chain(m2: str = "", m3: str = "", lower: float = -1.0, upper: float = 1.0) -> str:
    """base -> l1 -> l2 -> l3 by revolute index_q1, index_q2, index_q3, each link 1 kg."""
    joints = []
    for k, (parent, child, mimic) in enumerate(
        [("base", "l1", ""), ("l1", "l2", m2), ("l2", "l3", m3)], 1
    ):
        limit = LIMIT.format(lower, upper) if k == 1 else LIMIT.format(-3, 3)
        joints.append(
            f'  <joint name="index_q{k}" type="revolute">\n'
            f'    <parent link="{parent}"/><child link="{child}"/>\n'
            f'    <origin xyz="0.1 0 0" rpy="0 0.2 0"/><axis xyz="0 0 1"/>\n'
            f"    {limit}\n" + (f"    {mimic}\n" if mimic else "") + "  </joint>\n"
        )
    links = "".join(f'  <link name="{n}">{INERTIAL}</link>\n' for n in ("base", "l1", "l2", "l3"))
    return f'<?xml version="1.0"?>\n<robot name="finger">\n{links}{"".join(joints)}</robot>\n'


def write(tmp_path, text: str, name: str = "finger.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def pinocchio_frame(path, values: dict[str, float], frame: str) -> np.ndarray:
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = pin.neutral(model)
    for name, value in values.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame, pin.FrameType.BODY)].homogeneous


# -- H2: a mimic of a joint that does not exist ------------------------------------------


def test_a_mimic_of_a_missing_joint_is_a_warning_and_fk_is_pinocchios(tmp_path):
    mimic = '<mimic joint="q1" multiplier="1.5"/>'
    text = chain(m2=mimic)
    path = write(tmp_path, text)
    line, col = at(text, "<mimic")
    head = f"{path}:{line}:{col}: warning: joint 'index_q2' mimics unknown joint 'q1'"
    for command in ("fk", "check", "joints", "dyn"):
        result = run_cli(command, path)
        assert_exit(result, 0)
        assert result.stderr.count(head) == 1, result.stderr
        assert "moves on its own" in result.stderr and ": error: " not in result.stderr
    assert "valid joints, closest first: index_q1" in result.stderr
    values = {"index_q1": 0.3, "index_q2": -0.7, "index_q3": 0.4}
    given = [a for name, v in values.items() for a in ("-j", f"{name}={v}")]
    result = run_cli("fk", path, "--rad", *given, "--frame", "l3", "--format", "json")
    assert_exit(result, 0)
    expected = pinocchio_frame(path, values, "l3")  # Pinocchio reads no mimic
    np.testing.assert_allclose(
        json.loads(result.stdout)["links"]["l3"]["matrix"], expected, atol=1e-12
    )


# -- H3: a mimic of a mimic --------------------------------------------------------------


def test_a_mimic_of_a_mimic_is_a_warning_at_its_mimic_with_the_composed_driver(tmp_path):
    m2 = '<mimic joint="index_q1" multiplier="2" offset="0.1"/>'
    m3 = '<mimic joint="index_q2" multiplier="0.5" offset="-0.3"/>'
    text = chain(m2=m2, m3=m3)
    path = write(tmp_path, text)
    # The premise: Pinocchio's own mimic reading refuses the chain; its default loads it.
    with pytest.raises(ValueError):
        pin.buildModelFromUrdf(str(path), mimic=True)
    result = run_cli("check", path)
    assert_exit(result, 0)
    factor, offset = 0.5 * 2, 0.5 * 0.1 - 0.3
    line, col = at(text, "<mimic", 1)
    assert (
        f"{path}:{line}:{col}: warning: joint 'index_q3' mimics 'index_q2', itself a mimic of "
        f"'index_q1': robosim's commands follow the chain (index_q3 = {factor:.6g} * index_q1 "
        f"- {-offset:.6g} rad)"
    ) in result.stderr
    assert f'<mimic joint="index_q1" multiplier="{factor!r}" offset="{offset!r}"/>' in (
        result.stderr
    )
    assert result.stderr.count("itself a mimic") == 1, result.stderr  # index_q2's is direct
    # and fk follows the chain: index_q3 = factor * index_q1 + offset
    result = run_cli("fk", path, "--rad", "-j", "index_q1=0.3", "--frame", "l3", "--format", "json")
    assert_exit(result, 0)
    q2 = 2 * 0.3 + 0.1
    expected = pinocchio_frame(
        path, {"index_q1": 0.3, "index_q2": q2, "index_q3": 0.5 * q2 - 0.3}, "l3"
    )
    np.testing.assert_allclose(
        json.loads(result.stdout)["links"]["l3"]["matrix"], expected, atol=1e-12
    )


def test_a_chain_into_a_cycle_is_only_the_cycles_error(tmp_path):
    text = chain(m2='<mimic joint="index_q3"/>', m3='<mimic joint="index_q2"/>')
    result = run_cli("check", write(tmp_path, text))
    assert_exit(result, 1)
    assert "cycle of mimics" in result.stderr and "itself a mimic" not in result.stderr


# -- M3: a moving link without <inertial> ------------------------------------------------


def test_a_moving_link_without_inertial_and_nothing_heavy_below_is_a_warning(tmp_path):
    text = chain().replace(f'<link name="l3">{INERTIAL}</link>', '<link name="l3"/>')
    path = write(tmp_path, text)
    result = run_cli("check", path)
    assert_exit(result, 0)
    line, col = at(text, '<link name="l3"')
    assert (
        f"{path}:{line}:{col}: warning: link 'l3' moves (joint 'index_q3') but has no "
        "<inertial>, and no link below it has mass"
    ) in result.stderr
    assert result.stderr.count("has no <inertial>") == 1, result.stderr
    # l2 without <inertial> but l3 below it has mass: its joint moves a mass, no warning
    text = chain().replace(f'<link name="l2">{INERTIAL}</link>', '<link name="l2"/>')
    result = run_cli("check", write(tmp_path, text))
    assert_exit(result, 0)
    assert "no <inertial>" not in result.stderr
    # the base, moved by no joint, needs none
    text = chain().replace(f'<link name="base">{INERTIAL}</link>', '<link name="base"/>')
    result = run_cli("check", write(tmp_path, text))
    assert_exit(result, 0)
    assert "warning" not in result.stderr


# -- L3: a zero mesh scale ---------------------------------------------------------------


def test_a_zero_mesh_scale_is_an_error_at_the_mesh_found_or_not(tmp_path):
    import trimesh

    trimesh.creation.box((0.1, 0.1, 0.1)).export(tmp_path / "m.stl")
    for filename in ("m.stl", "gone.stl"):
        mesh = f'<mesh filename="{filename}" scale="0 1 1"/>'
        visual = f"<visual><geometry>{mesh}</geometry></visual>"
        text = chain().replace(f'<link name="l3">{INERTIAL}', f'<link name="l3">{INERTIAL}{visual}')
        path = write(tmp_path, text)
        result = run_cli("check", path)
        assert_exit(result, 1)
        line, col = at(text, "<mesh")
        assert (
            f"{path}:{line}:{col}: error: <mesh> attribute 'scale' is '0 1 1': it must not be zero"
            in (result.stderr)
        )
        assert result.stderr.count("must not be zero") == 1, result.stderr
        result = run_cli("import", path, "-o", tmp_path / "f.lsp")
        assert_exit(result, 1)  # import refuses it too
    # Pinocchio loads the geometry as written, flattened
    model = pin.buildModelFromUrdf(str(path))
    text = text.replace("gone.stl", "m.stl")
    path = write(tmp_path, text)
    geometry = pin.buildGeomFromUrdf(
        model, str(path), pin.GeometryType.VISUAL, package_dirs=[str(tmp_path)]
    )
    np.testing.assert_array_equal(geometry.geometryObjects[0].meshScale, [0, 1, 1])


# -- L1: reversed limits, once, in the file's units --------------------------------------


@pytest.mark.parametrize("command", ["fk", "joints", "dyn", "check"])
def test_reversed_limits_are_said_once_in_radians(tmp_path, command):
    text = chain(lower=1.2, upper=-0.3)
    path = write(tmp_path, text)
    result = run_cli(command, path)
    assert_exit(result, 0)
    line, col = at(text, "<limit")
    assert (
        f"{path}:{line}:{col}: warning: joint 'index_q1' has lower 1.2 rad > upper -0.3 rad: "
        "its limits are reversed"
    ) in result.stderr
    assert result.stderr.count("are reversed") == 1, result.stderr
    assert result.stderr.count(": warning: ") == 1, result.stderr
    assert f"{math.degrees(1.2):g}" not in result.stderr  # (it said 68.7549 .. -17.1887 deg)


def test_reversed_prismatic_limits_are_in_metres(tmp_path):
    text = chain(lower=0.5, upper=0.1).replace(
        '<joint name="index_q1" type="revolute">', '<joint name="index_q1" type="prismatic">'
    )
    result = run_cli("fk", write(tmp_path, text))
    assert_exit(result, 0)
    assert "joint 'index_q1' has lower 0.5 m > upper 0.1 m" in result.stderr
    assert result.stderr.count("are reversed") == 1, result.stderr


# -- L4: a millimetre mesh used by several links -----------------------------------------


def test_a_millimetre_mesh_used_by_three_links_is_said_once_with_notes(tmp_path):
    import trimesh

    trimesh.creation.box((120.0, 80.0, 250.0)).export(tmp_path / "part.stl")
    text = chain()
    for name in ("l1", "l2", "l3"):
        visual = '<visual><geometry><mesh filename="part.stl"/></geometry></visual>'
        text = text.replace(
            f'<link name="{name}">{INERTIAL}', f'<link name="{name}">{INERTIAL}{visual}'
        )
    text = text.replace(
        f'<link name="base">{INERTIAL}',
        f'<link name="base">{INERTIAL}<visual><geometry><box size="0.2 0.2 0.2"/></geometry></visual>',
    )
    path = write(tmp_path, text)
    result = run_cli("check", path)
    assert_exit(result, 0)
    assert result.stderr.count("warning: mesh 'part.stl'") == 1, result.stderr
    first = at(text, "<mesh")
    assert (
        f"{path}:{first[0]}:{first[1]}: warning: mesh 'part.stl' is 250 m across" in result.stderr
    )
    for nth, name in ((1, "l2"), (2, "l3")):
        line, col = at(text, "<mesh", nth)
        assert f"{path}:{line}:{col}: note: link '{name}' uses it too (its <visual>)" in (
            result.stderr
        )
    assert "1 warning" in result.stderr
