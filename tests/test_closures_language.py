"""Closed chains in the language (issue 22): the closes, close_joint, close_axis and
driven slots, their errors, the URDF extension elements they write (loaded by every
URDF reader, read back exactly) and their import."""

from __future__ import annotations

import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import ROBOTS, assert_exit, run_cli

from robosim_cli.errors import CompileError
from robosim_cli.model.compile import compile_file
from robosim_cli.sources.urdf_closures import NAMESPACE, read_closures

FOURBAR = ROBOTS / "fourbar.lsp"
SLIDER_CRANK = ROBOTS / "slider_crank.lsp"

# A small chain: base -> a -> b, and c on the base closing onto b.
CHAIN = """
(bar (a-kind-of (basedraw)) (draw (command "box" '(0 -0.01 0) (list (the 'length) 0.01 0.01))))
(base (a-kind-of (bar)) (length 0.4) (children (a c)) (local_point (0.01 0 0)))
(a (a-kind-of (bar)) (length 0.1) (parents (base)) (driven t))
(b (a-kind-of (bar)) (length 0.3) (parents (a)) (model_point (0.1 0 0)) (local_point (0 0.02 0)))
(c (a-kind-of (bar)) (length 0.2) (parents (base)) (model_point (0.4 0 0))
   CLOSE)
"""


def chain(close: str) -> str:
    return CHAIN.replace("CLOSE", close)


def compile_error(compile_text, text: str):
    with pytest.raises(CompileError) as info:
        compile_text(text)
    return [d for d in info.value.diagnostics() if d.severity == "error"]


def place(text: str, needle: str, occurrence: int = 1) -> tuple[int, int]:
    """The 1-based line and column of the `occurrence`-th `needle` in `text`."""
    at = -1
    for _ in range(occurrence):
        at = text.index(needle, at + 1)
    line = text.count("\n", 0, at) + 1
    return line, at - (text.rfind("\n", 0, at) + 1) + 1


# -- the model ------------------------------------------------------------------------


def test_points_are_taken_to_link_frames_minus_local_point(compile_text):
    robot = compile_text(chain("(closes ((b (0.3 0.02 0) (0.2 0 0))))")).robot
    (c,) = robot.closures
    assert (c.name, c.type, c.parent, c.child) == ("c_closes_b", "revolute", "b", "c")
    assert c.parent_xyz == (0.3, 0.0, 0.0)  # (0.3 0.02 0) - b's local_point (0 0.02 0)
    assert c.child_xyz == (0.2, 0.0, 0.0)
    assert c.axis == (0.0, 0.0, 1.0)  # c's own joint axis
    assert robot.joint("a").driven and not robot.joint("b").driven


def test_closing_onto_the_root_subtracts_its_local_point(compile_text):
    robot = compile_text(chain("(closes ((base (0.41 0 0) (0.2 0 0))))")).robot
    assert robot.closures[0].parent_xyz == pytest.approx((0.4, 0.0, 0.0), abs=1e-15)


def test_close_axis_defaults_to_the_joint_axis_and_is_normalised(compile_text):
    robot = compile_text(chain("(axis (0 0 -2)) (closes ((b (0 0 0) (0 0 0))))")).robot
    assert robot.closures[0].axis == (0.0, 0.0, -1.0)
    robot = compile_text(chain("(close_axis (0 3 4)) (closes ((b (0 0 0) (0 0 0))))")).robot
    assert robot.closures[0].axis == pytest.approx((0.0, 0.6, 0.8), abs=1e-15)
    robot = compile_text(chain("(joint fixed) (closes ((b (0 0 0) (0 0 0))))")).robot
    assert robot.closures[0].axis == (0.0, 0.0, 1.0)


def test_several_entries_share_the_close_joint_and_names_stay_unique(compile_text):
    text = chain("(close_joint ball) (closes ((b (0 0 0) (0 0 0)) (b (0.3 0 0) (0.2 0 0))))")
    robot = compile_text(text).robot
    assert [c.name for c in robot.closures] == ["c_closes_b", "c_closes_b_2"]
    assert {c.type for c in robot.closures} == {"ball"}
    line, col = place(text, "(b (0.3")
    assert (robot.closures[1].pos.line, robot.closures[1].pos.col) == (line, col)


def test_a_part_with_two_parents_stays_an_error(compile_text):
    errors = compile_error(compile_text, chain("(children (b))"))
    assert any("two different parents" in d.message for d in errors)


# -- errors at the user's token -------------------------------------------------------

ERRORS = [
    (
        "(closes ((bb (0 0 0) (0 0 0))))",
        "bb",
        "closes onto 'bb', which is not defined (did you mean 'b'?)",
    ),
    ("(closes ((c (0 0 0) (0 0 0))))", "c (0", "'c' cannot close a loop onto itself"),
    (
        "(closes ((b (0 0 0))))",
        "(b (0 0 0))",
        "is (OBJECT POINT_OF_OBJECT POINT_OF_MINE), got (b (0 0 0))",
    ),
    (
        "(closes ((b (0 0) (0 0 0))))",
        "(0 0)",
        "the point of 'b' in 'closes' of 'c' must be three numbers",
    ),
    (
        "(closes ((b (0 0 0) (0 x 0))))",
        "(0 x 0)",
        "the point of 'c' in 'closes' of 'c' must be three",
    ),
    ("(closes (b (0 0 0) (0 0 0)))", "(b (0", "'closes' of 'c' is a list of entries"),
    (
        "(close_joint hinge) (closes ((b (0 0 0) (0 0 0))))",
        "hinge",
        "unknown close_joint type hinge; use one of revolute, ball, weld",
    ),
    ("(close_joint bal) (closes ((b (0 0 0) (0 0 0))))", "bal", "(did you mean 'ball'?)"),
    (
        "(close_axis (0 0 0)) (closes ((b (0 0 0) (0 0 0))))",
        "(0 0 0)) (closes",
        "'close_axis' of 'c' is zero",
    ),
]


def located(compile_text, text: str, message: str, severity: str) -> tuple[int, int]:
    """Where the one diagnostic of `severity` saying `message` is (line, col)."""
    try:
        diags = compile_text(text).warnings
    except CompileError as exc:
        diags = exc.diagnostics()
    found = [d for d in diags if message in d.message and d.severity == severity]
    assert len(found) == 1, [d.message for d in diags]
    if severity == "error":
        assert [d.severity for d in diags].count("error") == 1, diags
    return found[0].pos.line, found[0].pos.col


@pytest.mark.parametrize(("close", "token", "message"), ERRORS, ids=[e[1] for e in ERRORS])
def test_errors_are_located_at_the_users_token(compile_text, close, token, message):
    text = chain(close)
    assert located(compile_text, text, message, "error") == place(text, token)


WARNINGS = [
    ("(close_joint weld)", "(close_joint", "'close_joint' of 'c' applies to nothing"),
    ("(close_axis (1 0 0))", "(close_axis", "'close_axis' of 'c' applies to nothing"),
    ("(close ((b (0 0 0) (0 0 0))))", "(close ", "looks like a misspelling of 'closes'"),
    (
        "(joint fixed) (driven t)",
        "t))",
        "'c' is a fixed joint, which does not move: its (driven t) is ignored",
    ),
    (
        "(close_joint ball) (close_axis (1 0 0)) (closes ((b (0 0 0) (0 0 0))))",
        "(1 0 0)",
        "closes with a ball joint, which has no axis",
    ),
]


@pytest.mark.parametrize(("close", "token", "message"), WARNINGS, ids=[w[0] for w in WARNINGS])
def test_warnings_are_located(compile_text, close, token, message):
    text = chain(close)
    at = place(text, token, 2 if token == "t))" else 1)  # a's (driven t) is first
    assert located(compile_text, text, message, "warning") == at


def test_driven_on_the_root_is_a_warning_and_driven_takes_t_or_nil(compile_text):
    text = CHAIN.replace("(local_point (0.01 0 0))", "(driven t)").replace("CLOSE", "")
    compiled = compile_text(text)
    assert any("'base' is the root, which has no joint" in d.message for d in compiled.warnings)
    errors = compile_error(compile_text, chain("(driven 1)"))
    assert "'driven' of 'c' is t or nil, got 1" in errors[0].message
    assert not compile_text(chain("(driven nil)")).robot.joint("c").driven


def test_check_prints_file_line_col_and_a_caret(write):
    text = chain("(closes ((bb (0 0 0) (0 0 0))))")
    path = write(text)
    result = run_cli("check", path)
    assert_exit(result, 1)
    line, col = place(text, "bb")
    assert f"{path}:{line}:{col}: error: 'c' closes onto 'bb'" in result.output
    assert "^" in result.output


# -- the URDF -----------------------------------------------------------------------------


def _world(model, data, link: str, xyz) -> np.ndarray:
    import pinocchio as pin

    frame = data.oMf[model.getFrameId(link, pin.FrameType.BODY)]
    return frame.rotation @ np.asarray(xyz) + frame.translation


@pytest.mark.parametrize("program", [FOURBAR, SLIDER_CRANK], ids=lambda p: p.stem)
def test_the_examples_are_drawn_closed_at_home(program):
    """At q = 0 (Pinocchio's neutral) the closure's two points coincide, and the
    closure axis is the same line in both links (Pinocchio run directly)."""
    import pinocchio as pin

    text = compile_file(program).urdf.text
    model = pin.buildModelFromXML(text)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    (c,) = read_closures(text).loops
    gap = _world(model, data, c.parent, c.parent_xyz) - _world(model, data, c.child, c.child_xyz)
    assert np.linalg.norm(gap) < 1e-12
    axis = data.oMf[model.getFrameId(c.child, pin.FrameType.BODY)].rotation @ np.asarray(c.axis)
    assert np.allclose(axis, (0, 0, 1), atol=1e-12)
    assert read_closures(text).driven == {"crank"}


def test_fourbar_is_a_grashof_crank_rocker():
    """The bars as drawn: ground 0.4, crank 0.1, coupler 0.35, rocker 0.3, and
    s + l <= p + q with the crank the shortest (it turns fully)."""
    robot = compile_file(FOURBAR).robot
    (c,) = robot.closures
    ground = math.dist(robot.joint("rocker").xyz, robot.joint("crank").xyz)
    crank = math.dist(robot.joint("coupler").xyz[:2], (0, 0))
    coupler, rocker = c.parent_xyz[0], c.child_xyz[0]
    assert (ground, crank, coupler, rocker) == pytest.approx((0.4, 0.1, 0.35, 0.3))
    assert crank + ground <= coupler + rocker and crank == min(ground, crank, coupler, rocker)


def test_the_extension_is_written_only_for_loops_or_driven_marks(compile_text):
    plain = compile_text(chain("")).urdf.text
    driven_only = compile_text(chain("").replace("(driven t)", "")).urdf.text
    assert "xmlns:robosim" not in driven_only and "robosim:" not in driven_only
    assert f'xmlns:robosim="{NAMESPACE}"' in plain  # a's (driven t), no loop
    assert read_closures(plain).loops == () and '<robosim:driven joint="a"/>' in plain


def test_written_closures_are_read_back_exactly(compile_text):
    close = (
        "(close_axis (0.1 0.7 0.3)) "
        "(closes ((b (0.1 0.2 0.30000000000000004) (1e-17 0.123456789012345678 2.5))))"
    )
    robot = compile_text(chain(close)).robot
    text = compile_text(chain(close)).urdf.text
    back = read_closures(text)
    (spec,) = robot.closures
    (read,) = back.loops
    assert (read.name, read.type, read.parent, read.child) == (
        spec.name,
        spec.type,
        spec.parent,
        spec.child,
    )
    assert (read.parent_xyz, read.child_xyz) == (spec.parent_xyz, spec.child_xyz)  # exact
    assert read.axis == pytest.approx(spec.axis, abs=1e-15)  # the reader normalises again
    assert back.driven == {"a"}
    root = ET.fromstring(text)
    tags = [el.tag for el in root]
    assert tags.index(f"{{{NAMESPACE}}}closure") > max(
        i for i, t in enumerate(tags) if t == "joint"
    )


def test_ball_and_weld_closures_have_no_axis(compile_text):
    for kind in ("ball", "weld"):
        text = compile_text(chain(f"(close_joint {kind}) (closes ((b (0 0 0) (0 0 0))))")).urdf.text
        assert f'type="{kind}"' in text and "robosim:axis" not in text
        assert read_closures(text).loops[0].type == kind


@pytest.fixture
def with_loops(compile_text, tmp_path):
    """A URDF with a ball closure, a revolute one and driven marks, on disk."""
    text = chain("(closes ((b (0.3 0 0) (0.2 0 0))))").replace(
        "(driven t)", "(driven t) (mass 0.5)"
    )
    text += "(d (a-kind-of (bar)) (length 0.1) (parents (b)) (closes ((base (0 0 0) (0 0 0)))) (close_joint ball))\n"
    text = text.replace("(parents (a))", "(parents (a)) (children (d))")
    out = tmp_path / "loops.urdf"
    out.write_text(compile_text(text).urdf.text)
    return out


def test_every_urdf_reader_loads_the_extension(with_loops):
    import mujoco
    import pinocchio as pin
    import pybullet
    import yourdfpy

    text = with_loops.read_text()
    assert len(read_closures(text).loops) == 2
    assert pin.buildModelFromXML(text).njoints == 5  # universe + a, b, c, d
    urdf = yourdfpy.URDF.load(str(with_loops))
    assert urdf.validate() and len(urdf.robot.joints) == 4
    check = subprocess.run(
        [sys.executable.replace("python", "check_urdf"), str(with_loops)],
        capture_output=True,
        text=True,
    )
    assert check.returncode == 0 and "Successfully Parsed XML" in check.stdout, check.stderr
    assert mujoco.MjModel.from_xml_string(text).njnt == 4
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(with_loops), physicsClientId=client)
        assert pybullet.getNumJoints(body, physicsClientId=client) == 4
    finally:
        pybullet.disconnect(client)


# -- import -----------------------------------------------------------------------------


@pytest.mark.parametrize("program", [FOURBAR, SLIDER_CRANK], ids=lambda p: p.stem)
def test_compile_import_compile_gives_the_same_urdf(program, tmp_path):
    first = tmp_path / "first.urdf"
    assert_exit(run_cli("compile", program, "-o", first), 0)
    imported = tmp_path / "back.lsp"
    result = run_cli("import", first, "-o", imported)
    assert_exit(result, 0)
    assert "left out" not in result.output and "robosim:" not in result.output
    again = tmp_path / "again.urdf"
    assert_exit(run_cli("compile", imported, "-o", again), 0)
    assert again.read_text() == first.read_text()
    assert "(closes (" in imported.read_text() and "(driven t)" in imported.read_text()


def test_import_keeps_ball_closures_and_close_axes(with_loops, tmp_path):
    imported = tmp_path / "back.lsp"
    assert_exit(run_cli("import", with_loops, "-o", imported), 0)
    program = imported.read_text()
    assert "(close_joint ball)" in program
    # compiled by the model alone: this made-up robot's loops need not assemble at
    # home (the compile command refuses a loop that cannot), the format is the point
    again = compile_file(imported).urdf.text
    assert read_closures(again) == read_closures(with_loops.read_text())


def _import_edited(tmp_path, old: str, new: str, code: int) -> str:
    """Import the four-bar's URDF with `old` replaced by `new`: the output's
    diagnostics, checked to end with `code`, with FILE:LINE:COL of the closure
    element replaced by `AT`."""
    text = compile_file(FOURBAR).urdf.text.replace(old, new)
    path = tmp_path / "edited.urdf"
    path.write_text(text)
    result = run_cli("import", path, "-o", tmp_path / "edited.lsp")
    assert_exit(result, code)
    line = text[: text.index("<robosim:closure")].count("\n") + 1
    return result.output.replace(f"{path}:{line}:3:", "AT")


def test_import_refuses_a_closure_naming_an_unknown_link(tmp_path):
    edit = ('<robosim:parent link="coupler"', '<robosim:parent link="nope"')
    output = _import_edited(tmp_path, *edit, 1)
    assert "AT error: closure 'rocker_closes_coupler' names link 'nope'" in output


def test_import_says_a_closure_name_the_program_cannot_keep(tmp_path):
    output = _import_edited(tmp_path, 'name="rocker_closes_coupler"', 'name="loop1"', 0)
    assert "AT warning: closure 'loop1' is named rocker_closes_coupler by the program" in output


def test_closing_onto_an_object_outside_the_chosen_root_is_an_error(compile_text):
    text = chain("") + "(tool (parents (c)) (closes ((a (0 0 0) (0 0 0)))))\n"
    with pytest.raises(CompileError) as info:
        compile_text(text, root="c")
    errors = [d for d in info.value.diagnostics() if d.severity == "error"]
    assert len(errors) == 1, errors
    d = errors[0]
    assert "'tool' closes onto 'a', which is not part of the robot" in d.message
    assert (d.pos.line, d.pos.col) == place(text, "a (0 0 0)")
