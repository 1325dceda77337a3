"""Objects, inheritance, late binding and the evaluator's built-ins."""

from __future__ import annotations

import math

import pytest

from robosim_cli.errors import CompileError
from robosim_cli.language.program import load as load_program
from robosim_cli.language.values import NIL, Symbol, T


@pytest.fixture
def value(write):
    """value(program, obj, slot) -> evaluated slot value."""

    def _value(text: str, obj: str, slot: str):
        loaded = load_program(write(text))
        return loaded.evaluator.value(obj, slot)

    return _value


@pytest.fixture
def eval_error(write):
    """eval_error(program, obj, slot) -> (line, col, message) of the failure."""
    from robosim_cli.language.evaluator import EvalFailure

    def _err(text: str, obj: str, slot: str):
        loaded = load_program(write(text))
        with pytest.raises(EvalFailure) as info:
            loaded.evaluator.value(obj, slot)
        d = info.value.diagnostic
        return (d.pos.line if d.pos else None, d.pos.col if d.pos else None, d.message)

    return _err


# -- inheritance -------------------------------------------------------------------


def test_lookup_order_is_depth_first_through_each_parent(value):
    program = """
    (a (x "a"))
    (b0 (z "b0") (y "b0"))
    (b (a-kind-of (b0)) (y "b"))
    (c (x "c") (y "c") (z "c") (w "c"))
    (o (a-kind-of (b c)))
    """
    # o: own, then b and everything b inherits (b0), then c.
    assert value(program, "o", "y") == "b"
    assert value(program, "o", "z") == "b0"
    assert value(program, "o", "x") == "c"
    assert value(program, "o", "w") == "c"


def test_own_slot_wins(value):
    assert value("(p (w 1)) (o (a-kind-of (p)) (w 2))", "o", "w") == 2


def test_late_binding_reads_the_object_being_compiled(value):
    # The paper's Table 1: low_corner is inherited from rect but computed from
    # the inheriting object's own center/width/height.
    program = "(r (a-kind-of (rect)) (center (10 20 30)) (width 4) (height 6))"
    assert value(program, "r", "low_corner") == (8.0, 17.0, 30)


def test_the_with_an_object_reads_that_object(value):
    program = "(a (len 3)) (b (x (* 2 (the 'len 'a))))"
    assert value(program, "b", "x") == 6


def test_structural_slots_are_not_inherited(write):
    program = """
    (top (children (arm1)))
    (arm1 (a-kind-of (box0)) (parents (top)) (children (arm2)) (width 1) (length 1) (height 1))
    (arm2 (a-kind-of (arm1)) (parents (arm1)))
    """
    loaded = load_program(write(program))
    assert "children" not in loaded.objects["arm2"].slots
    assert "parents" in loaded.objects["arm2"].slots  # its own
    assert loaded.objects["arm2"].slots["width"].owner == "arm1"


def test_user_frames_replace_prelude_frames(value):
    assert value("(box0 (colour red)) (o (a-kind-of (box0)))", "o", "colour") == Symbol("red")


def test_unknown_frame_in_a_kind_of_suggests(errors_of):
    ((line, col, msg),) = errors_of("(o\n (a-kind-of (boxx0)))")
    assert (line, col) == (2, 14)
    assert "unknown frame 'boxx0'" in msg and "did you mean 'box0'" in msg


def test_inheritance_cycle_is_shown(errors_of):
    errs = errors_of("(a (a-kind-of (b)))\n(b (a-kind-of (c)))\n(c (a-kind-of (a)))")
    assert len(errs) == 1
    assert "inheritance cycle" in errs[0][2]
    assert all(n in errs[0][2] for n in ("a", "b", "c"))


def test_duplicate_objects_and_slots_name_both_places(write):
    path = write("(a (w 1))\n(a (w 2))\n(b (w 1)\n   (w 2))")
    with pytest.raises(CompileError) as info:
        load_program(path)
    diags = info.value.diagnostics()
    dup_obj = next(d for d in diags if "object 'a' is defined twice" in d.message)
    assert dup_obj.pos.line == 2 and dup_obj.notes[0].pos.line == 1
    dup_slot = next(d for d in diags if "slot 'w' of 'b' is defined twice" in d.message)
    assert dup_slot.pos.line == 4 and dup_slot.notes[0].pos.line == 3


def test_a_slot_has_exactly_one_value(errors_of):
    errs = errors_of("(a (w 1 2)\n (h))")
    assert (1, 9) == errs[0][:2] and "has 2 values" in errs[0][2]
    assert (2, 3) == errs[1][:2] and "has no value" in errs[1][2]


def test_include_relative_to_the_including_file(write, value):
    write("(part (w 7))", "lib/parts.lsp")
    write('(include "parts.lsp") (holder (a-kind-of (part)))', "lib/more.lsp")
    path = write('(include "lib/more.lsp")\n(o (a-kind-of (holder)))')
    loaded = load_program(path)
    assert loaded.evaluator.value("o", "w") == 7
    assert [p.name for p in loaded.program.files] == ["robot.lsp", "more.lsp", "parts.lsp"]


def test_include_cycle_is_an_error(write, errors_of):
    write('(include "robot.lsp")\n(b (w 1))', "other.lsp")
    errs = errors_of('(include "other.lsp")\n(a (w 1))')
    assert any("include cycle" in m and "robot.lsp" in m for _, _, m in errs)


def test_missing_include_is_located(errors_of):
    ((line, col, msg),) = errors_of('(a (w 1))\n(include "nope.lsp")')
    assert (line, col) == (2, 10) and "no such file" in msg


# -- evaluation -------------------------------------------------------------------


@pytest.mark.parametrize(
    "expr, expected",
    [
        ("(+ 1 2)", 3),
        ("(+ 1 2.0)", 3.0),
        ("(/ 7 2)", 3),
        ("(/ -7 2)", -3),  # truncates toward zero, as AutoLISP
        ("(/ 7 (float 2))", 3.5),
        ("(- 5)", -5),
        ("(* 2 3 4)", 24),
        ("(rem 7 3)", 1),
        ("(fix 3.7)", 3),
        ("(fix -3.7)", -3),
        ("(abs -2)", 2),
        ("(min 3 1 2)", 1),
        ("(max 1 2.5)", 2.5),
        ("(sqrt 16)", 4.0),
        ("(expt 2 10)", 1024),
        ("(1+ 4)", 5),
        ("(1- 4)", 3),
        ("(atan 1 1)", math.pi / 4),
        ("(cos 0)", 1.0),
        ("(car '(1 2 3))", 1),
        ("(cdr '(1 2 3))", (2, 3)),
        ("(cadr '(1 2 3))", 2),
        ("(caddr '(1 2 3))", 3),
        ("(nth 1 '(1 2 3))", 2),
        ("(nth 5 '(1 2 3))", NIL),
        ("(last '(1 2 3))", 3),
        ("(length '(1 2 3))", 3),
        ("(append '(1) '(2 3))", (1, 2, 3)),
        ("(reverse '(1 2 3))", (3, 2, 1)),
        ("(mapcar '- '(0 0 0) '(1 2 3))", (-1, -2, -3)),
        ("(mapcar '+ '(1 2) '(10 20))", (11, 22)),
        ("(list 1 (+ 1 1))", (1, 2)),
        ("(0 (+ 1 2) 0)", (0, 3, 0)),  # literal list: elements evaluated
        ("(arm1 body)", (Symbol("arm1"), Symbol("body"))),  # names stay names
        ("(if (< 1 2) 'yes 'no)", Symbol("yes")),
        ("(if nil 1)", NIL),
        ("(cond ((= 1 2) 'a) ((= 1 1) 'b))", Symbol("b")),
        ("(and 1 nil)", NIL),
        ("(or nil 2)", T),
        ("(not nil)", T),
        ("(/= 1 2)", T),
        ("(<= 1 1 2)", T),
        ('(strcat "a" "b")', "ab"),
        ("(progn 1 2)", 2),
        ("pi", math.pi),
    ],
)
def test_builtins_have_autolisp_meanings(value, expr, expected):
    got = value(f"(o (v {expr}))", "o", "v")
    assert got == expected and type(got) is type(expected)


def test_self_reference_loop_shows_the_chain(eval_error):
    line, col, msg = eval_error("(o\n (a (the 'b))\n (b (+ 1 (the 'a))))", "o", "a")
    assert "depends on itself" in msg and "o.a -> o.b -> o.a" in msg
    assert (line, col) == (3, 10)  # the reference that closes the loop


@pytest.mark.parametrize(
    "expr, col, message",
    [
        ("(/ 1 0)", 5, "division by zero"),
        ('(+ 1 "a")', 5, "expects numbers"),
        ("(car 1 2)", 5, "takes 1 argument"),
        ("(sqrt -1)", 5, "negative"),
        ("(expt 10.0 400)", 5, "too large"),
        ("(log 0)", 5, "not positive"),
        ("(the 'nothing)", 5, "has no slot 'nothing'"),
        ("(mapcar 'frobnicate '(1))", 5, "quoted built-in"),
    ],
)
def test_evaluation_errors_at_the_expression(eval_error, expr, col, message):
    line, c, msg = eval_error(f"(o\n (v {expr}))", "o", "v")
    assert (line, c) == (2, col) and message in msg


def test_deep_nesting_is_an_error_not_a_crash(eval_error):
    expr = "(+ 1 " * 400 + "1" + ")" * 400
    line, col, msg = eval_error(f"(o (v {expr}))", "o", "v")
    assert "levels deep" in msg


def test_no_escape_from_the_sandbox(value):
    # Python-looking names are plain data, never evaluated.
    got = value("(o (v (eval \"__import__('os')\")))", "o", "v")
    assert got == (Symbol("eval"), "__import__('os')")


def test_misspelt_placement_slot_is_warned(compile_text):
    compiled = compile_text("(a (children (b)))\n(b (parents (a)) (rotatz 30))")
    (w,) = [w for w in compiled.warnings if "misspelling" in w.message]
    assert w.severity == "warning" and (w.pos.line, w.pos.col) == (2, 18)
    assert "'rotatez'" in w.message


def test_non_finite_result_is_an_error(eval_error):
    line, col, msg = eval_error("(o\n (v (* 1e300 1e300)))", "o", "v")
    assert (line, col) == (2, 5) and "non-finite" in msg


@pytest.mark.parametrize(
    "color, rgba",
    [
        ("(255 0 128)", (1.0, 0.0, 128 / 255, 1.0)),
        ("(255 0 0 0.5)", (1.0, 0.0, 0.0, 0.5)),
        ("(0.2 0.4 0.6)", (0.2, 0.4, 0.6, 1.0)),
    ],
)
def test_colours(compile_text, color, rgba):
    robot = compile_text(f"(a (children (b)))\n(b (parents (a)) (color {color}))").robot
    assert robot.links[1].rgba == pytest.approx(rgba)


def test_colour_out_of_range_is_an_error(errors_of):
    ((line, col, msg),) = errors_of(
        "(a (children (b)))\n(b (parents (a)) (color (0.5 0.5 0.5 1.5)))"
    )
    assert (line, col) == (2, 25) and "alpha in 0..1" in msg


@pytest.mark.parametrize(
    "slots, message",
    [
        ("(joint continuous) (limits (-90 90))", "limits are ignored"),
        ("(limits (0 0))", "lock 'b'"),
    ],
)
def test_joint_limit_warnings(compile_text, slots, message):
    compiled = compile_text(f"(a (children (b)))\n(b (parents (a)) {slots})")
    assert any(message in w.message for w in compiled.warnings)


def test_limits_that_exclude_zero_are_no_warning(compile_text):
    # commands use the home brought within them, with a note (tests/test_home_pose.py)
    compiled = compile_text("(a (children (b)))\n(b (parents (a)) (limits (10 90)))")
    assert not [w for w in compiled.warnings if "limits" in w.message], compiled.warnings


def test_fixed_joint_ignores_axis(compile_text):
    robot = compile_text("(a (children (b)))\n(b (parents (a)) (joint fixed) (axis (0 0 0)))").robot
    assert robot.joint("b").type == "fixed"


def test_child_listed_twice_is_warned(compile_text):
    compiled = compile_text("(a (children (b b)))\n(b (parents (a)))")
    assert any("'b' is listed twice in children of 'a'" in w.message for w in compiled.warnings)
    assert [link.name for link in compiled.robot.links] == ["a", "b"]


@pytest.mark.parametrize(
    "program, line, col, message",
    [
        ("(a (a-kind-of (b)))\n(b (a-kind-of (a)))", 2, 16, "inheritance cycle: a -> b -> a"),
        (
            "(a (children (b)))\n(c (children (b)))\n(b (w 1))",
            2,
            15,
            "'b' has two different parents, 'a' and 'c'",
        ),
        (
            "(r (children (a)))\n(a (parents (r)))\n(x (children (y)))\n(y (children (x)))",
            3,
            15,
            "cycle in the tree",
        ),
        ("(a (children (b)))\n(b (parents (a)) (joint hinge))", 2, 25, "unknown joint type hinge"),
        ("(a (children (zz)))", 1, 15, "child 'zz' of 'a' is not defined"),
    ],
)
def test_structure_diagnostics_are_located(errors_of, program, line, col, message):
    errs = errors_of(program)
    assert any((ln, c) == (line, col) and message in m for ln, c, m in errs), errs
