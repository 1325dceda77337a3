"""The compile path's fast parts give what the slow, plain ones give (no timing here)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robosim_cli.errors import CompileError
from robosim_cli.language import reader as R


def test_scanner_is_the_grammars():
    """The scanner written out in reader.py is what lark builds from the grammar."""
    pattern, ignored = R._scanner_from_grammar()
    assert pattern == R.TERMINALS
    assert ignored == R.IGNORED


def _lalr(text: str):
    try:
        return R.read_text_lalr(text)
    except CompileError as exc:
        return [(d.message, d.pos) for d in exc.diagnostics()]


def _fast(text: str):
    try:
        return R.read_text(text)
    except CompileError as exc:
        return [(d.message, d.pos) for d in exc.diagnostics()]


@pytest.mark.parametrize(
    "text",
    [
        '(a "two\nlines" b)',  # a string over two lines: read whole
        "(a 1)  \t \n (b 2) \r\n",
        "(a\x0b1)",  # a vertical tab is no white space of the grammar
        "(a\u00a01)",
        "(a 1) ; (b\n(c 'd)",
        "'",
        "(a '",
        "('a 'b '(c))",
        "(1e5 .5 -3. 1+ 1- +1 -.5e-3x)",
        '("a\\"b" "c\\\\")',
        "\f(a)\f",
        "",
        "\n\n",
    ],
)
def test_line_reader_equals_grammar_parser(text):
    assert _fast(text) == _lalr(text)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="()'\" ab1.;\n\t\r\x0b\\e+-", max_size=40))
def test_line_reader_on_any_text(text):
    assert _fast(text) == _lalr(text)


# -- reuse of evaluations, links and joints: the same as computing each afresh ------

CHAIN = """
(segment
  (a-kind-of (cyl))
  (radius 0.05)
  (depth 0.2)
  (model_point (list 0 0 (the 'depth)))
  (rotatez 10)
  (limits (-90 90)))
(long (a-kind-of (segment)) (depth 0.4))
(boxy
  (a-kind-of (basedraw))
  (draw (progn (command "box" '(0 0 0) (list (the 'w) 0.1 0.1)) nil))
  (w 0.1))
(base (a-kind-of (basedraw)) (children (s1)))
(s1 (a-kind-of (segment)) (children (s2)))
(s2 (a-kind-of (segment)) (depth 0.3) (children (s3)))
(s3 (a-kind-of (long)) (children (s4)))
(s4 (a-kind-of (long)) (rotatez 0.5) (children (s5)))
(s5 (a-kind-of (segment)) (joint fixed) (children (b1)))
(b1 (a-kind-of (boxy)) (children (b2)))
(b2 (a-kind-of (boxy)) (w 0.3) (children (b3)))
(b3 (a-kind-of (boxy)) (joint_name wrist) (children (r1)))
(r1 (a-kind-of (segment)) (depth (the 'depth 's2)) (children (r2)))
(r2 (a-kind-of (segment)) (children (r3)))
(r3 (a-kind-of (s4)) (children (r4)))
(r4 (a-kind-of (segment)) (limits (-1 1)) (mass 2))
"""


def _compiled(tmp_path, text: str):
    from robosim_cli.model.compile import compile_file

    path = tmp_path / "chain.lsp"
    path.write_text(text)
    compiled = compile_file(path)
    return compiled.urdf.text, [str(d) for d in compiled.warnings]


@pytest.mark.parametrize("text", [CHAIN, CHAIN.replace("(rotatez 10)", "(rotatez 0.3)")])
def test_reuse_gives_what_computing_afresh_gives(tmp_path, monkeypatch, text):
    from robosim_cli.language import evaluator
    from robosim_cli.model import replay

    reused = _compiled(tmp_path, text)
    monkeypatch.setattr(evaluator, "SHARED_PER_SLOT", 0)  # nothing kept: each afresh
    monkeypatch.setattr(replay, "KEPT_PER_KIND", 0)
    afresh = _compiled(tmp_path, text)
    assert reused == afresh
    assert 'name="wrist"' in reused[0]
    assert reused[0].count('<box size="0.3 0.1 0.1"/>') == 2  # b2's own width, visual and collision


def test_a_link_reused_keeps_its_own_name_and_place(tmp_path):
    from robosim_cli.model.compile import compile_file

    path = tmp_path / "chain.lsp"
    path.write_text(CHAIN)
    robot = compile_file(path).robot
    lines = CHAIN.split("\n")

    def line_of(name: str) -> int:
        return next(k for k, t in enumerate(lines, 1) if t.startswith(f"({name} "))

    for name in ("s1", "r2", "b3"):
        assert robot.link(name).pos.line == line_of(name)
        assert robot.joint(name if name != "b3" else "wrist").child == name
    assert robot.joint("r2").parent == "r1"
    assert robot.joint("r2").pos.line == line_of("r2")  # no joint slot: the object


@pytest.mark.parametrize(
    "text", ["arm1", "a b", "it's", 'say "hi"', "a&b<c>", "tab\there", "line\nbreak", "", "é"]
)
def test_quoteattr_is_saxutils(text):
    from xml.sax.saxutils import quoteattr

    from robosim_cli.model.xml_text import quoteattr as ours

    assert ours(text) == quoteattr(text)


@pytest.mark.parametrize("x", [0.0, -0.0, 1, 1.0, 0.1, -2.5e-300, 1e16, float("nan"), True, 3])
def test_remembered_numbers_are_numbers_num(x):
    from robosim_cli.model.xml_text import num
    from robosim_cli.numbers import num as plain

    assert num(x) == plain(x) and num(x) == plain(x)  # the second from memory


@pytest.mark.parametrize("program", ["six_axis.lsp", "scara.lsp", "paper_robot.lsp"])
def test_robot_size_is_the_box_around_every_corner(program):
    """units._size moves every box at once: the same numbers as box by box."""
    import math
    from pathlib import Path

    import numpy as np

    from robosim_cli.model.compile import compile_file
    from robosim_cli.model.units import _size
    from robosim_cli.primitives.placed import rotation_matrix

    robot = compile_file(Path(__file__).parent.parent / "robots" / program).robot
    frames: dict[str, np.ndarray] = {}
    points = [np.zeros(3)]
    for j in robot.joints:
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = rotation_matrix(j.rpy), j.xyz
        frames[j.child] = frames.get(j.parent, np.eye(4)) @ step
        points.append(frames[j.child][:3, 3])
    for link in robot.links:
        frame = frames.get(link.name, np.eye(4))
        for p in link.primitives:
            box = p.bounds()
            if box is None:
                continue
            for i in (0, 1):
                for k in (0, 1):
                    for m in (0, 1):
                        corner = np.array([box[i][0], box[k][1], box[m][2]]) - link.local_point
                        points.append(frame[:3, :3] @ corner + frame[:3, 3])
    cloud = np.array(points)
    expected = float(np.linalg.norm(cloud.max(axis=0) - cloud.min(axis=0)))
    assert math.isclose(_size(robot.links, robot.joints)[0], expected, rel_tol=1e-12)
