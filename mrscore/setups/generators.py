"""Terrain geometry generators and the geometry files of the reference setup database.

Every generator is deterministic for its arguments (``seed`` drives Python's
:class:`random.Random`, whose integer seeding is stable across Python versions). Coordinates
are rounded to the millimetre, so a generated geometry, written with :func:`write_geometry`,
is byte-for-byte reproducible; :func:`regenerate_reference_geometry` rewrites every generated
geometry file of ``reference_setups`` and a test checks that the shipped files match.

Run ``python -m mrscore.setups.generators OUT_DIR`` to regenerate the files into ``OUT_DIR``.
"""

from __future__ import annotations

import itertools
import math
import random
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Literal

import yaml
from shapely import affinity
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union

from mrscore._atomic import atomic_write_text
from mrscore.spec.geometry import Geometry, Obstacle
from mrscore.spec.setup import Extent

Role = Literal["wall", "block", "door", "furniture"]
PaperTerrain = Literal["loop", "cross", "zigzag", "maze"]

#: Decimal places of every written coordinate (millimetres).
_DIGITS = 3


def _r(v: float) -> float:
    out = round(float(v), _DIGITS)
    return 0.0 if out == 0 else out  # no "-0.0" in files


def rect(
    obstacle_id: str,
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    *,
    role: Role = "wall",
    description: str | None = None,
    initially_open: bool = False,
) -> Obstacle:
    """An axis-aligned rectangular obstacle with corners (x0, y0), (x1, y1), metres."""
    xa, xb = sorted((_r(x0), _r(x1)))
    ya, yb = sorted((_r(y0), _r(y1)))
    return Obstacle(
        id=obstacle_id,
        role=role,
        polygon=((xa, ya), (xb, ya), (xb, yb), (xa, yb)),
        description=description,
        initially_open=initially_open,
    )


def polygon_obstacle(obstacle_id: str, poly: Polygon, *, role: Role = "block") -> Obstacle:
    """An obstacle from a shapely polygon's exterior (rounded to millimetres)."""
    coords = [(_r(x), _r(y)) for x, y in list(poly.exterior.coords)[:-1]]
    return Obstacle(id=obstacle_id, role=role, polygon=tuple(coords))


def outer_walls(extent: Extent, thickness_m: float, prefix: str = "outer") -> list[Obstacle]:
    """Four walls of ``thickness_m`` lining the inside of ``extent`` (flush with its edges)."""
    x0, y0, x1, y1 = extent.x_min_m, extent.y_min_m, extent.x_max_m, extent.y_max_m
    t = thickness_m
    return [
        rect(f"{prefix}_south", x0, y0, x1, y0 + t, description="outer wall"),
        rect(f"{prefix}_north", x0, y1 - t, x1, y1, description="outer wall"),
        rect(f"{prefix}_west", x0, y0 + t, x0 + t, y1 - t, description="outer wall"),
        rect(f"{prefix}_east", x1 - t, y0 + t, x1, y1 - t, description="outer wall"),
    ]


def lattice_wall(
    obstacle_id: str,
    a: tuple[float, float],
    b: tuple[float, float],
    thickness_m: float,
    extent: Extent,
    role: Role = "wall",
) -> Obstacle:
    """An axis-aligned wall centred on the segment a–b, extended by half its thickness at
    both ends (so walls meeting at a lattice node close the corner), clipped to ``extent``."""
    h = thickness_m / 2.0
    (xa, ya), (xb, yb) = a, b
    x0, x1 = min(xa, xb) - h, max(xa, xb) + h
    y0, y1 = min(ya, yb) - h, max(ya, yb) + h
    x0, x1 = max(x0, extent.x_min_m), min(x1, extent.x_max_m)
    y0, y1 = max(y0, extent.y_min_m), min(y1, extent.y_max_m)
    return rect(obstacle_id, x0, y0, x1, y1, role=role)


def _runs(indices: Iterable[int]) -> list[tuple[int, int]]:
    """Consecutive runs of sorted integers as (first, last)."""
    out: list[tuple[int, int]] = []
    for i in sorted(set(indices)):
        if out and i == out[-1][1] + 1:
            out[-1] = (out[-1][0], i)
        else:
            out.append((i, i))
    return out


def grid_maze_geometry(
    cols: int,
    rows: int,
    cell_m: float,
    wall_m: float,
    horizontal: dict[int, Sequence[int]],
    vertical: dict[int, Sequence[int]],
    *,
    x_min_m: float = 0.0,
    y_max_m: float | None = None,
    outer_wall_m: float = 0.5,
    description: str | None = None,
) -> Geometry:
    """A maze on a ``cols`` x ``rows`` lattice of ``cell_m`` cells from its wall lists.

    Lattice lines are numbered from the top-left corner: ``horizontal[k]`` lists the cell
    columns j whose edge on the k-th horizontal line (y = y_max - k * cell_m) is a wall,
    ``vertical[k]`` the cell rows i whose edge on the k-th vertical line (x = x_min + k *
    cell_m) is a wall, for 0 < k < rows (cols). Runs of adjacent wall edges become one
    obstacle. The border is a wall of ``outer_wall_m`` lining the inside of the extent.
    """
    width, height = cols * cell_m, rows * cell_m
    top = height if y_max_m is None else y_max_m
    extent = Extent(
        x_min_m=_r(x_min_m), y_min_m=_r(top - height), x_max_m=_r(x_min_m + width), y_max_m=_r(top)
    )
    obstacles = outer_walls(extent, outer_wall_m)
    for k in sorted(horizontal):
        y = top - k * cell_m
        for first, last in _runs(horizontal[k]):
            a = (x_min_m + first * cell_m, y)
            b = (x_min_m + (last + 1) * cell_m, y)
            obstacles.append(lattice_wall(f"h{k}_{first}_{last}", a, b, wall_m, extent))
    for k in sorted(vertical):
        x = x_min_m + k * cell_m
        for first, last in _runs(vertical[k]):
            a = (x, top - first * cell_m)
            b = (x, top - (last + 1) * cell_m)
            obstacles.append(lattice_wall(f"v{k}_{first}_{last}", a, b, wall_m, extent))
    return Geometry(extent=extent, obstacles=tuple(obstacles), description=description)


# --------------------------------------------------------------------------- paper2015

#: The paper's terrains: 80 m x 80 m, x and y in [-40, 40], 8 m corridors/lattice.
PAPER_HALF_M = 40.0
PAPER_CELL_M = 8.0
PAPER_OUTER_WALL_M = 0.5
PAPER_THIN_WALL_M = 0.2

#: The maze of the paper's Fig. 2(d), transcribed edge by edge on its 10 x 10 lattice of 8 m
#: cells (line numbers from the top-left corner, see :func:`grid_maze_geometry`).
PAPER_MAZE_HORIZONTAL: dict[int, tuple[int, ...]] = {
    1: (1, 2, 3, 6, 8),
    2: (2, 3, 4, 6),
    3: (1, 3, 5, 7, 8),
    4: (1, 4, 8),
    5: (1, 4, 6, 8, 9),
    6: (2, 6, 9),
    7: (1, 2, 5, 7, 9),
    8: (1, 2, 5, 7, 9),
    9: (1, 3, 4),
}
PAPER_MAZE_VERTICAL: dict[int, tuple[int, ...]] = {
    1: (1, 2, 5),
    2: (3, 5, 6, 8),
    3: (4, 5, 7),
    4: (2, 6, 7),
    5: (1, 3, 5, 6, 8),
    6: (3, 4, 8),
    7: (0, 2, 3, 6, 9),
    8: (1, 2, 5, 7, 9),
    9: (0, 2, 4, 8),
}


def paper_terrain(name: PaperTerrain) -> Geometry:
    """One of the four terrains of Yan et al. (IROS 2015), Fig. 2, as exact geometry.

    All span x, y in [-40, 40] m with a 0.5 m outer wall lining the inside of the extent.
    ``loop``: a solid central block leaving an 8 m ring corridor; ``cross``: four blocks
    leaving the ring and a cross of 8 m corridors (five road forks); ``zigzag``: nine 0.2 m
    walls on the 8 m lattice hanging alternately from the bottom (odd) and the top (even),
    leaving 8 m gaps, one serpentine corridor; ``maze``: 0.2 m walls on the 8 m lattice as
    drawn in the paper.
    """
    h, c, t = PAPER_HALF_M, PAPER_CELL_M, PAPER_OUTER_WALL_M
    extent = Extent(x_min_m=-h, y_min_m=-h, x_max_m=h, y_max_m=h)
    inner = h - t - c  # block faces 8 m from the outer wall's inner face
    if name == "loop":
        obstacles = [
            *outer_walls(extent, t),
            rect("block", -inner, -inner, inner, inner, role="block", description="central block"),
        ]
        text = "paper2015 loop: ring corridor (8 m free width) around a solid central block"
        return Geometry(extent=extent, obstacles=tuple(obstacles), description=text)
    if name == "cross":
        half = c / 2.0
        obstacles = [*outer_walls(extent, t)]
        for label, sx, sy in (("nw", -1, 1), ("ne", 1, 1), ("sw", -1, -1), ("se", 1, -1)):
            obstacles.append(
                rect(f"block_{label}", sx * half, sy * half, sx * inner, sy * inner, role="block")
            )
        text = (
            "paper2015 cross: ring corridor plus a cross of corridors through the centre, all "
            "8 m free width; four solid blocks; five road forks"
        )
        return Geometry(extent=extent, obstacles=tuple(obstacles), description=text)
    if name == "zigzag":
        w = PAPER_THIN_WALL_M
        obstacles = [*outer_walls(extent, t)]
        for k in range(1, 10):
            x = -h + k * c
            if k % 2 == 1:  # from the bottom wall up to 8 m below the top wall's lattice line
                obstacles.append(rect(f"wall_{k}", x - w / 2, -h + t, x + w / 2, h - c))
            else:  # from the top wall down
                obstacles.append(rect(f"wall_{k}", x - w / 2, -h + c, x + w / 2, h - t))
        text = (
            "paper2015 zigzag: nine thin walls on the 8 m lattice hanging alternately from the "
            "bottom and the top outer wall; one serpentine corridor, no road fork"
        )
        return Geometry(extent=extent, obstacles=tuple(obstacles), description=text)
    if name == "maze":
        return grid_maze_geometry(
            10,
            10,
            c,
            PAPER_THIN_WALL_M,
            {k: list(v) for k, v in PAPER_MAZE_HORIZONTAL.items()},
            {k: list(v) for k, v in PAPER_MAZE_VERTICAL.items()},
            x_min_m=-h,
            y_max_m=h,
            outer_wall_m=t,
            description=(
                "paper2015 maze: thin walls on the 8 m lattice (10 x 10 cells) transcribed "
                "edge by edge from the paper's Fig. 2(d)"
            ),
        )
    msg = f"unknown paper terrain {name!r}; use loop, cross, zigzag or maze"
    raise ValueError(msg)


# --------------------------------------------------------------------------- generators


def generate_maze(
    cols: int,
    rows: int,
    cell_m: float,
    wall_m: float,
    seed: int,
    *,
    outer_wall_m: float = 0.5,
    braid: float = 0.0,
) -> Geometry:
    """A perfect maze (every cell reachable, one path between any two cells) on a ``cols`` x
    ``rows`` lattice of ``cell_m`` cells, carved by a randomised depth-first search from the
    top-left cell. Extent ``[0, cols * cell_m] x [0, rows * cell_m]``.

    Args:
        cols, rows: lattice size (>= 2 each).
        cell_m: lattice pitch in metres.
        wall_m: thickness of the inner walls in metres (< cell_m / 2).
        seed: random seed.
        outer_wall_m: thickness of the border walls.
        braid: fraction (0..1) of the remaining inner walls removed afterwards, which adds
            loops (a "braided" maze has fewer dead ends).

    Raises:
        ValueError: sizes out of range.
    """
    if cols < 2 or rows < 2 or not 0 < wall_m < cell_m / 2 or not 0 <= braid <= 1:
        msg = (
            f"maze {cols} x {rows}, cell {cell_m} m, wall {wall_m} m, braid {braid}: need at "
            "least 2 x 2 cells, 0 < wall < cell / 2 and 0 <= braid <= 1"
        )
        raise ValueError(msg)
    rng = random.Random(seed)
    # Walls between cell (i, j) [row from top, col] and its east / south neighbour.
    east = [[True] * (cols - 1) for _ in range(rows)]
    south = [[True] * cols for _ in range(rows - 1)]
    seen = [[False] * cols for _ in range(rows)]
    stack = [(0, 0)]
    seen[0][0] = True
    while stack:
        i, j = stack[-1]
        options = [
            (di, dj)
            for di, dj in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= i + di < rows and 0 <= j + dj < cols and not seen[i + di][j + dj]
        ]
        if not options:
            stack.pop()
            continue
        di, dj = options[rng.randrange(len(options))]
        ni, nj = i + di, j + dj
        if di == 0:
            east[i][min(j, nj)] = False
        else:
            south[min(i, ni)][j] = False
        seen[ni][nj] = True
        stack.append((ni, nj))
    if braid > 0:
        walls = [("e", i, j) for i in range(rows) for j in range(cols - 1) if east[i][j]]
        walls += [("s", i, j) for i in range(rows - 1) for j in range(cols) if south[i][j]]
        for kind, i, j in rng.sample(walls, round(braid * len(walls))):
            if kind == "e":
                east[i][j] = False
            else:
                south[i][j] = False
    horizontal = {k: [j for j in range(cols) if south[k - 1][j]] for k in range(1, rows)}
    vertical = {k: [i for i in range(rows) if east[i][k - 1]] for k in range(1, cols)}
    return grid_maze_geometry(
        cols,
        rows,
        cell_m,
        wall_m,
        {k: v for k, v in horizontal.items() if v},
        {k: v for k, v in vertical.items() if v},
        outer_wall_m=outer_wall_m,
        description=(
            f"generated maze {cols} x {rows} cells of {cell_m} m, walls {wall_m} m, "
            f"braid {braid}, seed {seed}"
        ),
    )


def generate_office(
    rooms_per_side: int,
    room_width_m: float,
    room_depth_m: float,
    corridor_width_m: float,
    seed: int,
    *,
    wall_m: float = 0.15,
    door_width_m: float = 1.0,
    outer_wall_m: float = 0.3,
    doors_open: bool = True,
    furniture_per_room: int = 1,
) -> Geometry:
    """An office floor: one straight corridor along x with ``rooms_per_side`` rooms on each
    side, each reached through one door (an obstacle of role ``door`` filling the gap in the
    corridor wall, ids ``door_s<i>``/``door_n<i>``). The seed places the doors along each
    room's wall, merges some neighbouring rooms into double rooms and places furniture
    blocks (tables, cabinets) inside rooms, away from the door. Extent
    ``[0, W] x [0, H]``, W = rooms_per_side * room_width_m + 2 * outer wall, H = 2 * room_depth_m
    + corridor_width_m + 2 * outer wall.

    Args:
        doors_open: doors are ``initially_open`` (else closed until a door event opens them).

    Raises:
        ValueError: a door wider than a room, or sizes that leave no space.
    """
    if rooms_per_side < 1 or door_width_m >= room_width_m - 2 * wall_m or corridor_width_m <= 0:
        msg = (
            f"office of {rooms_per_side} rooms of {room_width_m} m with {door_width_m} m doors "
            f"and a corridor of {corridor_width_m} m: need >= 1 room, a door narrower than a "
            "room and a positive corridor width"
        )
        raise ValueError(msg)
    rng = random.Random(seed)
    t = outer_wall_m
    width = rooms_per_side * room_width_m + 2 * t
    height = 2 * room_depth_m + corridor_width_m + 2 * t
    extent = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=_r(width), y_max_m=_r(height))
    obstacles = outer_walls(extent, t)
    h = wall_m / 2
    y_south = t + room_depth_m  # corridor wall between the south rooms and the corridor
    y_north = t + room_depth_m + corridor_width_m
    for side, y_wall, y_far in (("s", y_south, t), ("n", y_north, height - t)):
        # Partitions: a room boundary between rooms k-1 and k is dropped with p = 0.25.
        bounds = [0] + [k for k in range(1, rooms_per_side) if rng.random() >= 0.25]
        bounds.append(rooms_per_side)
        edges_x = [t + k * room_width_m for k in bounds]
        for k, x in enumerate(edges_x[1:-1], start=1):
            obstacles.append(
                rect(f"partition_{side}{k}", x - h, min(y_wall, y_far), x + h, max(y_wall, y_far))
            )
        wall_pieces_x = [t]
        for r, (xa, xb) in enumerate(itertools.pairwise(edges_x)):
            lo = xa + wall_m + 0.3
            hi = xb - wall_m - 0.3 - door_width_m
            dx = lo + rng.random() * max(hi - lo, 0.0)
            obstacles.append(
                rect(
                    f"door_{side}{r}",
                    dx,
                    y_wall - h,
                    dx + door_width_m,
                    y_wall + h,
                    role="door",
                    initially_open=doors_open,
                )
            )
            wall_pieces_x += [dx, dx + door_width_m]
            room = box(
                min(xa, xb) + h, min(y_wall, y_far) + h, max(xa, xb) - h, max(y_wall, y_far) - h
            )
            keep_clear = box(dx - 1.0, y_wall - 2.0, dx + door_width_m + 1.0, y_wall + 2.0)
            for f in range(furniture_per_room):
                fw, fd = 0.8 + rng.random() * 1.2, 0.6 + rng.random() * 0.8
                fx = (
                    room.bounds[0]
                    + 0.4
                    + rng.random() * max(room.bounds[2] - room.bounds[0] - fw - 0.8, 0)
                )
                fy = (
                    room.bounds[1]
                    + 0.4
                    + rng.random() * max(room.bounds[3] - room.bounds[1] - fd - 0.8, 0)
                )
                piece = box(fx, fy, fx + fw, fy + fd)
                if room.buffer(-0.3).contains(piece) and not piece.intersects(keep_clear):
                    obstacles.append(
                        rect(f"furniture_{side}{r}_{f}", fx, fy, fx + fw, fy + fd, role="furniture")
                    )
        wall_pieces_x.append(width - t)
        for p in range(0, len(wall_pieces_x), 2):
            xa, xb = wall_pieces_x[p], wall_pieces_x[p + 1]
            if xb - xa > 1e-6:
                obstacles.append(
                    rect(f"corridor_wall_{side}{p // 2}", xa, y_wall - h, xb, y_wall + h)
                )
    return Geometry(
        extent=extent,
        obstacles=tuple(obstacles),
        description=(
            f"generated office: {rooms_per_side} rooms of {room_width_m} x {room_depth_m} m on "
            f"each side of a {corridor_width_m} m corridor, {door_width_m} m doors, seed {seed}"
        ),
    )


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
    extent = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=_r(width_m), y_max_m=_r(height_m))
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
    return Polygon([(_r(x), _r(y)) for x, y in list(moved.exterior.coords)[:-1]])


# --------------------------------------------------------------------------- files


def geometry_document(geometry: Geometry) -> dict[str, object]:
    """The plain mapping a geometry file holds (defaults left out, order fixed)."""
    e = geometry.extent
    doc: dict[str, object] = {"kind": "geometry", "spec_version": 1}
    if geometry.description:
        doc["description"] = geometry.description
    doc["extent"] = {
        "x_min_m": _r(e.x_min_m),
        "y_min_m": _r(e.y_min_m),
        "x_max_m": _r(e.x_max_m),
        "y_max_m": _r(e.y_max_m),
    }
    obstacles: list[dict[str, object]] = []
    for o in geometry.obstacles:
        item: dict[str, object] = {"id": o.id, "role": o.role}
        if o.description:
            item["description"] = o.description
        if o.initially_open:
            item["initially_open"] = True
        item["polygon"] = [[_r(x), _r(y)] for x, y in o.polygon]
        obstacles.append(item)
    doc["obstacles"] = obstacles
    return doc


def geometry_text(geometry: Geometry) -> str:
    """The YAML text of a geometry file: one flow-style line per obstacle (compact, diffable)."""
    doc = geometry_document(geometry)
    obstacles = doc.pop("obstacles")
    assert isinstance(obstacles, list)
    text = "# Generated by mrscore.setups.generators; regenerate, do not edit by hand.\n"
    text += yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)
    if not obstacles:
        return text + "obstacles: []\n"
    text += "obstacles:\n"
    for item in obstacles:
        line = yaml.safe_dump(item, sort_keys=False, default_flow_style=True, width=1_000_000)
        text += f"- {line.strip()}\n"
    return text


def write_geometry(geometry: Geometry, path: Path) -> Path:
    """Write ``geometry`` as a YAML geometry file (deterministic bytes, atomic); returns
    ``path``."""
    path = Path(path)
    atomic_write_text(path, geometry_text(geometry))
    return path


#: Every generated geometry file of ``reference_setups``, by path relative to its root.
REFERENCE_GEOMETRY: dict[str, Callable[[], Geometry]] = {
    "paper2015/terrains/loop.geometry.yaml": lambda: paper_terrain("loop"),
    "paper2015/terrains/cross.geometry.yaml": lambda: paper_terrain("cross"),
    "paper2015/terrains/zigzag.geometry.yaml": lambda: paper_terrain("zigzag"),
    "paper2015/terrains/maze.geometry.yaml": lambda: paper_terrain("maze"),
    "mazes/terrains/maze-8x8-s1.geometry.yaml": lambda: generate_maze(8, 8, 5.0, 0.2, seed=1),
    "mazes/terrains/maze-8x8-s2.geometry.yaml": lambda: generate_maze(8, 8, 5.0, 0.2, seed=2),
    "mazes/terrains/maze-12x12-s3.geometry.yaml": lambda: generate_maze(
        12, 12, 4.0, 0.2, seed=3, braid=0.1
    ),
    "mazes/terrains/maze-16x10-s4.geometry.yaml": lambda: generate_maze(16, 10, 3.0, 0.15, seed=4),
    "office/terrains/office-6-s1.geometry.yaml": lambda: generate_office(6, 5.0, 6.0, 2.4, seed=1),
    "office/terrains/office-10-s2.geometry.yaml": lambda: generate_office(
        10, 4.0, 5.0, 2.0, seed=2
    ),
    "fields/terrains/field-d05.geometry.yaml": lambda: generate_field(
        60.0, 60.0, 0.05, seed=5, keep_clear=[(0.5, 0.5, 5.0, 59.5)]
    ),
    "fields/terrains/field-d12.geometry.yaml": lambda: generate_field(
        60.0, 60.0, 0.12, seed=12, keep_clear=[(0.5, 0.5, 5.0, 59.5)]
    ),
    "fields/terrains/field-d20.geometry.yaml": lambda: generate_field(
        60.0, 60.0, 0.20, seed=20, gap_m=1.0, keep_clear=[(0.5, 0.5, 5.0, 59.5)]
    ),
    "large/terrains/maze-25x25-s7.geometry.yaml": lambda: generate_maze(
        25, 25, 8.0, 0.2, seed=7, braid=0.05
    ),
    "large/terrains/field-240-d10.geometry.yaml": lambda: generate_field(
        240.0,
        240.0,
        0.10,
        seed=10,
        min_size_m=2.0,
        max_size_m=10.0,
        gap_m=2.0,
        keep_clear=[(0.5, 0.5, 6.0, 239.5)],
    ),
    "dynamic/terrains/office-doors-s3.geometry.yaml": lambda: generate_office(
        5, 5.0, 6.0, 2.4, seed=3, doors_open=False
    ),
}


def regenerate_reference_geometry(out_dir: Path) -> list[Path]:
    """Write every generated geometry file of the reference database under ``out_dir``
    (same relative paths as in ``reference_setups``); returns the written paths."""
    out_dir = Path(out_dir)
    return [write_geometry(make(), out_dir / rel) for rel, make in REFERENCE_GEOMETRY.items()]


def _main(argv: Sequence[str]) -> int:
    if len(argv) != 1:
        print("usage: python -m mrscore.setups.generators OUT_DIR", file=sys.stderr)
        return 2
    for path in regenerate_reference_geometry(Path(argv[0])):
        print(path)
    return 0


__all__ = [
    "PAPER_MAZE_HORIZONTAL",
    "PAPER_MAZE_VERTICAL",
    "REFERENCE_GEOMETRY",
    "generate_field",
    "generate_maze",
    "generate_office",
    "geometry_document",
    "geometry_text",
    "grid_maze_geometry",
    "lattice_wall",
    "outer_walls",
    "paper_terrain",
    "polygon_obstacle",
    "rect",
    "regenerate_reference_geometry",
    "write_geometry",
]

if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1:]))
