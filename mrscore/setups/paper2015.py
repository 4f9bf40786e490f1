"""The four terrains of Yan et al. (IROS 2015), Fig. 2: loop, cross, zigzag and maze.

Exact geometry, not generated at random: the maze is transcribed edge by edge from the
paper's figure (:data:`PAPER_MAZE_HORIZONTAL`, :data:`PAPER_MAZE_VERTICAL`).
"""

from __future__ import annotations

from typing import Literal

from mrscore.setups.mazes import grid_maze_geometry
from mrscore.setups.obstacles import outer_walls, rect
from mrscore.spec.geometry import Geometry
from mrscore.spec.setup import Extent

PaperTerrain = Literal["loop", "cross", "zigzag", "maze"]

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


__all__ = [
    "PAPER_CELL_M",
    "PAPER_HALF_M",
    "PAPER_MAZE_HORIZONTAL",
    "PAPER_MAZE_VERTICAL",
    "PAPER_OUTER_WALL_M",
    "PAPER_THIN_WALL_M",
    "PaperTerrain",
    "paper_terrain",
]
