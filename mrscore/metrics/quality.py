"""Map error against the ground truth (docs/metrics.md): the known cells whose class differs from G.

Inputs are class rasters on G's lattice (UNKNOWN -1, FREE 0, OCCUPIED 100), as produced by
:func:`mrscore.maps.resample.resample_to_grid`; cells a map knows outside G's extent are
passed in as counts, since they have no G cell to compare with and are errors by definition.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN


def error_mask(classes: npt.NDArray[np.int8], truth: npt.NDArray[np.int8]) -> npt.NDArray[np.bool_]:
    """Cells of G that the map knows with a class different from G's (a known cell where G
    itself is unknown counts: its class differs)."""
    out: npt.NDArray[np.bool_] = (classes != UNKNOWN) & (classes != truth)
    return out


def map_error_cells(
    classes: npt.NDArray[np.int8], truth: npt.NDArray[np.int8], outside_cells: int = 0
) -> int:
    """|error|: error cells inside G plus ``outside_cells`` known cells beyond G's extent."""
    return int(np.count_nonzero(error_mask(classes, truth))) + int(outside_cells)


def tolerant_error_cells(
    classes: npt.NDArray[np.int8],
    truth: npt.NDArray[np.int8],
    tolerance_cells: int,
    outside_cells: int = 0,
) -> int:
    """|error| with a tolerance of k cells: an error cell with a G cell of the map's class
    within k cells (Chebyshev distance, the 8-neighbourhood for k = 1) is not an error.

    Raises:
        ValueError: for a negative tolerance.
    """
    if tolerance_cells < 0:
        msg = f"tolerance_cells = {tolerance_cells} must be >= 0"
        raise ValueError(msg)
    err = error_mask(classes, truth)
    if tolerance_cells == 0 or not err.any():
        return int(np.count_nonzero(err)) + int(outside_cells)
    k = tolerance_cells
    rows, cols = np.nonzero(err)
    if rows.size * (2 * k + 1) ** 2 < err.size // 4:
        return _sparse_tolerant(classes, truth, rows, cols, k) + int(outside_cells)
    # Dense errors: on the bounding box of the error cells, padded by k, a square maximum
    # filter of size 2k+1 is the Chebyshev distance transform thresholded at k. (scipy is
    # imported here, not with the module: a run whose map has few errors never needs it.)
    from scipy import ndimage

    r0, r1 = max(int(rows.min()) - k, 0), min(int(rows.max()) + k + 1, err.shape[0])
    c0, c1 = max(int(cols.min()) - k, 0), min(int(cols.max()) + k + 1, err.shape[1])
    t = truth[r0:r1, c0:c1]
    m = classes[r0:r1, c0:c1]
    e = err[r0:r1, c0:c1]
    remaining = 0
    for cls in (FREE, OCCUPIED):
        sel = e & (m == cls)
        if not sel.any():
            continue
        near = ndimage.maximum_filter((t == cls).astype(np.uint8), size=2 * k + 1, mode="constant")
        remaining += int(np.count_nonzero(sel & (near == 0)))
    return remaining + int(outside_cells)


def _sparse_tolerant(
    classes: npt.NDArray[np.int8],
    truth: npt.NDArray[np.int8],
    rows: npt.NDArray[np.intp],
    cols: npt.NDArray[np.intp],
    k: int,
) -> int:
    """Error cells (at ``rows``, ``cols``) with no truth cell of their class within k cells,
    found by looking at the (2k+1)² neighbours of each: cheaper than a filter over the whole
    grid when errors are few."""
    mine = classes[rows, cols]
    forgiven = np.zeros(rows.shape, dtype=bool)
    n_rows, n_cols = truth.shape
    for dr in range(-k, k + 1):
        r = rows + dr
        r_ok = (r >= 0) & (r < n_rows)
        for dc in range(-k, k + 1):
            c = cols + dc
            ok = r_ok & (c >= 0) & (c < n_cols)
            hit = np.zeros(rows.shape, dtype=bool)
            hit[ok] = truth[r[ok], c[ok]] == mine[ok]
            forgiven |= hit
    return int(np.count_nonzero(~forgiven))


@dataclass(frozen=True)
class ClassCounts:
    """Per-class agreement of a map with G, in cells.

    Attributes:
        known: cells the map marks with this class (inside G and outside its extent).
        correct: of those, cells where G has the same class.
        truth: cells of E where G has this class.
        found: cells of E where G has this class and the map agrees.
    """

    known: int
    correct: int
    truth: int
    found: int

    @property
    def precision(self) -> float | None:
        """correct / known; None when the map marks no cell of this class."""
        return self.correct / self.known if self.known else None

    @property
    def recall(self) -> float | None:
        """found / truth; None when E holds no cell of this class."""
        return self.found / self.truth if self.truth else None


def class_counts(
    classes: npt.NDArray[np.int8],
    truth: npt.NDArray[np.int8],
    explorable: npt.NDArray[np.bool_],
    cls: int,
    outside_cells: int = 0,
) -> ClassCounts:
    """Agreement counts for class ``cls`` (FREE or OCCUPIED); ``outside_cells`` are the map's
    cells of that class beyond G's extent (all wrong)."""
    mine = classes == cls
    theirs = truth == cls
    agree = mine & theirs
    return ClassCounts(
        known=int(np.count_nonzero(mine)) + int(outside_cells),
        correct=int(np.count_nonzero(agree)),
        truth=int(np.count_nonzero(theirs & explorable)),
        found=int(np.count_nonzero(agree & explorable)),
    )
