"""The simulator's laser caster: pybullet's ray test against triangle meshes, compiled.

Every body of the pybullet world (:mod:`mrscore.sim.world`) is a triangle mesh: the static
obstacles' vertical faces, each door, and every robot and moving obstacle as a 16-sided prism.
For a ray and a triangle, Bullet (``btTriangleRaycastCallback::processTriangle``, in the
double-precision build pybullet ships) computes, in the body's frame:

- the triangle's normal ``n = (v1 - v0) x (v2 - v0)`` and ``d = v0 . n``;
- ``a = n . from - d`` and ``b = n . to - d``; no hit when ``a * b >= 0``;
- the hit fraction ``f = a / (a - b)``, kept only when it is below the closest so far;
- the point ``p = (1 - f) * from + f * to``; the hit counts when each of
  ``((v0 - p) x (v1 - p)) . n``, ``((v1 - p) x (v2 - p)) . n`` and ``((v2 - p) x (v0 - p)) . n``
  is at least ``-1e-4 * |n|^2``.

:func:`cast_rays` evaluates exactly these expressions, in the same order, in IEEE double
arithmetic (numba, no fast-math, no fused multiply-adds), for every triangle a ray can hit, so
its hit fractions are pybullet's ``rayTestBatch`` fractions bit for bit; the tests compare the
two on rays of real runs of every terrain. What differs is the search, not the arithmetic: the
static mesh's triangles are bucketed on a uniform grid of :data:`CELL_M` cells, each with a
margin wider than the tolerance above lets a hit fall outside its triangle, and a ray walks the
cells it crosses, stopping once its closest hit lies in a cell already walked; a moving body is
tested only when the ray passes within its bounding circle (plus the same margin). Bullet's own
search (a bounding-volume tree per mesh behind a broadphase tree) is conservative too, so both
test every triangle that can report a hit, and the closest fraction is the same.

The caster costs about a quarter of ``rayTestBatch``'s CPU time per ray here; most of pybullet's
cost is its per-ray interface, not the geometry (see ``docs/performance.md``).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

#: Edge length of the static mesh's grid cells, metres.
CELL_M = 1.0
#: Columns of a triangle row: v0, v1, v2, the normal n and d = v0 . n (13), then the bounds of
#: the triangle's leaf in Bullet's quantized tree, quantized (6) and as Bullet reads them back (6).
TRI_COLS = 25
#: Columns of a mesh's quantization: the tree's box (min, max) and its scale.
QUANT_COLS = 9
#: How far outside a triangle's bounds (metres, plus a share of its size) it is still looked
#: for: Bullet's edge tolerance lets a hit fall up to 1e-4 of the triangle's height outside it.
MARGIN_M = 0.01
MARGIN_SHARE = 2e-4


def _quantize(
    point: npt.NDArray[np.float64], quant: npt.NDArray[np.float64], is_max: bool
) -> npt.NDArray[np.float64]:
    """``btQuantizedBvh::quantize`` of ``point`` rows (mesh frame), as unsigned shorts."""
    v = (point - quant[0:3]) * quant[6:9]
    if is_max:
        q = (np.trunc(v + 1.0).astype(np.int64) & 0xFFFF) | 1
    else:
        q = np.trunc(v).astype(np.int64) & 0xFFFE
    return np.asarray(q & 0xFFFF, dtype=np.float64)


def _unquantize(
    q: npt.NDArray[np.float64], quant: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """``btQuantizedBvh::unQuantize``: the coordinates Bullet's tree tests rays against."""
    out: npt.NDArray[np.float64] = q / quant[6:9] + quant[0:3]
    return out


def quantization(vertices: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The quantization of a mesh's bounding-volume tree as Bullet sets it up
    (``btQuantizedBvh::setQuantizationValues`` on the mesh's bounds, margin 1): rows of
    :data:`QUANT_COLS` (the tree's box min and max, then its scale)."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    clamp = np.ones(3)
    lo = v.min(axis=0) - clamp
    hi = v.max(axis=0) + clamp
    quant = np.empty(QUANT_COLS)
    quant[0:3] = lo
    quant[3:6] = hi
    quant[6:9] = 65533.0 / (hi - lo)
    q = _quantize(lo[None], quant, is_max=False)[0]
    lo = np.minimum(lo, _unquantize(q, quant) - clamp)
    quant[0:3] = lo
    quant[6:9] = 65533.0 / (hi - lo)
    q = _quantize(hi[None], quant, is_max=True)[0]
    hi = np.maximum(hi, _unquantize(q, quant) + clamp)
    quant[3:6] = hi
    quant[6:9] = 65533.0 / (hi - lo)
    return quant


def triangle_table(
    vertices: npt.NDArray[np.float64], quant: npt.NDArray[np.float64] | None = None
) -> npt.NDArray[np.float64]:
    """Rows of :data:`TRI_COLS` for triangles ``vertices`` of shape (m, 3, 3), in the body's
    frame: the vertices, the normal and its offset, computed as Bullet computes them, and each
    triangle's leaf box in the mesh's quantized tree (``quant``: :func:`quantization` of the
    whole mesh; by default, of these triangles)."""
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3, 3)
    if quant is None:
        quant = quantization(v) if v.shape[0] else np.ones(QUANT_COLS)
    v0, v1, v2 = v[:, 0], v[:, 1], v[:, 2]
    e1 = v1 - v0
    e2 = v2 - v0
    n = np.empty_like(v0)
    n[:, 0] = e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1]
    n[:, 1] = e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2]
    n[:, 2] = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    d = (v0[:, 0] * n[:, 0] + v0[:, 1] * n[:, 1]) + v0[:, 2] * n[:, 2]
    out = np.empty((v.shape[0], TRI_COLS))
    out[:, 0:9] = v.reshape(-1, 9)
    out[:, 9:12] = n
    out[:, 12] = d
    if v.shape[0]:
        # The leaf's box: the triangle's bounds, widened to 2 mm where flatter
        # (QuantizedNodeTriangleCallback), quantized outwards.
        lo = v.min(axis=1)
        hi = v.max(axis=1)
        thin = (hi - lo) < 0.002
        hi = np.where(thin, hi + 0.001, hi)
        lo = np.where(thin, lo - 0.001, lo)
        qlo = _quantize(lo, quant, is_max=False)
        qhi = _quantize(hi, quant, is_max=True)
        out[:, 13:16] = qlo
        out[:, 16:19] = qhi
        out[:, 19:22] = _unquantize(qlo, quant)
        out[:, 22:25] = _unquantize(qhi, quant)
    return out


def triangle_margins(table: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """How far outside its bounds each triangle of ``table`` is looked for, metres."""
    xy = table[:, 0:9].reshape(-1, 3, 3)[:, :, :2]
    extent = (xy.max(axis=1) - xy.min(axis=1)).max(axis=1)
    z = table[:, 0:9].reshape(-1, 3, 3)[:, :, 2]
    extent = np.maximum(extent, z.max(axis=1) - z.min(axis=1))
    return np.asarray(MARGIN_M + MARGIN_SHARE * extent, dtype=np.float64)


def body_margins(table: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """How far outside its bounds each triangle of ``table`` can report a hit, metres: the
    share of its size that Bullet's edge tolerance allows, doubled."""
    return triangle_margins(table) - MARGIN_M


class StaticGrid:
    """The static mesh's triangles bucketed on a grid of :data:`CELL_M` cells.

    Args:
        table: triangle rows (:func:`triangle_table`) in the world frame.
    """

    def __init__(self, table: npt.NDArray[np.float64]) -> None:
        self.table = np.ascontiguousarray(table, dtype=np.float64)
        m = self.table.shape[0]
        self.quant = quantization(self.table[:, 0:9]) if m else np.ones(QUANT_COLS)
        if m == 0:
            self.origin = (0.0, 0.0)
            self.rows = self.cols = 1
            self.start = np.zeros(2, dtype=np.int64)
            self.index = np.zeros(0, dtype=np.int64)
            return
        xy = self.table[:, 0:9].reshape(-1, 3, 3)[:, :, :2]
        margin = triangle_margins(self.table)
        lo = xy.min(axis=1) - margin[:, None]
        hi = xy.max(axis=1) + margin[:, None]
        x0 = float(lo[:, 0].min()) - CELL_M
        y0 = float(lo[:, 1].min()) - CELL_M
        self.origin = (x0, y0)
        self.cols = math.ceil((float(hi[:, 0].max()) - x0) / CELL_M) + 2
        self.rows = math.ceil((float(hi[:, 1].max()) - y0) / CELL_M) + 2
        c0 = np.floor((lo[:, 0] - x0) / CELL_M).astype(np.int64)
        c1 = np.floor((hi[:, 0] - x0) / CELL_M).astype(np.int64)
        r0 = np.floor((lo[:, 1] - y0) / CELL_M).astype(np.int64)
        r1 = np.floor((hi[:, 1] - y0) / CELL_M).astype(np.int64)
        cells: list[npt.NDArray[np.int64]] = []
        tris: list[npt.NDArray[np.int64]] = []
        for k in range(m):
            rr, cc = np.meshgrid(
                np.arange(r0[k], r1[k] + 1), np.arange(c0[k], c1[k] + 1), indexing="ij"
            )
            flat = (rr * self.cols + cc).ravel()
            cells.append(flat)
            tris.append(np.full(flat.shape[0], k, dtype=np.int64))
        cell = np.concatenate(cells)
        tri = np.concatenate(tris)
        order = np.lexsort((tri, cell))
        self.index = np.ascontiguousarray(tri[order])
        counts = np.bincount(cell, minlength=self.rows * self.cols)
        self.start = np.zeros(self.rows * self.cols + 1, dtype=np.int64)
        np.cumsum(counts, out=self.start[1:])


@numba.njit(cache=True, nogil=True)
def _ray_query(
    fx: float,
    fy: float,
    fz: float,
    tx: float,
    ty: float,
    tz: float,
    quant: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
) -> None:
    """What Bullet's quantized tree walk (``walkStacklessQuantizedTreeAgainstRay``) derives
    from a ray in a mesh's frame, into ``q``: the inverse normalised direction (3), its signs
    (3), the ray's length along it, and the ray's box, quantized (6)."""
    dx = tx - fx
    dy = ty - fy
    dz = tz - fz
    l2 = (dx * dx + dy * dy) + dz * dz
    if l2 >= 2.220446049250313e-16 * 2.220446049250313e-16:
        inv_len = 1.0 / math.sqrt(l2)
        nx = dx * inv_len
        ny = dy * inv_len
        nz = dz * inv_len
    else:
        nx = 1.0
        ny = 0.0
        nz = 0.0
    q[6] = (nx * dx + ny * dy) + nz * dz
    q[0] = 1e30 if nx == 0.0 else 1.0 / nx
    q[1] = 1e30 if ny == 0.0 else 1.0 / ny
    q[2] = 1e30 if nz == 0.0 else 1.0 / nz
    for a in range(3):
        q[3 + a] = 1.0 if q[a] < 0.0 else 0.0
    for a in range(3):
        p0 = fx if a == 0 else (fy if a == 1 else fz)
        p1 = tx if a == 0 else (ty if a == 1 else tz)
        lo = p1 if p1 < p0 else p0
        hi = p1 if p1 > p0 else p0
        for k in range(2):
            v = lo if k == 0 else hi
            if v < quant[a]:
                v = quant[a]
            if quant[3 + a] < v:
                v = quant[3 + a]
            v = (v - quant[a]) * quant[6 + a]
            if k == 0:
                q[7 + a] = float(int(v) & 0xFFFE)
            else:
                q[10 + a] = float((int(v + 1.0) & 0xFFFF) | 1)


@numba.njit(cache=True, nogil=True)
def _leaf(
    tri: npt.NDArray[np.float64],
    k: int,
    fx: float,
    fy: float,
    fz: float,
    q: npt.NDArray[np.float64],
) -> bool:
    """Whether Bullet's tree walk reaches triangle ``k``'s leaf for the ray of ``q``: the ray's
    quantized box overlaps the leaf's, and ``btRayAabb2`` meets the leaf's box."""
    for a in range(3):
        if q[7 + a] > tri[k, 16 + a] or q[10 + a] < tri[k, 13 + a]:
            return False
    sx = 22 if q[3] > 0.0 else 19
    sy = 23 if q[4] > 0.0 else 20
    sz = 24 if q[5] > 0.0 else 21
    tmin = (tri[k, sx] - fx) * q[0]
    tmax = (tri[k, 41 - sx] - fx) * q[0]
    tymin = (tri[k, sy] - fy) * q[1]
    tymax = (tri[k, 43 - sy] - fy) * q[1]
    if tmin > tymax or tymin > tmax:
        return False
    if tymin > tmin:
        tmin = tymin
    if tymax < tmax:
        tmax = tymax
    tzmin = (tri[k, sz] - fz) * q[2]
    tzmax = (tri[k, 45 - sz] - fz) * q[2]
    if tmin > tzmax or tzmin > tmax:
        return False
    if tzmin > tmin:
        tmin = tzmin
    if tzmax < tmax:
        tmax = tzmax
    return bool(tmin < q[6] and tmax > 0.0)


@numba.njit(cache=True, nogil=True, inline="always")
def _inside(
    ax: float,
    ay: float,
    az: float,
    bx: float,
    by: float,
    bz: float,
    nx: float,
    ny: float,
    nz: float,
    tol: float,
) -> bool:
    """One of Bullet's three edge tests: ``((v_a - p) x (v_b - p)) . n >= tol``, with
    ``a``, ``b`` the two corners relative to the hit point."""
    cx = ay * bz - az * by
    cy = az * bx - ax * bz
    cz = ax * by - ay * bx
    return bool(((cx * nx + cy * ny) + cz * nz) >= tol)


@numba.njit(cache=True, nogil=True)
def _test(
    tri: npt.NDArray[np.float64],
    k: int,
    fx: float,
    fy: float,
    fz: float,
    tx: float,
    ty: float,
    tz: float,
    best: float,
    q: npt.NDArray[np.float64],
) -> float:
    """Bullet's ray-triangle test of triangle ``k`` (body frame) for the ray of ``q``
    (:func:`_ray_query`); the new closest fraction."""
    nx = tri[k, 9]
    ny = tri[k, 10]
    nz = tri[k, 11]
    dist = tri[k, 12]
    da = (nx * fx + ny * fy) + nz * fz
    da -= dist
    db = (nx * tx + ny * ty) + nz * tz
    db -= dist
    if da * db >= 0.0:
        return best
    proj = da - db
    distance = da / proj
    if not distance < best:
        return best
    # Only a triangle whose leaf Bullet's tree walk reaches is tested at all; which
    # triangles pass both tests does not depend on their order, so the cheaper one is first.
    if not _leaf(tri, k, fx, fy, fz, q):
        return best
    tol = (nx * nx + ny * ny) + nz * nz
    tol *= -0.0001
    s = 1.0 - distance
    px = s * fx + distance * tx
    py = s * fy + distance * ty
    pz = s * fz + distance * tz
    ax = tri[k, 0] - px
    ay = tri[k, 1] - py
    az = tri[k, 2] - pz
    bx = tri[k, 3] - px
    by = tri[k, 4] - py
    bz = tri[k, 5] - pz
    if not _inside(ax, ay, az, bx, by, bz, nx, ny, nz, tol):
        return best
    qx = tri[k, 6] - px
    qy = tri[k, 7] - py
    qz = tri[k, 8] - pz
    if not _inside(bx, by, bz, qx, qy, qz, nx, ny, nz, tol):
        return best
    if not _inside(qx, qy, qz, ax, ay, az, nx, ny, nz, tol):
        return best
    return float(distance)


@numba.njit(cache=True, nogil=True)
def _slab(lo: float, hi: float, f: float, d: float, t0: float, t1: float) -> tuple[float, float]:
    """The ray parameters ``t0..t1`` clipped to the slab ``lo..hi`` of one axis (the ray
    starts at ``f`` and moves ``d`` per unit of t); empty (``t0 > t1``) when it misses."""
    if d != 0.0:
        a = (lo - f) / d
        b = (hi - f) / d
        if a > b:
            a, b = b, a
        return max(t0, a), min(t1, b)
    if f < lo or f > hi:
        return 1.0, 0.0
    return t0, t1


@numba.njit(cache=True, nogil=True)
def _axis(cell: int, o: float, f: float, d: float) -> tuple[int, float, float]:
    """One axis of the walk through the cells from cell ``cell`` (grid origin ``o``): the
    cell step, the t at which the ray leaves the cell and the t to cross a cell."""
    if d > 0.0:
        return 1, ((cell + 1) * CELL_M + o - f) / d, CELL_M / d
    if d < 0.0:
        return -1, (cell * CELL_M + o - f) / d, -CELL_M / d
    return 0, math.inf, math.inf


@numba.njit(cache=True, nogil=True)
def _cast_static(
    fx: float,
    fy: float,
    fz: float,
    tx: float,
    ty: float,
    tz: float,
    tri: npt.NDArray[np.float64],
    start: npt.NDArray[np.int64],
    index: npt.NDArray[np.int64],
    ox: float,
    oy: float,
    rows: int,
    cols: int,
    quant: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
) -> float:
    """The closest hit fraction of one ray on the static mesh (1.0: none)."""
    best = 1.0
    if index.shape[0] == 0:
        return best
    _ray_query(fx, fy, fz, tx, ty, tz, quant, q)
    dx = tx - fx
    dy = ty - fy
    # Clip the ray to the grid's box (parametric slabs), conservatively by a cell.
    t0 = 0.0
    t1 = 1.0
    x_lo = ox
    x_hi = ox + cols * CELL_M
    y_lo = oy
    y_hi = oy + rows * CELL_M
    t0, t1 = _slab(x_lo, x_hi, fx, dx, t0, t1)
    t0, t1 = _slab(y_lo, y_hi, fy, dy, t0, t1)
    if t0 > t1:
        return best
    sx = fx + t0 * dx
    sy = fy + t0 * dy
    col = math.floor((sx - ox) / CELL_M)
    row = math.floor((sy - oy) / CELL_M)
    col = min(max(col, 0), cols - 1)
    row = min(max(row, 0), rows - 1)
    step_c, t_next_c, dt_c = _axis(col, ox, fx, dx)
    step_r, t_next_r, dt_r = _axis(row, oy, fy, dy)
    while True:
        cell = row * cols + col
        for j in range(start[cell], start[cell + 1]):
            k = index[j]
            best = _test(tri, k, fx, fy, fz, tx, ty, tz, best, q)
        t_exit = min(t_next_c, t_next_r)
        if best <= t_exit or t_exit >= t1:
            return best
        if t_next_c < t_next_r:
            col += step_c
            t_next_c += dt_c
            if col < 0 or col >= cols:
                return best
        else:
            row += step_r
            t_next_r += dt_r
            if row < 0 or row >= rows:
                return best


@numba.njit(cache=True, nogil=True)
def cast_rays(
    ray_from: npt.NDArray[np.float64],
    ray_to: npt.NDArray[np.float64],
    static_tri: npt.NDArray[np.float64],
    static_start: npt.NDArray[np.int64],
    static_index: npt.NDArray[np.int64],
    ox: float,
    oy: float,
    rows: int,
    cols: int,
    static_quant: npt.NDArray[np.float64],
    static_id: int,
    body_tri: npt.NDArray[np.float64],
    body_start: npt.NDArray[np.int64],
    body_quant: npt.NDArray[np.float64],
    body_pos: npt.NDArray[np.float64],
    body_circle: npt.NDArray[np.float64],
    body_id: npt.NDArray[np.int64],
    frac: npt.NDArray[np.float64],
    hit: npt.NDArray[np.int64],
) -> None:
    """Cast rays ``ray_from`` -> ``ray_to`` (shape (N, 3), world frame) into the static mesh
    (world frame, id ``static_id``, -1: none) and the other bodies (triangles in their own frame,
    at ``body_pos``; ``body_circle`` their bounding circles (cx, cy, r) in their frame).

    Writes every ray's closest hit fraction (1.0: none) in ``frac`` and the id of the body hit
    (-1: none) in ``hit``.
    """
    nb = body_pos.shape[0]
    q = np.empty(13)
    cand_u = np.empty(nb)
    cand_b = np.empty(nb, dtype=np.int64)
    for i in range(ray_from.shape[0]):
        fx = ray_from[i, 0]
        fy = ray_from[i, 1]
        fz = ray_from[i, 2]
        tx = ray_to[i, 0]
        ty = ray_to[i, 1]
        tz = ray_to[i, 2]
        best = 1.0
        who = -1
        if static_id >= 0:
            best = _cast_static(
                fx, fy, fz, tx, ty, tz, static_tri, static_start, static_index, ox, oy, rows, cols,
                static_quant, q,
            )  # fmt: skip
            if best < 1.0:
                who = static_id
        dx = tx - fx
        dy = ty - fy
        len2 = dx * dx + dy * dy
        inv_len = 1.0 / math.sqrt(len2) if len2 > 0.0 else 0.0
        inv_len2 = inv_len * inv_len
        # The bodies whose bounding circle the ray meets before its closest hit so far,
        # sorted by where it enters them, so that a near body's hit culls the ones behind.
        nc = 0
        for b in range(nb):
            cx = body_circle[b, 0] + body_pos[b, 0] - fx
            cy = body_circle[b, 1] + body_pos[b, 1] - fy
            r = body_circle[b, 2]
            u = (cx * dx + cy * dy) * inv_len2
            w = min(max(u, 0.0), best)
            ex = cx - w * dx
            ey = cy - w * dy
            if ex * ex + ey * ey > r * r:
                continue
            enter = u - r * inv_len
            j = nc
            while j > 0 and cand_u[j - 1] > enter:
                cand_u[j] = cand_u[j - 1]
                cand_b[j] = cand_b[j - 1]
                j -= 1
            cand_u[j] = enter
            cand_b[j] = b
            nc += 1
        for c in range(nc):
            if cand_u[c] > best + 1e-9:
                break
            b = cand_b[c]
            px = body_pos[b, 0]
            py = body_pos[b, 1]
            pz = body_pos[b, 2]
            lfx = fx - px
            lfy = fy - py
            lfz = fz - pz
            ltx = tx - px
            lty = ty - py
            ltz = tz - pz
            # A body hit exactly as far as the static mesh's is the body's (a door in its
            # frame, a robot against a wall), as pybullet answers it.
            before = np.nextafter(best, 2.0) if who == static_id and who >= 0 else best
            found = before
            _ray_query(lfx, lfy, lfz, ltx, lty, ltz, body_quant[b], q)
            for k in range(body_start[b], body_start[b + 1]):
                found = _test(body_tri, k, lfx, lfy, lfz, ltx, lty, ltz, found, q)
            if found < before:
                best = found
                who = body_id[b]
        frac[i] = best
        hit[i] = who


__all__ = [
    "CELL_M",
    "QUANT_COLS",
    "TRI_COLS",
    "StaticGrid",
    "body_margins",
    "cast_rays",
    "quantization",
    "triangle_table",
]
