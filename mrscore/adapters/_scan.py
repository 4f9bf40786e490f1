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
"""

from __future__ import annotations

import io
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

# Status codes returned by the compiled scanner.
_OK = 0
_BAD_COUNT = 1

#: Bytes of tables a process reads with ``loadtxt`` before it switches to the compiled
#: scanner, whose start-up has paid for itself by then (it parses about 0.3 s faster per
#: 100 MB and starts in about 0.5 s).
NUMBA_AFTER_BYTES = 160_000_000

_numba_scan: Any = None
_bytes_read = 0


@dataclass(frozen=True)
class ScanResult:
    """Rows of numbers found in a text table.

    Attributes:
        values: float64 (rows, ncols), the parsed numbers; NaN where a field failed to parse.
        line_numbers: int64 (rows,), the 1-based line number of every row in the file.
        bad_line: 1-based line of the first row with the wrong number of fields (0: none).
        bad_count: the number of fields found on ``bad_line``.
        slow: int64 (k, 4) of fields left to Python: (row, col, byte start, byte end).
    """

    values: npt.NDArray[np.float64]
    line_numbers: npt.NDArray[np.int64]
    bad_line: int
    bad_count: int
    slow: npt.NDArray[np.int64]


def _compile() -> Any:
    """The compiled scanner (compiled once, then cached on disk by numba)."""
    global _numba_scan
    if _numba_scan is None:
        from mrscore.adapters._scan_kernel import scan

        _numba_scan = scan
    return _numba_scan


def _no_slow() -> npt.NDArray[np.int64]:
    return np.zeros((0, 4), dtype=np.int64)


def _scan_regular(buf: bytes, start: int, ncols: int, comma: bool) -> ScanResult | None:
    """The rows by ``loadtxt`` when the table is regular, else None (use the scanner).

    Regular: after the leading blank and comment lines, every line is a row of ``ncols``
    numbers (a ``#`` may end a row), with blanks between fields, or commas when ``comma``.
    """
    pos = start
    n = len(buf)
    while pos < n:  # leading comment lines (a header), typically one
        end = buf.find(b"\n", pos)
        end = n if end < 0 else end
        line = buf[pos:end].strip()
        if line and not line.startswith(b"#"):
            break
        pos = end + 1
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
    first_line = buf.count(b"\n", 0, pos) + 1
    return ScanResult(
        values=values,
        line_numbers=np.arange(first_line, first_line + lines, dtype=np.int64),
        bad_line=0,
        bad_count=0,
        slow=_no_slow(),
    )


def scan_numbers(buf: bytes, *, start: int, ncols: int, comma: bool = False) -> ScanResult:
    """Scan ``buf`` from byte ``start`` for rows of exactly ``ncols`` numbers.

    Fields are separated by blanks (and commas when ``comma``); blank lines and lines whose
    first character is ``#`` are skipped; a ``#`` later in a line starts a comment. Scanning
    stops at the first row with a wrong number of fields (``bad_line``).
    """
    global _bytes_read
    if _numba_scan is None and _bytes_read < NUMBA_AFTER_BYTES:
        _bytes_read += len(buf) - start
        regular = _scan_regular(buf, start, ncols, comma)
        if regular is not None:
            return regular
    scan = _compile()
    arr = np.frombuffer(buf, dtype=np.uint8)
    # A row takes at least 2 bytes a field (a digit and a separator); the buffers are not
    # filled, so the pages beyond the rows found are never touched.
    max_rows = len(buf) // (2 * ncols) + 2
    values, lines, status, bad_line, bad_count, slow = scan(arr, start, ncols, comma, max_rows)
    return ScanResult(
        values=values,
        line_numbers=lines,
        bad_line=int(bad_line) if status == _BAD_COUNT else 0,
        bad_count=int(bad_count),
        slow=slow,
    )
