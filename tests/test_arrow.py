"""Arrow arrays built from their buffers (mrscore._arrow) equal pyarrow's own conversion."""

from __future__ import annotations

from typing import Any

import numpy as np
import pyarrow as pa
import pytest

from mrscore import _arrow

CASES: list[tuple[pa.DataType, list[Any]]] = [
    (pa.float64(), [1.5, None, -0.0, float("inf"), 2.0**-1074]),
    (pa.float32(), [1.5, None, 3.25]),
    (pa.int64(), [1, None, -(2**63), 2**63 - 1]),
    (pa.int32(), [7, -7, None]),
    (pa.uint16(), [0, 65535, None]),
    (pa.int8(), [-128, 127]),
    (pa.bool_(), [True, None, False, True, True, False, False, True, True]),
    (pa.string(), ["robot_0", None, "", "ümlaut ✓"]),
    (pa.large_string(), ["a", "bc", None]),
    (pa.binary(), [b"\x00\x01", None, b""]),
    (pa.large_binary(), [b"raster", b"", None, bytes(range(256))]),
    (pa.list_(pa.float32()), [np.arange(3, dtype=np.float32), None, np.empty(0, np.float32)]),
    (pa.list_(pa.float64()), [[1.0, 2.0], [3.0]]),
]


@pytest.mark.parametrize(("type_", "values"), CASES, ids=[str(t) for t, _ in CASES])
def test_lists_with_nulls_build_as_pyarrow_builds_them(
    type_: pa.DataType, values: list[Any]
) -> None:
    got = _arrow.array(values, type_)
    got.validate(full=True)
    want = pa.array(values, type_)
    assert got.equals(want), (got, want)
    assert got.null_count == want.null_count
    assert _arrow.array([], type_).equals(pa.array([], type_))


@pytest.mark.parametrize("dtype", [np.float64, np.float32, np.int64, np.int32, np.uint8, np.bool_])
def test_numpy_columns_build_as_pyarrow_builds_them(dtype: type) -> None:
    rng = np.random.default_rng(3)
    values = (rng.standard_normal(1000) * 100).astype(dtype)
    type_ = pa.from_numpy_dtype(np.dtype(dtype))
    assert _arrow.array(values, type_).equals(pa.array(values, type_))
    # A strided view (a column of a 2-D array) is packed first.
    xy = rng.standard_normal((50, 2))
    assert _arrow.array(xy[:, 1], pa.float64()).equals(pa.array(xy[:, 1], pa.float64()))


def test_tables_and_repeated_strings() -> None:
    schema = pa.schema(
        [("robot", pa.string()), ("t_s", pa.float64()), ("n", pa.int64()), ("ok", pa.bool_())]
    )
    cols = {"robot": _arrow.repeat("robot_1", 4), "t_s": np.arange(4.0), "n": [1, 2, None, 4]}
    cols["ok"] = [True, False, True, None]
    got = _arrow.table(cols, schema)
    plain = {**cols, "robot": ["robot_1"] * 4}
    assert got.equals(pa.table(plain, schema=schema))
    assert _arrow.repeat("x", 0).equals(pa.array([], pa.string()))
    with pytest.raises(TypeError, match="columns missing for the table: ok"):
        _arrow.table({k: v for k, v in cols.items() if k != "ok"}, schema)


def test_to_numpy_reads_every_chunk_and_offset() -> None:
    chunked = pa.chunked_array([pa.array([1.0, 2.0, 3.0]).slice(1), pa.array([4.0])])
    assert np.array_equal(_arrow.to_numpy(chunked), [2.0, 3.0, 4.0])
    sliced = pa.array(np.arange(10, dtype=np.int32)).slice(3, 4)
    assert np.array_equal(_arrow.to_numpy(sliced), [3, 4, 5, 6])
    assert _arrow.to_numpy(sliced).dtype == np.int32
    assert _arrow.to_numpy(pa.chunked_array([], pa.float64())).shape == (0,)
    # Nulls read as pyarrow reads them (NaN in a float column).
    with_null = _arrow.to_numpy(pa.chunked_array([pa.array([1, None], pa.int64())]))
    assert np.isnan(with_null[1]) and with_null[0] == 1


@pytest.mark.parametrize(
    ("type_", "values", "message"),
    [
        (pa.int64(), [1.5], "float64 do not fit a column of int64"),
        (pa.float64(), ["1.5"], "do not fit a column of float64"),
        (pa.int64(), [True], "booleans in a column of int64"),
        (pa.uint16(), [70000], "beyond the range of uint16"),
        (pa.string(), [b"bytes"], "a value that is not a str"),
        (pa.time64("us"), [1], "no buffer builder for Arrow type time64"),
        (pa.float64(), pa.array([1], pa.int64()), "an Arrow array of int64 where double"),
    ],
)
def test_values_that_do_not_fit_are_refused(type_: pa.DataType, values: Any, message: str) -> None:
    with pytest.raises(TypeError, match=message):
        _arrow.array(values, type_, what="value")
