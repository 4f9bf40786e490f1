"""Scoring: a RunLog against its setup's ground truth gives a ScoreCard
(:func:`score_run`); ScoreCards of many runs give the long-form results table
(:func:`scorecards_to_table`, :func:`write_results`, :func:`read_results`).

The ScoreCard model is a file format (:mod:`mrscore.spec.scorecard`), re-exported here; the
scorer and the results table are imported on first use.
"""

from __future__ import annotations

import lazy_loader

from mrscore.spec.scorecard import PAPER_METRICS, MetricValue, ScoreCard

__getattr__, _lazy_dir, _ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "results": ["append_results", "read_results", "scorecards_to_table", "write_results"],
        "score": ["read_scorecard", "score_run", "write_scorecard"],
    },
)


def __dir__() -> list[str]:
    return sorted(__all__)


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
