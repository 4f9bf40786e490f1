"""Comparing two algorithms on the same setup: is the difference significant? (the paper's
central question, docs/metrics.md).

The test is stated with every result. Mann–Whitney U (two-sided) makes no assumption on the
distributions; scipy chooses the exact distribution for small samples without ties and the
normal approximation with tie correction otherwise. The effect size is Cliff's delta,
P(a > b) − P(a < b), in [−1, 1], with the magnitude labels of Romano et al. (2006).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mrscore.errors import MrscoreError, problem

TESTS = ("mann-whitney-u",)


@dataclass(frozen=True)
class Comparison:
    """The outcome of comparing samples a and b.

    Attributes:
        test: the test's name (``mann-whitney-u``) and sidedness.
        n_a, n_b: sample sizes after dropping null / NaN values.
        statistic: U of sample a (pairs with a > b, ties counted ½).
        p_value: two-sided p-value; None when a sample is empty.
        effect_size: Cliff's delta of a over b; None when a sample is empty.
        effect_size_name: ``cliffs_delta``.
        magnitude: ``negligible``, ``small``, ``medium`` or ``large``.
        alpha: the significance level.
        significant: p < alpha.
        verdict: one sentence for reports.
    """

    test: str
    n_a: int
    n_b: int
    statistic: float | None
    p_value: float | None
    effect_size: float | None
    effect_size_name: str
    magnitude: str | None
    alpha: float
    significant: bool
    verdict: str


def cliffs_delta(a: Sequence[float], b: Sequence[float]) -> float:
    """Cliff's delta: (#(a_i > b_j) − #(a_i < b_j)) / (n_a·n_b).

    Raises:
        ValueError: a sample is empty.
    """
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if x.size == 0 or y.size == 0:
        msg = "Cliff's delta needs two non-empty samples"
        raise ValueError(msg)
    ys = np.sort(y)
    less = np.searchsorted(ys, x, side="left")  # b values below each a
    greater = y.size - np.searchsorted(ys, x, side="right")  # b values above each a
    return float((less.sum() - greater.sum()) / (x.size * y.size))


def magnitude_of(delta: float) -> str:
    """Romano et al.'s label for |delta|: < 0.147 negligible, < 0.33 small, < 0.474 medium."""
    d = abs(delta)
    if d < 0.147:
        return "negligible"
    if d < 0.33:
        return "small"
    if d < 0.474:
        return "medium"
    return "large"


def _clean(values: Sequence[float | None]) -> list[float]:
    return [float(v) for v in values if v is not None and math.isfinite(float(v))]


def compare(
    a_values: Sequence[float | None],
    b_values: Sequence[float | None],
    test: str = "mann-whitney-u",
    alpha: float = 0.05,
) -> Comparison:
    """Compare two samples with a stated two-sided test; null and NaN values are left out.

    Tiny samples are handled (a p-value exists from one value each, though it can never be
    small); with an empty sample the verdict says there is not enough data. When every value
    of both samples is equal the p-value is 1.

    Raises:
        MrscoreError: an unknown ``test`` or an ``alpha`` outside (0, 1).
    """
    if test not in TESTS:
        raise MrscoreError(
            problem(None, "test", test, "unknown test", f"use one of {', '.join(TESTS)}")
        )
    if not 0 < alpha < 1:
        raise MrscoreError(problem(None, "alpha", alpha, "must lie in (0, 1)", "e.g. 0.05"))
    a, b = _clean(a_values), _clean(b_values)
    name = f"{test} (two-sided)"
    if not a or not b:
        return Comparison(
            test=name,
            n_a=len(a),
            n_b=len(b),
            statistic=None,
            p_value=None,
            effect_size=None,
            effect_size_name="cliffs_delta",
            magnitude=None,
            alpha=alpha,
            significant=False,
            verdict=f"not enough data: {len(a)} and {len(b)} values",
        )
    delta = cliffs_delta(a, b)
    if len(set(a) | set(b)) == 1:
        # Every value is the same: no rank information, the samples are indistinguishable.
        statistic, p = len(a) * len(b) / 2.0, 1.0
    else:
        from scipy import stats as sps

        res = sps.mannwhitneyu(a, b, alternative="two-sided", method="auto")
        statistic, p = float(res.statistic), float(res.pvalue)
    significant = p < alpha
    verdict = (
        f"{'significant' if significant else 'not significant'} at alpha = {alpha} "
        f"({name}, p = {p:.3g}; Cliff's delta = {delta:+.2f}, {magnitude_of(delta)})"
    )
    return Comparison(
        test=name,
        n_a=len(a),
        n_b=len(b),
        statistic=statistic,
        p_value=p,
        effect_size=delta,
        effect_size_name="cliffs_delta",
        magnitude=magnitude_of(delta),
        alpha=alpha,
        significant=significant,
        verdict=verdict,
    )
