"""The compiled kernel of :mod:`mrscore.adapters._scan` (imported only when first needed,
because importing numba takes a while)."""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
import numpy.typing as npt

_OK = 0
_BAD_COUNT = 1

# Byte classes.
_OTHER = 0
_BLANK = 1
_NEWLINE = 2
_COMMENT = 3

_TWO_53 = 9007199254740992


@numba.njit(cache=True, nogil=True)
def scan(
    buf: npt.NDArray[np.uint8], start: int, ncols: int, comma: bool, max_rows: int
) -> tuple[Any, ...]:
    """One pass over ``buf``: rows of ``ncols`` numbers; see :func:`scan_numbers`.

    Returns (values, line numbers, status, bad line, bad count, slow fields).
    """
    n = buf.shape[0]
    cls = np.zeros(256, dtype=np.uint8)
    cls[32] = _BLANK
    cls[9] = _BLANK
    cls[13] = _BLANK
    if comma:
        cls[44] = _BLANK
    cls[10] = _NEWLINE
    cls[35] = _COMMENT
    values = np.empty((max_rows, ncols))
    lines = np.zeros(max_rows, dtype=np.int64)
    slow = np.zeros((64, 4), dtype=np.int64)
    nslow = 0
    pow10 = np.empty(23)
    p = 1.0
    for k in range(23):
        pow10[k] = p
        p *= 10.0
    row = 0
    line = 1
    # Line numbers count from the start of the buffer, including skipped header lines.
    for k in range(start):
        if buf[k] == 10:
            line += 1
    i = start
    while i < n:
        col = 0
        while True:
            while i < n and cls[buf[i]] == _BLANK:
                i += 1
            if i >= n or cls[buf[i]] != _OTHER:
                break
            tok_start = i
            neg = False
            c = buf[i]
            if c == 45 or c == 43:  # '-' or '+'
                neg = c == 45
                i += 1
            # Clinger's fast path: an integer mantissa below 2**53 scaled by an exact power
            # of ten (|e| <= 22) gives the correctly rounded double in one operation.
            mant = np.uint64(0)
            ndig = 0
            nd_total = 0
            frac = 0
            seen_dot = False
            ok = True
            while i < n:
                d = int(buf[i]) - 48
                if 0 <= d <= 9:
                    nd_total += 1
                    if ndig < 19:
                        mant = mant * np.uint64(10) + np.uint64(d)
                        if mant != 0:
                            ndig += 1
                        if seen_dot:
                            frac += 1
                    else:
                        ok = False
                    i += 1
                elif d == -2 and not seen_dot:  # '.'
                    seen_dot = True
                    i += 1
                else:
                    break
            exp = 0
            if ok and i < n and (buf[i] == 101 or buf[i] == 69):  # 'e' or 'E'
                i += 1
                eneg = False
                if i < n and (buf[i] == 45 or buf[i] == 43):
                    eneg = buf[i] == 45
                    i += 1
                edig = 0
                while i < n and 48 <= buf[i] <= 57:
                    if edig < 6:
                        exp = exp * 10 + (int(buf[i]) - 48)
                    edig += 1
                    i += 1
                if edig == 0:
                    ok = False
                if eneg:
                    exp = -exp
            if i < n and cls[buf[i]] == _OTHER:
                # not a plain decimal number (nan, inf, 1.2.3, x...): left to Python
                ok = False
                while i < n and cls[buf[i]] == _OTHER:
                    i += 1
            if nd_total == 0:
                ok = False
            if col < ncols:
                e10 = exp - frac
                v = 0.0
                if ok:
                    if e10 == 0:
                        v = float(mant)
                    elif mant < np.uint64(_TWO_53) and -22 <= e10 <= 22:
                        v = float(mant) / pow10[-e10] if e10 < 0 else float(mant) * pow10[e10]
                    else:
                        ok = False
                if ok:
                    values[row, col] = -v if neg else v
                else:
                    values[row, col] = np.nan
                    if nslow == slow.shape[0]:
                        bigger = np.zeros((2 * nslow, 4), dtype=np.int64)
                        bigger[:nslow] = slow
                        slow = bigger
                    slow[nslow, 0] = row
                    slow[nslow, 1] = col
                    slow[nslow, 2] = tok_start
                    slow[nslow, 3] = i
                    nslow += 1
            col += 1
        if i < n and cls[buf[i]] == _COMMENT:
            while i < n and buf[i] != 10:
                i += 1
        if col > 0:
            if col != ncols:
                return values[:row], lines[:row], _BAD_COUNT, line, col, slow[:nslow]
            lines[row] = line
            row += 1
        if i < n:  # on the newline
            i += 1
            line += 1
    return values[:row], lines[:row], _OK, 0, 0, slow[:nslow]
