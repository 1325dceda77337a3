"""Text of the URDF's XML: numbers as the shortest text that reads back the same,
remembered (a chain writes the same few numbers), and attribute values quoted."""

from __future__ import annotations

import re

from ..numbers import num as _plain_num

_NUMBERS: dict[float, str] = {}  # num's texts: a chain writes the same few numbers


def num(x: float) -> str:
    """numbers.num, remembered (the same text for the same value)."""
    text = _NUMBERS.get(x)
    if text is None:
        text = _plain_num(x)
        if len(_NUMBERS) < 100_000 and x == x:  # NaN is never found again
            _NUMBERS[x] = text
    return text


def vec(v) -> str:
    return " ".join([num(c) for c in v])


_PLAIN = re.compile(r"[^&<>\"\n\r\t]*")  # what xml.sax.saxutils.quoteattr leaves as it is


def quoteattr(text: str) -> str:
    """xml.sax.saxutils.quoteattr, without its import (urllib's) for the plain names
    of nearly every robot."""
    if _PLAIN.fullmatch(text):
        return f'"{text}"'
    from xml.sax.saxutils import quoteattr as quote

    return quote(text)
