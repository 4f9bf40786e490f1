"""The metrics of Yan et al. (IROS 2015) and the extras of ``docs/metrics.md``, one
implementation each.

Pure functions of grids, masks and trajectories (:mod:`~mrscore.metrics.coverage`,
:mod:`~mrscore.metrics.paths`, :mod:`~mrscore.metrics.quality`), a registry of versioned
metric definitions (:func:`metric`, :func:`registered_metrics`) and the prepared per-run
inputs they read (:class:`MetricInputs`, :func:`prepare_inputs`).

The names are imported on first use, so that one metric module does not pull in the others
(nor scipy, which only the map metrics need).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import lazy_loader

if TYPE_CHECKING:
    from mrscore.metrics.catalog import get_metric, registered_metrics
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
    from mrscore.metrics.registry import MetricSpec, Outcome, metric

__getattr__, __dir__, _ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "coverage": [
            "CoverageSeries",
            "cells_needed",
            "coverage",
            "coverage_curve",
            "explored_area_m2",
            "normalised_area",
        ],
        "inputs": ["EndMap", "MetricInputs", "prepare_inputs"],
        "paths": ["fleet_motion_start_s", "motion_start_s", "path_length_m"],
        "quality": ["map_error_cells", "tolerant_error_cells"],
        "catalog": ["get_metric", "registered_metrics"],
        "registry": ["MetricSpec", "Outcome", "metric"],
    },
)


__all__ = [
    "CoverageSeries",
    "EndMap",
    "MetricInputs",
    "MetricSpec",
    "Outcome",
    "cells_needed",
    "coverage",
    "coverage_curve",
    "explored_area_m2",
    "fleet_motion_start_s",
    "get_metric",
    "map_error_cells",
    "metric",
    "motion_start_s",
    "normalised_area",
    "path_length_m",
    "prepare_inputs",
    "registered_metrics",
    "tolerant_error_cells",
]
