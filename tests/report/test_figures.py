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


def test_distribution_figure_has_one_box_per_algorithm_at_the_median() -> None:
    from matplotlib.patches import PathPatch

    from mrscore.report.figures import distribution_figure

    values = {
        "a": [(10.0, True), (30.0, True), (20.0, True)],
        "b": [(5.0, True), (7.0, False)],
        "c": [(1.0, True), (2.0, True), (3.0, True), (100.0, False)],
    }
    fig = distribution_figure(values, metric_label="exploration time", unit="s", better="lower")
    ax = fig.axes[0]
    boxes = [p for p in ax.patches if isinstance(p, PathPatch)]
    assert len(boxes) == 3
    assert sorted(str(p.get_gid()) for p in boxes) == ["box-0", "box-1", "box-2"]
    # Median lines: the boxplot's short horizontal lines at each box's median, by hand.
    medians = sorted(
        float(line.get_ydata()[0])  # type: ignore[index]
        for line in ax.get_lines()
        if line.get_color() == "#222222"
    )
    assert medians == pytest.approx([2.5, 6.0, 20.0])
    # Every run a dot; failed runs hollow.
    dots = [c for c in ax.collections if isinstance(c, PathCollection)]
    assert sum(len(c.get_offsets()) for c in dots) == 9
    hollow = [c for c in dots if len(c.get_facecolors()) == 0]
    assert sum(len(c.get_offsets()) for c in hollow) == 2
    assert [t.get_text() for t in ax.get_xticklabels()] == ["a", "b", "c"]
    assert "lower is better" in ax.get_title()


def test_clip_curve_ends_at_t_end_holding_the_last_value() -> None:
    from mrscore.report.figures import clip_curve

    curve = [(0.0, 0.0), (2.0, 0.5), (4.0, 0.8), (6.0, 0.9)]
    assert clip_curve(curve, 5.0) == [(0.0, 0.0), (2.0, 0.5), (4.0, 0.8), (5.0, 0.8)]
    assert clip_curve(curve, 4.0) == [(0.0, 0.0), (2.0, 0.5), (4.0, 0.8)]
    assert clip_curve(curve, 9.0)[-1] == (9.0, 0.9)
    assert clip_curve(curve, None) == curve


def test_curve_band_counts_an_ended_run_at_its_final_coverage() -> None:
    from mrscore.report.figures import curve_band

    curves = [
        [(0.0, 0.1), (1.0, 0.5)],  # ends at t = 1 with 0.5
        [(0.0, 0.2), (2.0, 0.9)],
        [(0.0, 0.3), (1.0, 0.4), (3.0, 1.0)],
    ]
    grid = np.array([0.0, 1.0, 2.0, 3.0])
    q25, q50, q75 = curve_band(curves, grid)
    # By hand: t=0: {0.1,0.2,0.3}; t=1: {0.5,0.2,0.4}; t=2: {0.5,0.9,0.4}; t=3: {0.5,0.9,1.0}.
    assert q50 == pytest.approx([0.2, 0.4, 0.5, 0.9])
    assert q25 == pytest.approx([0.15, 0.3, 0.45, 0.7])
    assert q75 == pytest.approx([0.25, 0.45, 0.7, 0.95])


def test_coverage_figure_draws_runs_to_their_end_and_a_median_band() -> None:
    from matplotlib.collections import PolyCollection

    runs = [[(0.0, 0.0), (3.0, 0.6), (5.0, 0.95)], [(0.0, 0.0), (4.0, 0.7), (8.0, 0.92)]]
    fig = coverage_figure({"alg": runs, "solo": [[(0.0, 0.0), (2.0, 0.4)]]},
                          target_fraction=0.9)
    ax = fig.axes[0]
    lines = [line for line in ax.get_lines() if len(line.get_xdata()) > 2]  # type: ignore[arg-type]
    ends = sorted(float(line.get_xdata()[-1]) for line in lines)  # type: ignore[index]
    assert ends == [5.0, 8.0, 8.0]  # the two runs, then the median up to the longest run
    median = next(line for line in ax.get_lines() if "median of 2 runs" in str(line.get_label()))
    assert float(median.get_ydata()[-1]) == pytest.approx(100 * (0.95 + 0.92) / 2)  # type: ignore[index]
    assert len([c for c in ax.collections if isinstance(c, PolyCollection)]) == 1  # one band
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "solo" in labels and "alg: median of 2 runs, quartile band" in labels


def test_distance_figure_has_a_bar_per_robot_and_algorithm_at_the_median() -> None:
    from matplotlib.patches import Rectangle

    from mrscore.report.figures import distance_figure

    fig = distance_figure({
        "a": {"robot_10": [5.0], "robot_2": [1.0, 3.0, 8.0]},
        "b": {"robot_10": [4.0, 6.0], "robot_2": [2.0]},
    })
    ax = fig.axes[0]
    bars = [p for p in ax.patches if isinstance(p, Rectangle) and p.get_gid()]
    assert len(bars) == 4
    heights = {(str(b.get_gid()), round(b.get_x() + b.get_width() / 2)): b.get_height()
               for b in bars}
    # Robots in natural order: robot_2 at x = 0, robot_10 at x = 1.
    assert [t.get_text() for t in ax.get_xticklabels()] == ["robot_2", "robot_10"]
    assert heights == {("bar-0", 0): 3.0, ("bar-1", 0): 2.0, ("bar-0", 1): 5.0,
                       ("bar-1", 1): 5.0}


def test_maps_figure_has_one_panel_per_algorithm_with_its_error_count() -> None:
    from mrscore.maps.grid import OccupancyGrid
    from mrscore.report.figures import MapPanel, maps_figure

    gt = OccupancyGrid(np.zeros((4, 6), dtype=np.int8), 0.5, (0.0, 0.0, 0.0))
    explored = np.full((4, 6), FREE, dtype=np.int8)
    panels = []
    for name, wrong in (("a", 1), ("b", 3)):
        errors = np.zeros((4, 6), dtype=bool)
        errors.flat[:wrong] = True
        panels.append(MapPanel(name, explored, errors, {}))
    fig = maps_figure(gt, panels)
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in shown] == ["a\n1 error cells", "b\n3 error cells"]
    # Each panel is an image of the layers: red exactly where the errors are.
    img = shown[1].get_images()[0].get_array()
    red = np.all(np.isclose(img, (0.84, 0.15, 0.16)), axis=-1)
    assert int(red.sum()) == 3
