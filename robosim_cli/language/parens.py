"""Where a missing ')' most likely belongs, read from the indentation.

The LALR parser only knows that a '(' is still open when the file ends. As
Python's and rustc's parsers do, the layout says more: a later line that starts
at or left of an open '(' (a new top-level form, or a sibling slot) is where
that '(''s body ended, so its ')' belongs at the end of the code before that
line. Strings and comments are skipped, so parentheses inside them count for
nothing, and a line that starts inside a string has no indentation.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import NamedTuple

from ..errors import Diagnostic, Note, Pos, error


class Token(NamedTuple):
    """A token as the reader's scanner finds it (see reader.layout_tokens)."""

    kind: str  # "(", ")" or "atom" (a symbol, number, string or quote)
    line: int
    col: int
    end_line: int
    end_col: int  # the column just after its last character


@dataclass(frozen=True, slots=True)
class MissingClose:
    """The '(' left open, and where its ')' probably belongs (None: the file just
    ends, and the layout says nothing)."""

    opened: tuple[int, int]
    after: tuple[int, int] | None = None  # line and column where the ')' goes
    returns: tuple[int, int] | None = None  # the line whose indentation ends the body


class _Layout:
    """A walk over the tokens that keeps the open '('s, each with the column its
    body must stay right of, and says which tokens start their line."""

    def __init__(
        self, tokens: list[Token], start: int = 0, stack: list[tuple[Token, int]] | None = None
    ) -> None:
        self.tokens, self.start = tokens, start  # start: a token that starts its line
        self.stack: list[tuple[Token, int]] = stack or []  # an open '(' and its body's bound
        self.closed: tuple[int, Token, int] | None = None  # the last ')': index, '(', bound

    def walk(self) -> Iterator[tuple[int, Token, bool]]:
        """(index, token, whether it starts its line), before the token is applied."""
        tokens, line_indent = self.tokens, {}
        spanning = 0  # the last line a multi-line string reaches
        for k in range(self.start, len(tokens)):
            tok = tokens[k]
            first = tok.line not in line_indent and tok.line > spanning
            if first:
                line_indent[tok.line] = tok.col
            yield k, tok, first
            if tok.end_line > tok.line:  # the lines after a string's first start inside it
                spanning = tok.end_line
            if tok.kind == "(":
                ends_line = k + 1 == len(tokens) or tokens[k + 1].line > tok.line
                # a '(' that ends its line holds a body indented from its line, not from it
                bound = line_indent.get(tok.line, tok.col) if ends_line else tok.col
                self.stack.append((tok, bound))
            elif tok.kind == ")" and self.stack:
                opened, bound = self.stack.pop()
                self.closed = (k, opened, bound)


MAX_TRIED = 16  # places tried for a missing ')' at most, the first ones


def _ends_body(tok: Token, first: bool, stack: list[tuple[Token, int]]) -> bool:
    """Whether `tok` starts a line at or left of the innermost open '(''s bound."""
    return first and bool(stack) and tok.kind != ")" and tok.col <= stack[-1][1]


class _Fits:
    """Whether the tokens from a place, read with some '('s open, close every one of
    them, with no ')' left over and no later line that leaves an open '(' by its
    indentation. Two reads that reach the start of the same line with the same '('s
    open read the same from there: what a line start gives is remembered, so all
    the places tried read the file about once."""

    def __init__(self, tokens: list[Token]) -> None:
        self.tokens = tokens
        self.rest: dict[tuple[int, tuple[int, ...]], bool] = {}  # (line start, open) -> fits

    def __call__(self, k: int, stack: list[tuple[Token, int]]) -> bool:
        tokens, passed = self.tokens, []  # the line starts read on the way
        layout, result = _Layout(tokens, k, stack), None
        for i, tok, first in layout.walk():
            if first and i > k:
                key = (i, tuple(id(t) for t, _ in layout.stack))
                if key in self.rest:
                    result = self.rest[key]
                    break
                passed.append(key)
            if _ends_body(tok, first, layout.stack) or (tok.kind == ")" and not layout.stack):
                result = False
                break
        if result is None:
            result = not layout.stack
        self.rest.update(dict.fromkeys(passed, result))
        return result


def missing_close(tokens: list[Token]) -> MissingClose | None:
    """The '(' whose ')' is missing, by the indentation, or None when every '('
    is closed. Each line that starts at or left of the innermost open '(' is a
    place its ')' may be missing; the first place where a ')' makes the rest of
    the file fit (every '(' closed, no later line left of an open '(') is the
    guess. A line can also continue a list left of its '(' (a '(' closed on that
    line or later), so the first such line is not always the place. When no
    place fits, the guess is for the innermost '(' still open when the file ends:
    the first line that returns to it, if any."""
    layout = _Layout(tokens)
    stack = layout.stack
    places: list[tuple[int, list[tuple[Token, int]]]] = []  # a line start, the '('s open
    for k, tok, first in layout.walk():
        if _ends_body(tok, first, stack):
            places.append((k, stack.copy()))
        if tok.kind == ")" and len(stack) == 1:  # the form ends: no place inside it holds
            places.clear()
    if not stack:
        return None
    fits = _Fits(tokens)
    fitting = (p for p in places[:MAX_TRIED] if fits(p[0], p[1][:-1]))
    innermost = stack[-1][0]
    found = next(fitting, None) or next((p for p in places if p[1][-1][0] == innermost), None)
    if found is None:
        return MissingClose((innermost.line, innermost.col))
    k, open_then = found
    opened, before, tok = open_then[-1][0], tokens[k - 1], tokens[k]
    return MissingClose(
        (opened.line, opened.col), (before.end_line, before.end_col), (tok.line, tok.col)
    )


def last_line(text: str) -> int:
    """The number of the file's last line (a final newline starts no line)."""
    return text.count("\n") + (0 if text.endswith("\n") or not text else 1)


def never_closed(text: str, tokens: list[Token], file: str) -> Diagnostic | None:
    """The error for a '(' that is never closed, with where its ')' probably
    belongs when the indentation says so; None when every '(' is closed."""
    found = missing_close(tokens)
    if found is None:
        return None
    pos = Pos(file, *found.opened)
    if found.after is None or found.returns is None:
        return error(f"'(' is never closed (the file ends at line {last_line(text)})", pos)
    line, col = found.returns
    message = (
        f"'(' is never closed; the ')' is probably missing at the end of line"
        f" {found.after[0]}, before line {line}, where the indentation returns to column {col}"
    )
    return error(message, pos, Note(Pos(file, *found.after), "the ')' probably belongs here"))


def extra_close(tokens: list[Token], file: str, line: int, col: int) -> Note | None:
    """For a ')' at `line`:`col` that closes nothing: the earlier ')' that is
    probably one too many, when the indentation says so. A ')' that ends a line
    and closes a '(' while the next line is indented further than that '(' (so
    inside it) closed it too early. Removing any ')' before the stray one gives it
    a '(' to close, so the last such ')' before it is the likely one."""
    layout = _Layout(tokens)
    guess: Note | None = None
    for k, tok, first in layout.walk():
        if (tok.line, tok.col) == (line, col):
            break
        closed = layout.closed
        if first and closed is not None and closed[0] == k - 1:
            _, opened, bound = closed
            if tok.kind != ")" and tok.col > bound:
                shut = tokens[k - 1]
                message = (
                    f"this ')' is probably one too many: it closes the '(' at"
                    f" {opened.line}:{opened.col}, but line {tok.line} is indented"
                    f" to column {tok.col}, inside that '('"
                )
                guess = Note(Pos(file, shut.line, shut.col), message)
    return guess
