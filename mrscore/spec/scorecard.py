"""ScoreCard v1: the scores of one run, each value stored with its metric's name, version and
parameters so that it can be recomputed or invalidated when a definition changes.

A ScoreCard written under an older metric definition stays readable;
:func:`mrscore.metrics.registry.outdated_metrics` names the values whose definition has changed
since.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from mrscore.spec.base import SpecModel

#: The paper's five metrics, in the paper's order.
PAPER_METRICS = (
    "exploration_time",
    "exploration_cost",
    "exploration_efficiency",
    "map_completeness",
    "map_quality",
)


class MetricValue(SpecModel):
    """One metric value. ``value`` is ``None`` when the input cannot define it (``reason``)."""

    name: str
    version: int
    value: float | None
    unit: str
    params: dict[str, Any] = Field(default_factory=dict)
    reason: str | None = None
    #: e.g. {"pose_source": "ground_truth"} or {"censored": True}
    provenance: dict[str, Any] = Field(default_factory=dict)


class RunEnd(SpecModel):
    """The one instant every metric of the run is evaluated at, and what the log held after it
    (ignored by every metric; definition set v2)."""

    t0_s: float
    t_end_s: float
    #: ``target reached``, ``timeout`` (t0 + timeout) or ``log end`` (the log ended earlier).
    rule: Literal["target reached", "timeout", "log end"]
    log_end_s: float
    #: The log's last instant minus t_end.
    ignored_s: float = 0.0
    ignored_snapshots: int = 0
    ignored_poses: int = 0


class ScoreCard(SpecModel):
    """The scores of one run against one setup."""

    kind: Literal["scorecard"] = "scorecard"
    spec_version: Literal[1] = 1
    run_id: str
    setup_id: str
    setup_hash: str
    algorithm: dict[str, str | None] = Field(default_factory=dict)
    seed: int | None = None
    #: 0-based index of the run among the repetitions of its setup, when known.
    run_index: int | None = None
    #: "success" when the target coverage was reached before the timeout, "failed" when it was
    #: not, "unknown" when the run has no map to tell (trajectories only).
    status: Literal["success", "failed", "unknown"]
    metrics: dict[str, MetricValue]
    #: Coverage curve c(t): pairs (t_s since t0, fraction), for reports.
    coverage_curve: tuple[tuple[float, float], ...] = ()
    software: dict[str, str] = Field(default_factory=dict)
    #: t0, t_end and what was ignored after t_end (absent in cards of definition set v1).
    run_end: RunEnd | None = None
