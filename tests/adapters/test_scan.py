"""Tables of numbers in text (:mod:`mrscore.adapters._scan`): numpy's ``loadtxt``, the
line-by-line reader for what ``loadtxt`` refuses, and pyarrow's reader for large regular
tables give the same rows and line numbers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mrscore.adapters import _scan
from mrscore.adapters._scan import NumberTable, read_numbers
from mrscore.errors import AdapterError

WHERE = Path("t.txt")


def read(buf: bytes, ncols: int, comma: bool = False, start: int = 0) -> NumberTable:
    return read_numbers(WHERE, buf, ncols=ncols, rule="RULE", start=start, comma=comma)


def by_lines(buf: bytes, ncols: int, comma: bool = False, start: int = 0) -> NumberTable:
    return _scan._read_lines(WHERE, buf, start, ncols, comma, "RULE")


# (table, columns, comma, the rows, their lines), counted by hand.
TABLES = [
    (b"# timestamp x y\n1 2\n3 4\n", 2, False, [[1, 2], [3, 4]], [2, 3]),
    (b"1\t2\r\n3  4\r\n", 2, False, [[1, 2], [3, 4]], [1, 2]),
    (b"1 2 # a comment ends a row\n3 4", 2, False, [[1, 2], [3, 4]], [1, 2]),
    (b"1, 2\n3 ,4\n", 2, True, [[1, 2], [3, 4]], [1, 2]),
    (b"\n\n# two blank lines and a comment first\n5 6 7\n", 3, False, [[5, 6, 7]], [4]),
    (b"1 2\n\n3 4\n", 2, False, [[1, 2], [3, 4]], [1, 3]),  # a blank line between rows
    (b"1 2\n# a comment between rows\n3 4\n\n", 2, False, [[1, 2], [3, 4]], [1, 3]),
    (b"1_0 2\n", 2, False, [[10, 2]], [1]),  # Python's float takes it, loadtxt does not
    (b"1 2\n3 4\n", 2, True, [[1, 2], [3, 4]], [1, 2]),  # blanks, not commas, in a CSV
    (b"1,,2\n", 2, True, [[1, 2]], [1]),  # separators run together
    (b"# only a header\n", 2, False, [], []),
    (b"", 2, False, [], []),
]


@pytest.mark.parametrize(("buf", "ncols", "comma", "rows", "lines"), TABLES)
def test_tables_give_their_rows_and_lines(
    buf: bytes, ncols: int, comma: bool, rows: list[list[float]], lines: list[int]
) -> None:
    for table in (read(buf, ncols, comma), by_lines(buf, ncols, comma)):
        assert table.values.shape == (len(rows), ncols)
        assert table.values.tolist() == rows
        assert table.line_numbers.tolist() == lines
        assert [table.line_of(i) for i in range(len(rows))] == lines


def test_nan_and_infinities_are_numbers_here() -> None:
    table = read(b"nan inf\n-1e3 +5\n", 2)
    assert np.isnan(table.values[0, 0]) and table.values[0, 1] == np.inf
    assert table.values[1].tolist() == [-1000.0, 5.0]


BAD = [
    (b"# h\n1 2\n3 4 5\n6 7\n", 2, False, "t.txt:3: RULE, found 3"),
    (b"1 2\n3\n", 2, False, "t.txt:2: RULE, found 1"),
    (b"1 2 3\n4 5 6\n", 2, False, "t.txt:1: RULE, found 3"),  # every row too wide
    (b"1 x\n3 4 5\n", 2, False, "t.txt:1: 'x' is not a number; RULE"),  # the first bad line
    (b"1 2\n3 x 5\n", 2, False, "t.txt:2: RULE, found 3"),  # the width, on the same line
    (b"1,2\n3,nan(1)\n", 2, True, "t.txt:2: 'nan(1)' is not a number; RULE"),
]


@pytest.mark.parametrize(("buf", "ncols", "comma", "message"), BAD)
def test_the_first_bad_line_is_named(buf: bytes, ncols: int, comma: bool, message: str) -> None:
    with pytest.raises(AdapterError) as info:
        read(buf, ncols, comma)
    assert str(info.value) == message


def test_start_offset_counts_lines_before_it() -> None:
    buf = b"t,x,y\n1,2,3\n4,5,6\n"
    table = read(buf, 3, comma=True, start=buf.index(b"\n") + 1)
    assert table.values.tolist() == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]
    assert table.line_numbers.tolist() == [2, 3]


def test_line_numbers_are_made_only_when_asked_for() -> None:
    table = read(b"# h\n\n1 2\n3 4\n", 2)
    assert table.consecutive and table.first_line == 3
    assert "line_numbers" not in vars(table)
    assert table.line_numbers.tolist() == [3, 4]


def test_large_regular_table_is_exact() -> None:
    rng = np.random.default_rng(5)
    want = rng.normal(scale=1e3, size=(2000, 4))
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in want) + "\n"
    table = read(text.encode(), 4)
    assert np.array_equal(table.values, want)  # repr round-trips exactly
    assert table.line_of(1999) == 2000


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
]


@pytest.mark.parametrize(("buf", "ncols", "comma"), ARROW_READS)
def test_pyarrow_reads_regular_tables_like_loadtxt(buf: bytes, ncols: int, comma: bool) -> None:
    start = buf.index(b"\n") + 1 if buf.startswith(b"t,") else 0
    fast = _scan._read_regular(buf, _scan.data_start(buf, start), ncols, comma)
    assert fast is not None
    ref = read(buf, ncols, comma, start)
    assert np.array_equal(fast, ref.values)
    assert fast.flags.writeable


@pytest.mark.parametrize(("buf", "ncols", "comma"), ARROW_REFUSES)
def test_pyarrow_leaves_everything_else_to_loadtxt(buf: bytes, ncols: int, comma: bool) -> None:
    assert _scan._read_regular(buf, 0, ncols, comma) is None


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


def test_every_reader_rounds_like_pythons_float(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(11)
    tokens = [t for t in _hard_numbers(rng, 3000) if abs(float(t)) < 1e308]
    tokens = tokens[: len(tokens) // 4 * 4]
    text = "\n".join(" ".join(tokens[i : i + 4]) for i in range(0, len(tokens), 4)) + "\n"
    want = np.array([float(t) for t in tokens]).reshape(-1, 4)
    fast = _scan._read_regular(text.encode(), 0, 4, False)
    assert fast is not None and np.array_equal(fast, want)
    assert np.array_equal(read(text.encode(), 4).values, want)  # loadtxt
    assert np.array_equal(by_lines(text.encode(), 4).values, want)


def test_large_tables_are_offered_to_pyarrow(monkeypatch: pytest.MonkeyPatch) -> None:
    buf = b"# header\n1 2\n3 4\n"
    monkeypatch.setattr(_scan, "ARROW_AFTER_BYTES", 0)
    used: list[object] = []
    real = _scan._read_regular
    monkeypatch.setattr(_scan, "_read_regular", lambda *a: used.append(real(*a)) or used[-1])
    table = read(buf, 2)
    assert len(used) == 1 and used[0] is not None
    assert table.values.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert table.line_numbers.tolist() == [2, 3]
    # Not regular: loadtxt and the line reader, with their messages.
    with pytest.raises(AdapterError, match=r"t\.txt:2: RULE, found 3"):
        read(b"1 2\n3 4 5\n", 2)
    assert len(used) == 2 and used[1] is None
