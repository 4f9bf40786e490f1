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


# ---------------------------------------------------------------- pyarrow's reader

ARROW_READS = [
    (b"# timestamp x y\n1 2\n3 4\n", 2, False),
    (b"\n\n# two blank lines and a comment first\n5 6 7\n-1e3 +5 .5\n", 3, False),
    (b"1 2", 2, False),  # no newline at the end
    (b"0.1000000000000000055511151231257827 7\n1e-320 1.7976931348623157e308\n", 2, False),
    (b"t,x,y\n1,2,3\n4,5,6\n", 3, True),
    (b"1403636579758555392,4.688319,-1.786938\n", 3, True),
    (b"1, 2\n3 ,4\n", 2, True),  # blanks around commas, as the other readers take them
]
ARROW_REFUSES = [
    (b"1\t2\n3 4\n", 2, False),  # a tab
    (b"1  2\n", 2, False),  # two blanks
    (b"1 2\r\n3 4\r\n", 2, False),  # carriage returns: left to the readers that always read them
    (b"1 2\r3 4\n", 2, False),
    (b"1 2 # a comment ends a row\n3 4", 2, False),
    (b"1 2\n\n3 4\n", 2, False),  # a blank line between rows
    (b"1 2\n3 4\n\n", 2, False),  # and at the end
    (b"1 2\n# a comment between rows\n3 4\n", 2, False),
    (b"nan 2\n", 2, False),  # not finite: the readers name the line
    (b"nan(1) 2\n", 2, False),  # pyarrow takes it, Python's float does not
    (b"inf 2\n", 2, False),
    (b"1 2\n3\n", 2, False),
    (b"1 2 3\n", 2, False),
    (b"1_0 2\n", 2, False),
    (b'"1" 2\n', 2, False),
    (b"1 2,3\n", 2, True),
    (b"# only a header\n", 2, False),
    (b"", 2, False),
]


@pytest.mark.parametrize(("buf", "ncols", "comma"), ARROW_READS)
def test_pyarrow_reads_regular_tables_like_the_scanner(buf: bytes, ncols: int, comma: bool) -> None:
    start = buf.index(b"\n") + 1 if buf.startswith(b"t,") else 0
    fast = _scan._scan_arrow(buf, start, ncols, comma)
    assert fast is not None
    ref = (
        compiled(buf, ncols, comma)
        if start == 0
        else scan_numbers(buf, start=start, ncols=3, comma=True)
    )
    assert np.array_equal(fast.values, ref.values)
    assert np.array_equal(fast.line_numbers, ref.line_numbers)
    assert fast.values.flags.writeable


@pytest.mark.parametrize(("buf", "ncols", "comma"), ARROW_REFUSES)
def test_pyarrow_leaves_everything_else_to_the_other_readers(
    buf: bytes, ncols: int, comma: bool
) -> None:
    assert _scan._scan_arrow(buf, 0, ncols, comma) is None


def _hard_numbers(rng: np.random.Generator, n: int) -> list[str]:
    """Decimal strings that are hard to round: many digits, halfway cases, exponents."""
    out = []
    for _ in range(n):
        digits = "".join(rng.choice(list("0123456789"), size=int(rng.integers(1, 30))))
        dot = int(rng.integers(0, len(digits) + 1))
        text = (digits[:dot] or "0") + "." + digits[dot:]
        if rng.random() < 0.5:
            text += f"e{int(rng.integers(-330, 310))}"
        out.append(("-" if rng.random() < 0.5 else "") + text)
    out += [repr(float(v)) for v in rng.normal(scale=1e6, size=n)]
    out += ["9007199254740993", "2.2250738585072011e-308", "4.9406564584124654e-324"]
    return out


def test_pyarrow_rounds_like_pythons_float() -> None:
    rng = np.random.default_rng(11)
    tokens = [t for t in _hard_numbers(rng, 3000) if abs(float(t)) < 1e308]
    tokens = tokens[: len(tokens) // 4 * 4]
    text = "\n".join(" ".join(tokens[i : i + 4]) for i in range(0, len(tokens), 4)) + "\n"
    fast = _scan._scan_arrow(text.encode(), 0, 4, False)
    assert fast is not None
    want = np.array([float(t) for t in tokens]).reshape(-1, 4)
    assert np.array_equal(fast.values, want)


def test_scan_numbers_uses_pyarrow_for_large_tables(monkeypatch: pytest.MonkeyPatch) -> None:
    buf = b"# header\n1 2\n3 4\n"
    monkeypatch.setattr(_scan, "ARROW_AFTER_BYTES", 0)
    used = []
    real = _scan._scan_arrow
    monkeypatch.setattr(_scan, "_scan_arrow", lambda *a: used.append(1) or real(*a))
    result = scan_numbers(buf, start=0, ncols=2)
    assert used == [1] and result.values.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert result.lines is None and result.line_numbers.tolist() == [2, 3]
    # Not regular: the other readers, with their messages.
    bad = scan_numbers(b"1 2\n3 4 5\n", start=0, ncols=2)
    assert (bad.bad_line, bad.bad_count) == (2, 3)
    assert scan_numbers(buf, start=0, ncols=2, arrow=False).values.tolist() == [[1, 2], [3, 4]]
    assert used == [1, 1]


def test_arrow_batches_read_a_part_and_lines_are_counted() -> None:
    buf = b"# h\n" + b"".join(f"{i} {i / 2}\n".encode() for i in range(5000))
    start = buf.index(b"\n") + 1
    cut = buf.index(b"\n", len(buf) // 2) + 1
    first = list(_scan.arrow_batches(buf, start, 2, False, cut))
    second = list(_scan.arrow_batches(buf, cut, 2, False))
    n_first = _scan.count_lines(buf, start, cut)
    assert sum(len(b[0]) for b in first) == n_first
    t = np.concatenate([b[0] for b in first + second])
    assert np.array_equal(t, np.arange(5000.0))
    assert _scan.count_lines(buf, 0, len(buf)) == 5001
    with pytest.raises(_scan.NotRegularError):
        list(_scan.arrow_batches(buf + b"x 1\n", cut, 2, False))


def test_line_numbers_are_made_only_when_asked_for(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_scan, "_bytes_read", 0)
    monkeypatch.setattr(_scan, "_numba_scan", None)  # loadtxt, as in a fresh process
    result = scan_numbers(b"# h\n\n1 2\n3 4\n", start=0, ncols=2)
    assert result.lines is None and result.first_line == 3
    assert "line_numbers" not in vars(result)
    assert result.line_numbers.tolist() == [3, 4]
