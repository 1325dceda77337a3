"""The batch readers' fast path (one match per column) against the cell-by-cell parse
it stands in for: the same doubles, and the same cells refused."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robosim_cli.cli.csv_rows import _all_numbers
from robosim_cli.numbers import parse_number

CELLS = [
    "1", " 2.5 ", "-3e2", ".5", "5.", "+1", "1_0", "nan", "inf", "", " ", "1e999",
    "0x1", "\u0661", "1 2", "\t4\t", "1e", "e1", "--1", "1.2.3", "\xa01", "1\xa0",
    "0.1", "-0", "1E+3", "7\r",
]  # fmt: skip


def _slow(column: list[str]) -> np.ndarray | None:
    values = [parse_number(c) for c in column]
    return None if any(v is None for v in values) else np.array(values, float)


def test_each_cell_alone():
    for cell in CELLS:
        fast = _all_numbers([[cell]], [0])
        slow = parse_number(cell)
        if fast is not None:
            assert slow is not None and fast[0, 0] == slow
        elif slow is not None:  # only blanks beyond ASCII's go the slow way
            assert cell.strip(" \t\r") != cell.strip()


@settings(max_examples=300, derandomize=True)
@given(st.lists(st.sampled_from(CELLS) | st.floats(allow_nan=False).map(repr), max_size=8))
def test_columns(column):
    fast = _all_numbers([[c] for c in column], [0])
    slow = _slow(column)
    if fast is not None:
        assert slow is not None and np.array_equal(fast[:, 0], slow)
    else:
        assert slow is None or any(c.strip(" \t\r") != c.strip() for c in column)
