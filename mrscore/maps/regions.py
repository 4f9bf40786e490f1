"""The explorable region of a ground-truth grid (metric definition v2, ``docs/metrics.md``).

This is the one implementation used by the scorer, the simulator and the terrain descriptors.

Reachability is 4-connected: a robot cannot pass between two diagonally touching OCCUPIED
cells, so a wall one cell thick closes whether it runs along an axis or diagonally, on raster
and geometry ground truths alike (v1 used 8-connectivity and leaked through diagonal raster
walls). The walls seen from the reachable cells are the OCCUPIED cells 8-adjacent to them.

The FREE cells 4-connected to the starts are found by filling with numpy on small grids (a
scoring grid of a room or a building): whole runs of FREE cells along rows and columns are
taken at once, then one 4-neighbour step, until nothing is added. When that would take many
steps (a large or maze-like grid), scipy's connected-component labelling is used instead; its
import alone takes longer than filling a small grid. Both give the same cells.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import FREE, OCCUPIED

AreaBasis = Literal["explorable", "free"]

#: 4-connectivity of the FREE cells a robot can reach (metric definition v2).
_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)

#: Grids of more cells than this are labelled by scipy without trying the numpy fill.
FILL_MAX_CELLS = 1_000_000
#: The numpy fill gives up (and scipy labels the grid) after this many cells × steps.
FILL_BUDGET = 10_000_000


def dilate8(mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """``mask`` grown by one cell in the 8-neighbourhood (cells beyond the edge are False):
    scipy's ``binary_dilation`` with a 3 x 3 structure, as two 3-cell passes."""
    out = mask.copy()
    out[1:, :] |= mask[:-1, :]
    out[:-1, :] |= mask[1:, :]
    rows = out.copy()
    out[:, 1:] |= rows[:, :-1]
    out[:, :-1] |= rows[:, 1:]
    return out


def dilate4(mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """``mask`` grown by one cell in the 4-neighbourhood (cells beyond the edge are False)."""
    out = mask.copy()
    out[1:, :] |= mask[:-1, :]
    out[:-1, :] |= mask[1:, :]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


def _run_ids(free: npt.NDArray[np.bool_]) -> npt.NDArray[np.int32]:
    """For every FREE cell the number (1, 2, ...) of the run of FREE cells along its row that
    holds it; 0 on other cells."""
    flat = np.ascontiguousarray(free).ravel()
    starts = flat.copy()
    starts[1:] &= ~flat[:-1]
    starts[:: free.shape[1]] = flat[:: free.shape[1]]  # a run does not go on to the next row
    ids = np.cumsum(starts, dtype=np.int32)
    ids[~flat] = 0
    return ids.reshape(free.shape)


def _fill_runs(
    reached: npt.NDArray[np.bool_], ids: npt.NDArray[np.int32], n_ids: int
) -> npt.NDArray[np.bool_]:
    """Every cell of a run (numbered by ``ids``) that holds a reached cell."""
    hit = np.zeros(n_ids + 1, dtype=bool)
    hit[ids[reached]] = True
    hit[0] = False
    out: npt.NDArray[np.bool_] = hit[ids]
    return out


def _fill(
    free: npt.NDArray[np.bool_], seeds: npt.NDArray[np.bool_]
) -> npt.NDArray[np.bool_] | None:
    """The FREE cells 4-connected to ``seeds`` (FREE cells), or None when it would take more
    than :data:`FILL_BUDGET` cells × steps."""
    row_ids = _run_ids(free)
    col_ids = _run_ids(free.T).T
    n_row, n_col = int(row_ids.max()), int(col_ids.max())
    reached = seeds
    count = int(np.count_nonzero(reached))
    for _ in range(max(1, FILL_BUDGET // free.size)):
        reached = _fill_runs(reached, row_ids, n_row)
        reached = _fill_runs(reached, col_ids, n_col)
        reached = dilate4(reached)
        reached &= free
        grown = int(np.count_nonzero(reached))
        if grown == count:
            return reached
        count = grown
    return None


def reachable_free(
    classes: npt.NDArray[np.int8], start_cells: Sequence[tuple[int, int]]
) -> npt.NDArray[np.bool_]:
    """FREE cells 4-connected to at least one start cell.

    Args:
        classes: int8 array (rows, cols) of FREE (0) / OCCUPIED (100) / UNKNOWN (-1) classes;
            anything but FREE is not free.
        start_cells: ``(row, col)`` of each start; starts outside the array or on a cell that
            is not FREE reach nothing.

    Returns:
        bool array of the shape of ``classes``.
    """
    free = classes == FREE
    rows, cols = classes.shape
    inside = [(r, c) for r, c in start_cells if 0 <= r < rows and 0 <= c < cols and free[r, c]]
    if not inside:
        return np.zeros(classes.shape, dtype=bool)
    if free.size <= FILL_MAX_CELLS:
        seeds = np.zeros(classes.shape, dtype=bool)
        for r, c in inside:
            seeds[r, c] = True
        filled = _fill(free, seeds)
        if filled is not None:
            return filled
    from scipy import ndimage

    labels, _count = ndimage.label(free, structure=_FOUR)
    wanted = {int(labels[r, c]) for r, c in inside}
    return np.asarray(np.isin(labels, np.fromiter(wanted, dtype=labels.dtype)), dtype=bool)


def explorable_region(
    classes: npt.NDArray[np.int8],
    start_cells: Sequence[tuple[int, int]],
    basis: AreaBasis = "explorable",
) -> npt.NDArray[np.bool_]:
    """The cells E that count towards the explorable area P = |E|·a.

    Args:
        classes: int8 array (rows, cols): FREE (0), OCCUPIED (100); UNKNOWN (-1) is allowed
            and is treated as not free (and never counted).
        start_cells: ``(row, col)`` of every robot's start cell.
        basis: ``"explorable"``: FREE cells 4-connected to a start cell plus the OCCUPIED cells
            8-adjacent to them (the walls a sensor can see); ``"free"``: the FREE cells only.

    Returns:
        bool array of the shape of ``classes``, True on the cells of E.

    Raises:
        ValueError: ``classes`` is not 2-D or ``basis`` is unknown.
    """
    if classes.ndim != 2:
        msg = f"classes must be a 2-D array, got shape {classes.shape}"
        raise ValueError(msg)
    if basis not in ("explorable", "free"):
        msg = f"basis = {basis!r} is not one of 'explorable', 'free'"
        raise ValueError(msg)
    region = reachable_free(classes, start_cells)
    if basis == "free" or not region.any():
        return region
    out: npt.NDArray[np.bool_] = region | (dilate8(region) & (classes == OCCUPIED))
    return out


__all__ = ["AreaBasis", "dilate4", "dilate8", "explorable_region", "reachable_free"]
