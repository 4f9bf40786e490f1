"""The first-known-time rasters of RunLog layout 2 (``spec/v1/runlog.md``): a table of the
distinct float32 times and an index raster into it, stored as byte planes.

The index is exact: every float32 bit pattern of the raster is a table entry (the canonical NaN
0x7FC00000, "never known", is index 0 and not in the table), so decoding gives the raster back
bit for bit. Snapshots flushed together share one table, so that the same time has the same
index in every robot's raster and the compressor finds what the robots' maps share.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

#: The bit pattern of numpy's NaN: "never known", index 0.
NEVER_BITS = np.uint32(0x7FC00000)


def time_table(rasters: Sequence[npt.NDArray[np.float32]]) -> npt.NDArray[np.uint32]:
    """The distinct bit patterns of ``rasters`` (without the canonical NaN), increasing."""
    parts = [np.unique(np.ascontiguousarray(r, dtype="<f4").view(np.uint32)) for r in rasters]
    table: npt.NDArray[np.uint32] = (
        np.unique(np.concatenate(parts)) if parts else np.zeros(0, np.uint32)
    )
    out: npt.NDArray[np.uint32] = table[table != NEVER_BITS]
    return out


def index_width(entries: int) -> int:
    """Bytes per cell of an index raster into a table of ``entries`` times (index 0: never)."""
    return 2 if entries < 0xFFFF else 4


def encode_first_known(raster: npt.NDArray[np.float32], table: npt.NDArray[np.uint32]) -> bytes:
    """The index raster of ``raster`` into ``table`` as byte planes: every cell's lowest byte,
    row-major, then every cell's next byte, and so on (:func:`index_width` planes)."""
    bits = np.ascontiguousarray(raster, dtype="<f4").view(np.uint32).ravel()
    index = np.searchsorted(table, bits).astype(np.uint32) + 1
    index[bits == NEVER_BITS] = 0
    width = index_width(table.size)
    cells = index.astype("<u2" if width == 2 else "<u4")
    return cells.view(np.uint8).reshape(-1, width).T.tobytes()


def decode_first_known(
    blob: bytes | memoryview, table: npt.NDArray[np.uint32], shape: tuple[int, int]
) -> npt.NDArray[np.float32]:
    """The float32 raster of an index raster written by :func:`encode_first_known`.

    Raises:
        ValueError: the blob is not ``rows * cols`` cells of the table's width, or an index
            points past the table.
    """
    width = index_width(table.size)
    n = shape[0] * shape[1]
    planes = np.frombuffer(blob, dtype=np.uint8)
    if planes.size != n * width:
        msg = f"holds {planes.size} bytes, not {n} cells of {width} bytes"
        raise ValueError(msg)
    index = np.ascontiguousarray(planes.reshape(width, n).T).view("<u2" if width == 2 else "<u4")
    index = index.ravel()
    if n and int(index.max()) > table.size:
        msg = f"an index ({int(index.max())}) points past the {table.size} times of the table"
        raise ValueError(msg)
    lookup = np.concatenate([np.array([NEVER_BITS], np.uint32), table])
    out: npt.NDArray[np.float32] = lookup[index].view(np.float32).reshape(shape)
    return out
