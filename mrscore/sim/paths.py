"""Shortest paths on the planning grid: Dijkstra over its blocks, 8-connected, no corner cutting.

:func:`dijkstra` gives the distance to every block at once, or stops at the first goal block
(the nearest frontier); :func:`extract_path` follows its parents back. The grid's codes are
:data:`CLOSED`, :data:`REACHABLE` (a goal may lie there, no path passes through) and
:data:`OPEN` (see :func:`mrscore.sim.planning.planning_grid`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

#: Codes of the planning grid (see :func:`mrscore.sim.planning.traversable_blocks`).
CLOSED = 0
REACHABLE = 1
OPEN = 2


@numba.njit(cache=True)
def _push(hd: npt.NDArray[np.float64], hi: npt.NDArray[np.int64], n: int, d: float, i: int) -> int:
    """Add (d, i) to the binary heap of size ``n`` held in ``hd``/``hi``; the new size."""
    j = n
    while j > 0:
        p = (j - 1) // 2
        if hd[p] <= d:
            break
        hd[j] = hd[p]
        hi[j] = hi[p]
        j = p
    hd[j] = d
    hi[j] = i
    return n + 1


@numba.njit(cache=True)
def _pop(hd: npt.NDArray[np.float64], hi: npt.NDArray[np.int64], n: int) -> int:
    """Remove the heap's top (read it from ``hd[0]``/``hi[0]`` first); the new size."""
    n -= 1
    d = hd[n]
    x = hi[n]
    j = 0
    while True:
        a = 2 * j + 1
        if a >= n:
            break
        b = a + 1
        m = b if (b < n and hd[b] < hd[a]) else a
        if d <= hd[m]:
            break
        hd[j] = hd[m]
        hi[j] = hi[m]
        j = m
    hd[j] = d
    hi[j] = x
    return n


#: Heap buffers of :func:`dijkstra`, by grid size: allocated once, reused by every search.
_HEAPS: dict[int, tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]] = {}


#: :func:`dijkstra`'s ``start_exits`` when every neighbour of the start may be entered.
ALL_EXITS = 0x1FF


def exit_bit(dr: int, dc: int) -> int:
    """The bit of a ``start_exits`` mask for the neighbour at row/column offset (dr, dc)."""
    return 1 << ((dr + 1) * 3 + (dc + 1))


def dijkstra(
    traversable: npt.NDArray[np.uint8],
    start: int,
    goals: npt.NDArray[np.uint8],
    early_exit: bool,
    start_exits: int = ALL_EXITS,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], int]:
    """Shortest 8-connected paths from flat index ``start`` over :data:`OPEN` blocks; a path
    may also end in a goal block that is :data:`REACHABLE`. ``start_exits`` (bits of
    :func:`exit_bit`) says which neighbours the start block may step into directly: the
    robot's straight move to a neighbour's anchor must not cross a known wall (see
    :func:`mrscore.sim.planning.start_exits`).

    Returns ``(dist, parent, found)``: distances in blocks (inf where unreached), the parent of
    every settled block (-1 at the start) and, with ``early_exit``, the first goal block settled
    (the nearest one, -1 if none); without it ``found`` is -1 and every block is settled.
    The start block counts as traversable even when the map says otherwise (a robot next to an
    obstacle must still be able to leave).
    """
    n = int(traversable.size)
    heap = _HEAPS.get(n)
    if heap is None:
        # Every push follows a relaxation that lowered a distance: at most 8 per block.
        heap = (np.empty(8 * n + 8), np.empty(8 * n + 8, dtype=np.int64))
        _HEAPS.clear()
        _HEAPS[n] = heap
    dist, parent, found = _dijkstra(
        traversable, start, goals, early_exit, heap[0], heap[1], start_exits
    )
    return dist, parent, int(found)


@numba.njit(cache=True, inline="always")
def expand(
    u: int,
    d: float,
    flat_t: npt.NDArray[np.uint8],
    flat_g: npt.NDArray[np.uint8],
    nr: int,
    nc: int,
    inv_nc: float,
    dist: npt.NDArray[np.float64],
    parent: npt.NDArray[np.int64],
    hd: npt.NDArray[np.float64],
    hi: npt.NDArray[np.int64],
    size: int,
    exits: int,
) -> int:
    """Relax the 8 neighbours of block ``u`` (settled at ``d``) on the planning grid: open
    blocks, and reachable goal blocks; diagonals (length sqrt 2) only between two open
    orthogonal neighbours; of those, only the ones whose bit is set in ``exits`` (see
    :func:`exit_bit`; :data:`ALL_EXITS` but at the start). Returns the heap's new size."""
    sq2 = math.sqrt(2.0)
    ur = int((u + 0.5) * inv_nc)
    uc = u - ur * nc
    for dr in range(-1, 2):
        for dc in range(-1, 2):
            if dr == 0 and dc == 0:
                continue
            vr = ur + dr
            vc = uc + dc
            if vr < 0 or vr >= nr or vc < 0 or vc >= nc:
                continue
            if not (exits >> ((dr + 1) * 3 + (dc + 1))) & 1:
                continue
            v = vr * nc + vc
            if not (flat_t[v] == OPEN or (flat_t[v] == REACHABLE and flat_g[v])):
                continue
            if dr != 0 and dc != 0:
                # No corner cutting: both orthogonal neighbours must be open.
                if flat_t[ur * nc + vc] != OPEN or flat_t[vr * nc + uc] != OPEN:
                    continue
                nd = d + sq2
            else:
                nd = d + 1.0
            if nd < dist[v]:
                dist[v] = nd
                parent[v] = u
                size = _push(hd, hi, size, nd, v)
    return size


@numba.njit(cache=True)
def _dijkstra(
    traversable: npt.NDArray[np.uint8],
    start: int,
    goals: npt.NDArray[np.uint8],
    early_exit: bool,
    hd: npt.NDArray[np.float64],
    hi: npt.NDArray[np.int64],
    start_exits: int,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], int]:
    nr, nc = traversable.shape
    n = nr * nc
    dist = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    size = _push(hd, hi, 0, 0.0, start)
    dist[start] = 0.0
    flat_t = traversable.ravel()
    flat_g = goals.ravel()
    # Row of a flat index by a multiplication: an integer division per block costs more than
    # the rest of its expansion (exact while n is far below 2**52).
    inv_nc = 1.0 / nc
    while size > 0:
        d = hd[0]
        u = hi[0]
        size = _pop(hd, hi, size)
        # Entries are pushed only when they lower a distance: a larger one is stale, and the
        # first pop of a block (at its final distance) settles it.
        if d > dist[u]:
            continue
        if early_exit and flat_g[u] and u != start:
            return dist, parent, u
        if flat_t[u] != OPEN and u != start:
            continue
        exits = start_exits if u == start else ALL_EXITS
        size = expand(u, d, flat_t, flat_g, nr, nc, inv_nc, dist, parent, hd, hi, size, exits)
    if early_exit and flat_g[start]:
        return dist, parent, start
    return dist, parent, -1


@numba.njit(cache=True)
def extract_path(parent: npt.NDArray[np.int64], goal: int) -> npt.NDArray[np.int64]:
    """Flat block indices (int64 array) from the start to ``goal`` (inclusive) following
    ``parent`` (from :func:`dijkstra`)."""
    n = 1
    b = goal
    while parent[b] >= 0:
        b = parent[b]
        n += 1
    out = np.empty(n, dtype=np.int64)
    b = goal
    for i in range(n - 1, -1, -1):
        out[i] = b
        b = parent[b]
    return out


__all__ = [
    "ALL_EXITS",
    "CLOSED",
    "OPEN",
    "REACHABLE",
    "dijkstra",
    "exit_bit",
    "expand",
    "extract_path",
]
