"""Maze terrains: walls on a square lattice, from wall lists or carved at random.

:func:`grid_maze_geometry` turns lists of wall edges into obstacles (the paper's maze is
given so); :func:`generate_maze` carves a perfect maze with a seeded depth-first search and
may braid it (remove some walls to add loops).
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Sequence

from mrscore.setups.obstacles import lattice_wall, outer_walls, round_mm
from mrscore.spec.geometry import Geometry
from mrscore.spec.setup import Extent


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
        x_min_m=round_mm(x_min_m),
        y_min_m=round_mm(top - height),
        x_max_m=round_mm(x_min_m + width),
        y_max_m=round_mm(top),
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


__all__ = ["generate_maze", "grid_maze_geometry"]
