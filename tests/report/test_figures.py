"""The report's figures: layers of the map figure, the paper's fleet-size panels."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.collections import PathCollection

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN
from mrscore.report.figures import (
    FleetPoint,
    coverage_figure,
    figure_to_svg,
    fleet_size_figure,
    map_layers,
    svg_data_uri,
)


def test_map_layers_colour_each_class() -> None:
    gt = np.array([[FREE, OCCUPIED], [FREE, FREE]], dtype=np.int8)
    explored = np.array([[UNKNOWN, OCCUPIED], [FREE, OCCUPIED]], dtype=np.int8)
    errors = explored != UNKNOWN
    errors &= explored != gt
    img = map_layers(gt, explored, errors)
    assert img.shape == (2, 2, 3)
    assert tuple(img[0, 0]) == pytest.approx((0.94, 0.94, 0.94))  # unexplored free ground truth
    assert tuple(img[0, 1]) == pytest.approx((0.10, 0.16, 0.36))  # explored occupied, correct
    assert tuple(img[1, 0]) == pytest.approx((0.78, 0.88, 0.98))  # explored free, correct
    assert tuple(img[1, 1]) == pytest.approx((0.84, 0.15, 0.16))  # error: red
    with pytest.raises(ValueError, match="map layers disagree"):
        map_layers(gt, explored[:1], errors)


def _points() -> list[FleetPoint]:
    pts = []
    for terrain in ("loop", "cross", "zigzag", "maze"):
        for algo in ("greedy", "probabilistic"):
            for n in (1, 2, 3):
                failed = terrain == "zigzag" and algo == "greedy" and n == 3
                pts.append(
                    FleetPoint(
                        terrain,
                        algo,
                        n,
                        2000.0 if failed else 100.0 / n,
                        90.0 / n,
                        2000.0 if failed else 120.0 / n,
                        5,
                        0 if failed else 5 - n,
                    )
                )
    return pts


def test_fleet_size_figure_has_a_panel_per_terrain_in_two_columns() -> None:
    fig = fleet_size_figure(_points(), metric_label="exploration time", unit="s")
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert sorted(ax.get_title() for ax in axes) == ["cross", "loop", "maze", "zigzag"]
    xs = sorted({round(ax.get_position().x0, 2) for ax in axes})
    ys = sorted({round(ax.get_position().y0, 2) for ax in axes})
    assert len(xs) == 2 and len(ys) == 2
    assert axes[0].get_ylabel() == "exploration time (s)"


def test_all_failed_points_are_hollow_and_counted_in_the_legend() -> None:
    fig = fleet_size_figure(_points(), metric_label="exploration time", unit="s")
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "greedy (1 all-failed point, hollow)" in labels
    assert "probabilistic" in labels
    zigzag = next(ax for ax in fig.axes if ax.get_title() == "zigzag")
    markers = [c for c in zigzag.collections if isinstance(c, PathCollection)]
    hollow = [c for c in markers if len(c.get_facecolor()) == 0]
    assert len(hollow) == 1
    assert hollow[0].get_offsets()[0].tolist() == [3.0, 2000.0]
    # Marker area grows with the successful runs.
    filled = [c for c in markers if len(c.get_facecolor())]
    sizes = filled[0].get_sizes()
    assert sizes[0] > sizes[1]


def test_svg_is_deterministic_and_embeddable() -> None:
    svg1 = figure_to_svg(
        coverage_figure(
            {"a": [[(0.0, 0.0), (10.0, 0.5), (20.0, 1.0)]]}, target_fraction=0.99, timeout_s=30.0
        )
    )
    svg2 = figure_to_svg(
        coverage_figure(
            {"a": [[(0.0, 0.0), (10.0, 0.5), (20.0, 1.0)]]}, target_fraction=0.99, timeout_s=30.0
        )
    )
    assert svg1 == svg2
    assert svg1.lstrip().startswith("<?xml")
    assert svg_data_uri(svg1).startswith("data:image/svg+xml;base64,")
