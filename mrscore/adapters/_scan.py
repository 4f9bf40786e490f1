"""A fast scanner for text tables of numbers (TUM, KITTI, EuRoC, CSV trajectory files).

One compiled pass over the bytes finds the rows, checks that every row has the expected
number of fields and parses the numbers, so a million-line file is read without a Python
loop per line. Numbers the compiled parser cannot convert exactly (more than 15 significant
digits with a fraction, ``nan``, ``inf``, or anything that is not a number) are handed back
by byte offset and converted by Python's ``float``, which is the reference for exactness.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

# Status codes returned by the compiled scanner.
_OK = 0
_BAD_COUNT = 1

_numba_scan: Any = None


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


def scan_numbers(buf: bytes, *, start: int, ncols: int, comma: bool = False) -> ScanResult:
    """Scan ``buf`` from byte ``start`` for rows of exactly ``ncols`` numbers.

    Fields are separated by blanks (and commas when ``comma``); blank lines and lines whose
    first character is ``#`` are skipped; a ``#`` later in a line starts a comment. Scanning
    stops at the first row with a wrong number of fields (``bad_line``).
    """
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
