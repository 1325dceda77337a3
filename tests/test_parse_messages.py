"""What the reader says about a missing or a stray ')', and an include not found.

A program is written with markers: `⟨` is the '(' the message should name and
`⟩` the ')' that is left out (the correct program has it, the one read has not),
so every expected line and column is counted here from the text itself.
"""

from __future__ import annotations

import pytest
from conftest import assert_exit, run_cli
from hypothesis import given
from hypothesis import strategies as st

from robosim_cli.errors import CompileError
from robosim_cli.language.reader import read_text

NOTE = "the ')' probably belongs here"


def where(text: str, index: int) -> tuple[int, int]:
    """1-based line and column of text[index]."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def offset(text: str, line: int, col: int) -> int:
    lines = text.split("\n")
    return sum(len(s) + 1 for s in lines[: line - 1]) + col - 1


def unmark(marked: str) -> tuple[str, str, int, int]:
    """(the correct program, the one missing its ')', index of the reported '(',
    index where the ')' was left out)."""
    good = marked.replace("⟨", "(").replace("⟩", ")")
    bad = marked.replace("⟨", "(").replace("⟩", "")
    return good, bad, marked.index("⟨"), marked.index("⟩")


def read_error(text: str, file: str = "bad.lsp"):
    with pytest.raises(CompileError) as info:
        read_text(text, file)
    (d,) = info.value.diagnostics()
    return d


def quoted(text: str, line: int, col: int) -> list[str]:
    source = text.split("\n")[line - 1]
    return [f"  {source}", "  " + " " * (col - 1) + "^"]


# -- a missing ')' that the indentation places ------------------------------------------

PLACED = {
    "the end of an object, before the next one": (
        "; a two-link arm\n"
        "⟨base (a-kind-of link)\n"
        "  (shape (box 1 1 1))\n"
        "  (mass 2)⟩\n"
        "\n"
        "(arm (a-kind-of link)\n"
        "  (parent base)\n"
        "  (shape (box 1 1 1)))\n",
        "(arm",
    ),
    "a nested slot, before its sibling": (
        "(base (a-kind-of link)\n  ⟨shape (box 1 1 1)⟩\n  (mass 2))\n(arm (a-kind-of link))\n",
        "(mass 2)",
    ),
    "a slot on the object's first line": (
        "(base ⟨a-kind-of link⟩\n  (mass 2))\n(arm (a-kind-of link))\n",
        "(mass 2)",
    ),
    "parens inside comments and strings": (
        "; (a comment with ( parens\n"
        "⟨base (a-kind-of link)\n"
        '  (name "a ( b (")\n'
        "  ; (mass 3\n"
        "  (mass 2)⟩ ; kg (roughly\n"
        "     ; ) a comment line at any column\n"
        "\n"
        '(arm (a-kind-of link) (name ")"))\n',
        "(arm",
    ),
    # the points are indented from their line, not from the '(' that ends it
    "a quoted list that ends its line": (
        "(path (a-kind-of thing)\n  ⟨points '(\n    (0 0 0)\n    (1 1 1))⟩\n  (speed 2))\n",
        "(speed 2)",
    ),
    # a list continued on a line indented less than its '(' is closed there or later:
    # that line is no place for the missing ')', which is the one after `0.1`
    "a list continued left of its '('": (
        "(base\n"
        "  (a-kind-of part)\n"
        '  (draw (command "box" (0 0 0)\n'
        "    (0.1 0.1 0.1)))\n"
        "  ⟨radius 0.1⟩\n"
        "  (depth 0.05))\n",
        "(depth",
    ),
    "numbers continued left of their '('": (
        "(base\n  (a-kind-of part)\n  (color (0.1\n   0.2 0.3))\n  ⟨radius 0.1⟩\n  (depth 0.05))\n",
        "(depth",
    ),
    "a quoted list continued left of its '('": (
        "(base\n"
        "  (a-kind-of part)\n"
        '  (draw \'(command "box"\n'
        "  (0 0 0) (1 1 1)))\n"
        "  ⟨radius 0.1⟩\n"
        "  (depth 0.05))\n",
        "(depth",
    ),
    "a string whose lines start at column 1": (
        "\n".join(
            [
                "(base (a-kind-of link)",
                '  ⟨doc "the base:',
                "(not code) and ( more",
                '"⟩',
                "  (mass 2))",
                "",
            ]
        ),
        "(mass 2)",
    ),
}


@pytest.mark.parametrize("marked, returns", PLACED.values(), ids=list(PLACED))
def test_a_missing_paren_is_placed_by_the_indentation(marked, returns):
    good, bad, opened, missing = unmark(marked)
    back = bad.index(returns, missing)
    (line, col), (after_line, after_col) = where(bad, back), where(bad, missing)
    assert bad.split("\n")[line - 1].lstrip().startswith(returns)
    d = read_error(bad)
    message = (
        f"'(' is never closed; the ')' is probably missing at the end of line {after_line},"
        f" before line {line}, where the indentation returns to column {col}"
    )
    assert (d.message, (d.pos.line, d.pos.col)) == (message, where(bad, opened))
    (note,) = d.notes
    assert (note.message, (note.pos.line, note.pos.col)) == (NOTE, (after_line, after_col))
    # the suggestion is the fix: a ')' where the note points gives the program back
    at = offset(bad, note.pos.line, note.pos.col)
    assert bad[:at] + ")" + bad[at:] == good
    assert read_text(good)


def test_two_missing_parens_name_one_still_open_at_the_end():
    # shape's and base's ')' are both left out: no single ')' fits the rest, so
    # the error names the innermost '(' still open when the file ends (shape)
    bad = "(base (a-kind-of link)\n  (shape (box 1 1 1)\n  (mass 2)\n(arm (a-kind-of link))\n"
    shape, mass = bad.index("(shape"), bad.index("(mass")
    (line, col), after = where(bad, mass), where(bad, bad.index("\n", shape))
    d = read_error(bad)
    message = (
        f"'(' is never closed; the ')' is probably missing at the end of line {after[0]},"
        f" before line {line}, where the indentation returns to column {col}"
    )
    assert (d.message, (d.pos.line, d.pos.col)) == (message, where(bad, shape))
    (note,) = d.notes
    assert (note.message, (note.pos.line, note.pos.col)) == (NOTE, after)
    # with that ')' the program still lacks base's, at the end of line 3
    at = offset(bad, *after)
    fixed = bad[:at] + ")" + bad[at:]
    again = read_error(fixed)
    assert (again.pos.line, again.pos.col) == (1, 1)
    assert (again.notes[0].pos.line, again.notes[0].pos.col) == where(fixed, fixed.index("\n(arm"))


def test_check_prints_the_missing_paren_with_its_place(write):
    marked, returns = PLACED["the end of an object, before the next one"]
    _, bad, opened, missing = unmark(marked)
    path = write(bad, "arm.lsp")
    result = run_cli("check", path)
    assert_exit(result, 1)
    (line, col), (after_line, after_col) = (
        where(bad, bad.index(returns, missing)),
        where(bad, missing),
    )
    open_line, open_col = where(bad, opened)
    expected = [
        f"{path}:{open_line}:{open_col}: error: '(' is never closed; the ')' is probably"
        f" missing at the end of line {after_line}, before line {line}, where the"
        f" indentation returns to column {col}",
        *quoted(bad, open_line, open_col),
        f"{path}:{after_line}:{after_col}: note: {NOTE}",
        *quoted(bad, after_line, after_col),
    ]
    assert result.stderr.splitlines() == expected


# -- a missing ')' the layout cannot place: the file just ends ---------------------------

UNPLACED = {
    "the last object": "(base (a-kind-of link))\n⟨arm (a-kind-of link)\n  (mass 2)\n",
    "a slot of the last object": "(arm (a-kind-of link)\n  (mass 2)\n  ⟨shape (box 1 1 1)\n",
    "no newline at the end": "(base (a-kind-of link))\n⟨arm (a-kind-of link) (mass 2)",
    # line 2 is left of base's '(' but base is closed: no ')' is missing there
    "after a sloppy but closed object": (
        "(base (a-kind-of link)\n(mass 2))\n⟨arm (a-kind-of link)\n  (mass 3)\n"
    ),
}


@pytest.mark.parametrize("marked", UNPLACED.values(), ids=list(UNPLACED))
def test_a_paren_the_file_ends_in_says_only_that(marked, write):
    bad = marked.replace("⟨", "(")
    last = len(bad.splitlines())
    d = read_error(bad)
    message = f"'(' is never closed (the file ends at line {last})"
    assert (d.message, (d.pos.line, d.pos.col), d.notes) == (
        message,
        where(bad, marked.index("⟨")),
        (),
    )
    path = write(bad, "arm.lsp")
    result = run_cli("check", path)
    assert_exit(result, 1)
    line, col = where(bad, marked.index("⟨"))
    expected = [f"{path}:{line}:{col}: error: {message}", *quoted(bad, line, col)]
    assert result.stderr.splitlines() == expected


# -- a stray ')' ---------------------------------------------------------------------------


def test_a_stray_paren_at_the_end_is_located():
    bad = "(base (a-kind-of link)\n  (mass 2)))\n"
    d = read_error(bad)
    assert (d.message, (d.pos.line, d.pos.col), d.notes) == (
        "unexpected ')' with no matching '('",
        where(bad, bad.rindex(")")),
        (),
    )


def test_a_stray_paren_names_the_one_that_closed_too_early(write):
    bad = "(base (a-kind-of link)\n  (shape (box 1 1 1)))\n  (mass 2))\n(arm (mass 1))\n"
    lines = bad.split("\n")
    stray = where(bad, offset(bad, 3, 1) + lines[2].rindex(")"))
    early = where(bad, offset(bad, 2, 1) + lines[1].rindex(")"))
    d = read_error(bad)
    assert (d.message, (d.pos.line, d.pos.col)) == ("unexpected ')' with no matching '('", stray)
    (note,) = d.notes
    indent = len(lines[2]) - len(lines[2].lstrip()) + 1
    assert (note.pos.line, note.pos.col) == early
    assert note.message == (
        "this ')' is probably one too many: it closes the '(' at 1:1, but line 3 is"
        f" indented to column {indent}, inside that '('"
    )
    # removing it gives a program that reads
    at = offset(bad, *early)
    assert read_text(bad[:at] + bad[at + 1 :])
    path = write(bad, "arm.lsp")
    result = run_cli("check", path)
    assert_exit(result, 1)
    assert result.stderr.splitlines() == [
        f"{path}:{stray[0]}:{stray[1]}: error: unexpected ')' with no matching '('",
        *quoted(bad, *stray),
        f"{path}:{early[0]}:{early[1]}: note: {note.message}",
        *quoted(bad, *early),
    ]


# -- any layout of the house style: the suggestion restores the program ------------------

atoms = st.sampled_from(["a", "link", "1", "-2.5", '"s ( t"', '")"', "'x"])
trees = st.recursive(
    atoms, lambda inner: st.lists(inner, min_size=1, max_size=4).map(tuple), max_leaves=25
)


def layout(tree, col: int, out: list[str]) -> None:
    """The house layout: a list of atoms on one line; otherwise its first item on
    its line and each further item on a line of its own, in the first item's
    column (one right of the '(')."""
    if not isinstance(tree, tuple):
        out[-1] += tree
        return
    if all(not isinstance(t, tuple) for t in tree):
        out[-1] += "(" + " ".join(tree) + ")"
        return
    out[-1] += "("
    layout(tree[0], col + 1, out)
    for item in tree[1:]:
        out.append(" " * (col + 1))
        layout(item, col + 1, out)
    out[-1] += ")"


@given(st.lists(trees.filter(lambda t: isinstance(t, tuple)), min_size=1, max_size=4), st.data())
def test_a_paren_left_out_at_a_line_end_is_put_back(forms, data):
    lines: list[str] = []
    for form in forms:
        lines.append("")
        layout(form, 0, lines)
        lines.append("; (a comment (")
    good = "\n".join(lines) + "\n"
    ends = [i for i, c in enumerate(good) if c == ")" and good[i + 1] == "\n"]
    missing = data.draw(st.sampled_from(ends))
    bad = good[:missing] + good[missing + 1 :]
    d = read_error(bad)
    code_after = [s for s in bad[missing:].split("\n")[1:] if s.strip() and s[0] != ";"]
    if not code_after:  # the ')' of the file's last line: nothing to place it by
        assert d.message.endswith(f"(the file ends at line {len(bad.splitlines())})")
        assert d.notes == ()
        return
    (note,) = d.notes
    at = offset(bad, note.pos.line, note.pos.col)
    assert bad[:at] + ")" + bad[at:] == good


# -- an include not found ------------------------------------------------------------------


def test_an_include_not_found_says_the_path_tried(write, tmp_path):
    main = write('(robot (a-kind-of robot))\n(include "parts/arm.lsp")\n', "robot.lsp")
    result = run_cli("check", main)
    assert_exit(result, 1)
    tried = tmp_path.resolve() / "parts" / "arm.lsp"
    col = main.read_text().split("\n")[1].index('"') + 1
    assert result.stderr.splitlines()[0] == (
        f"{main}:2:{col}: error: cannot include 'parts/arm.lsp': no such file; tried {tried}"
        " (an include is read relative to its file)"
    )


def test_an_include_is_tried_beside_the_file_that_includes_it(write, tmp_path):
    write("(b (w 1))\n", "b.lsp")  # beside the main program: not where sub/a.lsp looks
    sub = write('(include "b.lsp")\n(a (w 1))\n', "sub/a.lsp")
    main = write('(include "sub/a.lsp")\n', "robot.lsp")
    result = run_cli("check", main)
    assert_exit(result, 1)
    tried = tmp_path.resolve() / "sub" / "b.lsp"
    assert result.stderr.splitlines()[0] == (
        f"{sub}:1:10: error: cannot include 'b.lsp': no such file; tried {tried}"
        " (an include is read relative to its file)"
    )


def test_an_absolute_include_not_found(write, tmp_path):
    gone = tmp_path.resolve() / "gone" / "x.lsp"
    main = write(f'(include "{gone}")\n', "robot.lsp")
    result = run_cli("check", main)
    assert_exit(result, 1)
    assert result.stderr.splitlines()[0] == (
        f"{main}:1:10: error: cannot include '{gone}': no such file; tried {gone}"
    )
