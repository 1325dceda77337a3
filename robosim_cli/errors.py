"""Diagnostics and the one exception family of robosim.

Every stage reports problems as `Diagnostic`s with a source position; the CLI is
the only place that prints them (see `cli.main`). Exit codes follow click:
1 for bad input, 2 for usage.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True, slots=True)
class Pos:
    """A place in a source file: 1-based line and column."""

    file: str
    line: int
    col: int

    def __str__(self) -> str:
        if self.line <= 0:  # the file as a whole
            return self.file
        return f"{self.file}:{self.line}:{self.col}"

    @staticmethod
    def of_file(file: str) -> Pos:
        """A program-wide place: FILE, no line."""
        return Pos(file, 0, 0)


@dataclass(frozen=True)
class Note:
    pos: Pos | None
    message: str


@dataclass(frozen=True)
class Diagnostic:
    severity: str  # "error" or "warning"
    message: str
    pos: Pos | None = None
    notes: tuple[Note, ...] = ()
    # "units" for a number that looks like the wrong unit (check --no-unit-warnings)
    kind: str = ""


def error(message: str, pos: Pos | None, *notes: Note) -> Diagnostic:
    return Diagnostic("error", message, pos, tuple(notes))


def warning(message: str, pos: Pos | None, *notes: Note) -> Diagnostic:
    return Diagnostic("warning", message, pos, tuple(notes))


class RobosimError(Exception):
    """Base of every error robosim reports to a user; carries its exit code."""

    exit_code = 1

    def __init__(self, message: str, pos: Pos | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.pos = pos  # where: a file (Pos.of_file) or a line of it, when one is known

    def diagnostics(self) -> list[Diagnostic]:
        return [Diagnostic("error", self.message, self.pos)]


class CompileError(RobosimError):
    """One or more located diagnostics from a stage of the pipeline."""

    def __init__(self, diagnostics: Sequence[Diagnostic]) -> None:
        self._diagnostics = list(diagnostics)
        errors = [d for d in self._diagnostics if d.severity == "error"]
        first = errors[0] if errors else self._diagnostics[0]
        super().__init__(first.message)

    def diagnostics(self) -> list[Diagnostic]:
        return self._diagnostics


class InputError(RobosimError):
    """Bad input without a source position (missing file, unwritable output...)."""


class Diagnostics:
    """Collects independent diagnostics so a stage can report them together."""

    def __init__(self) -> None:
        self.items: list[Diagnostic] = []

    def add(self, diagnostic: Diagnostic) -> None:
        self.items.append(diagnostic)

    def extend(self, diagnostics: Iterable[Diagnostic]) -> None:
        self.items.extend(diagnostics)

    @property
    def has_errors(self) -> bool:
        return any(d.severity == "error" for d in self.items)

    def raise_if_errors(self) -> None:
        if self.has_errors:
            raise CompileError(self.items)

    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "warning"]


MAX_CANDIDATES = 400  # names compared per suggestion, the most alike by length first
_HINT_BUDGET = [20_000]  # suggestions per process: thousands of bad names stay fast


def close_matches(name: str, candidates: Iterable[str], n: int = 1) -> list[str]:
    """The candidates most like `name`, best first: names that extend it or that it
    extends (`cyl` for `cylinder`), then difflib's closest. Bounded work: at most
    MAX_CANDIDATES compared, and a budget of suggestions per process."""
    import difflib  # here: only a misspelt name pays for it

    if not name or _HINT_BUDGET[0] <= 0:
        return []
    _HINT_BUDGET[0] -= 1
    pool = [c for c in dict.fromkeys(candidates) if c != name]
    prefixed = sorted(
        (c for c in pool if c.startswith(name) or (len(c) >= 3 and name.startswith(c))),
        key=lambda c: (abs(len(c) - len(name)), c),
    )
    if len(pool) > MAX_CANDIDATES:
        pool = sorted(pool, key=lambda c: abs(len(c) - len(name)))[:MAX_CANDIDATES]
    close = difflib.get_close_matches(name, pool, n=n, cutoff=0.6)
    return list(dict.fromkeys(prefixed + close))[:n]


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest candidate, or ''."""
    close = close_matches(name, candidates)
    return f" (did you mean '{close[0]}'?)" if close else ""


def by_closeness(name: str, candidates: Iterable[str]) -> list[str]:
    """Candidates with the closest matches to `name` first, the rest in order."""
    import difflib

    candidates = list(candidates)
    if not candidates:  # difflib refuses n=0
        return []
    close = difflib.get_close_matches(name, candidates, n=len(candidates), cutoff=0.0)
    # 'ur5' should offer 'ur5_robot' before 'ur3': names it starts first.
    return [c for c in close if c.startswith(name)] + [c for c in close if not c.startswith(name)]


# -- formatting ---------------------------------------------------------------

_source_cache: dict[str, list[str]] = {}


def _lines(text: str) -> list[str]:
    """Lines as the reader counts them: text read in Python's universal-newline mode
    ends lines at \n only (str.splitlines would also break at form feeds, vertical
    tabs, U+0085, U+2028..., which the reader does not count)."""
    return text.split("\n")


def remember_source(file: str, text: str) -> None:
    """Keep a file's text so diagnostics can quote its lines."""
    _source_cache[file] = _lines(text)


MAX_QUOTED_FILE = 64 * 2**20  # a file this large is not read again to quote a line


def _source_line(pos: Pos) -> str | None:
    if pos.line <= 0:  # the file as a whole: nothing to quote (and never read /dev/zero)
        return None
    lines = _source_cache.get(pos.file)
    if lines is None:
        path = Path(pos.file)
        try:
            if not path.is_file() or path.stat().st_size > MAX_QUOTED_FILE:
                return None
            lines = _lines(path.read_text(encoding="utf-8-sig"))
        except (OSError, UnicodeDecodeError, ValueError):
            return None
        _source_cache[pos.file] = lines
    if 1 <= pos.line <= len(lines):
        return lines[pos.line - 1]
    return None


def _located(severity: str, message: str, pos: Pos | None) -> list[str]:
    message = visible(message)
    if pos is None:
        return [f"{severity}: {message}"]
    out = [f"{visible(str(pos))}: {severity}: {message}"]
    line = _source_line(pos)
    if line is not None:
        start = 0
        if len(line) > MAX_QUOTED:  # quote a window around the column, not 10,000 characters
            start = max(0, pos.col - 1 - MAX_QUOTED // 2)
            line = ("..." if start else "") + line[start : start + MAX_QUOTED] + "..."
            start -= 3 if start else 0
        before = line[: pos.col - 1 - start]
        out += [f"  {visible(line)}", f"  {_caret_pad(visible(before))}^"]
    return out


MAX_QUOTED = 120


def has_control(text: str) -> bool:
    """Whether `text` holds an ASCII control character (a tab, a newline, ESC, DEL),
    which no program name may hold."""
    return any(ord(c) < 32 or ord(c) == 127 for c in text)


def escaped(text: str) -> str:
    """`text` with every non-ASCII or control character as a Python escape."""
    return text.encode("unicode_escape").decode("ascii")


def visible(text: str) -> str:
    """Characters a terminal would not show as themselves written as escapes:
    control characters (an ESC that would recolour the terminal, a carriage return
    that would overwrite the line), format characters (a right-to-left override
    that would reorder it, zero-width spaces, byte-order marks), line and paragraph
    separators: \\xNN, or \\uNNNN above U+00FF. Tabs stay tabs."""
    if text.isprintable():
        return text
    return "".join(c if c == "\t" or c.isprintable() else _escape(c) for c in text)


def _escape(c: str) -> str:
    code = ord(c)
    if code <= 0xFF:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"


def _caret_pad(text: str) -> str:
    """Blank space as wide as `text` on a terminal: tabs stay tabs, wide (CJK)
    characters take two columns, combining marks none."""
    import unicodedata

    def width(c: str) -> str:
        if c == "\t":
            return "\t"
        if unicodedata.combining(c):
            return ""
        return "  " if unicodedata.east_asian_width(c) in "WF" else " "

    return "".join(width(c) for c in text)


def format_diagnostic(d: Diagnostic) -> str:
    out = _located(d.severity, d.message, d.pos)
    for note in d.notes:
        out += _located("note", note.message, note.pos)
    return "\n".join(out)


class UnknownNameError(InputError):
    """A joint, frame or robot name that does not exist; lists the valid ones."""

    def __init__(self, kind: str, name: str, valid: Iterable[str], hint: str = "") -> None:
        self.kind, self.name = kind, name
        self.valid = by_closeness(name, valid)
        suggested = close_matches(name, self.valid)
        if suggested:  # the suggestion heads the list 'closest first', as it says
            self.valid.remove(suggested[0])
            self.valid.insert(0, suggested[0])
        shown = self.valid[:12]
        more = (
            f", ... ({len(self.valid) - len(shown)} more)" if len(self.valid) > len(shown) else ""
        )
        if shown:
            listing = f"; valid {kind}s, closest first: {', '.join(shown)}{more}"
        else:
            listing = f"; the robot has no {kind}s that take a value" if kind == "joint" else ""
        hinted = f" (did you mean '{suggested[0]}'?)" if suggested else ""
        super().__init__(f"unknown {kind} '{name}'{hinted}{listing}{hint}")


class JointValueError(InputError):
    """A joint value that cannot be used: out of limits, for a fixed joint, not a number."""

    def __init__(
        self,
        message: str,
        joint: str,
        value: float | str | None = None,
        limits: tuple[float, float] | None = None,
        pos: Pos | None = None,
    ) -> None:
        super().__init__(message, pos)
        self.joint, self.value, self.limits = joint, value, limits


class LoopError(InputError):
    """A closed loop that cannot close (at home, or at the driven values asked for),
    or whose driven joints do not match its degrees of freedom."""

    def __init__(
        self,
        message: str,
        closure: str,
        gap: float | None = None,
        driven: dict[str, float] | None = None,
        pos: Pos | None = None,
    ) -> None:
        super().__init__(message, pos)
        self.closure, self.gap, self.driven = closure, gap, dict(driven or {})


class SourceError(InputError):
    """A robot source (program, URDF file, bundled name) that cannot be loaded."""


class UrdfLoadError(SourceError):
    """Pinocchio refuses a URDF; `reason` is what its parser said."""

    def __init__(self, source: str, reason: str) -> None:
        super().__init__(f"{source}: Pinocchio cannot load this URDF: {reason}")
        self.source, self.reason = source, reason
