"""The leaderboard's summary: who is best over the whole protocol, at a glance.

The rule, stated on the site and in ``site.json``:

- The protocol's setups are every setup any entry of the site (submission or baseline) ran.
- On each setup and paper metric the entries are ranked by their median over their runs
  (lower is better for exploration time and cost, higher for efficiency, completeness and
  quality; failed runs count at their censored value). Equal medians share the best of their
  places (1, 1, 3). An entry without a value on a setup (it did not run it, or no run has a
  value) is placed after every entry with one, all such entries sharing that place.
- An entry's mean rank on a metric is the mean of its ranks over the selected setups (all
  setups of the protocol, or those of one terrain and/or fleet size), missing setups
  included at their place after the others.
- Wins count the (setup, metric) pairs where the entry is ranked 1; best overall counts the
  setups where the entry's mean of its five ranks there is the lowest of all entries (ties
  share it); an entry that did not run a setup is never best overall on it.
- Entries are listed by the mean of their five mean ranks, then by wins; equal in both, they
  share a place.
- Coverage: the selected setups it ran, out of the selected setups, and its runs on them.

The summary is computed for every filter of the page (all, each terrain, each fleet size and
each pair of them), so the page's script only shows and hides rows; it computes nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from mrscore.report.sweep import FIGURE_METRICS, group_runs, summarize_group

#: The filter value meaning "every terrain" / "every fleet size".
ALL = "all"

RULE = (
    "On each setup and metric, entries are ranked by their median over their runs (lower is "
    "better for exploration time and cost, higher for efficiency, completeness and quality; "
    "failed runs count at their censored value); equal medians share the best of their places "
    "(1, 1, 3); an entry without a value on a setup, or that did not run it, is placed after "
    "every entry with one. Mean rank: the mean over the selected setups of the protocol (every "
    "setup any entry ran), missing setups included at that place. Wins: setup and metric pairs "
    "ranked 1. Best overall: setups where the entry's mean of its five ranks is the lowest "
    "(ties share it; only among entries that ran the setup). Place: by the mean of the five mean "
    "ranks, then by wins; equal in both share a place."
)


@dataclass(frozen=True)
class SetupInfo:
    """One setup of the protocol."""

    setup_id: str
    terrain: str
    fleet_size: int


def protocol_setups(rows: Sequence[Mapping[str, Any]]) -> list[SetupInfo]:
    """Every setup of ``rows``, in order of terrain (as the rows list them), fleet size, id."""
    seen: dict[str, SetupInfo] = {}
    for r in rows:
        sid = str(r["setup_id"])
        if sid not in seen:
            seen[sid] = SetupInfo(sid, str(r["terrain"]), int(r["fleet_size"]))
    order = list(dict.fromkeys(s.terrain for s in seen.values()))
    return sorted(seen.values(),
                  key=lambda s: (order.index(s.terrain), s.fleet_size, s.setup_id))


def setup_ranks(
    rows: Sequence[Mapping[str, Any]], entries: Sequence[str], confidence: float = 0.95
) -> dict[tuple[str, str], dict[str, int | None]]:
    """``{(setup_id, metric): {entry: rank or None}}``: the rank of each entry with a value
    on the setup; None for an entry without one (placed after the others by the summary)."""
    out: dict[tuple[str, str], dict[str, int | None]] = {}
    setups = [s.setup_id for s in protocol_setups(rows)]
    for info in FIGURE_METRICS:
        medians: dict[str, dict[str, float]] = {}
        for (_t, setup_id, _n, entry), group in group_runs(rows, info.name).items():
            m = summarize_group(group, confidence).median
            if m is not None:
                medians.setdefault(setup_id, {})[entry] = m
        sign = 1.0 if info.better == "lower" else -1.0
        for setup_id in setups:
            valued = medians.get(setup_id, {})
            ranks: dict[str, int | None] = dict.fromkeys(entries)
            for entry, m in valued.items():
                ranks[entry] = 1 + sum(1 for o in valued.values() if sign * o < sign * m)
            out[(setup_id, info.name)] = ranks
    return out


def _runs(rows: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str], int]:
    """Runs per (setup_id, entry): distinct run ids."""
    seen: dict[tuple[str, str], set[object]] = {}
    for r in rows:
        seen.setdefault((str(r["setup_id"]), str(r["algorithm"])), set()).add(r.get("run_id"))
    return {k: len(v) for k, v in seen.items()}


def summary_view(
    setups: Sequence[SetupInfo],
    entries: Sequence[str],
    ranks: Mapping[tuple[str, str], Mapping[str, int | None]],
    runs: Mapping[tuple[str, str], int],
) -> list[dict[str, Any]]:
    """One row per entry over ``setups``, best first (lowest mean of the mean ranks, then
    most wins, then label), with its place."""
    placed: dict[tuple[str, str], dict[str, int]] = {}
    for s in setups:
        for info in FIGURE_METRICS:
            r = ranks[(s.setup_id, info.name)]
            last = 1 + sum(1 for v in r.values() if v is not None)
            placed[(s.setup_id, info.name)] = {
                e: v if (v := r.get(e)) is not None else last for e in entries}
    # Best overall: per setup, the lowest mean of the five ranks among entries that ran it
    # (compared as sums of whole ranks: exact).
    best: dict[str, int] = dict.fromkeys(entries, 0)
    for s in setups:
        sums = {e: sum(placed[(s.setup_id, i.name)][e] for i in FIGURE_METRICS)
                for e in entries if runs.get((s.setup_id, e), 0) > 0}
        if sums:
            low = min(sums.values())
            for e, m in sums.items():
                if m == low:
                    best[e] += 1
    out: list[dict[str, Any]] = []
    for e in entries:
        row: dict[str, Any] = {"entry": e}
        for info in FIGURE_METRICS:
            row[info.name] = sum(placed[(s.setup_id, info.name)][e] for s in setups) / len(setups)
        row["mean_rank"] = sum(row[i.name] for i in FIGURE_METRICS) / len(FIGURE_METRICS)
        row["wins"] = sum(1 for s in setups for i in FIGURE_METRICS
                          if ranks[(s.setup_id, i.name)].get(e) == 1)
        row["best_overall"] = best[e]
        row["setups_covered"] = sum(1 for s in setups if runs.get((s.setup_id, e), 0) > 0)
        row["setups"] = len(setups)
        row["runs"] = sum(runs.get((s.setup_id, e), 0) for s in setups)
        out.append(row)
    # Means of small ranks: four decimals say all there is (1.3, not 1.3000000000000003), and
    # equal means compare equal whatever the order of their sums.
    for row in out:
        for key in ("mean_rank", *(i.name for i in FIGURE_METRICS)):
            row[key] = round(row[key], 4)
    out.sort(key=lambda r: (r["mean_rank"], -r["wins"], r["entry"]))
    # Places: an equal mean rank and equal wins share the place (1, 1, 3).
    for row in out:
        row["place"] = 1 + sum(1 for o in out
                               if (o["mean_rank"], -o["wins"]) < (row["mean_rank"], -row["wins"]))
    return out


def summary(
    rows: Sequence[Mapping[str, Any]], entries: Sequence[str], confidence: float = 0.95
) -> dict[str, Any]:
    """The summary of a site: the rule, the protocol's setups, and one view per filter
    (terrain and fleet size, each a value or :data:`ALL`) that selects at least one setup."""
    setups = protocol_setups(rows)
    ranks = setup_ranks(rows, entries, confidence)
    runs = _runs(rows)
    terrains = list(dict.fromkeys(s.terrain for s in setups))
    fleets = sorted({s.fleet_size for s in setups})
    views = []
    for terrain in [ALL, *terrains]:
        for fleet in [ALL, *map(str, fleets)]:
            chosen = [s for s in setups if terrain in (ALL, s.terrain)
                      and fleet in (ALL, str(s.fleet_size))]
            if chosen:
                views.append({"terrain": terrain, "fleet_size": fleet, "setups": len(chosen),
                              "rows": summary_view(chosen, entries, ranks, runs)})
    return {
        "rule": RULE,
        "setups": [{"setup_id": s.setup_id, "terrain": s.terrain, "fleet_size": s.fleet_size}
                   for s in setups],
        "terrains": terrains,
        "fleet_sizes": fleets,
        "views": views,
    }
