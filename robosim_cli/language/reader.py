"""Stage 1: text -> syntax tree of s-expressions, every node with its position.

The parser is built from grammar/robosim.lark (shipped as `robosim_cli.grammar`).
The transformer runs inside the LALR parser, so no intermediate parse tree is
built: this keeps a 10,000-object program fast to read.
"""

from __future__ import annotations

import re
import sys
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Union

from ..errors import CompileError, InputError, Pos, error, remember_source
from .record import FrozenRecord

if TYPE_CHECKING:  # parens.py is for syntax errors: imported when one is said
    from .parens import Token


# The syntax tree's nodes: plain classes (language/record.py), made by the thousand.
class Num(FrozenRecord):
    __slots__ = FIELDS = ("value", "pos")

    def __init__(self, value: int | float, pos: Pos) -> None:
        self.value = value
        self.pos = pos


class Str(FrozenRecord):
    __slots__ = FIELDS = ("value", "pos")

    def __init__(self, value: str, pos: Pos) -> None:
        self.value = value
        self.pos = pos


class Sym(FrozenRecord):
    __slots__ = FIELDS = ("name", "pos")

    def __init__(self, name: str, pos: Pos) -> None:
        self.name = name
        self.pos = pos


class Lst(FrozenRecord):
    __slots__ = FIELDS = ("items", "pos")

    def __init__(self, items: tuple[Node, ...], pos: Pos) -> None:
        self.items = items
        self.pos = pos


Node = Union[Num, Str, Sym, Lst]

_ESCAPES = {"n": "\n", "t": "\t", '"': '"', "\\": "\\", "r": "\r"}
_ESCAPE_RE = re.compile(r"\\(.)", re.S)


def _unescape(body: str) -> str:
    return _ESCAPE_RE.sub(lambda m: _ESCAPES.get(m.group(1), m.group(1)), body)


NUMBER_LIMIT = sys.float_info.max  # beyond a double every later step would overflow


def number_node(text: str, pos: Pos) -> Num:
    """A number literal; one too large for a double is an error at the literal."""
    try:
        value: int | float = int(text)
    except ValueError:
        value = float(text)
    if abs(value) > NUMBER_LIMIT:  # 1e400 reads as inf; 400-digit integers do not fit
        shown = text if len(text) <= 24 else f"{text[:12]}...{text[-6:]} ({len(text)} characters)"
        message = f"number {shown} is too large (the limit is about 1e308)"
        raise CompileError([error(message, pos)])
    return Num(value, pos)


def grammar_text() -> str:
    from importlib import resources

    return resources.files("robosim_cli.grammar").joinpath("robosim.lark").read_text("utf-8")


@lru_cache(maxsize=1)
def _parser():
    import lark

    class _ToNodes(lark.Transformer):
        # `self.file` is set per parse; lark calls these at each reduction.
        file = "<input>"

        def _pos(self, tok) -> Pos:
            return Pos(self.file, tok.line, tok.column)

        def start(self, items):
            return items

        def number(self, items):
            (tok,) = items
            return number_node(str(tok), self._pos(tok))

        def string(self, items):
            (tok,) = items
            return Str(_unescape(str(tok)[1:-1]), self._pos(tok))

        def symbol(self, items):
            (tok,) = items
            return Sym(str(tok), self._pos(tok))

        def list(self, items):
            return Lst(tuple(items[1:-1]), self._pos(items[0]))

        def quoted(self, items):
            quote, datum = items
            pos = self._pos(quote)
            return Lst((Sym("quote", pos), datum), pos)

    transformer = _ToNodes()
    parser = lark.Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        transformer=transformer,
        maybe_placeholders=False,
    )
    return parser, transformer


def read_text(text: str, file: str = "<input>") -> list[Node]:
    """Parse a program's text into its top-level forms.

    A fast scanner built from the grammar's own terminals reads well-formed
    text; anything it does not accept is parsed again by the LALR parser, so
    every syntax error is the grammar's (tests check both agree).
    """
    remember_source(file, text)
    forms = _read_lines(text, file)
    if forms is None:  # a string over several lines, or text the grammar refuses
        forms = _fast_read(text, file)
    if forms is None:
        forms = read_text_lalr(text, file)
    return forms


def read_text_lalr(text: str, file: str = "<input>") -> list[Node]:
    """Parse with the LALR parser generated from grammar/robosim.lark."""
    import lark

    parser, transformer = _parser()
    transformer.file = file
    try:
        return parser.parse(text)
    except lark.exceptions.UnexpectedInput as exc:
        raise CompileError([_syntax_error(exc, text, file)]) from exc


# The grammar's terminals as one pattern, a group per terminal in lark's lexer order
# (priority, then width): what `_scanner_from_grammar` builds from grammar/robosim.lark,
# written out so that reading a program never builds lark's parser (about a tenth of a
# second); tests/test_compile_speed.py checks the two are the same.
TERMINALS = (
    r"""(?P<NUMBER>[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?(?![^\s()'";]))"""
    r"""|(?P<STRING>"(\\.|[^"\\])*")"""
    "|(?P<WS>(?:[ \t\x0c\r\n])+)"  # lark writes the characters themselves
    r"""|(?P<SYMBOL>[^\s()'";]+)"""
    "|(?P<COMMENT>;[^\n]*)"
    r"""|(?P<LPAR>\()|(?P<QUOTE>')|(?P<RPAR>\))|(?P<_BAD>.)"""
)
IGNORED = frozenset({"WS", "COMMENT"})


@lru_cache(maxsize=1)
def _scanner() -> tuple[re.Pattern, frozenset[str]]:
    """One regular expression with a group per terminal, in lark's lexer order."""
    return re.compile(TERMINALS), IGNORED


def _scanner_from_grammar() -> tuple[str, frozenset[str]]:
    """The scanner's pattern as lark's terminals of the grammar give it."""
    parser, _ = _parser()
    terminals = sorted(
        parser.terminals,
        key=lambda t: (-t.priority, -t.pattern.max_width, -len(t.pattern.value), t.name),
    )
    groups = [f"(?P<{t.name}>{t.pattern.to_regexp()})" for t in terminals]
    groups.append("(?P<_BAD>.)")
    return "|".join(groups), frozenset(parser.ignore_tokens)


def layout_tokens(text: str) -> list[Token]:
    """Every token of `text` with where it starts and ends, as the scanner reads it
    (comments and white space left out): what parens.py reads the layout from."""
    from .parens import Token

    pattern, ignored = _scanner()
    out: list[Token] = []
    line, line_start = 1, 0
    for m in pattern.finditer(text):
        kind, start, chunk = m.lastgroup, m.start(), m.group()
        first = (line, start - line_start + 1)
        if "\n" in chunk:
            line += chunk.count("\n")
            line_start = start + chunk.rindex("\n") + 1
        if kind not in ignored:
            shown = {"LPAR": "(", "RPAR": ")"}.get(kind or "", "atom")
            out.append(Token(shown, *first, line, m.end() - line_start + 1))
    return out


# A token of one line (no newline in it), after the white space before it. Groups:
# 1 (, 2 ), 3 NUMBER, 4 SYMBOL, 5 ', 6 STRING, 7 a comment (the rest of the line),
# 8 anything else but that white space (no token starts with it, so none can match
# inside it). The same terminals as TERMINALS, NUMBER before SYMBOL; a string that goes
# on to the next line is no STRING here: it is group 8, and `_fast_read` reads the text.
_LINE_TOKEN = re.compile(
    "[ \t\x0c\r]*(?:(\\()|(\\))"
    r"""|([+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?(?![^\s()'";]))"""
    r"""|([^\s()'";]+)|(')|("(?:\\.|[^"\\])*")|(;)|([^ \t\x0c\r]))"""
)


def _read_lines(text: str, file: str) -> list[Node] | None:
    """`_fast_read` line by line (the hot path: a 10,000-object program is read in a
    few hundredths of a second); None where `_fast_read` is needed instead."""
    stack: list[list] = [[]]
    opened: list[Pos] = []
    quotes: list[int] = []  # stack depth at which a quote waits for its datum
    for line, chars in enumerate(text.split("\n"), 1):
        for m in _LINE_TOKEN.finditer(chars):
            kind = m.lastindex
            if kind == 1:
                stack.append([])
                opened.append(Pos(file, line, m.start(1) + 1))
                continue
            if kind == 2:
                if len(stack) == 1 or (quotes and quotes[-1] == len(stack)):
                    return None
                node: Node = Lst(tuple(stack.pop()), opened.pop())
            elif kind == 3:
                node = number_node(m.group(3), Pos(file, line, m.start(3) + 1))
            elif kind == 4:
                node = Sym(m.group(4), Pos(file, line, m.start(4) + 1))
            elif kind == 5:
                pos = Pos(file, line, m.start(5) + 1)
                stack.append([Sym("quote", pos)])
                opened.append(pos)
                quotes.append(len(stack))
                continue
            elif kind == 6:
                node = Str(_unescape(m.group(6)[1:-1]), Pos(file, line, m.start(6) + 1))
            elif kind == 7:
                break
            else:
                return None
            _add(node, stack, opened, quotes)
    return _finished(stack)


def _add(node: Node, stack: list[list], opened: list[Pos], quotes: list[int]) -> None:
    """A completed datum into the list being read, after it closes every quote waiting
    directly on it (the fast readers' one way to add a datum)."""
    while quotes and quotes[-1] == len(stack):
        quotes.pop()
        stack[-1].append(node)
        node = Lst(tuple(stack.pop()), opened.pop())
    stack[-1].append(node)


def _finished(stack: list[list]) -> list[Node] | None:
    """The forms read, or None when a list was never closed."""
    return stack[0] if len(stack) == 1 else None


def _fast_read(text: str, file: str) -> list[Node] | None:
    """Forms of well-formed text, or None to let the LALR parser report the error."""
    pattern, ignored = _scanner()
    stack: list[list] = [[]]
    opened: list[Pos] = []
    quotes: list[int] = []  # stack depth at which a quote waits for its datum
    line, line_start = 1, 0
    for m in pattern.finditer(text):
        kind = m.lastgroup
        start = m.start()
        if kind in ignored:
            chunk = m.group()
            if "\n" in chunk:
                line += chunk.count("\n")
                line_start = start + chunk.rindex("\n") + 1
            continue
        pos = Pos(file, line, start - line_start + 1)
        if kind == "LPAR":
            stack.append([])
            opened.append(pos)
            continue
        if kind == "QUOTE":
            stack.append([Sym("quote", pos)])
            opened.append(pos)
            quotes.append(len(stack))
            continue
        tok = m.group()
        if kind == "RPAR":
            if len(stack) == 1 or (quotes and quotes[-1] == len(stack)):
                return None
            node: Node = Lst(tuple(stack.pop()), opened.pop())
        elif kind == "NUMBER":
            node = number_node(tok, pos)
        elif kind == "SYMBOL":
            node = Sym(tok, pos)
        elif kind == "STRING":
            node = Str(_unescape(tok[1:-1]), pos)
            if "\n" in tok:
                line += tok.count("\n")
                line_start = start + tok.rindex("\n") + 1
        else:
            return None
        _add(node, stack, opened, quotes)
    return _finished(stack)


class MissingFileError(InputError):
    """A program file that does not exist (an include says the paths it tried)."""


def read_file(path: Path) -> list[Node]:
    if "\0" in str(path):
        raise InputError(f"{str(path)!r} cannot be a file name (it holds a NUL byte)")
    try:
        if path.is_dir():
            raise InputError("this is a directory, not a program", Pos.of_file(str(path)))
        if path.exists() and not path.is_file():  # a device or a pipe could block forever
            raise InputError("this is not a regular file", Pos.of_file(str(path)))
    except OSError as exc:  # a name the file system refuses (too long, ...)
        raise InputError(f"cannot read this file: {exc.strerror}", Pos.of_file(str(path))) from exc
    try:
        # utf-8-sig: a byte-order mark that some Windows editors write is not a character
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError as exc:
        raise MissingFileError("no such file", Pos.of_file(str(path))) from exc
    except IsADirectoryError as exc:
        raise InputError("this is a directory, not a program", Pos.of_file(str(path))) from exc
    except UnicodeDecodeError as exc:
        raise CompileError([_not_utf8(path, exc)]) from exc
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from exc
    return read_text(text, str(path))


def _not_utf8(path: Path, exc: UnicodeDecodeError):
    """The first byte that is not UTF-8, at its line and column."""
    data = exc.object if isinstance(exc.object, bytes) else b""
    before = data[: exc.start]
    line = before.count(b"\n") + 1
    start = before.rfind(b"\n") + 1
    col = len(before[start:].decode("utf-8", "replace")) + 1
    text = data.decode("utf-8", "replace")
    remember_source(str(path), text)
    byte = data[exc.start : exc.start + 1].hex() or "?"
    return error(f"not UTF-8 text: byte 0x{byte} ({exc.reason})", Pos(str(path), line, col))


def _syntax_error(exc, text: str, file: str):
    import lark

    from .parens import extra_close, never_closed

    line, col = getattr(exc, "line", 0), getattr(exc, "column", 0)
    if isinstance(exc, lark.exceptions.UnexpectedEOF) or line in (0, -1):
        unclosed = never_closed(text, layout_tokens(text), file)
        return unclosed or error("unexpected end of file", _end_pos(text, file))
    pos = Pos(file, line, col)
    if isinstance(exc, lark.exceptions.UnexpectedCharacters):
        char = exc.char
        if char == '"':
            return error("unterminated string", pos)
        return error(f"unexpected character {char!r}", pos)
    token = getattr(exc, "token", None)
    if token is not None and token.type == "$END":
        unclosed = never_closed(text, layout_tokens(text), file)
        if unclosed is not None:
            return unclosed
    if token is not None and token.type == "RPAR":
        notes = [n for n in [extra_close(layout_tokens(text), file, line, col)] if n is not None]
        return error("unexpected ')' with no matching '('", pos, *notes)
    if token is not None and token.type == "QUOTE" or str(token) == "'":
        return error("quote must be followed by a value", pos)
    return error(f"unexpected {str(token)!r}", pos)


def _end_pos(text: str, file: str) -> Pos:
    lines = text.split("\n")
    return Pos(file, len(lines), len(lines[-1]) + 1)


TEXT_CHARS = 240  # a datum quoted in a message is cut here, with "..."


def to_text(node: Node, max_chars: int | None = TEXT_CHARS) -> str:
    """Print a node back as source (used by `show` and in messages); iterative, and
    cut after `max_chars` characters (None: in full)."""
    out: list[str] = []
    length = 0
    stack: list[Node | str] = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, str):
            piece = n
        elif isinstance(n, Num):
            piece = repr(n.value)
        elif isinstance(n, Str):
            piece = '"' + n.value.replace("\\", "\\\\").replace('"', '\\"') + '"'
        elif isinstance(n, Sym):
            piece = n.name
        else:
            items = n.items
            quote = items[0] if len(items) == 2 else None
            if isinstance(quote, Sym) and quote.name == "quote" and quote.pos == n.pos:
                stack.append(items[1])
                piece = "'"
            else:
                stack.append(")")
                for k in range(len(items) - 1, -1, -1):
                    stack.append(items[k])
                    if k:
                        stack.append(" ")
                piece = "("
        out.append(piece)
        length += len(piece)
        if max_chars is not None and length > max_chars:
            return "".join(out)[:max_chars] + "..."
    return "".join(out)
