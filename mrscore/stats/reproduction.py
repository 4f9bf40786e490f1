"""The findings of the benchmark paper (Yan et al., IROS 2015, Section V.D) as hypotheses with
a named statistical test each, checked on the results of a sweep (docs/reproduction.md).

- **F1** greedy and probabilistic merging do not differ significantly in exploration time,
  cost and efficiency.
- **F2** on loop, cross and zigzag, time and cost grow with the fleet and efficiency falls.
- **F3** on the maze, 11 robots is the best fleet: it minimises time and cost.
- **F4** the mergers differ mainly in map quality.
- **F5** zigzag is the worst terrain, and one robot does most of the exploring there.

As in the paper, time, cost and efficiency are taken over the successful runs of a setup
(the paper plots the median of its successful runs and nothing when all five fail); F5's
"worst terrain" keeps failed runs at their censored time (a failed run is worse than any
successful one). With five runs per setup a test per setup has no power after a correction
for 120 setups (the smallest two-sided Mann–Whitney p of 5 against 5 runs is 0.008, times
120), so the merger comparisons (F1, F4) pair the two mergers' medians fleet size by fleet
size and test the differences with Wilcoxon's signed-rank test, one test per terrain and
metric, Holm-corrected over the tests of the finding. A non-significant difference test is
not evidence of no difference (with too few runs it cannot fail), so F1 is an equivalence
test: the medians agree within :data:`EQUIVALENCE_MARGIN` (two one-sided tests).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pyarrow as pa

#: The paper's fleet of minimum exploration time and cost on the maze (F3).
PAPER_BEST_MAZE_FLEET = 11
#: F1: greedy and probabilistic medians must agree within this relative difference.
EQUIVALENCE_MARGIN = 0.10
#: F4: map qualities closer than this (absolute, on a 0..1 score) are "the same" (equivalence).
QUALITY_MARGIN = 0.001
#: F5: the most productive robot "does most of the exploring" above this share of the area.
MAJORITY_SHARE = 0.5
#: Fewest paired fleet sizes for a signed-rank test (with 6 the smallest two-sided p is 1/32).
MIN_PAIRS = 6
#: Bootstrap resamples of F3's best fleet size.
BOOTSTRAP_RESAMPLES = 2000

_COMPARED = ("exploration_time", "exploration_cost", "exploration_efficiency")
_SHORT = {
    "exploration_time": "time",
    "exploration_cost": "cost",
    "exploration_efficiency": "efficiency",
    "map_quality": "quality",
}
_GROWING_TERRAINS = ("loop", "cross", "zigzag")


@dataclass(frozen=True)
class Verdict:
    """One finding checked.

    Attributes:
        finding: ``F1`` .. ``F5``.
        claim: the paper's finding in one sentence.
        test: the test that decides it, named.
        holds: True (the test shows the finding), False (it shows the contrary), or None:
            inconclusive when ``tested`` (the results show neither), untested otherwise (the
            results cannot test it; ``statistic`` says why).
        tested: whether the results hold what the test needs.
        statistic: the deciding figures, one line.
        details: one line per terrain, metric or part.
    """

    finding: str
    claim: str
    test: str
    holds: bool | None
    statistic: str
    details: tuple[str, ...] = ()
    tested: bool = True

    @property
    def label(self) -> str:
        """``holds``, ``does not hold``, ``inconclusive`` or ``untested``."""
        if self.holds is None:
            return "inconclusive" if self.tested else "untested"
        return "holds" if self.holds else "does not hold"

    def as_dict(self) -> dict[str, Any]:
        return {
            "finding": self.finding,
            "claim": self.claim,
            "test": self.test,
            "holds": self.holds,
            "tested": self.tested,
            "verdict": self.label,
            "statistic": self.statistic,
            "details": list(self.details),
        }


@dataclass
class _Run:
    terrain: str
    n: int
    merger: str
    success: bool
    values: dict[str, float] = field(default_factory=dict)


def _untested(finding: str, claim: str, test: str, why: str) -> Verdict:
    return Verdict(finding, claim, test, None, why, tested=False)


def runs_of(table: pa.Table) -> dict[str, _Run]:
    """The runs of a results table (long form, one row per run and metric), by run id."""
    cols = {
        c: table.column(c).to_pylist()
        for c in ("run_id", "terrain", "fleet_size", "merger", "status", "metric", "value")
    }
    runs: dict[str, _Run] = {}
    for i, run_id in enumerate(cols["run_id"]):
        run = runs.get(run_id)
        if run is None:
            run = _Run(
                str(cols["terrain"][i]),
                int(cols["fleet_size"][i]),
                str(cols["merger"][i] or ""),
                cols["status"][i] == "success",
            )
            runs[run_id] = run
        value = cols["value"][i]
        if value is not None and math.isfinite(value):
            run.values[str(cols["metric"][i])] = float(value)
    return runs


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment of ``p_values`` (same order), capped at 1."""
    m = len(p_values)
    order = sorted(range(m), key=lambda i: p_values[i])
    adjusted = [1.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted


def _medians(
    runs: Iterable[_Run], metric: str, *, successful: bool = True
) -> dict[tuple[str, int, str], float]:
    groups: dict[tuple[str, int, str], list[float]] = {}
    for r in runs:
        if (successful and not r.success) or metric not in r.values:
            continue
        groups.setdefault((r.terrain, r.n, r.merger), []).append(r.values[metric])
    return {k: float(np.median(v)) for k, v in groups.items()}


def _signed_rank(diffs: Sequence[float], alternative: str = "two-sided") -> float:
    """p of Wilcoxon's signed-rank test of ``diffs`` (zero differences dropped); 1 when all
    are zero."""
    from scipy import stats

    nonzero = [d for d in diffs if d != 0.0]
    if not nonzero:
        return 1.0
    # The exact null distribution without ties; with tied magnitudes the normal
    # approximation with tie correction (scipy would run a slow permutation test).
    tied = len({abs(d) for d in nonzero}) < len(nonzero)
    method = "approx" if tied or len(nonzero) > 50 else "exact"
    return float(stats.wilcoxon(nonzero, alternative=alternative, method=method).pvalue)


def _fmt_p(p: float) -> str:
    if p <= 0.0:
        return "< 1e-300"  # below double precision
    return f"{p:.2g}" if p >= 1e-3 else f"{p:.1e}"


@dataclass(frozen=True)
class _Paired:
    terrain: str
    metric: str
    sizes: tuple[int, ...]
    diffs: tuple[float, ...]  # greedy − probabilistic, per fleet size
    rel: tuple[float, ...]  # the same over the mean of the two medians
    p: float


def _paired_mergers(runs: Sequence[_Run], metric: str, mergers: tuple[str, str]) -> list[_Paired]:
    med = _medians(runs, metric)
    out = []
    for terrain in sorted({r.terrain for r in runs}):
        sizes = sorted(
            n for (t, n, m) in med if t == terrain and m == mergers[0] and (t, n, mergers[1]) in med
        )
        if len(sizes) < MIN_PAIRS:
            continue
        a = [med[(terrain, n, mergers[0])] for n in sizes]
        b = [med[(terrain, n, mergers[1])] for n in sizes]
        diffs = [x - y for x, y in zip(a, b, strict=True)]
        rel = [
            (x - y) / (0.5 * (abs(x) + abs(y))) if x != y else 0.0
            for x, y in zip(a, b, strict=True)
        ]
        p = _signed_rank(diffs)
        out.append(_Paired(terrain, metric, tuple(sizes), tuple(diffs), tuple(rel), p))
    return out


def _mergers(runs: Sequence[_Run]) -> tuple[str, str] | None:
    names = sorted({r.merger for r in runs if r.merger})
    if "greedy" in names and "probabilistic" in names:
        return ("greedy", "probabilistic")
    return (names[0], names[1]) if len(names) >= 2 else None


def check_f1(runs: Sequence[_Run], alpha: float) -> Verdict:
    claim = (
        "greedy and probabilistic merging do not differ significantly in exploration time, "
        "cost and efficiency"
    )
    test = (
        "per terrain and metric, an equivalence test (two one-sided Wilcoxon signed-rank "
        "tests over fleet sizes) that the two mergers' medians differ by less than "
        f"±{EQUIVALENCE_MARGIN:.0%}, Holm-corrected; the difference test is shown beside it"
    )
    pair = _mergers(runs)
    if pair is None:
        return _untested("F1", claim, test, "needs runs of two mergers")
    tests = [t for m in _COMPARED for t in _paired_mergers(runs, m, pair)]
    if not tests:
        return _untested("F1", claim, test, f"needs both mergers at {MIN_PAIRS} or more fleet sizes"
        )
    margin = EQUIVALENCE_MARGIN
    equivalence = [
        max(
            _signed_rank([r + margin for r in t.rel], "greater"),
            _signed_rank([r - margin for r in t.rel], "less"),
        )
        for t in tests
    ]
    eq_adjusted = holm(equivalence)
    diff_adjusted = holm([t.p for t in tests])
    equivalent = [p < alpha for p in eq_adjusted]
    # Contrary evidence: a detected difference whose median exceeds the margin.
    beyond = [
        p < alpha and abs(float(np.median(t.rel))) > margin
        for t, p in zip(tests, diff_adjusted, strict=True)
    ]
    differ = sum(p < alpha for p in diff_adjusted)
    details = tuple(
        f"{t.terrain} {_SHORT[t.metric]}: median difference {float(np.median(t.rel)):+.1%} "
        f"over {len(t.sizes)} fleet sizes; equivalent within ±{margin:.0%}: p = {_fmt_p(pe)}"
        f"{'' if ok else ' ✗'}; different: p = {_fmt_p(pd)} (Holm)"
        for t, pe, pd, ok in zip(tests, eq_adjusted, diff_adjusted, equivalent, strict=True)
    )
    stat = (
        f"{sum(equivalent)} of {len(tests)} comparisons equivalent within ±{margin:.0%} at "
        f"α = {alpha}; {differ} of {len(tests)} detectably different, {sum(beyond)} by more "
        "than the margin"
    )
    holds = True if all(equivalent) else (False if any(beyond) else None)
    return Verdict("F1", claim, test, holds, stat, details)


def check_f2(runs: Sequence[_Run], alpha: float) -> Verdict:
    from scipy import stats

    claim = (
        "on loop, cross and zigzag, exploration time and cost grow with the fleet and "
        "efficiency falls"
    )
    test = (
        "per terrain and metric, Spearman's ρ between fleet size and the successful runs' "
        "values, one-sided (ρ > 0 for time and cost, ρ < 0 for efficiency), Holm-corrected"
    )
    terrains = [t for t in _GROWING_TERRAINS if any(r.terrain == t for r in runs)]
    if not terrains:
        return _untested("F2", claim, test, "needs runs on loop, cross or zigzag")
    rows: list[tuple[str, str, float, float, float]] = []
    opposite = {"greater": "less", "less": "greater"}
    for terrain in terrains:
        for metric, side in (
            ("exploration_time", "greater"),
            ("exploration_cost", "greater"),
            ("exploration_efficiency", "less"),
        ):
            pts = [
                (r.n, r.values[metric])
                for r in runs
                if r.terrain == terrain and r.success and metric in r.values
            ]
            if len({n for n, _ in pts}) < 3:
                continue
            xs, ys = [n for n, _ in pts], [v for _, v in pts]
            res = stats.spearmanr(xs, ys, alternative=side)
            rho = float(res.statistic)
            if not math.isfinite(rho):
                rows.append((terrain, metric, rho, 1.0, 1.0))
                continue
            p_other = float(stats.spearmanr(xs, ys, alternative=opposite[side]).pvalue)
            rows.append((terrain, metric, rho, float(res.pvalue), p_other))
    if not rows:
        return _untested("F2", claim, test, "needs successful runs at 3 or more fleet sizes")
    adjusted = holm([r[3] for r in rows])
    contrary = holm([r[4] for r in rows])
    ok = [p < alpha for p in adjusted]
    against = [p < alpha for p in contrary]
    missing = [t for t in _GROWING_TERRAINS if t not in terrains]
    details = tuple(
        f"{t} {_SHORT[m]}: ρ = {rho:+.2f}, p = {_fmt_p(p)} (Holm)"
        + ("" if good else " ✗ (significant the other way)" if bad else " ✗")
        for (t, m, rho, *_), p, good, bad in zip(rows, adjusted, ok, against, strict=True)
    )
    stat = (
        f"{sum(ok)} of {len(rows)} trends significant in the paper's direction, "
        f"{sum(against)} in the other"
    )
    if missing:
        stat += f"; not tested on {', '.join(missing)} (no runs)"
    complete = len(rows) == 3 * len(_GROWING_TERRAINS)
    holds = False if any(against) else (True if all(ok) and complete else None)
    return Verdict("F2", claim, test, holds, stat, details)


def _best_size(groups: Mapping[int, npt.NDArray[np.float64]]) -> int:
    sizes = sorted(groups)
    return sizes[int(np.argmin([np.median(groups[n]) for n in sizes]))]


def check_f3(runs: Sequence[_Run], alpha: float, seed: int = 0) -> Verdict:
    claim = (
        f"on the maze, {PAPER_BEST_MAZE_FLEET} robots is the best fleet: it minimises time and cost"
    )
    level = 1.0 - alpha
    test = (
        "for time and cost, the fleet size of minimum median (successful runs) with its "
        f"{level:.0%} bootstrap percentile interval ({BOOTSTRAP_RESAMPLES} resamples of the "
        f"runs of every size); holds when both intervals hold {PAPER_BEST_MAZE_FLEET} and "
        "neither reaches the largest fleet tested"
    )
    maze = [r for r in runs if r.terrain == "maze" and r.success]
    if len({r.n for r in maze}) < 3:
        need = "needs successful maze runs at 3 or more fleet sizes"
        return _untested("F3", claim, test, need)
    rng = np.random.default_rng(seed)
    details = []
    verdicts = []
    largest = max(r.n for r in maze)
    for metric in ("exploration_time", "exploration_cost"):
        groups: dict[int, npt.NDArray[np.float64]] = {}
        for r in maze:
            if metric in r.values:
                groups.setdefault(r.n, np.zeros(0))
                groups[r.n] = np.append(groups[r.n], r.values[metric])
        best = _best_size(groups)
        sizes = sorted(groups)
        # Every resample draws each size's runs with replacement; the best size of each.
        meds = np.column_stack(
            [
                np.median(
                    groups[n][
                        rng.integers(0, groups[n].size, (BOOTSTRAP_RESAMPLES, groups[n].size))
                    ],
                    axis=1,
                )
                for n in sizes
            ]
        )
        boots = np.asarray(sizes, dtype=np.int64)[np.argmin(meds, axis=1)]
        lo = int(np.quantile(boots, alpha / 2, method="inverted_cdf"))
        hi = int(np.quantile(boots, 1 - alpha / 2, method="inverted_cdf"))
        share = float(np.mean(boots == PAPER_BEST_MAZE_FLEET))
        good = lo <= PAPER_BEST_MAZE_FLEET <= hi and hi < largest
        verdicts.append(good)
        details.append(
            f"{_SHORT[metric]}: best fleet {best} (median {np.median(groups[best]):.0f}), "
            f"{level:.0%} interval [{lo}, {hi}]; {share:.0%} of resamples at "
            f"{PAPER_BEST_MAZE_FLEET}" + ("" if good else " ✗")
        )
    stat = "; ".join(d.split(" (median")[0] + d[d.find(", "):d.find(";")] for d in details)
    return Verdict("F3", claim, test, all(verdicts), stat, tuple(details))


def check_f4(runs: Sequence[_Run], alpha: float, f1: Verdict | None = None) -> Verdict:
    """F4; ``f1`` is :func:`check_f1`'s verdict on the same runs, computed when not given."""
    claim = "the mergers differ mainly in map quality"
    test = (
        "per terrain, Wilcoxon signed-rank over fleet sizes of the difference of the two "
        "mergers' median map quality, Holm-corrected over terrains; holds when quality differs "
        "on every terrain tested while time, cost and efficiency do not (F1); does not hold when "
        f"F1 does not or the qualities are equivalent within ±{QUALITY_MARGIN} everywhere"
    )
    pair = _mergers(runs)
    if pair is None:
        return _untested("F4", claim, test, "needs runs of two mergers")
    tests = _paired_mergers(runs, "map_quality", pair)
    if not tests:
        return _untested("F4", claim, test, f"needs both mergers at {MIN_PAIRS} or more fleet sizes"
        )
    adjusted = holm([t.p for t in tests])
    differ = [p < alpha for p in adjusted]
    if f1 is None:
        f1 = check_f1(runs, alpha)
    details = tuple(
        f"{t.terrain}: {pair[0]} − {pair[1]} median quality difference "
        f"{float(np.median(t.diffs)):+.4f} over {len(t.sizes)} fleet sizes, "
        f"p = {_fmt_p(p)} (Holm)" + ("" if d else " ✗")
        for t, p, d in zip(tests, adjusted, differ, strict=True)
    )
    others = {
        "holds": "agree within the margin",
        "does not hold": "differ beyond the margin",
        "inconclusive": "are neither shown to agree nor to differ",
        "untested": "are untested",
    }[f1.label]
    stat = (
        f"quality differs on {sum(differ)} of {len(tests)} terrains; time, cost and "
        f"efficiency {others} (F1)"
    )
    # Contrary evidence: qualities shown equal within QUALITY_MARGIN on every terrain.
    same = holm(
        [
            max(
                _signed_rank([d + QUALITY_MARGIN for d in t.diffs], "greater"),
                _signed_rank([d - QUALITY_MARGIN for d in t.diffs], "less"),
            )
            for t in tests
        ]
    )
    holds: bool | None = None
    if f1.holds is False or all(p < alpha for p in same):
        holds = False
    elif all(differ) and f1.holds is True:
        holds = True
    if all(p < alpha for p in same):
        stat += f"; quality equal within ±{QUALITY_MARGIN} on every terrain"
    return Verdict("F4", claim, test, holds, stat, details)


def check_f5(runs: Mapping[str, _Run], alpha: float, shares: Mapping[str, float] | None) -> Verdict:
    claim = "zigzag is the worst terrain, and one robot does most of its exploring"
    test = (
        "(a) per other terrain, one-sided Wilcoxon signed-rank over fleet sizes that zigzag's "
        "median time (failed runs at the timeout) is longer, Holm-corrected; (b) one-sided "
        "Wilcoxon signed-rank that the most productive robot's share of the explored area "
        f"exceeds {MAJORITY_SHARE:.0%} on zigzag runs of 2 robots or more"
    )
    every = list(runs.values())
    if not any(r.terrain == "zigzag" for r in every):
        return _untested("F5", claim, test, "needs runs on zigzag")
    med = _medians(every, "exploration_time", successful=False)
    rows = []
    for other in sorted({r.terrain for r in every} - {"zigzag"}):
        sizes = sorted(
            {n for (t, n, _) in med if t == "zigzag"} & {n for (t, n, _) in med if t == other}
        )
        diffs = []
        for n in sizes:
            z = [v for (t, k, _), v in med.items() if t == "zigzag" and k == n]
            o = [v for (t, k, _), v in med.items() if t == other and k == n]
            diffs.append(float(np.median(z) - np.median(o)))
        if len(diffs) >= MIN_PAIRS:
            rows.append((other, diffs, _signed_rank(diffs, "greater")))
    details = []
    worst_ok: bool | None = None
    if rows:
        adjusted = holm([p for *_, p in rows])
        faster = holm([_signed_rank(diffs, "less") for _, diffs, _ in rows])
        if all(p < alpha for p in adjusted):
            worst_ok = True
        elif any(p < alpha for p in faster):
            worst_ok = False  # zigzag significantly faster than some terrain
        for (other, diffs, _), p in zip(rows, adjusted, strict=True):
            details.append(
                f"(a) zigzag − {other} median time {float(np.median(diffs)):+.0f} s over "
                f"{len(diffs)} fleet sizes, p = {_fmt_p(p)} (Holm)" + ("" if p < alpha else " ✗")
            )
    else:
        details.append(f"(a) untested: needs another terrain at {MIN_PAIRS} or more fleet sizes")
    share_ok: bool | None = None
    if shares is None:
        details.append("(b) untested: needs the run folders (the maps), not only the results")
    else:
        by_terrain: dict[str, list[float]] = {}
        for run_id, share in shares.items():
            run = runs.get(run_id)
            if run is not None and run.n >= 2:
                by_terrain.setdefault(run.terrain, []).append(share)
        z = by_terrain.get("zigzag", [])
        if len(z) < MIN_PAIRS:
            details.append(f"(b) untested: needs {MIN_PAIRS} or more zigzag runs of 2+ robots")
        else:
            p = _signed_rank([v - MAJORITY_SHARE for v in z], "greater")
            if p < alpha:
                share_ok = True
            elif _signed_rank([v - MAJORITY_SHARE for v in z], "less") < alpha:
                share_ok = False
            details.append(
                f"(b) zigzag: median share of the most productive robot {np.median(z):.0%} "
                f"over {len(z)} runs, p = {_fmt_p(p)}" + ("" if share_ok else " ✗")
            )
            for t in sorted(by_terrain):
                if t != "zigzag":
                    details.append(
                        f"    {t}: median share {np.median(by_terrain[t]):.0%} over "
                        f"{len(by_terrain[t])} runs"
                    )
    parts = (worst_ok, share_ok)
    holds: bool | None = False if False in parts else (None if None in parts else True)
    # Untested when a part lacks its data (another terrain, the maps), not merely unclear.
    share_data = shares is not None and len(
        [r for k, r in runs.items() if r.terrain == "zigzag" and r.n >= 2 and k in shares]
    ) >= MIN_PAIRS
    tested = holds is False or (bool(rows) and share_data)
    part_a = {True: "zigzag slower than every other terrain", False: "zigzag not the slowest",
              None: "zigzag's rank unclear"}[worst_ok]  # fmt: skip
    if not rows:
        part_a = "no other terrain to compare"
    part_b = next((d[4:].split(", p =")[0] for d in details if d.startswith("(b) zigzag:")), "")
    stat = f"(a) {part_a}; (b) " + (part_b or "untested")
    return Verdict("F5", claim, test, holds, stat, tuple(details), tested)


def contribution_shares(run_dir: Path) -> dict[str, float]:
    """Each robot's share of the area its fleet explored in the run stored in ``run_dir``:
    the known cells of the robots' last maps, each credited to the robot whose map knew it
    first (from the first-known times of the maps; a cell known first by several robots in the
    same step is shared between them). Empty when the run has no such maps."""
    from mrscore.runlog.io import ParquetMaps
    from mrscore.runlog.model import MERGED

    path = Path(run_dir) / "maps.parquet"
    if not path.is_file():
        return {}
    maps = ParquetMaps(path)
    robots = [r for r in maps.robots() if r != MERGED]
    firsts = []
    for robot in robots:
        times = maps.times(robot)
        snap = maps.snapshot(robot, len(times) - 1)
        if snap.first_known_s is None:
            return {}
        firsts.append(np.where(np.isnan(snap.first_known_s), np.inf, snap.first_known_s))
    if not firsts:
        return {}
    stack = np.stack(firsts)
    earliest = stack.min(axis=0)
    known = np.isfinite(earliest)
    total = int(known.sum())
    if total == 0:
        return {}
    first = (stack == earliest[None]) & known[None]
    weight = first / np.maximum(first.sum(axis=0), 1)[None]
    credit = weight.reshape(len(robots), -1).sum(axis=1)
    return {robot: float(c) / total for robot, c in zip(robots, credit, strict=True)}


def top_shares(
    runs_dir: Path, run_ids: Iterable[str], progress: Any | None = None
) -> dict[str, float]:
    """The most productive robot's share (:func:`contribution_shares`) of every run in
    ``run_ids`` whose folder under ``runs_dir`` holds maps."""
    out: dict[str, float] = {}
    ids = list(run_ids)
    for k, run_id in enumerate(ids):
        shares = contribution_shares(runs_dir / run_id)
        if shares:
            out[run_id] = max(shares.values())
        if progress is not None:
            progress(k + 1, len(ids))
    return out


#: A failed run "stopped progressing" when its coverage grew less than this (a fraction of E)...
STALL_GAIN = 0.005
#: ...over this last share of its duration.
STALL_WINDOW = 0.2


def failure_cause(curve: Sequence[Sequence[float]]) -> str:
    """Why a run failed, from its coverage curve c(t) (pairs t, fraction): ``no progress``
    when the coverage grew less than :data:`STALL_GAIN` over the last :data:`STALL_WINDOW`
    of the run, else ``timeout while exploring``."""
    if len(curve) < 2:
        return "no progress"
    t = np.asarray([p[0] for p in curve], dtype=float)
    c = np.asarray([p[1] for p in curve], dtype=float)
    start = t[-1] - STALL_WINDOW * (t[-1] - t[0])
    before = float(np.interp(start, t, c))
    return "no progress" if c[-1] - before < STALL_GAIN else "timeout while exploring"


def run_outcomes(table: pa.Table, runs_dir: Path | None) -> dict[str, int]:
    """How the runs of a results table ended: ``success``, ``timeout while exploring``,
    ``no progress`` (see :func:`failure_cause`; needs the run folders' scorecards, else
    ``failed``) and ``crashed``."""
    runs = runs_of(table)
    out: dict[str, int] = {}
    for run_id, run in sorted(runs.items()):
        if run.success:
            kind = "success"
        else:
            kind = "failed"
            card = None if runs_dir is None else Path(runs_dir) / run_id / "scorecard.json"
            if card is not None and card.is_file():
                data = json.loads(card.read_text(encoding="utf-8"))
                kind = failure_cause(data.get("coverage_curve") or [])
            elif runs_dir is not None:
                kind = "crashed"
        out[kind] = out.get(kind, 0) + 1
    return out


def check_findings(
    table: pa.Table,
    *,
    runs_dir: Path | None = None,
    alpha: float = 0.05,
    seed: int = 0,
    progress: Any | None = None,
) -> list[Verdict]:
    """F1–F5 checked on a results table; ``runs_dir`` (the sweep's ``runs/``) gives F5 the
    maps it needs, read for the zigzag runs of 2 robots or more and one in five of the
    others' (the others are shown for contrast)."""
    runs = runs_of(table)
    every = list(runs.values())
    shares: dict[str, float] | None = None
    if runs_dir is not None and Path(runs_dir).is_dir():
        wanted = [
            k
            for k, r in sorted(runs.items())
            if r.n >= 2 and (r.terrain == "zigzag" or r.n % 5 == 0)
        ]
        shares = top_shares(Path(runs_dir), wanted, progress)
    f1 = check_f1(every, alpha)
    return [
        f1,
        check_f2(every, alpha),
        check_f3(every, alpha, seed),
        check_f4(every, alpha, f1),
        check_f5(runs, alpha, shares),
    ]


__all__ = [
    "EQUIVALENCE_MARGIN",
    "MAJORITY_SHARE",
    "MIN_PAIRS",
    "PAPER_BEST_MAZE_FLEET",
    "QUALITY_MARGIN",
    "Verdict",
    "check_f1",
    "check_f2",
    "check_f3",
    "check_f4",
    "check_f5",
    "check_findings",
    "contribution_shares",
    "failure_cause",
    "holm",
    "run_outcomes",
    "runs_of",
    "top_shares",
]
