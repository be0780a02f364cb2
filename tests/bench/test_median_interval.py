"""The benchmarks' confidence interval of a median (order statistics)."""

import numpy as np
import pytest

from shvis.bench.common import median_interval


@pytest.mark.parametrize(
    ("n", "ranks"),
    # the 95 % ranks of the published sign-test tables (e.g. Conover, Practical
    # Nonparametric Statistics, table A3): x_(j) .. x_(n + 1 - j)
    [(6, (1, 6)), (10, (2, 9)), (20, (6, 15)), (30, (10, 21)), (100, (40, 61))],
)
def test_ranks_are_those_of_the_tables(n, ranks):
    values = np.random.default_rng(n).permutation(np.arange(1.0, n + 1))  # x_(k) = k
    assert median_interval(list(values)) == ranks


def test_covers_the_true_median_at_least_as_often_as_promised():
    # a skewed law (lognormal, median 1) like frame times: 4000 samples of 30
    rng = np.random.default_rng(7)
    hits = [lo <= 1.0 <= hi for lo, hi in map(median_interval, rng.lognormal(0, 0.5, (4000, 30)))]
    assert np.mean(hits) >= 0.95 - 3 * np.sqrt(0.95 * 0.05 / 4000)


def test_too_few_values_are_refused():
    with pytest.raises(ValueError, match="too few"):
        median_interval([1.0, 2.0, 3.0, 4.0, 5.0])
