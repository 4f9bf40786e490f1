"""The metrics of Yan et al. (IROS 2015) and the extras of DESIGN §5, one implementation each.

Pure functions of grids, masks and trajectories (:mod:`~mrscore.metrics.resample`,
:mod:`~mrscore.metrics.coverage`, :mod:`~mrscore.metrics.paths`,
:mod:`~mrscore.metrics.quality`), a registry of versioned metric definitions
(:func:`metric`, :func:`registered_metrics`) and the prepared per-run inputs they read
(:class:`MetricInputs`, :func:`prepare_inputs`).
"""

from mrscore.metrics.coverage import (
    CoverageSeries,
    cells_needed,
    coverage,
    coverage_curve,
    explored_area_m2,
    normalised_area,
)
from mrscore.metrics.inputs import EndMap, MetricInputs, prepare_inputs
from mrscore.metrics.paths import fleet_motion_start_s, motion_start_s, path_length_m
from mrscore.metrics.quality import map_error_cells, tolerant_error_cells
from mrscore.metrics.registry import (
    MetricSpec,
    Outcome,
    get_metric,
    metric,
    registered_metrics,
)
from mrscore.metrics.resample import (
    GridSampler,
    known_outside_cells,
    map_classes,
    resample_to_grid,
)

__all__ = [
    "CoverageSeries",
    "EndMap",
    "GridSampler",
    "MetricInputs",
    "MetricSpec",
    "Outcome",
    "cells_needed",
    "coverage",
    "coverage_curve",
    "explored_area_m2",
    "fleet_motion_start_s",
    "get_metric",
    "known_outside_cells",
    "map_classes",
    "map_error_cells",
    "metric",
    "motion_start_s",
    "normalised_area",
    "path_length_m",
    "prepare_inputs",
    "registered_metrics",
    "resample_to_grid",
    "tolerant_error_cells",
]
