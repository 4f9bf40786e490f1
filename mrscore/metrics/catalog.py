"""The catalogue of metrics: every metric definition of mrscore (:mod:`mrscore.metrics.definitions`)
and every metric registered by a third party, looked up by name, and the check of a stored
ScoreCard against the current definitions.

The registry itself (:mod:`mrscore.metrics.registry`) knows nothing of the definitions; this
module imports both, so that a lookup always sees mrscore's own metrics.
"""

from __future__ import annotations

import mrscore.metrics.definitions  # noqa: F401  (mrscore's metrics register on import)
from mrscore.metrics.registry import _REGISTRY, MetricSpec
from mrscore.spec.scorecard import PAPER_METRICS, ScoreCard


def registered_metrics() -> dict[str, MetricSpec]:
    """Every registered metric by name, sorted by name."""
    return {name: _REGISTRY.get(name) for name in _REGISTRY.names()}


def get_metric(name: str) -> MetricSpec:
    """The metric called ``name``.

    Raises:
        ScoringError: for an unknown name (the message suggests the closest registered one).
    """
    return _REGISTRY.get(name)


def outdated_metrics(card: ScoreCard) -> list[tuple[str, int, int | None]]:
    """The values of ``card`` computed under an older definition than this mrscore's:
    ``(key, stored version, current version)``, the current version None for a metric this
    mrscore no longer has (renamed or retired). Empty for a card scored by this version."""
    current = {name: spec.version for name, spec in registered_metrics().items()}
    out: list[tuple[str, int, int | None]] = []
    for key, mv in card.metrics.items():
        now = current.get(mv.name)
        if now is None or mv.version < now:
            out.append((key, mv.version, now))
    return out


def outdated_note(card: ScoreCard) -> str | None:
    """One sentence for a user, or None when every value is current: how many of the card's
    values were computed under an older metric definition, naming the paper's metrics among
    them."""
    old = outdated_metrics(card)
    if not old:
        return None
    paper = [k for k, _, _ in old if k in PAPER_METRICS]
    named = f" (including {', '.join(paper)})" if paper else ""
    versions = sorted({v for _, v, _ in old})
    return (
        f"{len(old)} of {len(card.metrics)} values{named} were computed under an older metric "
        f"definition (version {', '.join(map(str, versions))}); rescore the run to update them"
    )


__all__ = ["get_metric", "outdated_metrics", "outdated_note", "registered_metrics"]
