"""A fast scanner for text tables of numbers (TUM, KITTI, EuRoC, CSV trajectory files).

Two readers give the same rows:

* numpy's C ``loadtxt`` (correctly rounded, like Python's ``float``) for a well-formed table:
  every line after the leading comments is a row of the expected width. It needs no start-up,
  so it is the first choice until a process has read :data:`NUMBA_AFTER_BYTES` of tables.
* a compiled pass (numba) that finds the rows, checks every row's field count and parses the
  numbers about twice as fast, but whose start-up (importing numba and loading the cached
  machine code) costs about half a second. It also reads what ``loadtxt`` refuses, and
  finds the line numbers of the rows and of the first bad row for the error messages.
  Numbers it cannot convert exactly (more than 15 significant digits with a fraction,
  ``nan``, ``inf``, or anything that is not a number) are handed back by byte offset and
  converted by Python's ``float``, which is the reference for exactness.

A large regular table (:data:`ARROW_AFTER_BYTES` or more) is first offered to pyarrow's CSV
reader, which parses about twice as fast as ``loadtxt`` and is already a dependency, in
batches of about a megabyte (:func:`arrow_batches`), so that a reader can reduce each batch
while it is still in the cache. Its numbers are correctly rounded too. It is used only when
every line after the leading comments is a row of ``ncols`` numbers separated by exactly one
blank (or comma), the file has no carriage return, and every number is finite; anything else
(where the readers might disagree, or where an error must be named) goes to the two readers
above, as before.
"""

from __future__ import annotations

import io
import math
import mmap
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

#: A table's bytes: read into memory, or a read-only map of the file.
Buffer = bytes | mmap.mmap

# Status codes returned by the compiled scanner.
_OK = 0
_BAD_COUNT = 1

#: Bytes of tables a process reads with ``loadtxt`` before it switches to the compiled
#: scanner, whose start-up has paid for itself by then (it parses about 0.3 s faster per
#: 100 MB and starts in about 0.5 s).
NUMBA_AFTER_BYTES = 160_000_000

#: Tables of at least this many bytes are offered to pyarrow's CSV reader first: below it,
#: importing pyarrow (about 0.04 s) costs more than its faster parsing saves.
ARROW_AFTER_BYTES = 8_000_000

#: Bytes of text that pyarrow parses into one batch of rows.
ARROW_BLOCK_BYTES = 1 << 20

_numba_scan: Any = None
_bytes_read = 0


class NotRegularError(Exception):
    """Raised by :func:`arrow_batches` when the table is not one that it reads exactly like
    the other readers; the caller then uses :func:`scan_numbers` without it."""


@dataclass(frozen=True)
class ScanResult:
    """Rows of numbers found in a text table.

    Attributes:
        values: float64 (rows, ncols), the parsed numbers; NaN where a field failed to parse.
        bad_line: 1-based line of the first row with the wrong number of fields (0: none).
        bad_count: the number of fields found on ``bad_line``.
        slow: int64 (k, 4) of fields left to Python: (row, col, byte start, byte end).
        lines: int64 (rows,), the 1-based line number of every row in the file; None when
            the rows are consecutive lines from ``first_line`` on (no array is made for them
            unless :attr:`line_numbers` is asked for: messages need one line, not all).
        first_line: the line of the first row when ``lines`` is None.
    """

    values: npt.NDArray[np.float64]
    bad_line: int
    bad_count: int
    slow: npt.NDArray[np.int64]
    lines: npt.NDArray[np.int64] | None = None
    first_line: int = 1

    @cached_property
    def line_numbers(self) -> npt.NDArray[np.int64]:
        """int64 (rows,): the 1-based line number of every row in the file."""
        if self.lines is not None:
            return self.lines
        return np.arange(self.first_line, self.first_line + self.values.shape[0], dtype=np.int64)


def _compile() -> Any:
    """The compiled scanner (compiled once, then cached on disk by numba)."""
    global _numba_scan
    if _numba_scan is None:
        from mrscore.adapters._scan_kernel import scan

        _numba_scan = scan
    return _numba_scan


def _no_slow() -> npt.NDArray[np.int64]:
    return np.zeros((0, 4), dtype=np.int64)


def data_start(buf: Buffer, start: int) -> int:
    """The byte offset of the first line at or after ``start`` that is neither blank nor a
    comment (``len(buf)`` or more when there is none)."""
    pos = start
    n = len(buf)
    while pos < n:  # leading comment lines (a header), typically one
        end = buf.find(b"\n", pos)
        end = n if end < 0 else end
        line = buf[pos:end].strip()
        if line and not line.startswith(b"#"):
            break
        pos = end + 1
    return pos


def _scan_regular(buf: bytes, start: int, ncols: int, comma: bool) -> ScanResult | None:
    """The rows by ``loadtxt`` when the table is regular, else None (use the scanner).

    Regular: after the leading blank and comment lines, every line is a row of ``ncols``
    numbers (a ``#`` may end a row), with blanks between fields, or commas when ``comma``.
    """
    pos = data_start(buf, start)
    n = len(buf)
    if pos >= n:
        return None
    lines = buf.count(b"\n", pos) + (0 if buf.endswith(b"\n") else 1)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            values = np.loadtxt(
                # From ``start``, not ``pos``: loadtxt skips the leading comment lines itself,
                # and the whole buffer is not copied for the usual start of 0.
                io.BytesIO(buf if start == 0 else buf[start:]),
                dtype=np.float64,
                comments="#",
                delimiter="," if comma else None,
                ndmin=2,
            )
    except (ValueError, UnicodeDecodeError):
        return None  # a bad field or row: the scanner finds and names it
    if values.shape != (lines, ncols):
        return None  # comment or blank lines between rows, or another width
    return ScanResult(
        values=values,
        bad_line=0,
        bad_count=0,
        slow=_no_slow(),
        first_line=buf.count(b"\n", 0, pos) + 1,
    )


def first_line_of(buf: Buffer, pos: int) -> int:
    """The 1-based line number of byte ``pos``."""
    return buf[:pos].count(b"\n") + 1


def row_capacity(buf: Buffer, pos: int, ncols: int) -> int:
    """An upper bound on the rows from byte ``pos`` on: a row takes at least two bytes a
    field (a digit and a separator). Arrays of this length are allocated, not filled, so
    the pages beyond the rows found are never touched."""
    return (len(buf) - pos) // (2 * ncols) + 2


def arrow_batches(
    buf: Buffer, pos: int, ncols: int, comma: bool, end: int | None = None
) -> Iterator[list[npt.NDArray[np.float64]]]:
    """The rows from byte ``pos`` (the first data line, or the start of any line after it)
    to byte ``end`` (the end of the buffer, or the start of a line), by pyarrow's CSV reader,
    in batches of consecutive rows: each batch is ``ncols`` float64 column arrays
    (read-only). pyarrow does not hold the GIL while it parses, so two threads can read two
    parts of one buffer at once.

    Raises:
        NotRegularError: a line is not ``ncols`` finite numbers separated by one blank (or one
            comma when ``comma``), the table has a carriage return, or a line is blank or a
            comment; possibly after some batches were given.
    """
    end = len(buf) if end is None else end
    if pos >= end or buf.find(b"\r", pos, end) >= 0:
        raise NotRegularError
    import pyarrow as pa
    import pyarrow.csv as pacsv

    names = [f"f{i}" for i in range(ncols)]
    try:
        reader = pacsv.open_csv(
            pa.BufferReader(pa.py_buffer(buf).slice(pos, end - pos)),
            read_options=pacsv.ReadOptions(
                column_names=names, use_threads=False, block_size=ARROW_BLOCK_BYTES
            ),
            parse_options=pacsv.ParseOptions(
                delimiter="," if comma else " ", quote_char=False, ignore_empty_lines=False
            ),
            convert_options=pacsv.ConvertOptions(
                column_types={name: pa.float64() for name in names},
                null_values=[],
                strings_can_be_null=False,
                quoted_strings_can_be_null=False,
            ),
        )
        for batch in reader:
            columns = [_float_column(batch.column(i)) for i in range(ncols)]
            for col in columns:
                # NaN, infinities (and "nan(...)", which Python's float refuses) are left to
                # the other readers, which also name the line of a bad one.
                if col.size and not (math.isfinite(col.min()) and math.isfinite(col.max())):
                    raise NotRegularError
            yield columns
    except (pa.ArrowException, ValueError):
        # A wrong field count, an empty field, or a field that is not a number.
        raise NotRegularError from None


def count_lines(buf: Buffer, start: int, end: int) -> int:
    """The newlines in ``buf[start:end]`` (counted a megabyte at a time, without a copy)."""
    data = np.frombuffer(buf, dtype=np.uint8)
    step = 1 << 20
    return sum(
        int(np.count_nonzero(data[i : min(end, i + step)] == 10)) for i in range(start, end, step)
    )


def _float_column(array: Any) -> npt.NDArray[np.float64]:
    """A pyarrow float64 array without nulls as a read-only numpy view of its data (its
    ``to_numpy`` would import pandas, which takes longer than the whole parse)."""
    if array.null_count:
        raise NotRegularError
    data = array.buffers()[1]
    return np.frombuffer(data, dtype=np.float64, count=len(array), offset=8 * array.offset)


def _scan_arrow(buf: Buffer, start: int, ncols: int, comma: bool) -> ScanResult | None:
    """The rows by pyarrow's reader when the table is regular, else None."""
    pos = data_start(buf, start)
    out = np.empty((ncols, row_capacity(buf, pos, ncols)), dtype=np.float64)
    rows = 0
    try:
        for columns in arrow_batches(buf, pos, ncols, comma):
            end = rows + columns[0].shape[0]
            for i, col in enumerate(columns):
                out[i, rows:end] = col
            rows = end
    except NotRegularError:
        return None
    return ScanResult(
        # Column-major: the readers take columns, which are then contiguous.
        values=out[:, :rows].T,
        bad_line=0,
        bad_count=0,
        slow=_no_slow(),
        first_line=first_line_of(buf, pos),
    )


def scan_numbers(
    buf: Buffer, *, start: int, ncols: int, comma: bool = False, arrow: bool = True
) -> ScanResult:
    """Scan ``buf`` from byte ``start`` for rows of exactly ``ncols`` numbers.

    Fields are separated by blanks (and commas when ``comma``); blank lines and lines whose
    first character is ``#`` are skipped; a ``#`` later in a line starts a comment. Scanning
    stops at the first row with a wrong number of fields (``bad_line``). ``arrow=False``
    skips pyarrow's reader (for a caller that already tried it on this table).
    """
    global _bytes_read
    if arrow and len(buf) - start >= ARROW_AFTER_BYTES:
        fast = _scan_arrow(buf, start, ncols, comma)
        if fast is not None:
            return fast
    if not isinstance(buf, bytes):
        buf = buf[:]  # the readers below want bytes
    if _numba_scan is None and _bytes_read < NUMBA_AFTER_BYTES:
        _bytes_read += len(buf) - start
        regular = _scan_regular(buf, start, ncols, comma)
        if regular is not None:
            return regular
    scan = _compile()
    arr = np.frombuffer(buf, dtype=np.uint8)
    max_rows = row_capacity(buf, 0, ncols)
    values, lines, status, bad_line, bad_count, slow = scan(arr, start, ncols, comma, max_rows)
    return ScanResult(
        values=values,
        bad_line=int(bad_line) if status == _BAD_COUNT else 0,
        bad_count=int(bad_count),
        slow=slow,
        lines=lines,
    )
