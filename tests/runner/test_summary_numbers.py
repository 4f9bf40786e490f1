"""summary.csv prints each metric at its unit's precision, not a double's every digit."""

from __future__ import annotations

import csv
from pathlib import Path

from mrscore.runner.summary import MetricSummary, SummaryRow, write_summary_csv


def test_summary_csv_rounds_each_metric_to_its_unit(tmp_path: Path) -> None:
    row = SummaryRow(
        setup_id="test/room-n1-v1",
        algorithm="nearest_frontier+greedy",
        runs=2,
        successes=2,
        crashed=0,
        metrics={
            # 242.7 s stored as float32 and widened; a mean of two costs; 0.1 + 0.2.
            "exploration_time": MetricSummary(242.6999969482422, 240.1000061035156, None),
            "exploration_cost": MetricSummary((100.1 + 100.2) / 2, 100.1, 100.2),
            "exploration_efficiency": MetricSummary(12.345678, None, None),
            "map_quality": MetricSummary(0.1 + 0.2, None, float("nan")),
        },
        confidence=0.95,
    )
    path = tmp_path / "summary.csv"
    write_summary_csv([row], path)
    with path.open() as f:
        (written,) = list(csv.DictReader(f))
    assert (written["exploration_time_median"], written["exploration_time_ci_low"]) == (
        "242.7",
        "240.1",
    )
    assert written["exploration_time_ci_high"] == ""
    assert written["exploration_cost_median"] == "100.15"
    assert written["exploration_efficiency_median"] == "12.3457"
    assert (written["map_quality_median"], written["map_quality_ci_high"]) == ("0.3", "")
    assert written["map_completeness_median"] == ""
