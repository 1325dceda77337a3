"""Reader: positions on every node, literals, syntax errors; fast path == LALR."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robosim_cli.errors import CompileError
from robosim_cli.language.reader import Lst, Num, Str, Sym, read_text, read_text_lalr, to_text


def test_positions_on_every_node():
    (form,) = read_text('(arm1\n  (width 5)\n  (name "x"))', "f.lsp")
    assert (form.pos.file, form.pos.line, form.pos.col) == ("f.lsp", 1, 1)
    head, width, name = form.items
    assert (head.pos.line, head.pos.col) == (1, 2)
    assert (width.pos.line, width.pos.col) == (2, 3)
    assert (width.items[1].pos.line, width.items[1].pos.col) == (2, 10)
    assert (name.items[1].pos.line, name.items[1].pos.col) == (3, 9)


@pytest.mark.parametrize(
    "text, value",
    [
        ("1", 1),
        ("-2", -2),
        ("0.5", 0.5),
        (".5", 0.5),
        ("1e-3", 0.001),
        ("-.25", -0.25),
        ("3.", 3.0),
    ],
)
def test_numbers(text, value):
    (node,) = read_text(text)
    assert isinstance(node, Num) and node.value == value and type(node.value) is type(value)


@pytest.mark.parametrize("text", ["1+", "1-", "-", "+", "/=", "<=", "a-kind-of", "model_point"])
def test_symbols_that_look_numeric(text):
    (node,) = read_text(text)
    assert isinstance(node, Sym) and node.name == text


def test_symbols_are_case_sensitive():
    a, b = read_text("Arm arm")
    assert a.name == "Arm" and b.name == "arm"


def test_strings_with_escapes():
    (node,) = read_text(r'"say \"hi\" \\ now"')
    assert isinstance(node, Str) and node.value == 'say "hi" \\ now'


def test_quote_and_nil_and_comments():
    q, nil = read_text("; a comment\n'(1 2) ; trailing\n()")
    assert isinstance(q, Lst) and q.items[0].name == "quote"
    assert to_text(q) == "'(1 2)"
    assert isinstance(nil, Lst) and nil.items == () and nil.pos.line == 3


@pytest.mark.parametrize(
    "text, line, col, message",
    [
        ("(a\n (b 1)", 1, 1, "'(' is never closed (the file ends at line 2)"),
        ("(a (b 1)))", 1, 10, "unexpected ')'"),
        ('(a "open)', 1, 4, "unterminated string"),
        ("(a ')", 1, 5, "unexpected ')'"),
    ],
)
def test_syntax_errors_are_located(text, line, col, message):
    with pytest.raises(CompileError) as info:
        read_text(text, "bad.lsp")
    (d,) = info.value.diagnostics()
    assert (d.pos.file, d.pos.line, d.pos.col) == ("bad.lsp", line, col)
    assert message in d.message


atoms = st.one_of(
    st.integers(-1000, 1000).map(str),
    st.floats(-1e3, 1e3, allow_nan=False).map(lambda f: repr(f)),
    st.sampled_from(["a", "arm1", "1+", "-", "model_point", "'x", "()", '"s"', '"q\\"x"']),
)
sexprs = st.recursive(
    atoms,
    lambda inner: st.lists(inner, max_size=4).map(lambda xs: "(" + " ".join(xs) + ")"),
    max_leaves=30,
)
separators = st.sampled_from([" ", "\n", "  ; note\n", "\t"])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(sexprs, separators), max_size=6))
def test_fast_reader_equals_grammar_parser(parts):
    text = "".join(s + sep for s, sep in parts)
    assert read_text(text) == read_text_lalr(text)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="()'\" ab1.;\n\\", max_size=30))
def test_any_text_reads_or_fails_with_a_located_error(text):
    try:
        fast = read_text(text)
    except CompileError as exc:
        (d,) = exc.diagnostics()
        assert d.pos is not None and d.pos.line >= 1
        with pytest.raises(CompileError):
            read_text_lalr(text)
    else:
        assert fast == read_text_lalr(text)
