"""Numbers as people type them and as robosim writes them.

Parsing: plain ASCII decimals only (Python's float() would also take '1_0' and
other scripts' digits). Writing: `num`/`vec` for URDF attributes, `fixed` for
aligned tables.
"""

from __future__ import annotations

import math
import re

# The range of lengths robosim draws and places (length units): beyond it, masses,
# inertias and float32 mesh files would overflow or lose every digit.
LENGTH_LIMIT = 1e9
MIN_SIZE = 1e-9  # the smallest extent, radius or height of a primitive; the smallest scale

NUMBER_RE = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def parse_number(text: str) -> float | None:
    """A finite number, or None."""
    text = text.strip()
    if not NUMBER_RE.fullmatch(text):
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def num(x: float) -> str:
    """A float in 15 significant digits (hides 0.1 - 0.09 noise), no '-0'."""
    if x == 0 or abs(x) < 1e-15:
        return "0"
    return format(float(x), ".15g")


def vec(v) -> str:
    return " ".join(num(c) for c in v)


def fixed_decimals(x: float, decimals: int) -> str:
    """`x` with a fixed number of decimals, never "-0.000"."""
    text = f"{x:.{decimals}f}"
    return text[1:] if text.startswith("-") and not text.strip("-0.") else text


def clean(x: float) -> float:
    """0.0 for rounding noise, so no "-0.000000" is printed."""
    return 0.0 if abs(x) < 5e-13 else x
