"""What Pinocchio loads, the import takes (issue 20): a mimic of a joint the robot
does not move, a mimic of a mimic, and limits of +-1e16 (Gazebo's "no limit", as
example-robot-data's iris has). Checked against Pinocchio run directly on the
original and on the compiled program: the same joints and limits, and the same
link poses with the mimics followed, computed here from each joint's own
multiplier and offset."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from conftest import assert_exit, urdf_mimics
from conftest import run_cli as run

INERTIAL = (
    '<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
    "</inertial>"
)


def _joint(name: str, parent: str, child: str, extra: str = "", limit: str = "-1 1") -> str:
    lo, hi = limit.split()
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="1 0 0"/><axis xyz="0 0 1"/>'
        f'<limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/>{extra}</joint>\n'
    )


def _urdf(joints: str, links: str = "abcd") -> str:
    body = "".join(f'  <link name="{n}">{INERTIAL}</link>\n' for n in links)
    return f'<?xml version="1.0"?>\n<robot name="m">\n{body}{joints}</robot>\n'


CHAIN = _urdf(
    _joint("j1", "a", "b")
    + _joint("j2", "b", "c", '<mimic joint="j1" multiplier="2" offset="0.1"/>', "-3 3")
    + _joint("j3", "c", "d", '<mimic joint="j2" multiplier="-1.5" offset="0.3"/>', "-9 9")
)
DANGLING = _urdf(
    _joint("j1", "a", "b") + _joint("j2", "b", "c", '<mimic joint="j01"/>'), links="abc"
)


def _where(text: str, needle: str) -> str:
    before = text[: text.index(needle)]
    return f"{before.count(chr(10)) + 1}:{len(before) - before.rfind(chr(10))}"


def _import_and_compile(tmp_path, text: str):
    original = tmp_path / "m.urdf"
    original.write_text(text)
    result = run("import", original, "-o", tmp_path / "out" / "m.lsp")
    assert_exit(result, 0)
    back = tmp_path / "out" / "back.urdf"
    assert_exit(run("compile", tmp_path / "out" / "m.lsp", "-o", back), 0)
    return original, back, result.output


def _mimics(urdf) -> dict[str, tuple[str, float, float]]:
    return urdf_mimics(urdf.read_text())


def _poses(urdf, q_by_name: dict[str, float]) -> list[np.ndarray]:
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    q = pin.neutral(model)
    for name, value in q_by_name.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    return [data.oMf[i].homogeneous for i in range(len(model.frames))]


def test_a_mimic_of_a_mimic_follows_the_driver_with_the_chain_composed(tmp_path):
    original, back, output = _import_and_compile(tmp_path, CHAIN)
    at = _where(CHAIN, '<mimic joint="j2"')
    assert f"{original}:{at}: warning: joint 'j3' mimics 'j2', itself a mimic" in output
    got = _mimics(back)
    assert got["j2"] == ("j1", 2.0, 0.1)
    driver, factor, offset = got["j3"]
    # q3 = -1.5 q2 + 0.3 and q2 = 2 q1 + 0.1, so q3 = -3 q1 - 0.15 + 0.3
    assert driver == "j1" and factor == -3.0 and math.isclose(offset, 0.15, rel_tol=1e-15)
    rng = np.random.default_rng(3)
    for q1 in rng.uniform(-1, 1, 5):
        q2 = 2 * q1 + 0.1
        values = {"j1": q1, "j2": q2, "j3": -1.5 * q2 + 0.3}  # the original's chain
        followed = {"j1": q1, "j2": q2, "j3": factor * q1 + offset}  # the import's
        for a, b in zip(_poses(original, values), _poses(back, followed)):
            np.testing.assert_allclose(a, b, atol=1e-12)


def test_a_mimic_of_a_missing_joint_is_left_out_as_pinocchio_loads_it(tmp_path):
    original, back, output = _import_and_compile(tmp_path, DANGLING)
    at = _where(DANGLING, '<mimic joint="j01"')
    message = (
        "warning: joint 'j2' mimics 'j01', not a moving joint of this robot "
        "(did you mean 'j1'?): imported as a joint of its own"
    )
    assert f"{original}:{at}: {message}" in output
    assert _mimics(back) == {}
    a, b = pin.buildModelFromUrdf(str(original)), pin.buildModelFromUrdf(str(back))
    assert list(a.names) == list(b.names) and a.nq == b.nq == 2
    values = {"j1": 0.3, "j2": -0.7}  # two joints of their own, as Pinocchio has them
    for x, y in zip(_poses(original, values), _poses(back, values)):
        np.testing.assert_allclose(x, y, atol=1e-12)


def test_limits_of_1e16_are_kept_to_the_double(tmp_path):
    text = _urdf(_joint("rotor", "a", "b", limit="-1e+16 1e+16"), links="ab")
    original, back, output = _import_and_compile(tmp_path, text)
    assert "warning" not in output and "error" not in output
    a, b = pin.buildModelFromUrdf(str(original)), pin.buildModelFromUrdf(str(back))
    assert list(b.lowerPositionLimit) == list(a.lowerPositionLimit) == [-1e16]
    assert list(b.upperPositionLimit) == list(a.upperPositionLimit) == [1e16]
    result = run("fk", tmp_path / "out" / "m.lsp", "-j", "rotor=720")
    assert_exit(result, 0)
