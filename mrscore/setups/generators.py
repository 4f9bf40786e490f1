"""Terrain geometry generators and the geometry files of the reference setup database.

One module per family of terrain: :mod:`~mrscore.setups.paper2015` (the paper's four),
:mod:`~mrscore.setups.mazes`, :mod:`~mrscore.setups.offices`, :mod:`~mrscore.setups.fields`;
their building blocks are in :mod:`~mrscore.setups.obstacles` and the file writer in
:mod:`~mrscore.setups.geometry_files`. Their names are importable from here as well.

Every generator is deterministic for its arguments (``seed`` drives Python's
:class:`random.Random`, whose integer seeding is stable across Python versions). Coordinates
are rounded to the millimetre, so a generated geometry, written with :func:`write_geometry`,
is byte-for-byte reproducible; :func:`regenerate_reference_geometry` rewrites every generated
geometry file of ``reference_setups`` and a test checks that the shipped files match.

Run ``python -m mrscore.setups.generators OUT_DIR`` to regenerate the files into ``OUT_DIR``.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from mrscore.setups.fields import generate_field
from mrscore.setups.geometry_files import geometry_document, geometry_text, write_geometry
from mrscore.setups.mazes import generate_maze, grid_maze_geometry
from mrscore.setups.obstacles import Role, lattice_wall, outer_walls, polygon_obstacle, rect
from mrscore.setups.offices import generate_office
from mrscore.setups.paper2015 import (
    PAPER_CELL_M,
    PAPER_HALF_M,
    PAPER_MAZE_HORIZONTAL,
    PAPER_MAZE_VERTICAL,
    PAPER_OUTER_WALL_M,
    PAPER_THIN_WALL_M,
    PaperTerrain,
    paper_terrain,
)
from mrscore.spec.geometry import Geometry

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
    "PAPER_CELL_M",
    "PAPER_HALF_M",
    "PAPER_MAZE_HORIZONTAL",
    "PAPER_MAZE_VERTICAL",
    "PAPER_OUTER_WALL_M",
    "PAPER_THIN_WALL_M",
    "REFERENCE_GEOMETRY",
    "PaperTerrain",
    "Role",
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
