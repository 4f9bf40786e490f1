"""Rasterisation: areas of known shapes within the documented bound, thin walls never leak."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from shapely import affinity
from shapely.geometry import Point, Polygon, box

from mrscore.maps.grid import FREE, OCCUPIED
from mrscore.maps.rasterize import _fill_centres, grid_shape, rasterize, segment_cells, thin_parts
from mrscore.spec.setup import Extent

EXTENT = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=20.0, y_max_m=20.0)
EIGHT = np.ones((3, 3), dtype=bool)

SHAPES = {
    "square": box(3.13, 3.31, 9.77, 11.21),
    "rotated_rectangle": affinity.rotate(box(5.0, 5.0, 15.0, 9.0), 33.0, origin="centroid"),
    "disc": Point(10.07, 9.93).buffer(6.0, quad_segs=64),
    "l_shape": Polygon(
        [(2.05, 2.05), (12.3, 2.05), (12.3, 5.1), (5.1, 5.1), (5.1, 15.2), (2.05, 15.2)]
    ),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
@pytest.mark.parametrize("res", [0.1, 0.2, 0.5])
def test_area_of_known_shapes_within_documented_bound(name: str, res: float) -> None:
    shape = SHAPES[name]
    grid = rasterize(shape, EXTENT, res)
    area = np.count_nonzero(grid.data == OCCUPIED) * res * res
    # The bound the module documents for obstacles at least two cells thick.
    assert abs(area - shape.area) <= 0.5 * shape.length * res
    assert set(np.unique(grid.data)) <= {FREE, OCCUPIED}


def test_grid_frame_is_the_extent_corner() -> None:
    extent = Extent(x_min_m=-4.0, y_min_m=-2.0, x_max_m=4.0, y_max_m=2.0)
    grid = rasterize([box(-4.0, -2.0, -3.0, -1.0)], extent, 0.5)
    assert grid.origin == (-4.0, -2.0, 0.0)
    assert grid.data.shape == grid_shape(extent, 0.5) == (8, 16)
    # The block sits at the lowest x and y: row 0 (origin row), column 0.
    assert grid.data[0:2, 0:2].tolist() == [[OCCUPIED, OCCUPIED], [OCCUPIED, OCCUPIED]]
    assert np.count_nonzero(grid.data) == 4


def test_polygon_with_hole_leaves_the_hole_free() -> None:
    ring = Polygon([(2, 2), (18, 2), (18, 18), (2, 18)], [[(6, 6), (14, 6), (14, 14), (6, 14)]])
    grid = rasterize(ring, EXTENT, 0.25)
    area = np.count_nonzero(grid.data == OCCUPIED) * 0.0625
    assert area == pytest.approx(ring.area, abs=0.5 * ring.length * 0.25)
    r, c = grid.world_to_cell(10.0, 10.0)
    assert grid.data[int(r), int(c)] == FREE


@pytest.mark.parametrize("angle_deg", [0.0, 7.0, 30.0, 45.0, 60.0, 89.0, 123.0])
@pytest.mark.parametrize("thickness_m", [0.01, 0.05, 0.15])
def test_thin_wall_blocks_8_connected_passage(angle_deg: float, thickness_m: float) -> None:
    wall = affinity.rotate(
        box(-30, -thickness_m / 2, 30, thickness_m / 2), angle_deg, origin=(0, 0)
    )
    wall = affinity.translate(wall, 10.03, 9.97).intersection(box(0, 0, 20, 20))
    grid = rasterize(wall, EXTENT, 0.2)
    _, count = ndimage.label(grid.data == FREE, structure=EIGHT)
    assert count == 2, "the free space on both sides of the wall must stay apart"


def test_centre_rule_alone_would_leak_through_a_thin_wall() -> None:
    # Why rule 2 exists: the cells whose centre lies inside a 5 cm diagonal wall do not close
    # it, while the full rule does.
    wall = affinity.rotate(box(-30, -0.025, 30, 0.025), 45.0, origin=(0, 0))
    wall = affinity.translate(wall, 10.0, 10.0).intersection(box(0, 0, 20, 20))
    assert thin_parts(wall, 0.2) == [wall]
    centres_only = np.zeros((100, 100), dtype=bool)
    _fill_centres(centres_only, wall, 0.0, 0.0, 0.2)
    _, leaky = ndimage.label(~centres_only, structure=EIGHT)
    assert leaky == 1
    _, closed = ndimage.label(rasterize(wall, EXTENT, 0.2).data == FREE, structure=EIGHT)
    assert closed == 2


def test_thick_obstacles_have_no_thin_parts() -> None:
    assert thin_parts(box(0, 0, 5, 5), 0.2) == []
    assert thin_parts(Point(0, 0).buffer(3, quad_segs=64), 0.2) == []
    # Exactly two cells thick is still thick.
    assert thin_parts(box(0, 0, 1, 1), 0.5) == []


def test_thick_block_with_thin_fin_keeps_the_fin() -> None:
    shape = box(2, 2, 8, 8).union(box(8, 4.97, 18, 5.03))  # a block with a 6 cm fin
    grid = rasterize(shape, EXTENT, 0.2)
    _, count = ndimage.label(grid.data == FREE, structure=EIGHT)
    # The fin from the block to x = 18 does not split the field, but it must be drawn.
    r, c = grid.world_to_cell(np.array([12.0, 16.0]), np.array([5.0, 5.0]))
    assert (grid.data[r, c] == OCCUPIED).all()
    assert count == 1


def test_empty_obstacles_give_a_free_grid() -> None:
    grid = rasterize(None, EXTENT, 1.0)
    assert grid.data.shape == (20, 20) and not grid.data.any()


def test_bad_resolution_is_refused() -> None:
    with pytest.raises(ValueError, match=r"resolution_m = 0\.0 must be a positive number"):
        rasterize([], EXTENT, 0.0)


def test_segment_cells_form_a_4_connected_chain() -> None:
    grid = rasterize(None, EXTENT, 0.5)
    rows, cols = segment_cells((0.3, 0.2), (19.1, 13.7), grid)
    mask = np.zeros(grid.data.shape, dtype=bool)
    mask[rows, cols] = True
    _, count = ndimage.label(mask)  # default structure: 4-connectivity
    assert count == 1
    assert mask[0, 0] and mask[int(13.7 / 0.5), int(19.1 / 0.5)]


def test_large_grid_is_vectorised() -> None:
    # 4000 x 4000 cells with 400 obstacles; correctness only, speed is benchmarked elsewhere.
    extent = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=800.0, y_max_m=800.0)
    walls = [box(x, y, x + 3, y + 0.1) for x in range(0, 800, 40) for y in range(0, 800, 40)]
    grid = rasterize(walls, extent, 0.2)
    assert grid.data.shape == (4000, 4000)
    assert np.count_nonzero(grid.data) >= 400 * 15


@pytest.mark.parametrize("name", ["rotated_rectangle", "disc"])
def test_slanted_and_curved_edges_do_much_better(name: str) -> None:
    shape = SHAPES[name]
    grid = rasterize(shape, EXTENT, 0.2)
    area = np.count_nonzero(grid.data == OCCUPIED) * 0.04
    assert abs(area - shape.area) <= 0.05 * shape.length * 0.2
