"""Per-robot occupancy-grid mapping in log-odds (float32), in the ground-truth grid frame.

A robot's map has the shape and origin of the ground-truth grid at the protocol's scoring
resolution, so its coverage needs no resampling. A cell is FREE when its log-odds are at most
``logit(FREE_THRESHOLD)`` and OCCUPIED when at least ``logit(OCCUPIED_THRESHOLD)`` (the
map_server thresholds of :mod:`mrscore.maps.grid`), else unknown; the scorer's
:meth:`~mrscore.maps.grid.OccupancyGrid.trinary` reads the written grids with the same rule.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import FREE_THRESHOLD, OCCUPIED_THRESHOLD, UNKNOWN, OccupancyGrid
from mrscore.sim.traversal import axis_start

#: Log-odds added to the cell a beam ends in (one hit makes a cell OCCUPIED).
L_HIT = 0.9
#: Log-odds added to every cell a beam passes through: one pass makes a cell FREE, as in
#: gmapping, where a cell seen once without a hit is free.
L_MISS = -1.5
#: How far behind a return (in cells) the cells are marked OCCUPIED.
HIT_DEPTH_CELLS = 1.0
#: Log-odds are clamped to [-L_CLAMP, L_CLAMP] so that a cell can still change its class.
L_CLAMP = 6.0
#: Log-odds at or below which a cell is FREE.
L_FREE_MAX = math.log(FREE_THRESHOLD / (1.0 - FREE_THRESHOLD))
#: Log-odds at or above which a cell is OCCUPIED.
L_OCC_MIN = math.log(OCCUPIED_THRESHOLD / (1.0 - OCCUPIED_THRESHOLD))

LogOdds = npt.NDArray[np.float32]

#: Capacity of a robot's change log, cells (see :func:`new_change_log`).
CHANGE_LOG_CELLS = 1 << 16


def new_change_log(robots: int) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.int64]]:
    """The change logs of ``robots`` maps: for each robot the flat indices of the cells its
    map's writers changed since its group's last exchange (:func:`merge_group`), and how many
    were logged; a count beyond :data:`CHANGE_LOG_CELLS` means the log overflowed (and the
    next exchange merges the whole maps). The counts start overflowed: nothing is known to
    agree yet. What a writer logs depends on the merger: a change between known and unknown
    (greedy), or any change of value (probabilistic)."""
    return (
        np.zeros((robots, CHANGE_LOG_CELLS), dtype=np.int32),
        np.full(robots, CHANGE_LOG_CELLS + 1, dtype=np.int64),
    )


def new_map(shape: tuple[int, int]) -> tuple[LogOdds, npt.NDArray[np.float32]]:
    """An empty map: log-odds 0 (unknown) and first-known times NaN, both of ``shape``."""
    return np.zeros(shape, dtype=np.float32), np.full(shape, np.nan, dtype=np.float32)


def known_mask(logodds: LogOdds) -> npt.NDArray[np.bool_]:
    """True where a cell is FREE or OCCUPIED."""
    return (logodds <= L_FREE_MAX) | (logodds >= L_OCC_MIN)


@numba.njit(cache=True)
def note_change(
    log: npt.NDArray[np.int32], count: npt.NDArray[np.int64], i: int, cell: int
) -> None:
    """Append flat cell index ``cell`` to robot ``i``'s change log (see :func:`new_change_log`);
    past the log's capacity only the count grows (the log has overflowed)."""
    k = count[i]
    if k < log.shape[1]:
        log[i, k] = cell
    count[i] = k + 1


@numba.njit(cache=True)
def _walk(
    logodds: LogOdds,
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    delta: float,
    last_delta: float,
    skip_first: bool,
    t_s: float,
    stamp: npt.NDArray[np.int32],
    scan_id: int,
    log: npt.NDArray[np.int32],
    count: npt.NDArray[np.int64],
    who: int,
    own: LogOdds,
    with_own: bool,
) -> int:
    """Add ``delta`` to the cells of the segment (grid coordinates) and ``last_delta`` to the
    cell it ends in (Amanatides-Woo traversal); returns the change in the number of known
    explorable cells (a cell can also fall back to unknown on conflicting evidence). Cells
    that become known or unknown are logged in robot ``who``'s change log (``log``,
    ``count``: :func:`new_change_log`).

    A negative (free-space) update is applied to a cell at most once per scan: near the robot
    many beams cross the same cell, and one scan is one observation of it. ``stamp`` holds
    the id of the last scan that did so. With ``with_own`` the same updates go to ``own`` too
    (the robot's own-evidence map, clamped alike; nothing of it is logged)."""
    rows, cols = logodds.shape
    change = 0
    cx = math.floor(x0)
    cy = math.floor(y0)
    ex = math.floor(x1)
    ey = math.floor(y1)
    step_x, t_dx, t_mx = axis_start(x0, x1 - x0)
    step_y, t_dy, t_my = axis_start(y0, y1 - y0)
    n = abs(ex - cx) + abs(ey - cy)
    lo = np.float32(-L_CLAMP)
    hi = np.float32(L_CLAMP)
    free_max = np.float32(L_FREE_MAX)
    occ_min = np.float32(L_OCC_MIN)
    d_mid = np.float32(delta)
    d_last = np.float32(last_delta)
    t32 = np.float32(t_s)
    for i in range(n + 1):
        if (i > 0 or not skip_first) and 0 <= cy < rows and 0 <= cx < cols:
            d = d_last if i == n else d_mid
            # A cell already freed by this scan is passed over (see the docstring).
            apply = d >= 0 or stamp[cy, cx] != scan_id
            if apply and d < 0:
                stamp[cy, cx] = scan_id
            if apply:
                old = logodds[cy, cx]
                v = old + d
                if v > hi:
                    v = hi
                elif v < lo:
                    v = lo
                logodds[cy, cx] = v
                if with_own:
                    w = own[cy, cx] + d
                    if w > hi:
                        w = hi
                    elif w < lo:
                        w = lo
                    own[cy, cx] = w
                was = 1 if (old <= free_max or old >= occ_min) else 0
                now = 1 if (v <= free_max or v >= occ_min) else 0
                if now != was:
                    note_change(log, count, who, cy * cols + cx)
                    change += (now - was) * int(explorable[cy, cx])
                    if now == 1 and math.isnan(first_known[cy, cx]):
                        first_known[cy, cx] = t32
        if i == n:
            break
        if t_mx < t_my:
            t_mx += t_dx
            cx += step_x
        else:
            t_my += t_dy
            cy += step_y
    return change


@numba.njit(cache=True)
def integrate_scan(
    logodds: LogOdds,
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    x0: float,
    y0: float,
    end_x: npt.NDArray[np.float64],
    end_y: npt.NDArray[np.float64],
    hit: npt.NDArray[np.bool_],
    t_s: float,
    stamp: npt.NDArray[np.int32],
    scan_id: int,
    log: npt.NDArray[np.int32],
    count: npt.NDArray[np.int64],
    who: int,
    own: LogOdds,
    with_own: bool,
) -> int:
    """Update a map with one scan, in place; returns the change in the number of known cells
    of the explorable region (cells can also fall back to unknown on conflicting evidence).

    Coordinates are continuous grid coordinates (column, row) in cells: world metres minus the
    grid origin, divided by the resolution. Beam ``i`` runs from ``(x0, y0)`` to
    ``(end_x[i], end_y[i])``; every cell it passes through gets :data:`L_MISS`. Without a return
    (``hit[i]`` False) the end cell gets :data:`L_MISS` too; with one, the cells from the end
    point to :data:`HIT_DEPTH_CELLS` behind it get :data:`L_HIT`. The depth matters: a wall
    surface usually cuts a cell, and a beam that only marked the cell holding the hit point
    would leave the wall's far half unknown forever, a frontier no robot can clear.
    ``t_s`` is stored in ``first_known`` for newly known cells. ``stamp`` (int32, map shape,
    kept between scans) and a ``scan_id`` that differs from every earlier one let each cell
    take at most one :data:`L_MISS` per scan. The map is robot ``who``'s: the cells it
    changes are logged as :func:`_walk` says; with ``with_own`` its own-evidence map ``own``
    takes the same scan.
    """
    newly = 0
    for i in range(end_x.shape[0]):
        x1 = end_x[i]
        y1 = end_y[i]
        # Free space up to the end point; the end cell itself is a hit or one more miss.
        end_delta = L_HIT if hit[i] else L_MISS
        newly += _walk(
            logodds, first_known, explorable, x0, y0, x1, y1,
            L_MISS, end_delta, False, t_s, stamp, scan_id, log, count, who, own, with_own,
        )  # fmt: skip
        length = math.hypot(x1 - x0, y1 - y0)
        if hit[i] and length > 0:
            f = HIT_DEPTH_CELLS / length
            x2 = x1 + f * (x1 - x0)
            y2 = y1 + f * (y1 - y0)
            newly += _walk(
                logodds, first_known, explorable, x1, y1, x2, y2,
                L_HIT, L_HIT, True, t_s, stamp, scan_id, log, count, who, own, with_own,
            )  # fmt: skip
    return newly


@numba.njit(cache=True)
def clear_disc(
    logodds: LogOdds,
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    x0: float,
    y0: float,
    off_r: npt.NDArray[np.int64],
    off_c: npt.NDArray[np.int64],
    t_s: float,
    log: npt.NDArray[np.int32],
    count: npt.NDArray[np.int64],
    who: int,
    own: LogOdds,
    with_own: bool,
) -> int:
    """Mark the cells under a robot's footprint (offsets around the cell of grid point
    (x0, y0)) firmly FREE: the robot stands there, whatever others saw of its body. Returns
    the change in known explorable cells; every cell it changes is logged in robot ``who``'s
    change log (more than :func:`_walk` logs; a cell logged without need is merged to the
    same value). With ``with_own`` the cells are FREE in ``own`` too."""
    rows, cols = logodds.shape
    r0 = math.floor(y0)
    c0 = math.floor(x0)
    change = 0
    lo = np.float32(-L_CLAMP)
    for j in range(off_r.shape[0]):
        r = r0 + off_r[j]
        c = c0 + off_c[j]
        if 0 <= r < rows and 0 <= c < cols:
            old = logodds[r, c]
            was = 1 if (old <= L_FREE_MAX or old >= L_OCC_MIN) else 0
            logodds[r, c] = lo
            if with_own:
                own[r, c] = lo
            if old != lo:
                note_change(log, count, who, r * cols + c)
            change += (1 - was) * int(explorable[r, c])
            if math.isnan(first_known[r, c]):
                first_known[r, c] = t_s
    return change


@numba.njit(cache=True)
def map_scans(
    maps: npt.NDArray[np.float32],
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    stamp: npt.NDArray[np.int32],
    scan_id: int,
    robots: npt.NDArray[np.int64],
    beam_start: npt.NDArray[np.int64],
    x0: npt.NDArray[np.float64],
    y0: npt.NDArray[np.float64],
    cos_a: npt.NDArray[np.float64],
    sin_a: npt.NDArray[np.float64],
    fractions: npt.NDArray[np.float64],
    noise_m: npt.NDArray[np.float64],
    teammate: npt.NDArray[np.bool_],
    start_m: npt.NDArray[np.float64],
    min_range_m: npt.NDArray[np.float64],
    max_range_m: npt.NDArray[np.float64],
    resolution_m: float,
    footprint_r: npt.NDArray[np.int64],
    footprint_c: npt.NDArray[np.int64],
    footprint_start: npt.NDArray[np.int64],
    t_s: float,
    log: npt.NDArray[np.int32],
    count: npt.NDArray[np.int64],
    own_maps: npt.NDArray[np.float32],
    with_own: bool,
) -> npt.NDArray[np.int64]:
    """Several robots' scans mapped at once, in place: for scan ``q`` of robot
    ``robots[q]`` (beams ``beam_start[q]:beam_start[q + 1]``), the measured ranges from the
    hit fractions along the rays (from ``start_m`` to ``max_range_m``) plus ``noise_m``, as
    :meth:`~mrscore.sim.lidar.LaserModel.ranges` defines them; beams that ended on a teammate
    return nothing and stop half a cell short of it; then :func:`integrate_scan` from the
    grid point (``x0``, ``y0``) along the mapping directions (``cos_a``, ``sin_a``: the
    robot's estimated heading plus the beam angles) with scan ids from ``scan_id + 1``, and
    :func:`clear_disc` of the robot's footprint (offsets ``footprint_start[q]:...[q + 1]``),
    logging changed cells in the robots' change logs (``log``, ``count``: see :func:`_walk`).
    With ``with_own`` every scan and footprint goes to the robot's map in ``own_maps`` too
    (its own evidence; ``own_maps`` is not read otherwise and may be ``maps``). Returns every
    scan's change in known explorable cells."""
    k = robots.shape[0]
    out = np.zeros(k, dtype=np.int64)
    for q in range(k):
        i = robots[q]
        a = beam_start[q]
        b = beam_start[q + 1]
        nb = b - a
        end_x = np.empty(nb)
        end_y = np.empty(nb)
        hit = np.empty(nb, dtype=np.bool_)
        lo_m = start_m[q]
        hi_m = max_range_m[q]
        for j in range(nb):
            f = fractions[a + j]
            measured = (lo_m + f * (hi_m - lo_m)) + noise_m[a + j]
            h = f < 1.0 and measured >= min_range_m[q] and measured < hi_m
            rng_m = measured if h else hi_m
            if teammate[a + j]:
                h = False
                rng_m = rng_m - 0.5 * resolution_m
            hit[j] = h
            end_x[j] = x0[q] + rng_m * cos_a[a + j] / resolution_m
            end_y[j] = y0[q] + rng_m * sin_a[a + j] / resolution_m
        mine = maps[i]
        fk = first_known[i]
        evidence = own_maps[i]
        out[q] += integrate_scan(
            mine, fk, explorable, x0[q], y0[q], end_x, end_y, hit, t_s, stamp, scan_id + q + 1,
            log, count, i, evidence, with_own,
        )  # fmt: skip
        c = footprint_start[q]
        d = footprint_start[q + 1]
        out[q] += clear_disc(
            mine, fk, explorable, x0[q], y0[q], footprint_r[c:d], footprint_c[c:d], t_s,
            log, count, i, evidence, with_own,
        )  # fmt: skip
    return out


@numba.njit(cache=True)
def adopt(
    logodds: LogOdds,
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    fused: LogOdds,
    t_s: float,
) -> tuple[int, int]:
    """Replace ``logodds`` by ``fused`` (the result of a map merge), in place; cells known for
    the first time get ``t_s``. Returns the change in known explorable cells and the number of
    cells that became known for the first time.
    """
    rows, cols = logodds.shape
    delta = 0
    first = 0
    for r in range(rows):
        for c in range(cols):
            old = logodds[r, c]
            v = fused[r, c]
            logodds[r, c] = v
            was = 1 if (old <= L_FREE_MAX or old >= L_OCC_MIN) else 0
            now = 1 if (v <= L_FREE_MAX or v >= L_OCC_MIN) else 0
            if now == 1 and math.isnan(first_known[r, c]):
                first_known[r, c] = t_s
                first += 1
            delta += (now - was) * int(explorable[r, c])
    return delta, first


@numba.njit(cache=True)
def adopt_evidence_sum(
    maps: npt.NDArray[np.float32],
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    own: npt.NDArray[np.float32],
    members: npt.NDArray[np.int64],
    targets: npt.NDArray[np.int64],
    t_s: float,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """The probabilistic exchange of a group that hears itself at once, in one pass and
    without temporary maps: every robot of ``targets`` adopts ``fuse(own, total - own)``,
    its own evidence ``own[i]`` plus the float32 sum ``total`` of the ``members``' own
    evidence (in member order) less its own, clamped to ±:data:`L_CLAMP`. The same result,
    bit for bit, as :func:`adopt` of the probabilistic merger's ``fuse`` of its
    ``combine_others`` (``maps``, ``first_known`` and ``own`` are (robots, rows, cols)).

    Returns, per target, the change in known explorable cells and the number of cells known
    for the first time (as :func:`adopt`)."""
    n, rows, cols = maps.shape
    cells = rows * cols
    flat = maps.reshape(n, cells)
    flat_fk = first_known.reshape(n, cells)
    flat_own = own.reshape(n, cells)
    expl = explorable.ravel()
    m = members.shape[0]
    k = targets.shape[0]
    delta = np.zeros(k, dtype=np.int64)
    first = np.zeros(k, dtype=np.int64)
    lo = np.float32(-L_CLAMP)
    hi = np.float32(L_CLAMP)
    chunk = 4096
    total = np.empty(chunk, dtype=np.float32)
    for a in range(0, cells, chunk):
        b = min(cells, a + chunk)
        size = b - a
        tot = total[:size]
        tot[:] = flat_own[members[0], a:b]
        for q in range(1, m):
            src = flat_own[members[q], a:b]
            for p in range(size):
                tot[p] = tot[p] + src[p]
        ex = expl[a:b]
        for j in range(k):
            i = targets[j]
            mine = flat_own[i, a:b]
            dst = flat[i, a:b]
            fk = flat_fk[i, a:b]
            d = 0
            f = 0
            for p in range(size):
                x = mine[p]
                r = tot[p] - x
                v = x + r
                if v < lo:
                    v = lo
                elif v > hi:
                    v = hi
                if L_FREE_MAX < v < L_OCC_MIN and (
                    (x >= L_OCC_MIN and r <= L_FREE_MAX) or (x <= L_FREE_MAX and r >= L_OCC_MIN)
                ):
                    v = x  # as the probabilistic merger's fuse decides a conflict
                old = dst[p]
                dst[p] = v
                was = 1 if (old <= L_FREE_MAX or old >= L_OCC_MIN) else 0
                now = 1 if (v <= L_FREE_MAX or v >= L_OCC_MIN) else 0
                if now == 1 and math.isnan(fk[p]):
                    fk[p] = t_s
                    f += 1
                d += (now - was) * int(ex[p])
            delta[j] += d
            first[j] += f
    return delta, first


@numba.njit(cache=True)
def adopt_merge(
    logodds: LogOdds,
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    received: LogOdds,
    t_s: float,
) -> tuple[int, int]:
    """:func:`adopt` fused with the greedy merge (unknown cells take the received known
    value), in one pass and without a temporary map. Same return values as :func:`adopt`."""
    rows, cols = logodds.shape
    free_max = np.float32(L_FREE_MAX)
    occ_min = np.float32(L_OCC_MIN)
    t32 = np.float32(t_s)
    delta = 0
    first = 0
    for r in range(rows):
        for c in range(cols):
            old = logodds[r, c]
            w = received[r, c]
            if (old <= free_max or old >= occ_min) or not (w <= free_max or w >= occ_min):
                continue
            logodds[r, c] = w
            delta += int(explorable[r, c])
            if math.isnan(first_known[r, c]):
                first_known[r, c] = t32
                first += 1
    return delta, first


@numba.njit(cache=True)
def _set_cell(
    own: LogOdds,
    fk: npt.NDArray[np.float32],
    p: int,
    old: np.float32,
    v: np.float32,
    explorable: int,
    t32: np.float32,
) -> tuple[np.int64, int]:
    """Write ``v`` over ``old`` in cell ``p`` of a flat map and its first-known times (``t32``
    for a cell known for the first time); returns the change in known explorable cells
    (``explorable`` is the cell's 0/1) and whether the cell was known for the first time."""
    own[p] = v
    e = np.int64(explorable)  # a uint8 from the region: negated below
    free_max = np.float32(L_FREE_MAX)
    occ_min = np.float32(L_OCC_MIN)
    was = old <= free_max or old >= occ_min
    now = v <= free_max or v >= occ_min
    if now and not was:
        if math.isnan(fk[p]):
            fk[p] = t32
            return e, 1
        return e, 0
    if was and not now:
        return -e, 0
    return np.int64(0), 0


@numba.njit(cache=True)
def merge_group(
    maps: npt.NDArray[np.float32],
    first_known: npt.NDArray[np.float32],
    explorable: npt.NDArray[np.uint8],
    members: npt.NDArray[np.int64],
    t_s: float,
    log: npt.NDArray[np.int32],
    count: npt.NDArray[np.int64],
    since_last: bool,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """A whole group of robots that all reach each other exchanges maps with the greedy
    merger at once, in place: the same result as every member receiving the combination of
    the others' maps and :func:`adopt_merge` (bit for bit).

    ``maps`` and ``first_known`` are (robots, rows, cols); ``members`` the robots of the group
    in fleet order. The combination is, cell by cell, the first known value in member order,
    and a member's unknown cells take it (its known cells come back unchanged).

    ``log`` and ``count`` are the fleet's change logs (:func:`new_change_log`). With
    ``since_last`` (this group, the same members in the same order, exchanged here last time)
    and no member's log overflowed, only the logged cells are merged: every other cell is
    as the last exchange left it, and that is a fixed point. A greedy exchange leaves every
    cell known to all members or to none, and only a cell becoming known or unknown breaks
    that (the map's writers log those). Otherwise the whole maps are merged, in one pass of
    chunks. The members' logs are emptied either way.

    Returns, per member, the change in known explorable cells and the number of cells known
    for the first time.
    """
    n, rows, cols = maps.shape
    cells = rows * cols
    flat = maps.reshape(n, cells)
    flat_fk = first_known.reshape(n, cells)
    expl = explorable.ravel()
    m = members.shape[0]
    delta = np.zeros(m, dtype=np.int64)
    first = np.zeros(m, dtype=np.int64)
    free_max = np.float32(L_FREE_MAX)
    occ_min = np.float32(L_OCC_MIN)
    t32 = np.float32(t_s)
    cap = log.shape[1]
    total = 0
    use_log = since_last
    for q in range(m):
        logged = int(count[members[q]])
        if logged > cap:
            use_log = False
        total += logged
    if use_log:
        todo = np.empty(total, dtype=np.int64)
        j = 0
        for q in range(m):
            i = members[q]
            for k in range(count[i]):
                todo[j] = log[i, k]
                j += 1
        todo.sort()
        last = -1
        for idx in range(total):
            cell = int(todo[idx])
            if cell == last:
                continue
            last = cell
            v = flat[members[0], cell]
            for q in range(1, m):
                w = flat[members[q], cell]
                if (v > free_max) and (v < occ_min) and ((w <= free_max) or (w >= occ_min)):
                    v = w
            if not (v <= free_max or v >= occ_min):
                continue
            for q in range(m):
                i = members[q]
                old = flat[i, cell]
                if old <= free_max or old >= occ_min:
                    continue
                d, f = _set_cell(flat[i], flat_fk[i], cell, old, v, expl[cell], t32)
                delta[q] += d
                first[q] += f
    else:
        # Chunks small enough for the combination to stay in cache. The combination and the
        # check of each run of SUB cells are written without branches and with fixed trip
        # counts, so that they compile to vector instructions; only runs where some cell
        # changes are updated cell by cell (few, once the maps agree).
        chunk = 4096
        sub = 64
        comb = np.empty(chunk, dtype=np.float32)
        for a in range(0, cells, chunk):
            b = min(cells, a + chunk)
            size = b - a
            c = comb[:size]
            c[:] = flat[members[0], a:b]
            for q in range(1, m):
                src = flat[members[q], a:b]
                for p in range(size):
                    v = c[p]
                    w = src[p]
                    take = (v > free_max) & (v < occ_min) & ((w <= free_max) | (w >= occ_min))
                    c[p] = w if take else v
            ex = expl[a:b]
            for q in range(m):
                own = flat[members[q], a:b]
                fk = flat_fk[members[q], a:b]
                for s0 in range(0, size, sub):
                    if s0 + sub <= size:
                        o = own[s0 : s0 + sub]
                        w_run = c[s0 : s0 + sub]
                        need = np.int32(0)
                        for p in range(sub):
                            old = o[p]
                            w = w_run[p]
                            unknown = (old > free_max) & (old < occ_min)
                            need += np.int32(unknown & ((w <= free_max) | (w >= occ_min)))
                        if need == 0:
                            continue
                    for p in range(s0, min(size, s0 + sub)):
                        old = own[p]
                        w = c[p]
                        if (old <= free_max or old >= occ_min) or not (
                            w <= free_max or w >= occ_min
                        ):
                            continue
                        # The unknown cells take the combination's known value.
                        d, f = _set_cell(own, fk, p, old, w, ex[p], t32)
                        delta[q] += d
                        first[q] += f
    for q in range(m):
        count[members[q]] = 0
    return delta, first


def to_occupancy_grid(
    logodds: LogOdds, resolution_m: float, origin: tuple[float, float, float]
) -> OccupancyGrid:
    """The map as an :class:`OccupancyGrid`: -1 for unknown cells, else the occupancy percent,
    kept on the right side of the map_server thresholds so the classes survive rounding."""
    p = 100.0 / (1.0 + np.exp(-logodds.astype(np.float64)))
    data = np.full(logodds.shape, UNKNOWN, dtype=np.int8)
    free = logodds <= L_FREE_MAX
    occ = logodds >= L_OCC_MIN
    free_max = math.floor(FREE_THRESHOLD * 100.0)
    occ_min = math.ceil(OCCUPIED_THRESHOLD * 100.0)
    data[free] = np.minimum(np.rint(p[free]), free_max).astype(np.int8)
    data[occ] = np.maximum(np.rint(p[occ]), occ_min).astype(np.int8)
    return OccupancyGrid(data=data, resolution_m=resolution_m, origin=origin)


__all__ = [
    "CHANGE_LOG_CELLS",
    "HIT_DEPTH_CELLS",
    "L_CLAMP",
    "L_FREE_MAX",
    "L_HIT",
    "L_MISS",
    "L_OCC_MIN",
    "LogOdds",
    "adopt",
    "adopt_evidence_sum",
    "adopt_merge",
    "clear_disc",
    "integrate_scan",
    "known_mask",
    "map_scans",
    "merge_group",
    "new_change_log",
    "new_map",
    "note_change",
    "to_occupancy_grid",
]
