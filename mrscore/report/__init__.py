"""HTML reports: per run (final map over the ground truth, trajectories, coverage curve,
distance per robot, metrics), per setup (each metric's distribution over the runs per
algorithm, distances per robot, the final maps side by side) and per sweep (the paper's
figures 4–7, summary and significance tables), with every table exportable as CSV, Markdown
and LaTeX. Pages are self-contained and work offline."""

from mrscore.report.build import (
    SweepView,
    build_report,
    detect_input,
    run_section,
    sweep_section,
)
from mrscore.report.figures import (
    FleetPoint,
    MapPanel,
    clip_curve,
    coverage_figure,
    distance_figure,
    distribution_figure,
    figure_to_svg,
    fleet_size_figure,
    map_figure,
    maps_figure,
    svg_data_uri,
)
from mrscore.report.html import ExportTable, FigureView, export_table, render_page
from mrscore.report.run import RunView, run_view
from mrscore.report.sweep import FIGURE_METRICS, fleet_figures
from mrscore.report.tables import to_csv, to_latex, to_markdown

__all__ = [
    "FIGURE_METRICS",
    "ExportTable",
    "FigureView",
    "FleetPoint",
    "MapPanel",
    "RunView",
    "SweepView",
    "build_report",
    "clip_curve",
    "coverage_figure",
    "detect_input",
    "distance_figure",
    "distribution_figure",
    "export_table",
    "figure_to_svg",
    "fleet_figures",
    "fleet_size_figure",
    "map_figure",
    "maps_figure",
    "render_page",
    "run_section",
    "run_view",
    "svg_data_uri",
    "sweep_section",
    "to_csv",
    "to_latex",
    "to_markdown",
]
