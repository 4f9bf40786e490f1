"""The metrics of Yan et al. (IROS 2015) and the extras of docs/metrics.md, one implementation each.

Pure functions of grids, masks and trajectories (:mod:`~mrscore.metrics.resample`,
:mod:`~mrscore.metrics.coverage`, :mod:`~mrscore.metrics.paths`,
:mod:`~mrscore.metrics.quality`), a registry of versioned metric definitions
(:func:`metric`, :func:`registered_metrics`) and the prepared per-run inputs they read
(:class:`MetricInputs`, :func:`prepare_inputs`).

The names are imported on first use, so that one metric module does not pull in the others
(nor scipy, which only the map metrics need).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mrscore._lazy import lazy_exports

if TYPE_CHECKING:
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
    from mrscore.metrics.registry import MetricSpec, Outcome, get_metric, metric, registered_metrics
    from mrscore.metrics.resample import (
        GridSampler,
        known_outside_cells,
        map_classes,
        resample_to_grid,
    )

_LAZY = {
    "CoverageSeries": "mrscore.metrics.coverage",
    "EndMap": "mrscore.metrics.inputs",
    "GridSampler": "mrscore.metrics.resample",
    "MetricInputs": "mrscore.metrics.inputs",
    "MetricSpec": "mrscore.metrics.registry",
    "Outcome": "mrscore.metrics.registry",
    "cells_needed": "mrscore.metrics.coverage",
    "coverage": "mrscore.metrics.coverage",
    "coverage_curve": "mrscore.metrics.coverage",
    "explored_area_m2": "mrscore.metrics.coverage",
    "fleet_motion_start_s": "mrscore.metrics.paths",
    "get_metric": "mrscore.metrics.registry",
    "known_outside_cells": "mrscore.metrics.resample",
    "map_classes": "mrscore.metrics.resample",
    "map_error_cells": "mrscore.metrics.quality",
    "metric": "mrscore.metrics.registry",
    "motion_start_s": "mrscore.metrics.paths",
    "normalised_area": "mrscore.metrics.coverage",
    "path_length_m": "mrscore.metrics.paths",
    "prepare_inputs": "mrscore.metrics.inputs",
    "registered_metrics": "mrscore.metrics.registry",
    "resample_to_grid": "mrscore.metrics.resample",
    "tolerant_error_cells": "mrscore.metrics.quality",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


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
