"""Summaries over repeated runs, against values computed by hand."""

from __future__ import annotations

import pyarrow as pa
import pytest

from mrscore.stats.summary import median_interval_ranks, summarize, summarize_table


@pytest.mark.parametrize(
    ("n", "ranks", "level"),
    [
        # 1 - 2 * P(B <= l - 1), B ~ Binomial(n, 1/2)
        (5, (1, 5), 1 - 2 / 32),  # cannot reach 0.95: [min, max] at 0.9375
        (10, (2, 9), 1 - 2 * 11 / 1024),
        (20, (6, 15), 1 - 2 * 21700 / 2**20),
        (1, (1, 1), 0.0),
    ],
)
def test_median_interval_ranks(n: int, ranks: tuple[int, int], level: float) -> None:
    ci = median_interval_ranks(n, 0.95)
    assert (ci.lower_rank, ci.upper_rank) == ranks
    assert ci.level == pytest.approx(level)


def test_median_interval_at_other_levels() -> None:
    ci = median_interval_ranks(10, 0.80)
    assert ci.lower_rank == 3
    assert ci.level == pytest.approx(1 - 2 * 56 / 1024)
    with pytest.raises(ValueError, match="at least one value"):
        median_interval_ranks(0)
    with pytest.raises(ValueError, match="must lie in"):
        median_interval_ranks(5, 1.5)


def test_summary_of_five_runs_with_a_censored_failure() -> None:
    values = [120.0, 80.0, 2000.0, 100.0, 90.0]
    s = summarize(
        values, [True, True, False, True, True], censored=[False, False, True, False, False]
    )
    assert (s.runs, s.count, s.successes, s.failures, s.censored, s.missing) == (5, 5, 4, 1, 1, 0)
    assert s.median == 100.0
    assert (s.ci_low, s.ci_high) == (80.0, 2000.0)
    assert s.ci_level == pytest.approx(0.9375)
    assert s.ci_high_censored and not s.median_censored
    assert s.mean == pytest.approx(478.0)
    assert (s.q1, s.q3, s.iqr) == (90.0, 120.0, 30.0)
    # Squared deviations from 478: 398², 388², 378², 358², 1522² = 2896480, over n - 1 = 4.
    assert s.std == pytest.approx((2896480 / 4) ** 0.5)


def test_a_majority_of_failures_censors_the_median() -> None:
    s = summarize([2000.0, 2000.0, 50.0], [False, False, True], censored=[True, True, False])
    assert s.median == 2000.0 and s.median_censored


def test_undefined_values_are_counted_not_sampled() -> None:
    s = summarize([None, 3.0, float("nan"), 5.0], [True, True, False, True])
    assert (s.runs, s.count, s.missing, s.failures) == (4, 2, 2, 1)
    assert s.median == 4.0
    empty = summarize([None], [False])
    assert empty.median is None and empty.count == 0 and empty.failures == 1
    one = summarize([7.0], [True])
    assert (one.median, one.ci_low, one.ci_high, one.std) == (7.0, 7.0, 7.0, None)
    with pytest.raises(ValueError, match="2 values but 1 success flags"):
        summarize([1.0, 2.0], [True])


def test_summarize_table_groups_by_setup_algorithm_metric() -> None:
    rows = []
    for algorithm, times in (("a+greedy", [10.0, 20.0, 30.0]), ("b+greedy", [5.0, 100.0])):
        for i, t in enumerate(times):
            for metric, value in (("exploration_time", t), ("map_quality", 0.5)):
                rows.append(
                    {
                        "results_version": 1,
                        "setup_id": "x/y-v1",
                        "setup_hash": "h",
                        "sweep_id": None,
                        "terrain": "y",
                        "fleet_size": 2,
                        "explorer": algorithm.split("+")[0],
                        "merger": "greedy",
                        "algorithm": algorithm,
                        "run_id": f"{algorithm}{i}",
                        "run_index": i,
                        "seed": i,
                        "status": "failed" if t == 100.0 else "success",
                        "metric": metric,
                        "metric_version": 1,
                        "value": value,
                        "unit": "s",
                        "censored": t == 100.0 and metric == "exploration_time",
                    }
                )
    table = summarize_table(pa.Table.from_pylist(rows))
    out = {(r["algorithm"], r["metric"]): r for r in table.to_pylist()}
    assert len(out) == 4
    a = out[("a+greedy", "exploration_time")]
    assert (a["runs"], a["median"], a["ci_low"], a["ci_high"], a["ci_level"]) == (
        3,
        20.0,
        10.0,
        30.0,
        0.75,
    )
    b = out[("b+greedy", "exploration_time")]
    assert (b["successes"], b["failures"], b["censored"], b["median"], b["ci_high_censored"]) == (
        1,
        1,
        1,
        52.5,
        True,
    )
    assert out[("b+greedy", "map_quality")]["censored"] == 0


def test_summarize_checks_its_arguments() -> None:
    with pytest.raises(ValueError, match="must lie in"):
        summarize([1.0], [True], confidence=0.0)
    with pytest.raises(ValueError, match="and 1 censoring flags"):
        summarize([1.0, 2.0], [True, True], censored=[True])


def test_the_tabulated_coverages_are_scipys_to_the_last_bit() -> None:
    from scipy import stats as sps

    from mrscore.stats._binomial_table import COVERAGE, MAX_N
    from mrscore.stats.summary import _coverage

    assert sorted(COVERAGE) == list(range(1, MAX_N + 1))
    for n, values in COVERAGE.items():
        assert len(values) == (n + 1) // 2
        for rank, value in enumerate(values, start=1):
            want = float(max(0.0, 1.0 - 2.0 * sps.binom.cdf(rank - 1, n, 0.5)))
            assert value == want, (n, rank)
    # Beyond the table scipy computes them, the same way.
    n = MAX_N + 3
    assert _coverage(n, 5) == float(max(0.0, 1.0 - 2.0 * sps.binom.cdf(4, n, 0.5)))
