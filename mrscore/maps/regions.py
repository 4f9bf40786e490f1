"""The explorable region of a ground-truth grid (metric definition v1, DESIGN §5).

This is the one implementation used by the scorer, the simulator and the terrain descriptors.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from mrscore.maps.grid import FREE, OCCUPIED

AreaBasis = Literal["explorable", "free"]

#: 8-connectivity, as the metric definition states; the rasteriser guarantees that walls are
#: 4-connected chains of OCCUPIED cells, so no diagonal step leaks through a wall.
_EIGHT = np.ones((3, 3), dtype=bool)


def reachable_free(
    classes: npt.NDArray[np.int8], start_cells: Sequence[tuple[int, int]]
) -> npt.NDArray[np.bool_]:
    """FREE cells 8-connected to at least one start cell.

    Args:
        classes: int8 array (rows, cols) of FREE (0) / OCCUPIED (100) / UNKNOWN (-1) classes;
            anything but FREE is not free.
        start_cells: ``(row, col)`` of each start; starts outside the array or on a cell that
            is not FREE reach nothing.

    Returns:
        bool array of the shape of ``classes``.
    """
    free = classes == FREE
    labels, _count = ndimage.label(free, structure=_EIGHT)
    rows, cols = classes.shape
    wanted = {int(labels[r, c]) for r, c in start_cells if 0 <= r < rows and 0 <= c < cols} - {0}
    if not wanted:
        return np.zeros(classes.shape, dtype=bool)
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
        basis: ``"explorable"``: FREE cells 8-connected to a start cell plus the OCCUPIED cells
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
    grown = np.asarray(ndimage.binary_dilation(region, structure=_EIGHT), dtype=bool)
    out: npt.NDArray[np.bool_] = region | (grown & (classes == OCCUPIED))
    return out


__all__ = ["AreaBasis", "explorable_region", "reachable_free"]
