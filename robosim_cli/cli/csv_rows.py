"""The CSV files commands read (fk's and ik's --batch): the non-blank rows with
their line numbers, where a cell starts on its line, and the numbers of the
data rows with located errors."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import CompileError, Pos, error
from ..numbers import parse_number


def csv_rows(text: str) -> tuple[list[list[str]], list[int]]:
    """The rows that hold anything but blanks, and the line number of each."""
    rows = list(csv.reader(io.StringIO(text)))
    lines = [i + 1 for i, r in enumerate(rows) if any(c.strip() for c in r)]
    return [r for r in rows if any(c.strip() for c in r)], lines


def cell_column(row: Sequence[str], c: int) -> int:
    """The 1-based column on its line where cell `c` of a CSV row starts."""
    return sum(len(x) + 1 for x in row[:c]) + 1


def number_rows(
    path: Path,
    rows: Sequence[Sequence[str]],
    lines: Sequence[int],
    picks: Sequence[int],
    width: int,
    noun: str,
) -> np.ndarray:
    """The cells `picks` of every data row (after the header) as numbers. A row of
    other than `width` cells ('the header names 3 columns': `noun`), or a cell that
    is not a finite number, is an error at its line and column."""
    data = rows[1:]
    if all(len(row) == width for row in data):
        fast = _all_numbers(data, picks)
        if fast is not None:
            return fast
    values = np.empty((len(rows) - 1, len(picks)))
    for r, (row, line) in enumerate(zip(data, lines[1:])):
        if len(row) != width:
            message = f"row has {len(row)} values, the header names {width} {noun}"
            raise CompileError([error(message, Pos(str(path), line, 1))])
        for k, c in enumerate(picks):
            value = parse_number(row[c])
            if value is None:
                message = f"{row[c].strip()!r} is not a finite number"
                raise CompileError([error(message, Pos(str(path), line, cell_column(row, c)))])
            values[r, k] = value
    return values


# What a plain decimal is made of (numbers.parse_number's, with the blanks around it):
# in this alphabet float() takes exactly what parse_number does ("nan", "inf", "1_0"
# and other scripts' digits need other characters).
_DECIMAL_CHARS = str.maketrans("", "", "0123456789+-.eE \t\r\f\v")


def _all_numbers(data: Sequence[Sequence[str]], picks: Sequence[int]) -> np.ndarray | None:
    """The picked cells as numbers when every one is a finite plain decimal, the same
    doubles parse_number gives (float() of the same text); None otherwise, and the
    caller finds the first bad cell."""
    values = np.empty((len(data), len(picks)))
    for k, c in enumerate(picks):
        cells = [row[c] for row in data]
        if "".join(cells).translate(_DECIMAL_CHARS):  # a character no decimal has
            return None
        try:
            values[:, k] = [float(cell) for cell in cells]
        except ValueError:  # "1e", "1.2.3", "", "1 2": the caller says where
            return None
    if not np.isfinite(values).all():  # 1e999
        return None
    return values
