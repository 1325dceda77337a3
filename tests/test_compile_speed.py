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
