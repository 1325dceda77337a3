"""Issue 9's reproducers, each a regression test: no crash, no hang, a located error
where the mistake is, nothing written outside the plan, exact numbers.

Every CLI run goes through conftest's run_cli, which fails a test on any exception
other than SystemExit (CliRunner would otherwise report a crash as exit 1)."""

from __future__ import annotations

import math
import re
import struct
import xml.etree.ElementTree as ET

import pinocchio as pin
import pytest
from conftest import assert_exit, run_cli

from robosim_cli.model.compile import compile_file

TREE = "(r (children (c)))\n(c (parents (r)) {slot})\n"


def located(result, path, line=None) -> str:
    """The first error line of stderr, checked to start with FILE:LINE:COL (or FILE:)."""
    first = next(ln for ln in result.stderr.splitlines() if ": error: " in ln)
    pattern = rf"{re.escape(str(path))}:(\d+):(\d+): error: " if line != 0 else ""
    if line == 0:
        assert first.startswith(f"{path}: error: "), result.stderr
    else:
        m = re.match(pattern, first)
        assert m, result.stderr
        if line is not None:
            assert int(m.group(1)) == line, result.stderr
    return first


# -- numbers that overflow where they are used --------------------------------------


@pytest.mark.parametrize(
    "slot, message",
    [
        ('(draw (command "cone" (0 0 0) 1e39 1))', "radius 1e+39 is outside"),
        ('(draw (command "sphere" (0 0 0) 1e155))', "radius 1e+155 is outside"),
        ("(local_point (-1e308 0 0))", "beyond"),
        ("(model_point (1e308 0 0))", "beyond"),
        ('(draw (command "box" (0 0 0) (5e-324 5e-324 5e-324))) (mass 1e308)', "no extent"),
        ("(inertia (1.7e308 1.7e308 1.7e308))", "beyond"),
        ("(mass 1e308)", "beyond"),
        ("(density 1e300)", "beyond"),
        ("(rotatez 1e300)", "beyond"),
    ],
)
def test_numbers_out_of_range_are_located_errors(write, slot, message):
    path = write(TREE.format(slot=slot))
    result = run_cli("compile", path)
    assert_exit(result, 1)
    first = located(result, path, 2)
    assert message in first
    assert not path.with_suffix(".urdf").exists()


def test_a_huge_axis_is_a_direction(compile_text):
    compiled = compile_text(TREE.format(slot="(axis (1e200 0 0))"))
    assert compiled.robot.joint("c").axis == (1.0, 0.0, 0.0)
    assert '<axis xyz="1 0 0"/>' in compiled.urdf.text


def test_every_number_of_a_compiled_urdf_is_finite(compile_text):
    text = compile_text(
        TREE.format(slot='(draw (command "sphere" (0 0 0) 1e9)) (density 1e9) (mass 1e30)')
    ).urdf.text
    for value in re.findall(r'"(-?[0-9][^" ]*(?: [^" ]+)*)"', text):
        assert all(math.isfinite(float(x)) for x in value.split()), value
    pin.buildModelFromXML(text)


# -- mesh files --------------------------------------------------------------------


def stl(triangles: list[tuple]) -> bytes:
    out = [b"test".ljust(80, b" "), struct.pack("<I", len(triangles))]
    for tri in triangles:
        out.append(struct.pack("<12fH", 0, 0, 1, *tri[0], *tri[1], *tri[2], 0))
    return b"".join(out)


def test_a_one_triangle_stl_has_no_volume_and_no_crash(write, tmp_path):
    (tmp_path / "tri.stl").write_bytes(stl([((0, 0, 0), (1, 0, 0), (0, 1, 0))]))
    path = write(TREE.format(slot='(draw (mesh "tri.stl"))'))
    result = run_cli("compile", path)
    assert_exit(result, 0)
    assert "has no volume" in result.stderr


@pytest.mark.parametrize(
    "name, data, message",
    [
        ("bad.stl", b"\x01\x02garbage" * 20, "not a valid STL file"),
        ("bad.glb", b"this is not glTF at all", "not a valid .glb file"),
    ],
)
def test_unreadable_mesh_files_are_located(write, tmp_path, name, data, message):
    (tmp_path / name).write_bytes(data)
    path = write(TREE.format(slot=f'(draw (mesh "{name}"))'))
    result = run_cli("compile", path)
    assert_exit(result, 1)
    assert message in located(result, path, 2)


@pytest.mark.parametrize(
    "call, message",
    [
        ('(mesh "part.stl" 1e-20)', "mesh scale 1e-20 is outside"),
        ('(mesh "a\\u0000b.stl")', "cannot be a file name"),
        (f'(mesh "{"x" * 300}.stl")', "cannot be a file name"),
    ],
)
def test_bad_mesh_arguments_are_located(write, tmp_path, call, message):
    (tmp_path / "part.stl").write_bytes(stl([((0, 0, 0), (1, 0, 0), (0, 1, 0))]))
    text = TREE.format(slot=f"(draw {call})").replace("\\u0000", "\0")
    path = write(text)
    result = run_cli("compile", path)
    assert_exit(result, 1)
    assert message in located(result, path, 2)


def test_an_include_name_with_a_nul_byte_is_located(write):
    path = write('(include "a\0b.lsp")\n' + TREE.format(slot=""))
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "not a usable file name" in located(result, path, 1)


# -- recursion, memory, hangs -------------------------------------------------------

D = 1000


def test_deep_data_prints_in_messages_without_recursion(write):
    deep = "(" * D + "x" + ")" * D
    path = write(TREE.format(slot=f"(model_point '{deep})"))
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "must be a point" in located(result, path, 2)
    assert len(result.stderr) < 2000  # the value is cut in the message


def test_quotes_repeated_a_thousand_times(write):
    path = write(TREE.format(slot="(v " + "'" * D + "x)"))
    assert_exit(run_cli("show", path, "c", "v"), 0)


def test_a_quoted_datum_1200_deep_is_data(write):
    path = write(TREE.format(slot="(v '" + "(" * 1200 + ")" * 1200 + ")"))
    assert_exit(run_cli("show", path, "c", "v"), 0)


def test_a_chain_of_a_thousand_slots_is_a_located_error(write):
    lines = ["(o0 (children (o1)) (previous 0))"]
    lines += [
        f"(o{k} (parents (o{k - 1})) (previous (list (the 'previous 'o{k - 1}))))"
        for k in range(1, D)
    ]
    lines.append(f"(o{D} (parents (o{D - 1})) (model_point (the 'previous 'o{D - 1})))")
    lines[D - 1] = lines[D - 1][:-1] + f" (children (o{D})))"
    path = write("\n".join(lines) + "\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    # a thousand nested lists reach model_point: an error at its line, the value cut
    first = located(result, path, D + 1)
    assert "'model_point' of 'o1000' must be a point" in first and len(first) < 600


@pytest.mark.parametrize("fn, seed", [("append", "'(1 2)"), ("strcat", '"ab"')])
def test_doubling_values_stop_at_a_size_limit(write, fn, seed):
    lines = [f"(o (children (p)) (d0 {seed})"]
    lines += [f"  (d{k} ({fn} (the 'd{k - 1}) (the 'd{k - 1})))" for k in range(1, 31)]
    path = write("\n".join(lines) + ")\n(p (parents (o)))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "value too large" in located(result, path)


def test_a_value_shared_two_to_the_forty_times_is_measured_not_flattened(write):
    lines = ["(o (children (p)) (d0 (1 2))"]
    lines += [f"  (d{k} (list (the 'd{k - 1}) (the 'd{k - 1})))" for k in range(1, 41)]
    lines.append("  (draw (the 'd40)))")
    path = write("\n".join(lines) + "\n(p (parents (o)))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "value too large" in located(result, path)


def test_a_long_digit_run_that_is_a_symbol_reads_in_linear_time(write):
    path = write(TREE.format(slot=f"(v {'1' * 30000}x)"))
    assert_exit(run_cli("check", path), 0)  # a symbol; hung for half a minute before


def test_thousands_of_undefined_children_stay_fast(write):
    names = " ".join(f"kid{k}" for k in range(3000))
    others = "\n".join(f"(obj{k} (w 1))" for k in range(3000))
    path = write(f"(r (children ({names})))\n{others}\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.count("is not defined") == 3000


@pytest.mark.parametrize(
    "expr, message",
    [
        ('(= 1 "a")', "compares numbers with numbers or strings with strings"),
        ('(< "a" 2)', "compares numbers with numbers or strings with strings"),
        ("(mapcar 'sin '(1 2) '(3 4))", "'sin' takes 1 argument(s), got 2"),
        (f"(mapcar '+ (list {'9' * 309} 0) (list {'9' * 309} 0))", "too large"),
    ],
)
def test_guarded_builtins(write, expr, message):
    path = write(TREE.format(slot=f"(v {expr})"))
    result = run_cli("show", path, "c", "v")
    assert_exit(result, 1)
    assert message in located(result, path, 2)


def test_a_comparison_inside_a_command_is_located(write):
    path = write(TREE.format(slot='(draw (command "box" (list (= 1 "a") 0 0) (1 1 1)))'))
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "compares numbers with numbers" in located(result, path, 2)


# -- names ------------------------------------------------------------------------


@pytest.mark.parametrize("clash", ["world_to_r", "world"])
def test_generated_world_names_never_collide(compile_text, clash):
    text = f"(r (children (c)) (model_point (0 0 1)))\n(c (parents (r)))\n({clash} (w 1))\n"
    compiled = compile_text(text)
    names = [j.name for j in compiled.robot.joints]
    links = [link.name for link in compiled.robot.links]
    assert len(set(names)) == len(names) and clash not in names
    assert len(set(links)) == len(links)
    pin.buildModelFromXML(compiled.urdf.text)


def test_a_control_character_in_a_name_is_an_error(errors_of):
    (line, _, message), *_ = errors_of("(r\x01x (children (c)))\n(c (parents (r\x01x)))\n")
    assert line == 1 and "control character" in message


def test_generated_meshes_stay_in_the_output_folder(write, tmp_path):
    out = tmp_path / "deep" / "out"
    text = "(r (children (../../escaped)))\n(../../escaped (parents (r)) "
    text += '(draw (command "cone" (0 0 0) 1 2)))\n'
    path = write(text)
    result = run_cli("compile", path, "-o", out / "r.urdf")
    assert_exit(result, 0)
    written = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*.stl"))
    assert all(str(p).startswith("deep/out/robot_meshes/") for p in written), written
    ET.fromstring((out / "r.urdf").read_text())


# -- errors with a location -------------------------------------------------------


def test_a_program_that_is_not_utf8_is_located_at_the_byte(tmp_path):
    path = tmp_path / "latin1.lsp"
    path.write_bytes(b'(r (children (c)))\n(c (parents (r)) (x "caf\xe9"))\n')
    result = run_cli("check", path)
    assert_exit(result, 1)
    first = located(result, path, 2)
    assert ":2:25:" in first and "not UTF-8" in first


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "empty program"),
        ("(a (w 1))\n(b (w 2))\n", "no robot found"),
    ],
)
def test_program_wide_errors_name_the_file(write, text, message):
    path = write(text)
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert message in located(result, path, 0)


def test_several_roots_name_the_file_and_the_candidates(write):
    path = write("(a (children (b)))\n(b (w 1))\n(c (children (d)))\n(d (w 1))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "several objects could be the root" in located(result, path, 0)
    assert f"{path}:1:2: note: 'a' could be the root" in result.stderr


def test_an_internal_error_is_exit_3_with_a_report_hint(write, monkeypatch):
    import robosim_cli.model.urdf as urdf

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(urdf, "_joint", broken)
    path = write(TREE.format(slot=""))
    result = run_cli("compile", path)
    assert_exit(result, 3)
    assert "internal error: ZeroDivisionError: a bug" in result.stderr
    assert isinstance(result.exception, SystemExit)  # the boundary caught it
    assert not any(ln.startswith('  File "') for ln in result.stderr.splitlines())  # no frames
    monkeypatch.setenv("ROBOSIM_DEBUG", "1")
    debug = run_cli("compile", path)
    assert_exit(debug, 3)
    assert "Traceback" in debug.stderr


# -- outputs: one plan ------------------------------------------------------------------


def test_a_failed_compile_leaves_nothing_behind(write, tmp_path):
    path = write(TREE.format(slot='(draw (command "cone" (0 0 0) 1 2))'))
    (tmp_path / "existing_dir").mkdir()
    result = run_cli("compile", path, "-o", tmp_path / "existing_dir")
    assert_exit(result, 1)
    assert "it is a folder" in result.stderr
    assert not list(tmp_path.rglob("*.stl"))
    assert not list(tmp_path.rglob("*.tmp"))


def test_an_included_file_is_never_overwritten(write, tmp_path):
    lib = write("(c (parents (r)) (w 1))\n", "lib.lsp")
    before = lib.read_bytes()
    main = write('(include "lib.lsp")\n(r (children (c)))\n', "main.lsp")
    result = run_cli("compile", main, "-o", lib)
    assert_exit(result, 1)
    assert "is an input of this command" in result.stderr
    assert lib.read_bytes() == before


def test_a_mesh_the_program_reads_is_never_overwritten(write, tmp_path):
    mesh = tmp_path / "part.stl"
    mesh.write_bytes(stl([((0, 0, 0), (1, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 1, 0), (0, 0, 1))]))
    before = mesh.read_bytes()
    path = write(TREE.format(slot='(draw (mesh "part.stl"))'))
    result = run_cli("compile", path, "-o", mesh)
    assert_exit(result, 1)
    assert mesh.read_bytes() == before


def test_stdout_urdf_writes_nothing_into_the_current_folder(tmp_path, monkeypatch):
    from pathlib import Path

    program = Path(__file__).resolve().parent.parent / "robots" / "scara.lsp"
    here = tmp_path / "cwd"
    here.mkdir()
    monkeypatch.chdir(here)
    work = tmp_path / "prog"
    work.mkdir()
    copy = work / "scara.lsp"
    copy.write_text(program.read_text())
    result = run_cli("compile", copy, "-o", "-")
    assert_exit(result, 0)
    assert not list(here.iterdir())
    for filename in re.findall(r'filename="([^"]+)"', result.stdout):
        assert Path(filename).is_absolute() and Path(filename).is_file()
    pin.buildModelFromXML(result.stdout)


# -- exact numbers ------------------------------------------------------------------

MIMIC = """(r (children (a b)))
(a (parents (r)) (joint {driver}) (limits (0 1)))
(b (parents (r)) (joint {follower}) (limits (0 1)) (mimic (a 2 0.25)))
"""


@pytest.mark.parametrize(
    "driver, follower, offset",
    [("revolute", "prismatic", 0.25), ("prismatic", "revolute", math.radians(0.25))],
)
def test_a_mimic_offset_is_in_the_followers_unit(compile_text, driver, follower, offset):
    compiled = compile_text(MIMIC.format(driver=driver, follower=follower))
    assert compiled.robot.joint("b").mimic == ("a", 2.0, offset)
    assert f'offset="{offset!r}"' in compiled.urdf.text


def test_a_flat_box_is_a_located_error(write):
    path = write(TREE.format(slot="(draw (command \"box\" '(0 0 0) '(1 1 0)))"))
    result = run_cli("compile", path)
    assert_exit(result, 1)
    assert "no extent along z" in located(result, path, 2)


def test_tiny_inertias_are_written_exactly(compile_text):
    text = compile_text(TREE.format(slot="(inertia (2e-16 3e-16 4e-16))")).urdf.text
    assert 'ixx="2e-16" ixy="0" ixz="0" iyy="3e-16" iyz="0" izz="4e-16"' in text


def test_every_urdf_number_reads_back_to_the_double_computed(compile_text):
    compiled = compile_text(TREE.format(slot="(model_point (0.1 0.2 0.3)) (rotatez 30)"))
    joint = compiled.robot.joint("c")
    element = ET.fromstring(compiled.urdf.text).find("joint/origin")
    assert tuple(float(x) for x in element.get("xyz").split()) == joint.xyz
    assert tuple(float(x) for x in element.get("rpy").split()) == joint.rpy


def test_integer_rem_stays_exact(write):
    path = write(TREE.format(slot="(v (rem 10000000000000001 10)) (w (rem -7 2))"))
    result = run_cli("show", path, "c", "v", "w", "--format", "json")
    assert_exit(result, 0)
    import json

    slots = json.loads(result.stdout)["slots"]
    assert slots["v"]["value"] == 1 and slots["w"]["value"] == -1


def test_progn_returns_its_last_value_and_draw_keeps_every_command(write):
    body = '(progn (command "box" \'(0 0 0) \'(1 1 1)) (command "sphere" \'(3 0 0) 1) 5)'
    path = write(TREE.format(slot=f"(v {body}) (draw {body})"))
    result = run_cli("show", path, "c", "v")
    assert_exit(result, 0)
    assert " 5 " in result.stdout
    compiled = compile_file(path)
    kinds = [p.kind for p in compiled.robot.link("c").primitives]
    assert kinds == ["box", "sphere"]


def test_solids_whose_bounding_boxes_overlap_but_do_not_touch_keep_exact_formulas(compile_text):
    # A unit box at the origin and a sphere of radius 0.5 centred at (1.3, 1.3, 0.5):
    # their boxes overlap, the solids are 0.3 * sqrt(2) - 0.5 < 0 apart... not at all:
    # the nearest box corner (1, 1, z) is 0.424 from the centre, so move it out to 1.4.
    slot = (
        '(draw (progn (command "box" \'(0 0 0) \'(1 1 1)) (command "sphere" \'(1.4 1.4 0.5) 0.5)))'
    )
    compiled = compile_text(TREE.format(slot=slot))
    mass = compiled.robot.link("c").inertial.mass
    exact = 1000 * (1 + 4 / 3 * math.pi * 0.5**3)
    assert mass == pytest.approx(exact, rel=1e-12)


# -- diagnostics where the user's mistake is ------------------------------------------


def test_a_bad_value_for_inherited_code_is_reported_at_the_users_slot(write):
    path = write('(arm (a-kind-of (box0)) (length 1) (height 1)\n  (width "wide"))\n')
    result = run_cli("check", path)
    assert_exit(result, 1)
    first = located(result, path, 2)
    assert "'width' of 'arm' is \"wide\"" in first
    assert "prelude.lsp" in result.stderr and "inherited from 'box0'" in result.stderr


def test_a_misspelt_slot_is_reported_at_the_misspelling(write):
    text = "(b (a-kind-of (box0)) (width 1) (length 1) (height 1) (children (a)))\n"
    text += "(a (a-kind-of (cyl)) (parents (b)) (depth 2)\n  (radus 0.1))\n"
    path = write(text)
    result = run_cli("check", path)
    assert_exit(result, 1)
    first = located(result, path, 3)
    assert "'a' has no slot 'radius'" in first
    assert "'radus' looks like a misspelling of 'radius'" in first


def test_a_kind_of_suggests_a_prelude_object(errors_of):
    (_, _, message), *_ = errors_of(
        "(r (children (slider)) (a-kind-of (cylinder)))\n(slider (parents (r)))\n"
    )
    assert "did you mean 'cyl'" in message


def test_an_object_left_out_of_the_tree_is_a_warning(compile_text):
    compiled = compile_text(
        TREE.format(slot="") + "(lost (a-kind-of (box0)) (width 1) (length 1) (height 1))\n"
    )
    assert any("'lost' is not part of the robot" in w.message for w in compiled.warnings)


@pytest.mark.parametrize("slot", ["(rotatez 0.5236)", "(limits (-3.14 3.14))"])
def test_angles_that_look_like_radians_are_a_warning(compile_text, slot):
    compiled = compile_text(TREE.format(slot=slot))
    assert any("looks like radians" in w.message for w in compiled.warnings)


@pytest.mark.parametrize("slot", ["(rotatez 30)", "(limits (-90 90))", "(rotatez 22.5)"])
def test_degrees_are_not_warned_about(compile_text, slot):
    compiled = compile_text(TREE.format(slot=slot))
    assert [w for w in compiled.warnings if "radians" in w.message] == []


@pytest.mark.parametrize(
    "slot", ["(rotatez 1e300)", '(draw (command "cone" (0 0 0) 1e39 1))', "(axis (0 0 0))"]
)
def test_check_fails_where_compile_fails(write, slot):
    path = write(TREE.format(slot=slot))
    compiled, checked = run_cli("compile", path), run_cli("check", path)
    assert_exit(compiled, 1)
    assert_exit(checked, 1)
    assert compiled.stderr == checked.stderr


# -- the fuzz test: every built-in with every kind of argument --------------------------

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from robosim_cli.language.functions import FUNCTIONS  # noqa: E402

ATOMS = st.sampled_from(
    [
        "0",
        "1",
        "-2",
        "0.5",
        "1e308",
        "-1e308",
        "1e-320",
        "9" * 309,
        "9" * 20,
        "pi",
        '""',
        '"a"',
        '"wide"',
        "x",
        "nil",
        "t",
        "'x",
        "'(1 2 3)",
        "'((1) (2 (3)))",
        "(0 0 0)",
        "(1 1 1)",
        "'" + "(" * 60 + ")" * 60,
        "(the 'w)",
        "(the 'nope)",
    ]
)
NAMES = sorted(FUNCTIONS) + ["quote", "if", "cond", "and", "or", "progn", "the"]
COMMANDS = ['"box"', '"cylinder"', '"sphere"', '"cone"', '"line"', '"nope"']


def _call(children):
    return st.one_of(
        st.tuples(st.sampled_from(NAMES), st.lists(children, max_size=4)).map(
            lambda t: f"({t[0]} {' '.join(t[1])})"
        ),
        st.tuples(st.sampled_from(COMMANDS), st.lists(children, max_size=4)).map(
            lambda t: f"(command {t[0]} {' '.join(t[1])})"
        ),
        st.lists(children, max_size=3).map(lambda xs: f"(mapcar '+ {' '.join(xs)})"),
        st.lists(children, max_size=3).map(lambda xs: "(" + " ".join(xs) + ")"),
    )


EXPRESSIONS = st.recursive(ATOMS, _call, max_leaves=12)
SLOTS = st.sampled_from(["v", "draw", "model_point", "rotatez", "limits", "mass", "color", "w"])


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.lists(st.tuples(SLOTS, EXPRESSIONS), min_size=1, max_size=4, unique_by=lambda t: t[0]))
def test_no_builtin_call_crashes_or_goes_unlocated(write, slots):
    body = " ".join(f"({name} {expr})" for name, expr in slots)
    path = write(f"(r (children (c)) (w 2))\n(c (parents (r)) {body})\n")
    result = run_cli("check", path)
    assert_exit(result, 0 if result.exit_code == 0 else 1)
    if result.exit_code:
        first = next(ln for ln in result.stderr.splitlines() if ": error: " in ln)
        assert re.match(rf"{re.escape(str(path))}:\d+:\d+: error: ", first), result.stderr


# -- the design card's usage: compile, check without FILE -------------------------------


def test_compile_and_check_take_the_program_of_the_current_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "arm.lsp").write_text(TREE.format(slot=""))
    result = run_cli("compile")
    assert_exit(result, 0)
    assert "using arm.lsp" in result.stderr and (tmp_path / "arm.urdf").is_file()
    assert_exit(run_cli("check"), 0)
    (tmp_path / "other.lsp").write_text(TREE.format(slot=""))
    several = run_cli("check")
    assert_exit(several, 2)
    assert "arm.lsp, other.lsp" in several.output
    (tmp_path / "robot.lsp").write_text(TREE.format(slot=""))
    result = run_cli("compile")
    assert_exit(result, 0)
    assert "using robot.lsp" in result.stderr and (tmp_path / "robot.urdf").is_file()


# -- the issue 8 review's findings -----------------------------------------------------


@pytest.mark.parametrize("kind", ["cylinder", "cone"])
def test_round_commands_check_their_arguments_in_order(write, kind):
    path = write(TREE.format(slot=f'(draw (command "{kind}" 5 -1 2))'))
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert f'"{kind}" expects a point (x y z), got 5' in located(result, path, 2)


@pytest.mark.parametrize(
    "geometry, message",
    [
        ("<box/>", "attribute 'size' is missing"),
        ('<box size="a b c"/>', "not numbers"),
        ('<box size="1 2"/>', "3 number(s) expected"),
        ('<box size="1 1 nan"/>', "must be finite"),
        ('<cylinder radius="1"/>', "attribute 'length' is missing"),
        ("<sphere/>", "attribute 'radius' is missing"),
        ('<sphere radius="-1"/>', "must be positive"),
    ],
)
def test_bad_urdf_geometry_is_located(tmp_path, geometry, message):
    urdf = tmp_path / "g.urdf"
    urdf.write_text(
        '<robot name="x">\n  <link name="a">\n    <visual>\n      <geometry>\n'
        f"        {geometry}\n      </geometry>\n    </visual>\n  </link>\n</robot>\n"
    )
    result = run_cli("export", urdf, "-o", tmp_path / "g.glb")
    assert_exit(result, 1)
    assert message in located(result, urdf, 5)
    assert not (tmp_path / "g.glb").exists()


def test_non_ascii_digits_are_not_numbers(write, tmp_path):
    path = write(TREE.format(slot="(v \u0663)"))
    result = run_cli("show", path, "c", "v", "--format", "json")
    assert_exit(result, 0)
    import json

    assert json.loads(result.stdout)["slots"]["v"]["value"] == {"name": "\u0663"}  # not 3
    result = run_cli("fk", path, "-j", "c=\u0663")
    assert_exit(result, 1)
    assert "not a finite number" in result.stderr
    result = run_cli("export", path, "--sweep", "c=0:90:\u00b2", "-o", tmp_path / "s.glb")
    assert_exit(result, 2)


def test_a_series_takes_one_placeholder(tmp_path):
    from pathlib import Path

    program = Path(__file__).resolve().parent.parent / "robots" / "paper_robot.lsp"
    out = tmp_path / "pose_%03d_%03d.stl"
    result = run_cli("export", program, "--sweep", "arm4=0:180:4", "-o", out)
    assert_exit(result, 2)
    assert not list(tmp_path.iterdir())


def test_a_urdf_into_a_device_writes_its_meshes_beside_the_program(write, tmp_path):
    path = write(TREE.format(slot='(draw (command "cone" (0 0 0) 1 2))'))
    result = run_cli("compile", path, "-o", "/dev/null")
    assert_exit(result, 0)
    assert list((tmp_path / "robot_meshes").glob("*.stl"))


def test_fk_json_quaternions_have_no_negative_zero(tmp_path):
    import json
    from pathlib import Path

    program = Path(__file__).resolve().parent.parent / "robots" / "mobile_lift.lsp"
    result = run_cli("fk", program, "--format", "json")
    assert_exit(result, 0)
    quats = [c for link in json.loads(result.stdout)["links"].values() for c in link["quat"]]
    assert quats and all(math.copysign(1.0, c) > 0 for c in quats if c == 0)


# -- the issue 9 review's findings -----------------------------------------------------


@pytest.mark.parametrize(
    "command, suffix", [("fk", ".txt"), ("export", ".glb"), ("render", ".png")]
)
def test_no_command_overwrites_an_include(write, command, suffix):
    lib = write('(L (draw (command "box" (0 0 0) (1 1 1))))\n', f"lib{suffix}")
    before = lib.read_bytes()
    main = write(
        f'(include "{lib.name}")\n(r (a-kind-of (L)) (children (c)))\n(c (parents (r)))\n',
        "main.lsp",
    )
    result = run_cli(command, main, "-o", lib)
    assert_exit(result, 1)
    assert "is an input of this command" in result.stderr
    assert lib.read_bytes() == before


@pytest.mark.parametrize(
    "name, data",
    [
        ("bad.dae", bytes(range(256))),
        ("bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"),
    ],
)
def test_damaged_mesh_files_are_bad_input_not_bugs(write, tmp_path, name, data):
    (tmp_path / name).write_bytes(data)
    path = write(TREE.format(slot=f'(draw (mesh "{name}"))'))
    result = run_cli("compile", path)
    assert_exit(result, 1)
    assert "cannot read mesh" in located(result, path, 2)


def test_a_glb_whose_faces_point_past_its_vertices_is_refused(write, tmp_path):
    import trimesh

    mesh = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 2], [0, 1, 3]])
    data = bytearray(mesh.export(file_type="glb"))
    # the index buffer's last index (a uint32 near the end of the binary chunk) -> 99
    index_at = bytes(data).rfind(struct.pack("<I", 3))
    data[index_at : index_at + 4] = struct.pack("<I", 99)
    (tmp_path / "bad.glb").write_bytes(bytes(data))
    path = write(TREE.format(slot='(draw (mesh "bad.glb"))'))
    result = run_cli("compile", path)
    assert_exit(result, 1)
    assert "cannot read mesh" in located(result, path, 2)


def test_sections_have_an_upper_bound(tmp_path):
    from pathlib import Path

    program = Path(__file__).resolve().parent.parent / "robots" / "paper_robot.lsp"
    result = run_cli("export", program, "--sections", "100000000", "-o", tmp_path / "s.glb")
    assert_exit(result, 2)


def test_a_link_draws_a_bounded_number_of_primitives(write):
    lines = ['(o (children (p)) (d0 (command "box" (0 0 0) (1 1 1)))']
    lines += [f"  (d{k} (list (the 'd{k - 1}) (the 'd{k - 1})))" for k in range(1, 15)]
    lines.append("  (draw (the 'd14)))")
    path = write("\n".join(lines) + "\n(p (parents (o)))\n")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert "16,384 primitives" in located(result, path)


def test_many_overlapping_solids_keep_exact_formulas(compile_text):
    spheres = " ".join(f'(command "sphere" ({0.1 * i} 0 0) 1)' for i in range(100))
    compiled = compile_text(TREE.format(slot=f"(draw (progn {spheres}))"))
    mass = compiled.robot.link("c").inertial.mass
    assert mass == pytest.approx(100 * 1000 * 4 / 3 * math.pi, rel=1e-12)


def test_a_source_name_the_file_system_refuses_is_bad_input(tmp_path):
    result = run_cli("fk", tmp_path / ("z" * 300 + ".lsp"))
    assert_exit(result, 1)


def test_a_control_character_in_the_file_name_stays_out_of_the_xml(tmp_path):
    from pathlib import Path

    program = Path(__file__).resolve().parent.parent / "robots" / "paper_robot.lsp"
    odd = tmp_path / "ctl\x01.lsp"
    odd.write_text(program.read_text())
    result = run_cli("compile", odd, "-o", tmp_path / "out.urdf")
    assert_exit(result, 0)
    ET.fromstring((tmp_path / "out.urdf").read_text())


def test_fps_must_be_finite(tmp_path):
    from pathlib import Path

    program = Path(__file__).resolve().parent.parent / "robots" / "paper_robot.lsp"
    args = ["export", program, "--sweep", "arm1=0:90:3", "--fps", "nan", "-o", tmp_path / "s.glb"]
    assert_exit(run_cli(*args), 2)
    assert not (tmp_path / "s.glb").exists()


def test_mimic_factors_are_bounded(errors_of):
    text = MIMIC.format(driver="revolute", follower="revolute").replace(
        "(a 2 0.25)", "(a 1e308 1e308)"
    )
    (_, _, message), *_ = errors_of(text)
    assert "out of range" in message


def test_a_huge_mass_is_one_error(errors_of):
    errors = errors_of(TREE.format(slot="(mass 1e308)"))
    assert len(errors) == 1 and "beyond" in errors[0][2]


def test_obj_export_keeps_tiny_boxes(write, tmp_path):
    path = write(TREE.format(slot='(draw (command "box" (0 0 0) (1e-9 1e-9 1e-9)))'))
    out = tmp_path / "tiny.obj"
    assert_exit(run_cli("export", path, "-o", out), 0)
    xs = {float(line.split()[1]) for line in out.read_text().splitlines() if line.startswith("v ")}
    assert 1e-9 in xs
