"""Arrow arrays and tables built from Python lists and numpy arrays through their buffers.

pyarrow's converters (``pa.array``, ``pa.scalar``, ``pa.table`` of lists or numpy columns,
``Table.from_pylist``, and ``Array.to_numpy`` the other way) import pandas the first time they
run wherever pandas is installed, to learn whether a value is a pandas object: about half a
second of a single ``mrscore run`` (docs/performance.md, "A single run"). The tables mrscore
writes (RunLogs, results, summaries) hold a few column types only, so they are built here
from their buffers instead, which no pandas check precedes. The result equals what
``pa.array`` gives for the same values and type (tests compare the two on every type below).

Supported types: the fixed-width integers and floats, ``bool``, ``string``, ``binary``,
``large_string``, ``large_binary`` and ``list<float32 | float64 | int…>``, each nullable (a
``None`` in a list). ``pa.Array`` and ``pa.ChunkedArray`` values of the right type pass
through.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa

_NUMERIC: dict[str, np.dtype[Any]] = {
    name: np.dtype(code)
    for name, code in (
        ("int8", "i1"),
        ("int16", "i2"),
        ("int32", "i4"),
        ("int64", "i8"),
        ("uint8", "u1"),
        ("uint16", "u2"),
        ("uint32", "u4"),
        ("uint64", "u8"),
        ("float", "f4"),
        ("double", "f8"),
    )
}
_BYTES = {
    "string": np.int32,
    "binary": np.int32,
    "large_string": np.int64,
    "large_binary": np.int64,
}


def _bitmap(bits: npt.NDArray[np.bool_]) -> pa.Buffer:
    return pa.py_buffer(np.packbits(bits, bitorder="little"))


def _validity(values: Sequence[Any]) -> tuple[npt.NDArray[np.bool_] | None, int]:
    valid = np.fromiter((v is not None for v in values), dtype=bool, count=len(values))
    nulls = int(valid.size - np.count_nonzero(valid))
    return (valid if nulls else None), nulls


def _numbers(values: Any, dtype: np.dtype[Any], what: str) -> npt.NDArray[Any]:
    arr = np.asarray(values)
    kinds = {"b": "b", "i": "iu", "u": "iu", "f": "iuf"}[dtype.kind]
    if arr.size and arr.dtype.kind not in kinds:
        if arr.dtype.kind == "b":
            msg = f"{what}: booleans in a column of {dtype}"
        else:
            msg = f"{what}: values of dtype {arr.dtype} do not fit a column of {dtype}"
        raise TypeError(msg)
    if arr.size and dtype.kind in "iu" and arr.dtype != dtype:
        info = np.iinfo(dtype)
        if int(arr.min()) < info.min or int(arr.max()) > info.max:
            msg = f"{what}: values beyond the range of {dtype}"
            raise TypeError(msg)
    return np.ascontiguousarray(arr, dtype=dtype).reshape(-1)


def array(values: Any, type: pa.DataType, *, what: str = "column") -> pa.Array:
    """``values`` (a list, possibly with None, a numpy array or an Arrow array) as an Arrow
    array of ``type``, as ``pa.array(values, type)`` would build it.

    Raises:
        TypeError: a type this module does not build, or values that do not fit it.
    """
    if isinstance(values, (pa.Array, pa.ChunkedArray)):
        if values.type != type:
            msg = f"{what}: an Arrow array of {values.type} where {type} is expected"
            raise TypeError(msg)
        return values
    n = len(values)
    name = str(type)
    if isinstance(values, np.ndarray):
        valid, nulls = None, 0
        present: Any = values
    else:
        valid, nulls = _validity(values)
        present = values if valid is None else [v for v in values if v is not None]
    vbuf = None if valid is None else _bitmap(valid)

    def spread(filled: npt.NDArray[Any], fill: Any) -> npt.NDArray[Any]:
        # The present values at their rows, ``fill`` under the nulls.
        if valid is None:
            return filled
        out = np.full(n, fill, dtype=filled.dtype)
        out[valid] = filled
        return out

    if name in _NUMERIC:
        data = spread(_numbers(present, _NUMERIC[name], what), 0)
        return pa.Array.from_buffers(type, n, [vbuf, pa.py_buffer(data)], null_count=nulls)
    if name == "bool":
        bits = spread(_numbers(present, np.dtype(bool), what), False)
        return pa.Array.from_buffers(type, n, [vbuf, _bitmap(bits)], null_count=nulls)
    if name in _BYTES:
        if isinstance(values, np.ndarray):
            present = values.tolist()
        text = name.endswith("string")
        try:
            raw = [v.encode("utf-8") if text else bytes(v) for v in present]
        except (AttributeError, TypeError):
            msg = f"{what}: a value that is not {'a str' if text else 'bytes'}"
            raise TypeError(msg) from None
        lengths = spread(np.fromiter(map(len, raw), dtype=np.int64, count=len(raw)), 0)
        offsets = np.zeros(n + 1, dtype=_BYTES[name])
        np.cumsum(lengths, out=offsets[1:])
        return pa.Array.from_buffers(
            type, n, [vbuf, pa.py_buffer(offsets), pa.py_buffer(b"".join(raw))], null_count=nulls
        )
    if pa.types.is_list(type) and str(type.value_type) in _NUMERIC:
        dtype = _NUMERIC[str(type.value_type)]
        parts = [_numbers(v, dtype, what) for v in present]
        lengths = spread(np.fromiter(map(len, parts), dtype=np.int64, count=len(parts)), 0)
        offsets = np.zeros(n + 1, dtype=np.int32)
        np.cumsum(lengths, out=offsets[1:])
        child = array(np.concatenate(parts) if parts else np.empty(0, dtype), type.value_type)
        return pa.Array.from_buffers(
            type, n, [vbuf, pa.py_buffer(offsets)], null_count=nulls, children=[child]
        )
    msg = f"{what}: no buffer builder for Arrow type {type}"
    raise TypeError(msg)


def repeat(value: str, n: int) -> pa.Array:
    """``n`` copies of the string ``value`` as a ``string`` array, as
    ``pa.repeat(pa.scalar(value, pa.string()), n)`` gives them."""
    raw = value.encode("utf-8")
    offsets = np.arange(n + 1, dtype=np.int32) * len(raw)
    return pa.Array.from_buffers(
        pa.string(), n, [None, pa.py_buffer(offsets), pa.py_buffer(raw * n)]
    )


def table(columns: Mapping[str, Any], schema: pa.Schema) -> pa.Table:
    """A table of ``schema`` from ``columns`` (name to values, as :func:`array` takes them),
    as ``pa.table(columns, schema=schema)`` would build it.

    Raises:
        TypeError: a column is missing or its values do not fit its field.
    """
    missing = [f.name for f in schema if f.name not in columns]
    if missing:
        msg = f"columns missing for the table: {', '.join(missing)}"
        raise TypeError(msg)
    arrays = [array(columns[f.name], f.type, what=f.name) for f in schema]
    return pa.Table.from_arrays(arrays, schema=schema)


def to_numpy(values: pa.Array | pa.ChunkedArray) -> npt.NDArray[Any]:
    """A numeric Arrow column without nulls as a numpy array (a view of a single chunk's
    buffer, read-only; a copy of several), as its ``to_numpy()`` gives it. Other columns
    (nulls, booleans, strings) go through ``to_numpy(zero_copy_only=False)``."""
    chunks = values.chunks if isinstance(values, pa.ChunkedArray) else [values]
    dtype = _NUMERIC.get(str(values.type))
    if dtype is None or any(c.null_count for c in chunks):
        return np.asarray(values.to_numpy(zero_copy_only=False))
    parts = [
        np.frombuffer(c.buffers()[1], dtype, len(c), c.offset * dtype.itemsize)
        if len(c)
        else np.empty(0, dtype)
        for c in chunks
    ]
    if len(parts) == 1:
        return parts[0]
    return np.concatenate(parts) if parts else np.empty(0, dtype)


__all__ = ["array", "repeat", "table", "to_numpy"]
