"""Path planning on an inflated, coarse copy of a robot's map.

The planning grid has blocks of ``k x k`` fine map cells (about :data:`PLANNING_CELL_M` on a
side). Known OCCUPIED fine cells are inflated by the robot's footprint radius plus
:data:`CLEARANCE_M`, measured from the cell's square (see :func:`inflation_offsets`); a block is
traversable when one of its fine cells is known FREE outside the inflation, and a path through it
passes that cell nearest the block centre (its anchor), so that a gap of two footprint radii plus
the clearance (a 1 m door for a 0.26 m robot) stays open at any alignment of the blocks.
Frontier goals are taken only in blocks whose centre cell is outside the inflation. Dijkstra
from the robot (8-connected, no corner cutting) gives the distance to every block at once, or
stops at the first goal block for the nearest frontier (:mod:`mrscore.sim.paths`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from mrscore.sim.mapping import L_FREE_MAX, L_OCC_MIN, LogOdds
from mrscore.sim.paths import ALL_EXITS, CLOSED, OPEN, REACHABLE, dijkstra, extract_path
from mrscore.sim.traversal import axis_start

# Cell classes kept by :class:`PlanningState`.
_FREE = 0
_UNKNOWN = 1
_OCC = 2

#: Target edge length of a planning block, metres (a 0.2 m map plans on 0.4 m blocks).
PLANNING_CELL_M = 0.4


def block_size(resolution_m: float) -> int:
    """Fine cells per planning-block edge for a map of ``resolution_m``."""
    return max(1, math.floor(PLANNING_CELL_M / resolution_m + 1e-9))


#: Clearance kept between the footprint and known obstacles when planning, metres.
CLEARANCE_M = 0.03


def inflation_offsets(
    radius_m: float, resolution_m: float, clearance_m: float = CLEARANCE_M
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Row and column offsets of the cells whose centre is closer than ``radius_m +
    clearance_m`` (metres) to the square of the cell at offset (0, 0) of edge ``resolution_m``:
    the cells where the centre of a robot of that footprint radius would overlap the obstacle."""
    reach = (radius_m + clearance_m) / resolution_m
    n = math.ceil(reach + 0.5)
    rr, cc = np.mgrid[-n : n + 1, -n : n + 1]
    gap_r = np.clip(np.abs(rr) - 0.5, 0.0, None)
    gap_c = np.clip(np.abs(cc) - 0.5, 0.0, None)
    inside = gap_r * gap_r + gap_c * gap_c < reach * reach
    return rr[inside].astype(np.int64), cc[inside].astype(np.int64)


def disc_offsets(radius_cells: float) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Row and column offsets of the cells whose centres lie within ``radius_cells``."""
    n = math.ceil(radius_cells)
    rr, cc = np.mgrid[-n : n + 1, -n : n + 1]
    inside = rr * rr + cc * cc <= radius_cells * radius_cells + 1e-9
    return rr[inside].astype(np.int64), cc[inside].astype(np.int64)


@numba.njit(cache=True)
def planning_grid(
    logodds: LogOdds, k: int, off_r: npt.NDArray[np.int64], off_c: npt.NDArray[np.int64]
) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.float64], npt.NDArray[np.uint8]]:
    """The coarse planning grid, the anchor of every block and which blocks are clear.

    Returns ``(codes, anchors, clear)``: ``codes`` of shape ``(ceil(rows/k), ceil(cols/k))`` are
    :data:`OPEN` (2) when some cell of the block is FREE outside the inflation and at least
    two thirds of its known-or-unknown cells are (paths may cross it), :data:`REACHABLE` (1)
    when some cell is but more are unknown (a path may end there, a frontier goal, but not
    cross it, so that paths do not run through unexplored gaps), :data:`CLOSED` (0) otherwise;
    ``anchors`` (blocks, 2) are the fine-grid (column, row) coordinates, in cells from the
    grid corner, of the centre of the FREE non-inflated cell nearest the block centre (the block
    centre for CLOSED blocks); ``clear`` (same shape as ``codes``) is 1 where the block's
    centre cell is outside the inflation (a goal there does not hug a wall). ``off_r``/``off_c``
    are the inflation (see :func:`inflation_offsets`)."""
    rows, cols = logodds.shape
    blocked = np.zeros((rows, cols), dtype=np.uint8)
    for r in range(rows):
        for c in range(cols):
            if logodds[r, c] >= L_OCC_MIN:
                for j in range(off_r.shape[0]):
                    rr = r + off_r[j]
                    cc = c + off_c[j]
                    if 0 <= rr < rows and 0 <= cc < cols:
                        blocked[rr, cc] = 1
    nr = (rows + k - 1) // k
    nc = (cols + k - 1) // k
    out = np.zeros((nr, nc), dtype=np.uint8)
    anchors = np.empty((nr * nc, 2))
    clear = np.zeros((nr, nc), dtype=np.uint8)
    half = k // 2
    for br in range(nr):
        for bc in range(nc):
            mid_r = br * k + 0.5 * k
            mid_c = bc * k + 0.5 * k
            best = np.inf
            ar = mid_r
            ac = mid_c
            free = 0
            unknown = 0
            for r in range(br * k, min(rows, br * k + k)):
                for c in range(bc * k, min(cols, bc * k + k)):
                    v = logodds[r, c]
                    if v <= L_FREE_MAX:
                        if not blocked[r, c]:
                            free += 1
                            d = (r + 0.5 - mid_r) ** 2 + (c + 0.5 - mid_c) ** 2
                            if d < best:
                                best = d
                                ar = r + 0.5
                                ac = c + 0.5
                    elif v < L_OCC_MIN:
                        unknown += 1
            if not blocked[min(rows - 1, br * k + half), min(cols - 1, bc * k + half)]:
                clear[br, bc] = 1
            b = br * nc + bc
            anchors[b, 0] = ac
            anchors[b, 1] = ar
            if free > 0:
                out[br, bc] = OPEN if free >= 2 * unknown else REACHABLE
    return out, anchors, clear


@numba.njit(cache=True)
def _refresh_block(
    cls: npt.NDArray[np.uint8],
    cover: npt.NDArray[np.int32],
    k: int,
    br: int,
    bc: int,
    codes: npt.NDArray[np.uint8],
    clear: npt.NDArray[np.uint8],
    counts: npt.NDArray[np.int32],
    anchors_m: npt.NDArray[np.float64],
    resolution_m: float,
    ox: float,
    oy: float,
) -> None:
    """Recompute one block of :class:`PlanningState` from the cell classes and the inflation
    cover: the same rules, in the same order, as :func:`planning_grid` and
    :func:`~mrscore.sim.frontiers.frontier_counts`."""
    rows, cols = cls.shape
    nc = codes.shape[1]
    half = k // 2
    mid_r = br * k + 0.5 * k
    mid_c = bc * k + 0.5 * k
    best = np.inf
    ar = mid_r
    ac = mid_c
    free = 0
    unknown = 0
    frontier = 0
    for r in range(br * k, min(rows, br * k + k)):
        for c in range(bc * k, min(cols, bc * k + k)):
            v = cls[r, c]
            if v == _FREE:
                if cover[r, c] == 0:
                    free += 1
                    d = (r + 0.5 - mid_r) ** 2 + (c + 0.5 - mid_c) ** 2
                    if d < best:
                        best = d
                        ar = r + 0.5
                        ac = c + 0.5
                if (
                    (r > 0 and cls[r - 1, c] == _UNKNOWN)
                    or (r + 1 < rows and cls[r + 1, c] == _UNKNOWN)
                    or (c > 0 and cls[r, c - 1] == _UNKNOWN)
                    or (c + 1 < cols and cls[r, c + 1] == _UNKNOWN)
                ):
                    frontier += 1
            elif v == _UNKNOWN:
                unknown += 1
    centre = cover[min(rows - 1, br * k + half), min(cols - 1, bc * k + half)]
    clear[br, bc] = 1 if centre == 0 else 0
    b = br * nc + bc
    anchors_m[b, 0] = ac * resolution_m + ox
    anchors_m[b, 1] = ar * resolution_m + oy
    if free > 0:
        codes[br, bc] = OPEN if free >= 2 * unknown else REACHABLE
    else:
        codes[br, bc] = CLOSED
    counts[br, bc] = frontier


@numba.njit(cache=True)
def _reclassify(
    r: int,
    c: int,
    was: int,
    now: int,
    off_r: npt.NDArray[np.int64],
    off_c: npt.NDArray[np.int64],
    cls: npt.NDArray[np.uint8],
    cover: npt.NDArray[np.int32],
    dirty: npt.NDArray[np.uint8],
    row_block: npt.NDArray[np.int64],
    col_block: npt.NDArray[np.int64],
) -> None:
    """Cell (r, c) changed class from ``was`` to ``now``: record it, adjust the inflation
    cover, and mark the blocks whose results may change."""
    rows, cols = cls.shape
    cls[r, c] = now
    # The cell's own block and, for the frontier rule, its 4-neighbours' blocks (block indices
    # from lookup tables: an integer division per neighbour costs more than the rest).
    br = row_block[r]
    bc = col_block[c]
    dirty[br, bc] = 1
    if r > 0:
        dirty[row_block[r - 1], bc] = 1
    if r + 1 < rows:
        dirty[row_block[r + 1], bc] = 1
    if c > 0:
        dirty[br, col_block[c - 1]] = 1
    if c + 1 < cols:
        dirty[br, col_block[c + 1]] = 1
    if was == _OCC or now == _OCC:
        step = 1 if now == _OCC else -1
        for j in range(off_r.shape[0]):
            rr = r + off_r[j]
            cc = c + off_c[j]
            if 0 <= rr < rows and 0 <= cc < cols:
                before = cover[rr, cc]
                cover[rr, cc] = before + step
                if before == 0 or before + step == 0:
                    dirty[row_block[rr], col_block[cc]] = 1


@numba.njit(cache=True)
def _update_planning_state(
    logodds: LogOdds,
    k: int,
    off_r: npt.NDArray[np.int64],
    off_c: npt.NDArray[np.int64],
    cls: npt.NDArray[np.uint8],
    cover: npt.NDArray[np.int32],
    dirty: npt.NDArray[np.uint8],
    codes: npt.NDArray[np.uint8],
    clear: npt.NDArray[np.uint8],
    counts: npt.NDArray[np.int32],
    anchors_m: npt.NDArray[np.float64],
    resolution_m: float,
    ox: float,
    oy: float,
) -> int:
    """Bring a :class:`PlanningState` up to date with ``logodds``; returns the number of
    blocks recomputed."""
    rows, cols = logodds.shape
    free_max = np.float32(L_FREE_MAX)
    occ_min = np.float32(L_OCC_MIN)
    row_block = np.arange(rows) // k
    col_block = np.arange(cols) // k
    run = 64
    for r in range(rows):
        lo_row = logodds[r]
        cls_row = cls[r]
        for c0 in range(0, cols, run):
            c1 = min(cols, c0 + run)
            if c1 - c0 == run:
                # Most runs are unchanged: a branch-free check (vector instructions) first.
                lo_run = lo_row[c0:c1]
                cls_run = cls_row[c0:c1]
                changed = np.int32(0)
                for j in range(run):
                    v = lo_run[j]
                    run_cls = np.uint8(v > free_max) + np.uint8(v >= occ_min)
                    changed += np.int32(run_cls != cls_run[j])
                if changed == 0:
                    continue
            for c in range(c0, c1):
                v = lo_row[c]
                now = _FREE if v <= free_max else (_OCC if v >= occ_min else _UNKNOWN)
                was = int(cls_row[c])
                if now == was:
                    continue
                _reclassify(r, c, was, now, off_r, off_c, cls, cover, dirty, row_block, col_block)
    nr, nc = codes.shape
    refreshed = 0
    for br in range(nr):
        for bc in range(nc):
            if dirty[br, bc]:
                dirty[br, bc] = 0
                _refresh_block(
                    cls, cover, k, br, bc, codes, clear, counts,
                    anchors_m, resolution_m, ox, oy,
                )  # fmt: skip
                refreshed += 1
    return refreshed


class PlanningState:
    """A robot's planning grid and frontier counts, kept up to date incrementally.

    :meth:`update` compares the map with the cell classes (FREE, unknown, OCCUPIED) it saw last
    time, adjusts the inflation cover (how many OCCUPIED cells inflate each cell) where a cell
    became or stopped being OCCUPIED, and recomputes only the blocks whose cells, inflation or
    frontier neighbours changed. The results are exactly those of :func:`planning_grid` and
    :func:`~mrscore.sim.frontiers.frontier_counts` on the same map (tested), at a fraction of
    the cost once the map changes in a few places between replans.

    Args:
        shape: the map's shape (rows, columns).
        k: fine cells per block edge.
        off_r, off_c: the inflation (see :func:`inflation_offsets`).
        resolution_m, origin_xy_m: the map's cell size and the world position of its corner;
            the anchors are kept in world metres, ``anchors * resolution_m + origin_xy_m`` for
            the cell anchors of :func:`planning_grid`.
    """

    def __init__(
        self,
        shape: tuple[int, int],
        k: int,
        off_r: npt.NDArray[np.int64],
        off_c: npt.NDArray[np.int64],
        resolution_m: float = 1.0,
        origin_xy_m: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        rows, cols = shape
        nr, nc = (rows + k - 1) // k, (cols + k - 1) // k
        self.k = k
        self.off_r = np.ascontiguousarray(off_r, dtype=np.int64)
        self.off_c = np.ascontiguousarray(off_c, dtype=np.int64)
        # Every cell starts unknown with nothing inflating it; every block is computed once.
        self.cls = np.full(shape, _UNKNOWN, dtype=np.uint8)
        self.cover = np.zeros(shape, dtype=np.int32)
        self.dirty = np.ones((nr, nc), dtype=np.uint8)
        self.codes = np.zeros((nr, nc), dtype=np.uint8)
        self.anchors_m = np.empty((nr * nc, 2))
        self.resolution_m = float(resolution_m)
        self.origin_xy_m = (float(origin_xy_m[0]), float(origin_xy_m[1]))
        self.clear = np.zeros((nr, nc), dtype=np.uint8)
        self.counts = np.zeros((nr, nc), dtype=np.int32)

    def update(
        self, logodds: LogOdds
    ) -> tuple[
        npt.NDArray[np.uint8], npt.NDArray[np.float64], npt.NDArray[np.uint8], npt.NDArray[np.int32]
    ]:
        """``(codes, anchors_m, clear, counts)`` for the map as it is now: the three results of
        :func:`planning_grid` (the anchors in world metres) and the frontier counts. The
        arrays are this state's own and change at the next update: copy before modifying
        them."""
        _update_planning_state(
            logodds,
            self.k,
            self.off_r,
            self.off_c,
            self.cls,
            self.cover,
            self.dirty,
            self.codes,
            self.clear,
            self.counts,
            self.anchors_m,
            self.resolution_m,
            self.origin_xy_m[0],
            self.origin_xy_m[1],
        )
        return self.codes, self.anchors_m, self.clear, self.counts


@numba.njit(cache=True)
def path_blocked(
    logodds: LogOdds,
    path_xy_m: npt.NDArray[np.float64],
    index: int,
    count: int,
    ox: float,
    oy: float,
    resolution_m: float,
) -> bool:
    """True when one of the ``count`` waypoints from ``index`` on lies in a cell the map now
    holds OCCUPIED (waypoints off the map are ignored)."""
    rows, cols = logodds.shape
    for j in range(index, min(path_xy_m.shape[0], index + count)):
        c = math.floor((path_xy_m[j, 0] - ox) / resolution_m)
        r = math.floor((path_xy_m[j, 1] - oy) / resolution_m)
        if 0 <= r < rows and 0 <= c < cols and logodds[r, c] >= L_OCC_MIN:
            return True
    return False


@numba.njit(cache=True)
def segment_hits_occupied(logodds: LogOdds, x0: float, y0: float, x1: float, y1: float) -> bool:
    """True when the segment between two points (grid coordinates, cells from the grid
    corner) passes a cell the map holds OCCUPIED (Amanatides-Woo traversal; cells off the
    map are ignored)."""
    rows, cols = logodds.shape
    cx = math.floor(x0)
    cy = math.floor(y0)
    n = abs(math.floor(x1) - cx) + abs(math.floor(y1) - cy)
    step_x, t_dx, t_mx = axis_start(x0, x1 - x0)
    step_y, t_dy, t_my = axis_start(y0, y1 - y0)
    occ = np.float32(L_OCC_MIN)
    for _ in range(n + 1):
        if 0 <= cy < rows and 0 <= cx < cols and logodds[cy, cx] >= occ:
            return True
        if t_mx < t_my:
            t_mx += t_dx
            cx += step_x
        else:
            t_my += t_dy
            cy += step_y
    return False


@numba.njit(cache=True)
def start_exits(
    logodds: LogOdds,
    codes: npt.NDArray[np.uint8],
    anchors_m: npt.NDArray[np.float64],
    start: int,
    x_m: float,
    y_m: float,
    ox: float,
    oy: float,
    resolution_m: float,
) -> int:
    """Which neighbours of block ``start`` a robot at (``x_m``, ``y_m``) may step into
    directly (the ``start_exits`` of :func:`~mrscore.sim.paths.dijkstra`): those whose anchor
    it reaches in a straight line without crossing a cell its map holds OCCUPIED.

    Between two blocks that are both traversable a path cannot cross a known wall (both
    anchors are outside the wall's inflation), but the start block is entered from the
    robot's own position, which may be pressed against a wall thinner than a block: without
    this rule the shortest path runs through it to the free side beyond."""
    nr, nc = codes.shape
    sr = start // nc
    sc = start - sr * nc
    gx = (x_m - ox) / resolution_m
    gy = (y_m - oy) / resolution_m
    exits = ALL_EXITS
    for dr in range(-1, 2):
        for dc in range(-1, 2):
            vr = sr + dr
            vc = sc + dc
            if (dr == 0 and dc == 0) or vr < 0 or vr >= nr or vc < 0 or vc >= nc:
                continue
            v = vr * nc + vc
            if codes[vr, vc] == CLOSED:
                continue
            ax = (anchors_m[v, 0] - ox) / resolution_m
            ay = (anchors_m[v, 1] - oy) / resolution_m
            if segment_hits_occupied(logodds, gx, gy, ax, ay):
                exits &= ~(1 << ((dr + 1) * 3 + (dc + 1)))
    return exits


#: How far (in planning blocks) a robot boxed in by the inflation looks for a block to leave
#: it by (:func:`escape_block`).
ESCAPE_RADIUS_BLOCKS = 3


def escape_block(
    logodds: LogOdds,
    codes: npt.NDArray[np.uint8],
    anchors_m: npt.NDArray[np.float64],
    start: int,
    x_m: float,
    y_m: float,
    ox: float,
    oy: float,
    resolution_m: float,
) -> int | None:
    """The block a robot at (``x_m``, ``y_m``) in block ``start`` leaves by when no path can
    leave ``start`` (none of its four side neighbours is OPEN, so no diagonal either: see
    :func:`~mrscore.sim.paths.dijkstra`), else None.

    A robot can end up inside the inflation of a wall it has only just seen, typically at a
    goal by a corner: its block and its neighbours close, and no path leaves it, although the
    robot stands on free space. Its paths then start at the OPEN block within
    :data:`ESCAPE_RADIUS_BLOCKS` whose anchor is nearest and reachable in a straight line
    without crossing a cell the map holds OCCUPIED (None when there is none: it waits)."""
    nr, nc = codes.shape
    sr = start // nc
    sc = start - sr * nc
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        vr, vc = sr + dr, sc + dc
        if 0 <= vr < nr and 0 <= vc < nc and codes[vr, vc] == OPEN:
            return None
    gx = (x_m - ox) / resolution_m
    gy = (y_m - oy) / resolution_m
    best: tuple[float, int] | None = None
    reach = ESCAPE_RADIUS_BLOCKS
    for vr in range(max(0, sr - reach), min(nr, sr + reach + 1)):
        for vc in range(max(0, sc - reach), min(nc, sc + reach + 1)):
            if codes[vr, vc] != OPEN:
                continue
            v = vr * nc + vc
            d = math.hypot(anchors_m[v, 0] - x_m, anchors_m[v, 1] - y_m)
            if best is not None and d >= best[0]:
                continue
            ax = (anchors_m[v, 0] - ox) / resolution_m
            ay = (anchors_m[v, 1] - oy) / resolution_m
            if not segment_hits_occupied(logodds, gx, gy, ax, ay):
                best = (d, v)
    return None if best is None else best[1]


def traversable_blocks(
    logodds: LogOdds, k: int, off_r: npt.NDArray[np.int64], off_c: npt.NDArray[np.int64]
) -> npt.NDArray[np.uint8]:
    """The codes of :func:`planning_grid` alone; shape ``(ceil(rows/k), ceil(cols/k))``."""
    return planning_grid(logodds, k, off_r, off_c)[0]


__all__ = [
    "CLEARANCE_M",
    "CLOSED",
    "ESCAPE_RADIUS_BLOCKS",
    "OPEN",
    "PLANNING_CELL_M",
    "REACHABLE",
    "PlanningState",
    "block_size",
    "dijkstra",
    "disc_offsets",
    "escape_block",
    "extract_path",
    "inflation_offsets",
    "path_blocked",
    "planning_grid",
    "segment_hits_occupied",
    "start_exits",
    "traversable_blocks",
]
