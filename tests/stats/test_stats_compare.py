"""Two-sample comparison: Mann–Whitney U and Cliff's delta, by hand and against scipy."""

from __future__ import annotations

import pytest
from scipy import stats as sps

from mrscore.errors import MrscoreError
from mrscore.stats.compare import cliffs_delta, compare, magnitude_of


def test_completely_separated_samples_by_hand() -> None:
    c = compare([1.0, 2.0, 3.0], [4.0, 5.0, 6.0])
    # U of a = 0 pairs with a > b; the exact two-sided p is 2 / C(6, 3) = 0.1.
    assert c.statistic == 0.0
    assert c.p_value == pytest.approx(0.1)
    assert c.effect_size == -1.0 and c.magnitude == "large"
    assert not c.significant
    assert c.test == "mann-whitney-u (two-sided)"
    assert c.verdict.startswith("not significant at alpha = 0.05")


def test_five_runs_each_can_be_significant() -> None:
    c = compare([10, 11, 12, 13, 14], [20, 21, 22, 23, 24])
    assert c.p_value == pytest.approx(2 / 252)
    assert c.significant and c.verdict.startswith("significant")


def test_ties_follow_scipy() -> None:
    a = [1.0, 2.0, 2.0, 3.0, 5.0, 5.0]
    b = [2.0, 3.0, 3.0, 4.0, 6.0]
    c = compare(a, b, alpha=0.1)
    ref = sps.mannwhitneyu(a, b, alternative="two-sided", method="asymptotic", use_continuity=True)
    assert c.statistic == pytest.approx(float(ref.statistic))
    assert c.p_value == pytest.approx(float(ref.pvalue))
    # By hand: 9 pairs a > b, 17 pairs a < b, 4 ties of the 30.
    assert c.statistic == pytest.approx(9 + 4 / 2)
    assert c.effect_size == pytest.approx((9 - 17) / 30)


def test_cliffs_delta_and_magnitudes() -> None:
    assert cliffs_delta([3, 4], [1, 2]) == 1.0
    assert cliffs_delta([1, 2], [1, 2]) == 0.0
    assert [magnitude_of(d) for d in (0.1, -0.2, 0.4, 0.9)] == [
        "negligible",
        "small",
        "medium",
        "large",
    ]
    with pytest.raises(ValueError, match="non-empty"):
        cliffs_delta([], [1])


def test_tiny_degenerate_and_missing_samples() -> None:
    one = compare([1.0], [2.0])
    assert one.p_value == pytest.approx(1.0) and not one.significant
    same = compare([3.0, 3.0], [3.0, 3.0, 3.0])
    assert (same.p_value, same.statistic, same.effect_size) == (1.0, 3.0, 0.0)
    none = compare([None, float("nan")], [1.0])
    assert none.p_value is None and not none.significant
    assert none.verdict == "not enough data: 0 and 1 values"


def test_unknown_test_and_bad_alpha() -> None:
    with pytest.raises(
        MrscoreError, match="test = 't-test': unknown test; use one of mann-whitney-u"
    ):
        compare([1], [2], test="t-test")
    with pytest.raises(MrscoreError, match=r"alpha = 1\.5: must lie in \(0, 1\)"):
        compare([1], [2], alpha=1.5)
