"""Numbers as people type them and as robosim writes them.

Parsing: plain ASCII decimals only (Python's float() would also take '1_0' and
other scripts' digits). Writing: `num`/`vec` give every number in the shortest
form that reads back to the same double (URDF attributes); `fixed_decimals` is
for aligned tables.
"""

from __future__ import annotations

import math
import re

# The range of lengths robosim draws and places (length units): beyond it, masses,
# inertias and float32 mesh files would overflow or lose every digit.
LENGTH_LIMIT = 1e9
MIN_SIZE = 1e-9  # the smallest extent, radius or height of a primitive; the smallest scale

NUMBER_RE = re.compile(
    r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?"
)  # no two parts share digits


def parse_number(text: str) -> float | None:
    """A finite number, or None."""
    text = text.strip()
    if not NUMBER_RE.fullmatch(text):
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def num(x: float) -> str:
    """The shortest text that reads back to the same double (Python's repr), without a
    trailing ".0"; "0" for both zeros."""
    x = float(x)
    if x == 0:
        return "0"
    text = repr(x)
    return text[:-2] if text.endswith(".0") else text


def vec(v) -> str:
    return " ".join(num(c) for c in v)


def fixed_decimals(x: float, decimals: int) -> str:
    """`x` with a fixed number of decimals, never "-0.000"."""
    text = f"{x:.{decimals}f}"
    return text[1:] if text.startswith("-") and not text.strip("-0.") else text


def clean(x: float) -> float:
    """0.0 for rounding noise, so no "-0.000000" is printed."""
    return 0.0 if abs(x) < 5e-13 else x


def counted(n: int, noun: str, many: str | None = None) -> str:
    """'1 link', '2 links' ('1 body', '3 bodies' with `many`)."""
    return f"{n} {noun if n == 1 else many or noun + 's'}"
