"""Frontier detection (Yamauchi 1998): known-FREE cells with an unknown 4-neighbour.

Frontiers are found on the robot's fine map and counted per planning block (a square of
``k x k`` fine cells of the coarse planning grid, see :mod:`mrscore.sim.planning`), once per
planning request rather than once per simulation step.
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

from mrscore.sim.mapping import L_FREE_MAX, L_OCC_MIN, LogOdds

#: A planning block is a frontier target when it holds at least this many frontier cells.
#: One: a sharp diagonal frontier has a single frontier cell per 2 x 2 block, and every
#: unknown cell of the explorable region counts towards the target coverage.
MIN_FRONTIER_CELLS = 1


@numba.njit(cache=True)
def _is_unknown(v: float) -> bool:
    return L_FREE_MAX < v < L_OCC_MIN


@numba.njit(cache=True)
def is_frontier_cell(logodds: LogOdds, r: int, c: int) -> bool:
    """True when fine cell (r, c) is FREE and has an unknown 4-neighbour inside the grid."""
    rows, cols = logodds.shape
    if logodds[r, c] > L_FREE_MAX:
        return False
    if r > 0 and _is_unknown(logodds[r - 1, c]):
        return True
    if r + 1 < rows and _is_unknown(logodds[r + 1, c]):
        return True
    if c > 0 and _is_unknown(logodds[r, c - 1]):
        return True
    return c + 1 < cols and _is_unknown(logodds[r, c + 1])


@numba.njit(cache=True)
def frontier_counts(logodds: LogOdds, k: int) -> npt.NDArray[np.int32]:
    """Number of frontier cells in every ``k x k`` block; shape ``(ceil(rows/k), ceil(cols/k))``."""
    rows, cols = logodds.shape
    out = np.zeros(((rows + k - 1) // k, (cols + k - 1) // k), dtype=np.int32)
    free_max = np.float32(L_FREE_MAX)
    occ_min = np.float32(L_OCC_MIN)
    for r in range(rows):
        for c in range(cols):
            if logodds[r, c] > free_max:
                continue
            f = False
            if r > 0:
                v = logodds[r - 1, c]
                f = free_max < v < occ_min
            if not f and r + 1 < rows:
                v = logodds[r + 1, c]
                f = free_max < v < occ_min
            if not f and c > 0:
                v = logodds[r, c - 1]
                f = free_max < v < occ_min
            if not f and c + 1 < cols:
                v = logodds[r, c + 1]
                f = free_max < v < occ_min
            if f:
                out[r // k, c // k] += 1
    return out


@numba.njit(cache=True)
def block_is_frontier(logodds: LogOdds, k: int, br: int, bc: int) -> bool:
    """True while block (br, bc) still holds :data:`MIN_FRONTIER_CELLS` frontier cells: the
    cheap check that tells a robot its goal is still worth reaching."""
    rows, cols = logodds.shape
    n = 0
    for r in range(br * k, min(rows, br * k + k)):
        for c in range(bc * k, min(cols, bc * k + k)):
            if is_frontier_cell(logodds, r, c):
                n += 1
    return n >= MIN_FRONTIER_CELLS


__all__ = ["MIN_FRONTIER_CELLS", "block_is_frontier", "frontier_counts", "is_frontier_cell"]
