"""Statistics over repeated runs: summaries with a distribution-free median interval
(:func:`summarize`, :func:`summarize_table`) and two-sample comparisons with a stated test
(:func:`compare`)."""

from mrscore.stats.compare import TESTS, Comparison, cliffs_delta, compare, magnitude_of
from mrscore.stats.summary import (
    SUMMARY_SCHEMA,
    MedianInterval,
    Summary,
    median_interval_ranks,
    summarize,
    summarize_table,
)

__all__ = [
    "SUMMARY_SCHEMA",
    "TESTS",
    "Comparison",
    "MedianInterval",
    "Summary",
    "cliffs_delta",
    "compare",
    "magnitude_of",
    "median_interval_ranks",
    "summarize",
    "summarize_table",
]
