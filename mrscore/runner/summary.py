"""The sweep summary: one row per setup × algorithm, printed as a table and written as CSV.

The statistics are those of :func:`mrscore.stats.summarize_table` (median with its
distribution-free confidence interval; failed runs censored at the timeout, never dropped);
this module only picks the paper's columns and lays them out.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from mrscore._atomic import atomic_write_bytes

#: Metric columns of the summary: (metric, column prefix, unit shown).
SUMMARY_METRICS = (
    ("exploration_time", "exploration_time", "s"),
    ("exploration_cost", "exploration_cost", "m"),
    ("exploration_efficiency", "exploration_efficiency", "m²/m"),
    ("map_completeness", "map_completeness", ""),
    ("map_quality", "map_quality", ""),
)

#: Decimals that summary.csv keeps of each metric: milliseconds, millimetres, fractions to a
#: millionth. A median of two runs is their mean, and float32 times widen to doubles: without
#: this the file shows ``242.6999969482422`` for 242.7 s.
CSV_DECIMALS = {
    "exploration_time": 3,
    "exploration_cost": 3,
    "exploration_efficiency": 4,
    "map_completeness": 6,
    "map_quality": 6,
}


@dataclass(frozen=True)
class MetricSummary:
    """Median of one metric over the runs of a setup × algorithm, with its confidence interval.

    ``None`` where no run defines the metric.
    """

    median: float | None
    ci_low: float | None
    ci_high: float | None


@dataclass(frozen=True)
class SummaryRow:
    """One setup × algorithm of the sweep.

    Attributes:
        setup_id: the concrete setup.
        algorithm: the algorithm's display name (``explorer+merger``).
        runs: runs finished or crashed.
        successes: runs that reached the target coverage before the timeout.
        crashed: runs whose every attempt raised.
        metrics: per metric name of :data:`SUMMARY_METRICS`.
        confidence: confidence level of the intervals (the setup's protocol).
    """

    setup_id: str
    algorithm: str
    runs: int
    successes: int
    crashed: int
    metrics: dict[str, MetricSummary]
    confidence: float

    def csv_row(self) -> dict[str, Any]:
        """The row of ``summary.csv``."""
        row: dict[str, Any] = {
            "setup_id": self.setup_id,
            "algorithm": self.algorithm,
            "runs": self.runs,
            "successes": self.successes,
            "crashed": self.crashed,
            "confidence": self.confidence,
        }
        for name, _, _ in SUMMARY_METRICS:
            m = self.metrics.get(name, MetricSummary(None, None, None))
            digits = CSV_DECIMALS[name]
            row[f"{name}_median"] = _csv_number(m.median, digits)
            row[f"{name}_ci_low"] = _csv_number(m.ci_low, digits)
            row[f"{name}_ci_high"] = _csv_number(m.ci_high, digits)
        return row


@dataclass(frozen=True)
class RunSummary:
    """What :func:`mrscore.runner.sweep.run` did.

    Attributes:
        out_dir: the output folder.
        planned: runs in the plan.
        skipped: runs already finished on disk (resume), not run again.
        executed: runs finished by this invocation.
        successes: finished runs (all of the plan) whose status is success.
        failed: ids of runs whose every attempt raised (recorded in their error.json).
        attempts: attempts made by this invocation (retries included).
        rows: the summary table, one row per setup × algorithm.
        plan_path, results_path, summary_path: the files written.
        report_path: the HTML report, when the report module is installed.
        wall_s: wall-clock seconds of the invocation.
    """

    out_dir: Path
    planned: int
    skipped: int
    executed: int
    successes: int
    failed: tuple[str, ...]
    attempts: int
    rows: tuple[SummaryRow, ...]
    plan_path: Path
    results_path: Path
    summary_path: Path
    report_path: Path | None = None
    wall_s: float = 0.0


def _csv_number(value: float | None, decimals: int) -> str:
    if value is None or not math.isfinite(value):
        return ""
    # The shortest decimal of the rounded value: 242.7, 0.3, 1800.0.
    return repr(round(float(value), decimals))


def _shown(value: float | None, digits: int = 3) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:.{digits}g}" if abs(value) < 1000 else f"{value:.0f}"


def write_summary_csv(rows: Sequence[SummaryRow], path: Path) -> None:
    """Write ``rows`` as CSV to ``path`` (atomically). Empty cells are undefined values."""
    buffer = io.StringIO()
    fields = list(SummaryRow("", "", 0, 0, 0, {}, 0.95).csv_row())
    writer = csv.DictWriter(buffer, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow(row.csv_row())
    atomic_write_bytes(path, buffer.getvalue().encode())


def summary_table(rows: Sequence[SummaryRow]) -> Table:
    """The summary as a rich table: the paper's metrics, medians with the time's CI."""
    level = rows[0].confidence if rows else 0.95
    table = Table(title="summary (medians over runs)", show_lines=False)
    table.add_column("setup", no_wrap=True)
    table.add_column("algorithm", no_wrap=True)
    table.add_column("runs", justify="right")
    table.add_column("ok", justify="right")
    table.add_column(f"time s [{level:.0%} CI]", justify="right", no_wrap=True)
    table.add_column("cost m", justify="right")
    table.add_column("eff. m²/m", justify="right")
    table.add_column("quality", justify="right")
    # With few runs no order-statistic interval reaches the nominal level: say what it reaches.
    from mrscore.stats.summary import median_interval_ranks

    fewest = min((row.runs for row in rows if row.runs > 0), default=0)
    if fewest:
        reached = median_interval_ranks(fewest, level).level
        if reached < level:
            table.caption = (
                f"with {fewest} runs the interval of the median is \\[min, max], which covers "
                f"{reached:.1%}, not {level:.0%}: run more for the nominal level"
            )
    for row in rows:
        t = row.metrics.get("exploration_time", MetricSummary(None, None, None))
        time_cell = _shown(t.median, 4)
        if t.ci_low is not None and t.ci_high is not None:
            time_cell += f" [{_shown(t.ci_low, 4)}, {_shown(t.ci_high, 4)}]"
        successes = f"{row.successes}" + (f" ({row.crashed} crashed)" if row.crashed else "")
        table.add_row(
            row.setup_id,
            row.algorithm,
            str(row.runs),
            successes,
            time_cell,
            _shown(row.metrics.get("exploration_cost", MetricSummary(None, None, None)).median),
            _shown(
                row.metrics.get("exploration_efficiency", MetricSummary(None, None, None)).median
            ),
            _shown(row.metrics.get("map_quality", MetricSummary(None, None, None)).median),
        )
    return table


def print_summary(rows: Sequence[SummaryRow], console: Console) -> None:
    """Print the summary table on ``console``."""
    if rows:
        console.print(summary_table(rows))
    else:
        console.print("no finished runs")
