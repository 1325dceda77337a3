"""The command line through click's CliRunner: output, messages, exit codes."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from conftest import ROBOTS, assert_exit
from conftest import run_cli as run
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

TWO_LINKS = "(base (children (arm)))\n(arm (parents (base)) (joint prismatic) (limits (0 1)))\n"


def test_compile_writes_urdf_beside_the_input(write):
    src = write(TWO_LINKS)
    result = run("compile", src)
    assert result.exit_code == 0, result.output
    out = src.with_suffix(".urdf")
    root = ET.parse(out).getroot()
    assert [e.get("name") for e in root.iter("link")] == ["base", "arm"]
    assert "wrote" in result.stderr and "2 links, 1 joint (1 prismatic)" in result.stderr


def test_compile_to_stdout(write):
    result = run("compile", write(TWO_LINKS), "-o", "-")
    assert result.exit_code == 0
    assert ET.fromstring(result.stdout).tag == "robot"
    assert "1 prismatic" in result.stderr


def test_compile_to_named_output(write, tmp_path):
    out = tmp_path / "build" / "r.urdf"
    result = run("compile", write(TWO_LINKS), "-o", out)
    assert result.exit_code == 0 and out.exists()


def test_failed_compile_leaves_existing_output_untouched(write):
    src = write(TWO_LINKS)
    out = src.with_suffix(".urdf")
    out.write_text("previous")
    write("(base (children (arm)))\n(arm (parents (base)) (v (/ 1 0)))")
    result = run("compile", src)
    assert result.exit_code == 1
    assert out.read_text() == "previous"
    assert not [p for p in src.parent.iterdir() if p.name.endswith(".tmp")]


def test_error_format_is_file_line_col_with_caret(write):
    src = write("(base (children (arm)))\n(arm (parents (base))\n     (v (/ 1 0)))")
    result = run("check", src)
    assert_exit(result, 1)
    lines = result.stderr.splitlines()
    at = lines.index(f"{src}:3:9: error: division by zero")
    assert lines[at + 1] == "       (v (/ 1 0)))"
    assert lines[at + 2] == "          ^"


def test_independent_errors_reported_together(write):
    src = write(
        "(base (children (arm1 arm2)))\n"
        "(arm1 (parents (base)) (joint sliding))\n"
        "(arm2 (parents (base)) (axis (0 0 0)))\n"
    )
    result = run("check", src)
    assert result.exit_code == 1
    assert ":2:31: error: unknown joint type sliding" in result.stderr
    assert ":3:30: error: 'axis' of 'arm2' is zero" in result.stderr
    assert "2 errors" in result.stderr


def test_check_clean_exits_zero(write):
    result = run("check", write(TWO_LINKS))
    assert result.exit_code == 0 and "ok" in result.stderr


def test_missing_file_is_bad_input_for_every_command(tmp_path):
    for command in ("compile", "check", "fk", "joints", "dyn"):
        result = run(command, tmp_path / "nope.lsp")
        assert_exit(result, 1)
        assert result.stderr.startswith(f"{tmp_path / 'nope.lsp'}: error: no such file"), command
    result = run("check", tmp_path)
    assert_exit(result, 1)
    assert result.stderr.startswith(f"{tmp_path}: error: this is a directory")


def test_unknown_option_is_a_usage_error(write):
    assert run("compile", write(TWO_LINKS), "--bogus").exit_code == 2


def test_tree_errors(write):
    src = write("(a (children (b)))\n(b (parents (c)))\n(c (children (d)))\n(d (parents (a)))\n")
    result = run("check", src)
    assert result.exit_code == 1
    assert "'b' has two different parents, 'a' and 'c'" in result.stderr


def test_tree_cycle(write):
    src = write("(r (children (a)))\n(a (parents (r)))\n(x (children (y)))\n(y (children (x)))\n")
    result = run("check", src)
    assert "cycle in the tree" in result.stderr and result.exit_code == 1


def test_several_roots_need_root_option(write):
    src = write("(a (children (b)))\n(b (w 1))\n(c (children (d)))\n(d (w 1))\n")
    result = run("check", src)
    assert result.exit_code == 1
    assert "several objects could be the root: a, c; choose one with --root" in result.stderr
    ok = run("compile", src, "--root", "c", "-o", "-")
    assert ok.exit_code == 0
    assert [e.get("name") for e in ET.fromstring(ok.stdout).iter("link")] == ["c", "d"]


def test_unknown_root(write):
    result = run("check", write(TWO_LINKS), "--root", "bsae")
    assert result.exit_code == 1 and "did you mean 'base'" in result.stderr


def test_unknown_draw_command_lists_supported(write):
    src = write('(a (children (b)))\n(b (parents (a)) (draw (command "torus" 1)))')
    result = run("check", src)
    assert '2:24: error: unknown drawing command "torus"' in result.stderr
    assert '"box", "cylinder", "cone", "sphere", "line"' in result.stderr


def test_show_table_and_json():
    result = run("show", ROBOTS / "paper_robot.lsp", "arm4")
    assert result.exit_code == 0
    assert "inherits: arm3 -> box0 -> basedraw" in result.stdout
    row = next(line for line in result.stdout.splitlines() if line.strip().startswith("width"))
    assert row.split()[1] == "1" and "from arm3" in row

    result = run(
        "show", ROBOTS / "paper_robot.lsp", "arm4", "draw", "model_point", "--format", "json"
    )
    data = json.loads(result.stdout)
    assert data["object"] == "arm4"
    assert list(data["slots"]) == ["draw", "model_point"]
    draw = data["slots"]["draw"]
    assert draw["from"] == "box0" and not draw["own"]
    assert draw["value"] == [{"command": "box", "corner1": [0, 0, 0], "corner2": [1, 5, 0.5]}]
    assert data["slots"]["model_point"]["value"] == [0, 4, -0.5]


def test_show_unknown_slot_and_object():
    result = run("show", ROBOTS / "paper_robot.lsp", "arm4", "widht")
    assert result.exit_code == 1 and "did you mean 'width'" in result.stderr
    result = run("show", ROBOTS / "paper_robot.lsp", "amr4")
    assert result.exit_code == 1 and "did you mean 'arm4'" in result.stderr


def test_demo_writes_the_paper_robot(tmp_path):
    result = run("demo", "--out-dir", tmp_path)
    assert result.exit_code == 0, result.output
    root = ET.parse(tmp_path / "paper_robot.urdf").getroot()
    assert len(list(root.iter("joint"))) == 4
    assert str(tmp_path / "paper_robot.urdf") in result.stdout
    import numpy as np
    from conftest import paper_robot_by_hand

    rows = {line.split("(")[0].strip(): line for line in result.stdout.splitlines() if "x=" in line}
    for label, q in (
        ("home", ()),
        ("main axis rotated", (45,)),
        ("last joint rotated", (0, 0, 0, 60)),
    ):
        end = paper_robot_by_hand(*q)["arm4"] @ np.array([0.5, 5.0, 0.25, 1.0])
        shown = [float(rows[label].split(f"{k}=")[1].split()[0]) for k in "xyz"]
        np.testing.assert_allclose(shown, end[:3], atol=1e-4)


def test_help_has_examples():
    for command in ([], ["compile"], ["check"], ["show"], ["demo"]):
        result = run(*command, "--help")
        assert result.exit_code == 0 and "Example" in result.output


program_parts = st.sampled_from(
    [
        "(",
        ")",
        " ",
        "\n",
        "'",
        '"',
        "a",
        "b",
        "children",
        "parents",
        "(a-kind-of (box0))",
        "(draw (command \"box\" '(0 0 0) '(1 1 1)))",
        "(the 'w)",
        "(w (/ 1 0))",
        "1",
        "-",
        "(joint prismatic)",
        '(include "x.lsp")',
        "(limits (1 0))",
        ";",
        "(axis (0 0 0))",
    ]
)


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.lists(program_parts, max_size=25))
def test_no_input_crashes_check(write, parts):
    src = write("".join(parts))
    result = run("check", src)
    # ok (no exception at all) or a bad input (SystemExit(1)); never a crash or exit 3
    assert_exit(result, 0 if result.exit_code == 0 else 1)


def test_outputs_get_ordinary_permissions(write):
    import os
    import stat

    src = write(TWO_LINKS)
    assert run("compile", src).exit_code == 0
    mode = stat.S_IMODE(os.stat(src.with_suffix(".urdf")).st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask


@pytest.mark.parametrize(
    "expr, code, message",
    [
        ("1e400", 1, "number 1e400 is too large"),
        ("(+ 1e308 1e308)", 1, "overflow"),
        ("(sin 1e300)", 0, "-0.8"),  # fine: a finite answer
        ("(fix 1e400)", 1, "too large"),
        ("(float " + "9" * 400 + ")", 1, "too large"),
    ],
)
def test_huge_numbers_are_located_errors_not_crashes(write, expr, code, message):
    src = write(f"(r (children (c)) (foo {expr}))\n(c (parents (r)))\n")
    result = run("show", src, "r", "foo")
    assert_exit(result, code)
    assert message in result.output
    if code:
        assert result.stderr.startswith(f"{src}:1:"), result.stderr  # located on the line


def test_output_that_is_an_input_is_refused(write):
    src = write(TWO_LINKS)
    before = src.read_text()
    for args in (["compile", src, "-o", src], ["fk", src, "-o", src]):
        result = run(*args)
        assert result.exit_code == 1 and "is an input of this command" in result.stderr
    assert src.read_text() == before


def test_special_files_are_written_not_replaced(write, tmp_path):
    import fcntl
    import os
    import stat

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    # The read end is opened without blocking before robosim runs, so robosim's
    # open for writing finds a reader at once, and nothing here can wait: not
    # when compile fails before it opens the FIFO, nor after. The pipe holds
    # 1 MiB (64 KiB by default), far more than this URDF, so robosim's writes never block either.
    fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        if hasattr(fcntl, "F_SETPIPE_SZ"):  # Linux; elsewhere the URDF fits the default
            fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, 1 << 20)
        result = run("compile", write(TWO_LINKS), "-o", fifo)
        chunks = []
        while True:
            try:
                chunk = os.read(fd, 1 << 16)
            except BlockingIOError:  # robosim still holds the write end open
                pytest.fail("robosim returned without closing the FIFO")
            if not chunk:  # every writer closed it (or none ever opened it)
                break
            chunks.append(chunk)
    finally:
        os.close(fd)
    assert_exit(result, 0)
    got = b"".join(chunks)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode), "the FIFO was replaced"
    assert got.startswith(b"<?xml") and got.rstrip().endswith(b"</robot>"), got[:200]
    target, link = tmp_path / "real.urdf", tmp_path / "link.urdf"
    link.symlink_to(target)
    assert run("compile", write(TWO_LINKS), "-o", link).exit_code == 0
    assert link.is_symlink() and target.read_text().startswith("<?xml")


def test_programs_must_be_regular_files(write):
    result = run("check", "/dev/zero")
    assert_exit(result, 1)
    assert "/dev/zero: error: this is not a regular file" in result.stderr
    src = write('(include "/dev/zero")')
    result = run("check", src)
    assert result.exit_code == 1 and "is not a regular file" in result.stderr


def test_caret_under_wide_characters_and_long_lines(write):
    src = write("(ロボット (children (腕)))\n(腕 (parents (ロボット)) (v (/ 1 0)))\n")
    lines = run("check", src).stderr.splitlines()
    at = next(i for i, ln in enumerate(lines) if "division by zero" in ln)
    source, caret = lines[at + 1], lines[at + 2]
    # the caret sits under '(' of (/ 1 0): CJK characters are two columns wide
    import unicodedata

    width = sum(
        2 if unicodedata.east_asian_width(c) in "WF" else 1 for c in source[: source.index("(/")]
    )
    assert caret.index("^") == width
    long = write(
        "(a (children (b)))\n(b (parents (a)) (v (+ " + "1 " * 3000 + '"x")))\n', "long.lsp"
    )
    lines = run("check", long).stderr.splitlines()
    at = next(i for i, ln in enumerate(lines) if "expects numbers" in ln)
    assert len(lines[at + 1]) < 200 and lines[at + 2].strip() == "^"


def test_messages_name_things_whole(write):
    result = run("check", write("(r (children (r)))"))
    assert "'r' cannot be its own child" in result.stderr and "childre " not in result.stderr
    result = run("check", write("; nothing here\n", "empty.lsp"))
    assert result.exit_code == 1 and "empty program" in result.stderr
    result = run("show", write('(o (s "two\\nlines"))', "s.lsp"), "o", "s")
    assert '"two\\nlines"' in result.stdout


def test_show_a_template_shows_what_its_expressions_need(write):
    result = run("show", ROBOTS / "paper_robot.lsp", "box0", "--format", "json")
    assert result.exit_code == 0
    draw = json.loads(result.stdout)["slots"]["draw"]
    assert (
        draw["needs"] == "width" and draw["value"] is None and "(the 'width)" in draw["expression"]
    )
    # An object of the robot missing a slot is still an error.
    src = write("(a (children (b)))\n(b (parents (a)) (a-kind-of (box0)))")
    result = run("show", src, "b", "draw")
    assert result.exit_code == 1 and "'b' has no slot 'width'" in result.stderr
