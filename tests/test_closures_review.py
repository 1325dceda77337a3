"""A hostile review of closed chains (issue 22): each test is a bug found and fixed.

robots/fourbar.lsp stacks its bars in z: the rocker's box spans z 0 .. 0.01 m, the
coupler (model_point z 0.01 on the crank) z 0.01 .. 0.02 m, so the two touch, face to
face, where the rocker's end closes onto the coupler's end.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import assert_exit
from conftest import run_cli as run

ROBOTS = Path(__file__).resolve().parent.parent / "robots"


def test_the_four_bars_stacked_bars_make_no_contact_in_mujoco(tmp_path):
    """The coupler and rocker touch at distance 0 at home: MuJoCo made no contact there
    (its margin is 0) but did one step later, so they were not excluded and `sim`
    reported a contact between the two bars the loop pins together. Touching within
    a small fraction of the model's size counts now, as `path` counts it."""
    out = tmp_path / "fourbar.xml"
    result = run("compile", str(ROBOTS / "fourbar.lsp"), "-o", str(out))
    assert_exit(result, 0)
    assert '<exclude body1="coupler" body2="rocker"' in out.read_text()
    m = mujoco.MjModel.from_xml_path(str(out))
    d = mujoco.MjData(m)
    for _ in range(50):
        mujoco.mj_step(m, d)
        assert d.ncon == 0


def test_dyn_json_gives_a_unit_for_each_torque_it_reports_and_no_other():
    """With closed loops dyn reports the driven joints' torques only (S^T g), but its
    "units" named a torque unit for every joint, the passive ones too: the delta's
    three arms have torques and units, its ten passive joints neither."""
    result = run("dyn", str(ROBOTS / "delta.lsp"), "-j", "arm1=10,arm2=20", "--format", "json")
    assert_exit(result, 0)
    doc = json.loads(result.stdout)
    assert list(doc["gravity_torque"]) == ["arm1", "arm2", "arm3"]
    assert doc["units"]["gravity_torque"] == {"arm1": "N·m", "arm2": "N·m", "arm3": "N·m"}


FOURBAR_CLOSURE = (
    '<robosim:closure name="rocker_closes_coupler" type="revolute">\n'
    '    <robosim:parent link="coupler" xyz="0.35 0 -0.01"/>'
)


@pytest.mark.parametrize(
    "old, new, said",
    [
        ('xyz="0.35 0 -0.01"', 'xyz="0.35 zero"', "'xyz' must be three finite numbers"),
        ('xyz="0.35 0 -0.01"', 'xyz="nan 0 0"', "'xyz' must be three finite numbers"),
        ('<robosim:axis xyz="0 0 1"/>', '<robosim:axis xyz="0 0 0"/>', "has a zero axis"),
        ('<robosim:parent link="coupler" xyz="0.35 0 -0.01"/>', "", "needs one <robosim:parent"),
    ],
)
@pytest.mark.parametrize("command", [["check"], ["fk", "-j", "crank=10"], ["dyn"]])
def test_a_urdf_closure_element_that_cannot_be_read_is_an_error_at_it(
    tmp_path, old, new, said, command
):
    """check, fk and dyn on a URDF whose robosim:closure cannot be read said "internal
    error: ClosureFormatError ... This is a bug in robosim" (import said it right): it
    is bad input, the error at the element's line, exit 1."""
    good = tmp_path / "fourbar.urdf"
    assert_exit(run("compile", str(ROBOTS / "fourbar.lsp"), "-o", str(good)), 0)
    text = good.read_text()
    assert old in text and FOURBAR_CLOSURE in text
    line = text[: text.index("<robosim:closure")].count("\n") + 1
    bad = tmp_path / "bad.urdf"
    bad.write_text(text.replace(old, new, 1))
    result = run(command[0], str(bad), *command[1:])
    assert_exit(result, 1)
    assert "internal error" not in result.stderr
    assert f"bad.urdf:{line}:3: error: " in result.stderr
    assert said in result.stderr


@pytest.mark.parametrize("deg", [30.0, 90.0, 200.0])
def test_fk_jacobian_of_a_closed_chain_is_the_mechanisms(deg):
    """fk --jacobian gave the spanning tree's Jacobian, a column per joint with the
    others held: the slider-crank's slider moved 0 m per radian of its crank. With
    loops it is the driven joints' columns, the loops kept closed: dx/dt of the slider
    x = r cos t + sqrt(l^2 - r^2 sin^2 t), r = 0.1 m, l = 0.3 m."""
    r, length, t = 0.1, 0.3, math.radians(deg)
    dx = -r * math.sin(t) - r * r * math.sin(t) * math.cos(t) / math.sqrt(
        length**2 - (r * math.sin(t)) ** 2
    )
    result = run(
        "fk", str(ROBOTS / "slider_crank.lsp"), "-j", f"crank={deg}", "--frame", "slider",
        "--jacobian", "slider", "--format", "json",
    )  # fmt: skip
    assert_exit(result, 0)
    jac = json.loads(result.stdout)["jacobian"]
    assert jac["columns"] == ["crank"]
    matrix = np.array(jac["matrix"])
    assert matrix.shape == (6, 1)
    assert abs(matrix[0, 0] - dx) < 1e-9
    assert np.abs(matrix[1:, 0]).max() < 1e-9


DYAD = """
(d1
  (a-kind-of (bar))
  (parents (ground))
  (children (d2))
  (length 0.2)
  (model_point (0.2 0.4 0))
  (rotatez -90))
(d2
  (a-kind-of (bar))
  (parents (d1))
  (length 0.2)
  (model_point (list (the 'length 'd1) 0 0.02))
  (closes ((coupler (list (/ (the 'length 'coupler) 2) 0 0.01) (list (the 'length) 0 0)))))
"""


def test_a_passive_revolute_assembled_a_turn_away_is_brought_within_its_limits(tmp_path):
    """A second loop on the four-bar: a dyad d1-d2 from the ground pivot (0.2, 0.4)
    closing onto the coupler's middle, drawn open. The home assembly left d1 at
    -309.68 deg, the same pose as 50.32 deg, and every fk then refused it as outside
    d1's limits [-180, 180] while check said ok. At home and after a crank turn the
    dyad's end meets the coupler's middle (from the link poses fk gives), d1 within
    its limits, and the four-bar still closes (the rocker's end 0.35 m from the crank's)."""
    text = (ROBOTS / "fourbar.lsp").read_text()
    text = text.replace("(children (crank rocker))", "(children (crank rocker d1))")
    program = tmp_path / "nested.lsp"
    program.write_text(text + DYAD)
    for deg in (0.0, 90.0, 360.0):
        result = run("fk", str(program), "-j", f"crank={deg}", "--format", "json")
        assert_exit(result, 0)
        doc = json.loads(result.stdout)
        assert -180.0 <= doc["joints"]["d1"] <= 180.0
        links = {n: np.array(v["matrix"]) for n, v in doc["links"].items()}
        end = links["d2"] @ [0.2, 0, 0, 1]
        middle = links["coupler"] @ [0.175, 0, 0.01, 1]
        assert np.linalg.norm(end - middle) < 1e-9
        t = math.radians(deg)  # the rocker's end, 0.35 m from the crank's, 0.3 from (0.4, 0)
        crank_end = np.array([0.1 * math.cos(t), 0.1 * math.sin(t)])
        yaw = math.atan2(links["rocker"][1, 0], links["rocker"][0, 0])
        rocker_end = np.array([0.4, 0]) + 0.3 * np.array([math.cos(yaw), math.sin(yaw)])
        assert abs(np.linalg.norm(rocker_end - crank_end) - 0.35) < 1e-9


def test_check_refuses_a_home_assembly_that_leaves_a_passive_joint_outside_its_limits(
    tmp_path,
):
    """The four-bar's coupler drawn 0.05 deg past the closed pose, on a revolute joint
    limited to [0, 10] deg: assembling home turns it back to -0.05 deg. check and
    compile said ok while every command refused the home pose; now check, compile
    and fk say it at the closes slot (exit 1, nothing written), and fk --no-limits
    shows the pose."""
    text = (ROBOTS / "fourbar.lsp").read_text()
    for old, new in (
        ("  (joint continuous)                    ; turns a full turn against the crank\n",
         "  (joint revolute) (limits (0 10))\n"),
        ("(rotatez (rad (atan (the 'across 'ground) (the 'along 'ground)))))",
         "(rotatez (+ 0.05 (rad (atan (the 'across 'ground) (the 'along 'ground))))))"),
    ):  # fmt: skip
        assert old in text
        text = text.replace(old, new)
    program = tmp_path / "fourbar.lsp"
    program.write_text(text)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "(closes (" in s)
    for args in (["check"], ["compile", "-o", str(tmp_path / "out.urdf")], ["fk"]):
        result = run(args[0], str(program), *args[1:])
        assert_exit(result, 1)
        assert f"fourbar.lsp:{line}:12: error: coupler is passive" in result.stderr
        assert "outside its limits [0, 10] deg" in result.stderr
    assert not (tmp_path / "out.urdf").exists()
    result = run("fk", str(program), "--no-limits", "--format", "json")
    assert_exit(result, 0)
    assert abs(json.loads(result.stdout)["joints"]["coupler"] + 0.05) < 1e-6
