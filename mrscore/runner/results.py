"""From the scorecards of a sweep to its tables: ``results.parquet`` (the long-form results
table of :mod:`mrscore.scoring.results`) and ``summary.csv``.

A run that crashed on every attempt has no scorecard on disk; it enters the tables through
:func:`crashed_scorecard` with status ``failed`` and every paper metric undefined, so that it is
counted, never silently dropped.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pyarrow as pa

from mrscore import _arrow
from mrscore.runner.plan import RunSpec
from mrscore.runner.store import RunStore
from mrscore.runner.summary import SUMMARY_METRICS, MetricSummary, SummaryRow, write_summary_csv
from mrscore.spec.scorecard import PAPER_METRICS, MetricValue, ScoreCard
from mrscore.spec.setup import Setup


def crashed_scorecard(
    spec: RunSpec, failures: Sequence[Mapping[str, Any]], setup: Setup
) -> ScoreCard:
    """The ScoreCard standing for run ``spec`` whose every attempt raised.

    Status ``failed``; each of the paper's metrics has value ``None`` with the reason (the
    last attempt's error) and ``provenance["crashed"] = True``.
    """
    from mrscore.metrics.catalog import registered_metrics

    known = registered_metrics()
    last = failures[-1] if failures else {}
    reason = (
        f"the run crashed ({len(failures)} attempt{'s' if len(failures) != 1 else ''}): "
        f"{last.get('type', 'error')}: {last.get('message', '')}"
    )
    metrics: dict[str, MetricValue] = {}
    for name in PAPER_METRICS:
        definition = known.get(name)
        metrics[name] = MetricValue(
            name=name,
            version=definition.version if definition is not None else 1,
            value=None,
            unit=definition.unit if definition is not None else "",
            reason=reason,
            provenance={"crashed": True},
        )
    return ScoreCard(
        run_id=spec.run_id,
        setup_id=spec.setup_id,
        setup_hash=spec.setup_hash,
        algorithm={"explorer": spec.explorer, "merger": spec.merger},
        seed=spec.seed,
        run_index=spec.run_index,
        status="failed",
        metrics=metrics,
    )


def _ordered_cards(plan: Sequence[RunSpec], cards: Mapping[str, ScoreCard]) -> list[ScoreCard]:
    return [cards[spec.run_id] for spec in plan if spec.run_id in cards]


def write_tables(
    store: RunStore,
    plan: Sequence[RunSpec],
    setups: Mapping[str, Setup],
    cards: Mapping[str, ScoreCard],
    *,
    sweep_id: str | None = None,
) -> list[SummaryRow]:
    """Rebuild ``results.parquet`` and ``summary.csv`` of ``store`` from ``cards``.

    Args:
        store: the output folder.
        plan: the runs, in plan order (the tables follow it).
        setups: the concrete setups by id.
        cards: the scorecard of every finished (or crashed) run, by run id.
        sweep_id: the sweep's id, recorded in the results table.

    Returns:
        The summary rows, one per setup × algorithm with at least one run.
    """
    from mrscore.scoring.results import scorecards_to_table, write_results

    ordered = _ordered_cards(plan, cards)
    table = scorecards_to_table(ordered, list(setups.values()), sweep_id=sweep_id)
    write_results(table, store.results_path)
    rows = summary_rows(plan, setups, cards, table)
    write_summary_csv(rows, store.summary_path)
    return rows


def summary_rows(
    plan: Sequence[RunSpec],
    setups: Mapping[str, Setup],
    cards: Mapping[str, ScoreCard],
    table: pa.Table,
) -> list[SummaryRow]:
    """One :class:`SummaryRow` per setup × explorer × merger of ``plan`` with runs in ``cards``.

    ``table`` is the results table of ``cards``; the statistics of each group come from
    :func:`mrscore.stats.summarize_table` on that group's rows. Groups are formed from the plan
    (not from the table's display name of the algorithm), so two mergers never share a row.
    """
    from mrscore.stats import summarize_table

    groups: dict[tuple[str, str, str], list[str]] = {}
    for spec in plan:
        if spec.run_id in cards:
            groups.setdefault((spec.setup_id, spec.explorer, spec.merger), []).append(spec.run_id)

    # Grouped in Python: the table holds a few rows per run, and pyarrow.compute would cost a
    # single run's command more to import than all its groups take here.
    records = table.to_pylist()
    rows_of: dict[str, list[int]] = {}
    for index, record in enumerate(records):
        rows_of.setdefault(str(record["run_id"]), []).append(index)
    rows: list[SummaryRow] = []
    for (setup_id, explorer, merger), ids in groups.items():
        confidence = setups[setup_id].protocol.confidence_level
        picked = sorted(index for i in ids for index in rows_of.get(i, []))
        subset = _arrow.table(
            {name: [records[k][name] for k in picked] for name in table.schema.names},
            table.schema,
        )
        by_metric: dict[str, dict[str, Any]] = {}
        if subset.num_rows:
            for entry in summarize_table(subset, confidence).to_pylist():
                by_metric[str(entry["metric"])] = entry
        metrics: dict[str, MetricSummary] = {}
        for name, _, _ in SUMMARY_METRICS:
            entry = by_metric.get(name, {})
            metrics[name] = MetricSummary(
                _number(entry.get("median")),
                _number(entry.get("ci_low")),
                _number(entry.get("ci_high")),
            )
        group = [cards[i] for i in ids]
        rows.append(
            SummaryRow(
                setup_id=setup_id,
                algorithm=f"{explorer}+{merger}",
                runs=len(group),
                successes=sum(1 for c in group if c.status == "success"),
                crashed=sum(1 for c in group if _crashed(c)),
                metrics=metrics,
                confidence=confidence,
            )
        )
    return rows


def _crashed(card: ScoreCard) -> bool:
    return any(m.provenance.get("crashed") for m in card.metrics.values())


def _number(value: Any) -> float | None:
    return None if value is None else float(value)
