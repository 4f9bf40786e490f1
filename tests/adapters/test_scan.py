"""The two readers of :mod:`mrscore.adapters._scan` (numpy's ``loadtxt`` for regular tables,
the compiled scanner for everything) give the same rows and line numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrscore.adapters import _scan
from mrscore.adapters._scan import ScanResult, scan_numbers


def compiled(buf: bytes, ncols: int, comma: bool) -> ScanResult:
    """The compiled scanner alone, with the fields it leaves to Python converted."""
    monkey = pytest.MonkeyPatch()
    monkey.setattr(_scan, "_bytes_read", _scan.NUMBA_AFTER_BYTES)
    try:
        result = scan_numbers(buf, start=0, ncols=ncols, comma=comma)
    finally:
        monkey.undo()
    for row, col, start, end in result.slow:
        result.values[row, col] = float(buf[start:end])
    return result


REGULAR = [
    (b"# timestamp x y\n1 2\n3 4\n", 2, False),
    (b"1\t2\r\n3  4\r\n", 2, False),
    (b"1 2 # a comment ends a row\n3 4", 2, False),
    (b"nan inf\n-1e3 +5\n0.1000000000000000055511151231257827 7\n", 2, False),
    (b"1, 2\n3 ,4\n", 2, True),
    (b"\n\n# two blank lines and a comment first\n5 6 7\n", 3, False),
]
IRREGULAR = [
    (b"1 2\n\n3 4\n", 2, False),  # a blank line between rows
    (b"1 2\n# a comment between rows\n3 4\n", 2, False),
    (b"1 2\n3\n", 2, False),  # a short row
    (b"1 x\n", 2, False),  # not a number
    (b"1_0 2\n", 2, False),  # Python's float takes it, loadtxt does not
    (b"1 2 3\n4 5 6\n", 2, False),  # every row too wide
    (b"1 2\n3 4\n", 2, True),  # blanks, not commas, in a CSV
    (b"# only a header\n", 2, False),
]


@pytest.mark.parametrize(("buf", "ncols", "comma"), REGULAR)
def test_regular_tables_are_read_by_loadtxt_like_the_scanner(
    buf: bytes, ncols: int, comma: bool
) -> None:
    fast = _scan._scan_regular(buf, 0, ncols, comma)
    assert fast is not None
    ref = compiled(buf, ncols, comma)
    assert ref.bad_line == 0 and fast.bad_line == 0
    assert np.array_equal(fast.values, ref.values, equal_nan=True)
    assert np.array_equal(fast.line_numbers, ref.line_numbers)
    assert fast.values.flags.writeable


@pytest.mark.parametrize(("buf", "ncols", "comma"), IRREGULAR)
def test_irregular_tables_are_left_to_the_scanner(buf: bytes, ncols: int, comma: bool) -> None:
    assert _scan._scan_regular(buf, 0, ncols, comma) is None


def test_scan_numbers_falls_back_and_reports_the_bad_line() -> None:
    result = scan_numbers(b"# h\n1 2\n3 4 5\n6 7\n", start=0, ncols=2)
    assert (result.bad_line, result.bad_count) == (3, 3)
    assert result.values.tolist() == [[1.0, 2.0]]
    gaps = scan_numbers(b"1 2\n\n3 4\n", start=0, ncols=2)
    assert gaps.values.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert gaps.line_numbers.tolist() == [1, 3]


def test_start_offset_counts_lines_before_it() -> None:
    buf = b"t,x,y\n1,2,3\n4,5,6\n"
    result = scan_numbers(buf, start=buf.index(b"\n") + 1, ncols=3, comma=True)
    assert result.values.tolist() == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]
    assert result.line_numbers.tolist() == [2, 3]


def test_large_regular_table_is_exact(monkeypatch: pytest.MonkeyPatch) -> None:
    # A fresh process: neither bytes read nor the scanner compiled yet.
    monkeypatch.setattr(_scan, "_bytes_read", 0)
    monkeypatch.setattr(_scan, "_numba_scan", None)
    rng = np.random.default_rng(5)
    table = rng.normal(scale=1e3, size=(2000, 4))
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in table) + "\n"
    result = scan_numbers(text.encode(), start=0, ncols=4)
    assert result.slow.shape == (0, 4)  # read by loadtxt, nothing left to Python
    assert np.array_equal(result.values, table)  # repr round-trips exactly
    assert result.line_numbers[-1] == 2000 and math.isfinite(result.values.sum())


def test_the_scanner_takes_over_after_enough_bytes(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_scan, "_bytes_read", 0)
    monkeypatch.setattr(_scan, "_numba_scan", None)
    monkeypatch.setattr(_scan, "NUMBA_AFTER_BYTES", 5)
    first = scan_numbers(b"1 2\n3 4\n", start=0, ncols=2)
    assert _scan._bytes_read == 8 and first.slow.shape == (0, 4)
    second = scan_numbers(b"1 2\n3 4\n", start=0, ncols=2)
    assert np.array_equal(first.values, second.values)
    assert _scan._numba_scan is not None
