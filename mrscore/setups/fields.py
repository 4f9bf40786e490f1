"""Open-field terrains: rotated boxes and round pillars scattered to a density, from a seed."""

from __future__ import annotations

import math
import random
from collections.abc import Sequence

from shapely import affinity
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union

from mrscore.setups.obstacles import outer_walls, polygon_obstacle, round_mm
from mrscore.spec.geometry import Geometry
from mrscore.spec.setup import Extent


def generate_field(
    width_m: float,
    height_m: float,
    density: float,
    seed: int,
    *,
    min_size_m: float = 1.0,
    max_size_m: float = 4.0,
    gap_m: float = 1.2,
    outer_wall_m: float = 0.5,
    keep_clear: Sequence[tuple[float, float, float, float]] = (),
    max_tries: int = 200_000,
) -> Geometry:
    """An open field with scattered obstacles (rotated boxes and round pillars) covering
    ``density`` of the area inside the outer walls. Obstacles keep ``gap_m`` from each other,
    from the walls and from the ``keep_clear`` boxes (x0, y0, x1, y1), so the free space stays
    connected and start areas stay empty. Extent ``[0, width_m] x [0, height_m]``.

    Raises:
        ValueError: ``density`` outside [0, 0.5], or it cannot be reached in ``max_tries``.
    """
    if not 0 <= density <= 0.5:
        msg = f"density = {density} must lie in [0, 0.5] (fraction of the area covered)"
        raise ValueError(msg)
    rng = random.Random(seed)
    t = outer_wall_m
    extent = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=round_mm(width_m), y_max_m=round_mm(height_m))
    inner = box(t, t, width_m - t, height_m - t)
    allowed = inner.buffer(-gap_m)
    forbidden = unary_union([box(*b).buffer(gap_m) for b in keep_clear]) if keep_clear else None
    target = density * inner.area
    placed: list[Polygon] = []
    # Buckets of a coarse grid hold the grown obstacles near them, so each try tests only a
    # few neighbours instead of every placed obstacle.
    bucket_m = max_size_m + 2 * gap_m
    # Each entry: centre x, y, inscribed and circumscribed radius, the obstacle grown by gap_m.
    buckets: dict[tuple[int, int], list[tuple[float, float, float, float, Polygon]]] = {}
    covered = 0.0
    tries = 0
    while covered < target:
        tries += 1
        if tries > max_tries:
            msg = (
                f"field {width_m} x {height_m} m: density {density} not reached after "
                f"{max_tries} tries ({covered / inner.area:.3f}); lower the density or gap_m"
            )
            raise ValueError(msg)
        cx = rng.uniform(t, width_m - t)
        cy = rng.uniform(t, height_m - t)
        # All random draws come first, so the cheap rejections below never change the stream.
        if rng.random() < 0.3:
            radius = rng.uniform(min_size_m, max_size_m) / 2
            piece: tuple[float, float, float] = (radius, 0.0, -1.0)  # a pillar
            # A 16-gon: its inscribed circle is cos(pi / 16) of the radius.
            inner_r, outer_r = radius * math.cos(math.pi / 16), radius
        else:
            w = rng.uniform(min_size_m, max_size_m)
            d = rng.uniform(min_size_m, max_size_m)
            angle = rng.uniform(0.0, 180.0)
            piece = (w, d, angle)
            inner_r, outer_r = min(w, d) / 2, math.hypot(w, d) / 2
        # Millimetre rounding of the vertices may move them by up to this much.
        inner_r, outer_r = inner_r - 1e-3, outer_r + 1e-3
        x0, y0, x1, y1 = allowed.bounds
        # The inscribed disc must fit; the exact containment test follows.
        if not (x0 + inner_r <= cx <= x1 - inner_r and y0 + inner_r <= cy <= y1 - inner_r):
            continue
        bi, bj = int(cx // bucket_m), int(cy // bucket_m)
        near = [
            g for di in (-1, 0, 1) for dj in (-1, 0, 1) for g in buckets.get((bi + di, bj + dj), ())
        ]
        # Inscribed discs closer than the gap: a sure overlap, no geometry needed.
        if any(math.hypot(cx - n[0], cy - n[1]) < inner_r + n[2] + gap_m for n in near):
            continue
        shape = _rounded(_field_piece(*piece), cx, cy)
        if not allowed.contains(shape):
            continue
        if forbidden is not None and shape.intersects(forbidden):
            continue
        if any(
            math.hypot(cx - n[0], cy - n[1]) < outer_r + n[3] + gap_m and shape.intersects(n[4])
            for n in near
        ):
            continue
        placed.append(shape)
        buckets.setdefault((bi, bj), []).append((cx, cy, inner_r, outer_r, shape.buffer(gap_m)))
        covered += shape.area
    obstacles = outer_walls(extent, t)
    obstacles += [polygon_obstacle(f"obstacle_{i}", p, role="block") for i, p in enumerate(placed)]
    return Geometry(
        extent=extent,
        obstacles=tuple(obstacles),
        description=(
            f"generated field {width_m} x {height_m} m, obstacle density {density}, "
            f"obstacles {min_size_m}..{max_size_m} m, gap {gap_m} m, seed {seed}"
        ),
    )


def _field_piece(a: float, b: float, angle_deg: float) -> Polygon:
    """A field obstacle at the origin: a pillar of radius ``a`` (``angle_deg < 0``) or an
    ``a`` x ``b`` box rotated by ``angle_deg``."""
    if angle_deg < 0:
        return Point(0.0, 0.0).buffer(a, quad_segs=4)
    rotated: Polygon = affinity.rotate(box(-a / 2, -b / 2, a / 2, b / 2), angle_deg, origin=(0, 0))
    return rotated


def _rounded(poly: Polygon, dx: float, dy: float) -> Polygon:
    """``poly`` moved by (dx, dy) with coordinates rounded as they will be written."""
    moved = affinity.translate(poly, dx, dy)
    return Polygon([(round_mm(x), round_mm(y)) for x, y in list(moved.exterior.coords)[:-1]])


__all__ = ["generate_field"]
