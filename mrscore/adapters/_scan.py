"""Tables of numbers in text files (TUM, KITTI, EuRoC and CSV trajectories).

:func:`read_numbers` reads the rows of a table with numpy's ``loadtxt`` (correctly rounded,
like Python's ``float``): blank lines and lines starting with ``#`` are skipped, a ``#`` later
in a line ends the row, fields are separated by blanks (or commas). A table that ``loadtxt``
refuses is read line by line in Python, which names the first bad line (a row of another
width, a field that is not a number) or reads what only Python's ``float`` takes (``1_000``).

A large table (:data:`ARROW_AFTER_BYTES` or more) in which every line after the leading
comments is a row of finite numbers separated by exactly one blank (or comma), without
carriage returns, is read by pyarrow's CSV reader instead (:func:`regular_batches`): its
numbers are correctly rounded too, and it parses several times faster than ``loadtxt``, which
is what lets ``mrscore score`` read a million poses in a fraction of a second. Such a file is
mapped, not read into memory (:func:`read_table`). Any other table goes to ``loadtxt`` as above.
"""

from __future__ import annotations

import io
import mmap
import re
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import numpy.typing as npt

from mrscore.errors import AdapterError

#: Tables of at least this many bytes are offered to pyarrow's CSV reader first: below it,
#: importing pyarrow costs more than its faster parsing saves.
ARROW_AFTER_BYTES = 8_000_000

#: A table's bytes: read into memory, or a read-only map of the file.
Buffer = bytes | mmap.mmap


@dataclass(frozen=True)
class NumberTable:
    """The rows of numbers of a text table.

    Attributes:
        values: float64 (rows, ncols).
        first_line: the 1-based line of the first row.
        consecutive: the rows are the consecutive lines from ``first_line`` on (no blank or
            comment line between them); otherwise :attr:`line_numbers` finds each row's line.
        buf, start, comma: the table's bytes, where its rows start and whether commas
            separate fields (for :attr:`line_numbers`, which is made only when asked for: a
            message needs one line, not all).
    """

    values: npt.NDArray[np.float64]
    first_line: int
    consecutive: bool
    buf: Buffer
    start: int
    comma: bool

    @cached_property
    def line_numbers(self) -> npt.NDArray[np.int64]:
        """int64 (rows,): the 1-based line of every row in the file."""
        n = self.values.shape[0]
        if self.consecutive:
            return np.arange(self.first_line, self.first_line + n, dtype=np.int64)
        first = self.buf[: self.start].count(b"\n") + 1
        lines = [
            number
            for number, line in enumerate(self.buf[self.start :].split(b"\n"), first)
            if _fields(line, self.comma)
        ]
        return np.asarray(lines[:n], dtype=np.int64)

    def line_of(self, row: int) -> int:
        """The 1-based line of row ``row``."""
        if self.consecutive:
            return self.first_line + row
        return int(self.line_numbers[row])


def read_bytes(path: Path, what: str, limit: int = -1) -> bytes:
    """The bytes of ``path`` (its first ``limit`` bytes when ``limit >= 0``).

    Raises:
        AdapterError: a missing file, a folder, or a file that cannot be read.
    """
    try:
        with path.open("rb") as fh:
            return fh.read(limit)
    except FileNotFoundError:
        raise AdapterError(
            f"{path}: no such file; give the path of an existing {what} file"
        ) from None
    except IsADirectoryError:
        raise AdapterError(f"{path}: is a folder, not a {what} file") from None
    except OSError as exc:
        raise AdapterError(f"{path}: cannot be read ({exc.strerror})") from None


def read_table(path: Path, what: str) -> Buffer:
    """The bytes of a table file: a read-only map of a file of :data:`ARROW_AFTER_BYTES` or
    more (no copy of it is made in memory, and pages already cached by the system are used
    as they are), else the bytes read. (A mapped file must not be cut shorter while it is
    read: logs are read once they are written.)

    Raises:
        AdapterError: as :func:`read_bytes`.
    """
    try:
        with path.open("rb") as fh:
            if path.is_file() and path.stat().st_size >= ARROW_AFTER_BYTES:
                return mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
    except (OSError, ValueError):
        pass  # reported by read_bytes, with its messages; a file that cannot be mapped is read
    return read_bytes(path, what)


def data_start(buf: Buffer, start: int) -> int:
    """The byte offset of the first line at or after ``start`` that is neither blank nor a
    comment (``len(buf)`` or more when there is none)."""
    pos = start
    n = len(buf)
    while pos < n:
        end = buf.find(b"\n", pos)
        end = n if end < 0 else end
        line = buf[pos:end].strip()
        if line and not line.startswith(b"#"):
            break
        pos = end + 1
    return pos


def first_data_line(buf: Buffer, *, skip_comments: bool = False) -> tuple[int, bytes] | None:
    """(1-based line number, content) of the first non-blank line (and not a comment, when
    ``skip_comments``) among the first 64 lines."""
    pos = 0
    n = len(buf)
    for number in range(1, 65):
        if pos > n:
            break
        end = buf.find(b"\n", pos)
        end = n if end < 0 else end
        line = buf[pos:end]
        stripped = line.strip()
        if stripped and not (skip_comments and stripped.startswith(b"#")):
            return number, line
        pos = end + 1
    return None


_BLANKS = re.compile(rb"[ \t\r]+")
_BLANKS_OR_COMMAS = re.compile(rb"[ \t\r,]+")


def _fields(line: bytes, comma: bool) -> list[bytes]:
    """The fields of one line: up to a ``#``, split at blanks (and commas)."""
    text = line.split(b"#", 1)[0]
    return [f for f in (_BLANKS_OR_COMMAS if comma else _BLANKS).split(text) if f]


def read_numbers(
    path: Path,
    buf: Buffer,
    *,
    ncols: int,
    rule: str,
    start: int = 0,
    comma: bool = False,
    regular: bool = True,
) -> NumberTable:
    """The rows of exactly ``ncols`` numbers in ``buf`` from byte ``start`` on (see the
    module's documentation); ``rule`` is the format rule quoted by messages. ``regular=False``
    does not offer the table to pyarrow's reader (a caller that found it is not regular).

    Raises:
        AdapterError: ``path:LINE: RULE, found N`` for a row of another width, or
            ``path:LINE: 'TOKEN' is not a number; RULE``, for the first such line.
    """
    pos = data_start(buf, start)
    first_line = buf[:pos].count(b"\n") + 1
    if pos >= len(buf):
        empty = np.zeros((0, ncols), dtype=np.float64)
        return NumberTable(empty, first_line, True, buf, start, comma)
    if regular and len(buf) - pos >= ARROW_AFTER_BYTES:
        values = _read_regular(buf, pos, ncols, comma)
        if values is not None:
            return NumberTable(values, first_line, True, buf, start, comma)
    if not isinstance(buf, bytes):
        buf = buf[:]  # loadtxt and the line reader take bytes
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            values = np.loadtxt(
                io.BytesIO(buf if start == 0 else buf[start:]),
                dtype=np.float64,
                comments="#",
                delimiter="," if comma else None,
                ndmin=2,
            )
    except (ValueError, UnicodeDecodeError):
        return _read_lines(path, buf, start, ncols, comma, rule)
    if values.shape[1] != ncols:
        return _read_lines(path, buf, start, ncols, comma, rule)  # names the first bad line
    end = len(buf) - 1 if buf.endswith(b"\n") else len(buf)
    consecutive = buf.count(b"\n", pos, end) + 1 == values.shape[0]
    return NumberTable(values, first_line, consecutive, buf, start, comma)


def _read_lines(
    path: Path, buf: bytes, start: int, ncols: int, comma: bool, rule: str
) -> NumberTable:
    """:func:`read_numbers` line by line, for the tables that ``loadtxt`` refuses."""
    rows: list[list[float]] = []
    lines: list[int] = []
    first = buf.count(b"\n", 0, start) + 1
    for number, line in enumerate(buf[start:].split(b"\n"), first):
        fields = _fields(line, comma)
        if not fields:
            continue
        if len(fields) != ncols:
            raise AdapterError(f"{path}:{number}: {rule}, found {len(fields)}")
        row = []
        for token in fields:
            try:
                row.append(float(token))
            except ValueError:
                shown = token.decode("utf-8", "replace")
                raise AdapterError(f"{path}:{number}: {shown!r} is not a number; {rule}") from None
        rows.append(row)
        lines.append(number)
    values = np.array(rows, dtype=np.float64).reshape(len(rows), ncols)
    consecutive = not lines or lines[-1] - lines[0] + 1 == len(lines)
    return NumberTable(values, lines[0] if lines else first, consecutive, buf, start, comma)


class NotRegularError(Exception):
    """Raised by :func:`regular_batches` for a table that only the other readers read."""


def row_capacity(buf: Buffer, pos: int, ncols: int) -> int:
    """An upper bound on the rows from byte ``pos`` on: a row takes at least two bytes a
    field. Arrays of this length are allocated, not filled, so their pages beyond the rows
    found are never touched."""
    return (len(buf) - pos) // (2 * ncols) + 1


def regular_batches(
    buf: Buffer, pos: int, ncols: int, comma: bool
) -> Iterator[list[npt.NDArray[np.float64]]]:
    """The rows from byte ``pos`` (the first data line) by pyarrow's CSV reader, in batches
    of consecutive rows of about a megabyte of text: each batch is ``ncols`` float64 column
    arrays (read-only), so that a reader may reduce it while it is in the cache.

    Raises:
        NotRegularError: a line is not ``ncols`` finite numbers separated by one blank (or one
            comma when ``comma``), or the table has a carriage return; possibly after some
            batches were given.
    """
    if buf.find(b"\r", pos) >= 0:
        raise NotRegularError
    import pyarrow as pa
    import pyarrow.csv as pacsv

    from mrscore import _arrow

    names = [f"f{i}" for i in range(ncols)]
    try:
        reader = pacsv.open_csv(
            pa.BufferReader(pa.py_buffer(buf).slice(pos)),
            # One thread: as fast as several when the machine has other work.
            read_options=pacsv.ReadOptions(column_names=names, use_threads=False),
            parse_options=pacsv.ParseOptions(
                delimiter="," if comma else " ", quote_char=False, ignore_empty_lines=False
            ),
            convert_options=pacsv.ConvertOptions(
                column_types={name: pa.float64() for name in names},
                null_values=[],
                strings_can_be_null=False,
            ),
        )
        for batch in reader:
            columns = []
            for column in batch.columns:
                if column.null_count:
                    raise NotRegularError
                # (A column's own ``to_numpy`` would import pandas, which takes longer than
                # the whole parse.)
                values = _arrow.to_numpy(column)
                # NaN, infinities (and "nan(...)", which Python's float refuses) are left to
                # the other readers, which also name the line of a bad one.
                if not bool(np.isfinite(values).all()):
                    raise NotRegularError
                columns.append(values)
            yield columns
    except (pa.ArrowException, ValueError):
        # A wrong field count, an empty field, or a field that is not a number.
        raise NotRegularError from None


def _read_regular(buf: Buffer, pos: int, ncols: int, comma: bool) -> npt.NDArray[np.float64] | None:
    """The rows of :func:`regular_batches` as one table (rows, ncols) whose columns are
    contiguous, or None when the table is not regular."""
    out = np.empty((ncols, row_capacity(buf, pos, ncols)), dtype=np.float64)
    rows = 0
    try:
        for columns in regular_batches(buf, pos, ncols, comma):
            end = rows + columns[0].shape[0]
            for i, values in enumerate(columns):
                out[i, rows:end] = values
            rows = end
    except NotRegularError:
        return None
    return out[:, :rows].T
