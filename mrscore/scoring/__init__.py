"""Scoring: a RunLog against its setup's ground truth gives a ScoreCard
(:func:`score_run`); ScoreCards of many runs give the long-form results table
(:func:`scorecards_to_table`, :func:`write_results`, :func:`read_results`).

The scorer and the results table are imported on first use, so that the metric registry can
import :mod:`mrscore.scoring.scorecard` without a cycle.
"""

from __future__ import annotations

from mrscore._lazy import lazy_exports
from mrscore.scoring.scorecard import PAPER_METRICS, MetricValue, ScoreCard

_LAZY = {
    "append_results": "mrscore.scoring.results",
    "read_results": "mrscore.scoring.results",
    "read_scorecard": "mrscore.scoring.score",
    "score_run": "mrscore.scoring.score",
    "scorecards_to_table": "mrscore.scoring.results",
    "write_results": "mrscore.scoring.results",
    "write_scorecard": "mrscore.scoring.score",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


__all__ = [
    "PAPER_METRICS",
    "MetricValue",
    "ScoreCard",
    "append_results",
    "read_results",
    "read_scorecard",
    "score_run",
    "scorecards_to_table",
    "write_results",
    "write_scorecard",
]
