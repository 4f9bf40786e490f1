"""Terrain generators: determinism, validity, connectivity, and the shipped files' drift."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from mrscore.adapters.ground_truth import load_geometry
from mrscore.maps.ground_truth import ground_truth_from_geometry
from mrscore.resources import data_dir
from mrscore.setups.generators import (
    REFERENCE_GEOMETRY,
    generate_field,
    generate_maze,
    generate_office,
    geometry_text,
    paper_terrain,
    regenerate_reference_geometry,
    write_geometry,
)
from mrscore.spec.geometry import Geometry

EIGHT = np.ones((3, 3), dtype=bool)


def free_components(geometry: Geometry, res: float, open_all: bool = True) -> int:
    gt = ground_truth_from_geometry(geometry)
    grid = gt.grid(res, frozenset(gt.doors) if open_all else frozenset())
    _, count = ndimage.label(grid.data == 0, structure=EIGHT)
    return int(count)


def test_shipped_geometry_files_match_the_generators(tmp_path: Path) -> None:
    written = regenerate_reference_geometry(tmp_path)
    shipped = data_dir("reference_setups")
    assert len(written) == len(REFERENCE_GEOMETRY)
    for path in written:
        rel = path.relative_to(tmp_path)
        assert (shipped / rel).read_bytes() == path.read_bytes(), (
            f"{rel} drifted from its generator; run python -m mrscore.setups.generators "
            "reference_setups"
        )


def test_generated_files_load_back_equal(tmp_path: Path) -> None:
    path = write_geometry(paper_terrain("maze"), tmp_path / "maze.geometry.yaml")
    assert load_geometry(path) == paper_terrain("maze")


def test_maze_is_deterministic_and_perfect() -> None:
    a = generate_maze(6, 5, 3.0, 0.2, seed=11)
    assert a == generate_maze(6, 5, 3.0, 0.2, seed=11)
    assert geometry_text(a) != geometry_text(generate_maze(6, 5, 3.0, 0.2, seed=12))
    assert (a.extent.x_max_m, a.extent.y_max_m) == (18.0, 15.0)
    assert free_components(a, 0.2) == 1  # every cell reachable


def test_perfect_maze_has_no_loops() -> None:
    # A perfect maze's cell graph is a tree: E = cells - 1. Count open edges from the walls
    # by probing every lattice edge's midpoint on the grid.
    cols, rows, cell = 5, 4, 2.0
    grid = ground_truth_from_geometry(generate_maze(cols, rows, cell, 0.2, seed=3)).grid(0.1)
    open_edges = 0
    for i in range(rows):
        for j in range(cols):
            cx, cy = (j + 0.5) * cell, rows * cell - (i + 0.5) * cell
            for dx, dy in ((cell / 2, 0.0), (0.0, -cell / 2)):
                x, y = cx + dx, cy + dy
                if x >= cols * cell - 0.5 or y <= 0.5:
                    continue
                r, c = grid.world_to_cell(x, y)
                open_edges += int(grid.data[int(r), int(c)] == 0)
    assert open_edges == cols * rows - 1


def test_braided_maze_has_fewer_walls() -> None:
    plain = generate_maze(8, 8, 3.0, 0.2, seed=5)
    braided = generate_maze(8, 8, 3.0, 0.2, seed=5, braid=0.5)
    area = lambda g: sum(o.shape().area for o in g.obstacles)  # noqa: E731
    assert area(braided) < area(plain)


def test_office_rooms_doors_and_furniture() -> None:
    office = generate_office(4, 5.0, 6.0, 2.4, seed=9)
    roles = {o.role for o in office.obstacles}
    assert {"wall", "door", "furniture"} <= roles
    doors = office.doors()
    assert len(doors) >= 4 and all(d.initially_open for d in doors)
    assert free_components(office, 0.1) == 1  # doors open: one free space
    closed = generate_office(4, 5.0, 6.0, 2.4, seed=9, doors_open=False)
    assert not any(d.initially_open for d in closed.doors())
    assert free_components(closed, 0.1, open_all=False) > 1  # rooms sealed off


@pytest.mark.parametrize("density", [0.05, 0.15])
def test_field_density_and_connectivity(density: float) -> None:
    field = generate_field(30.0, 30.0, density, seed=1, keep_clear=[(0.5, 0.5, 4.0, 29.5)])
    blocks = [o.shape() for o in field.obstacles if o.role == "block"]
    inner = 29.0 * 29.0
    covered = sum(b.area for b in blocks) / inner
    assert density <= covered <= density + 0.02
    assert all(b.bounds[0] > 4.0 for b in blocks)  # the start strip stays clear
    assert free_components(field, 0.2) == 1


def test_generator_argument_errors() -> None:
    with pytest.raises(ValueError, match=r"need at least 2 x 2 cells"):
        generate_maze(1, 5, 3.0, 0.2, seed=0)
    with pytest.raises(ValueError, match=r"density = 0.9 must lie in \[0, 0.5\]"):
        generate_field(10.0, 10.0, 0.9, seed=0)
    with pytest.raises(ValueError, match=r"not reached after 50 tries"):
        generate_field(10.0, 10.0, 0.5, seed=0, max_tries=50)
    with pytest.raises(ValueError, match=r"need >= 1 room, a door narrower than a room"):
        generate_office(2, 1.0, 4.0, 2.0, seed=0)
    with pytest.raises(ValueError, match=r"unknown paper terrain 'ring'"):
        paper_terrain("ring")  # type: ignore[arg-type]


def test_paper_terrains_span_the_paper_extent() -> None:
    for name in ("loop", "cross", "zigzag", "maze"):
        g = paper_terrain(name)  # type: ignore[arg-type]
        e = g.extent
        assert (e.x_min_m, e.y_min_m, e.x_max_m, e.y_max_m) == (-40.0, -40.0, 40.0, 40.0)
        assert free_components(g, 0.4) == 1


def test_every_generator_name_is_importable_from_generators() -> None:
    # One module per family of terrain; ``generators`` re-exports them all, as the same objects.
    from mrscore.setups import fields, generators, geometry_files, mazes, offices, paper2015

    for module in (fields, geometry_files, mazes, offices, paper2015):
        for name in module.__all__:
            assert name in generators.__all__, name
            assert getattr(generators, name) is getattr(module, name), name
