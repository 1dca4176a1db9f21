"""Statistics over seeds, checked against values computed by hand."""

import math

import numpy as np
import pytest

from repro.analysis.stats import (
    auc,
    bootstrap_ci,
    bootstrap_difference_ci,
    independent_difference_ci,
    interpolate_curve,
    paired_difference_ci,
    rng_for,
    seed_difference_ci,
    summarize,
)


def test_bootstrap_ci_of_a_constant_sample_is_the_constant():
    assert bootstrap_ci([0.1] * 7, np.random.default_rng(0)) == (0.1, 0.1)


def test_bootstrap_ci_edge_sizes():
    assert bootstrap_ci([0.3], np.random.default_rng(0)) == (0.3, 0.3)
    low, high = bootstrap_ci([], np.random.default_rng(0))
    assert math.isnan(low) and math.isnan(high)


def test_bootstrap_ci_of_two_values_spans_them():
    # resampled means of (0, 0.5) are 0, 0.25 or 0.5 with probabilities 1/4, 1/2, 1/4
    assert bootstrap_ci([0.0, 0.5], np.random.default_rng(1)) == (0.0, 0.5)


def test_bootstrap_ci_contains_the_mean_and_narrows_with_n():
    data = np.random.default_rng(42).normal(2.0, 1.0, size=2000)
    widths = []
    for n in (20, 500):
        x = data[:n]
        low, high = bootstrap_ci(x, np.random.default_rng(7))
        assert low < x.mean() < high
        widths.append(high - low)
        # a normal sample's 95% interval of the mean is about 2 * 1.96 * sigma / sqrt(n)
        assert widths[-1] == pytest.approx(2 * 1.96 / math.sqrt(n), rel=0.3)
    assert widths[1] < widths[0] / 3


def test_bootstrap_ci_depends_only_on_the_generator():
    x = np.random.default_rng(5).random(12)
    assert bootstrap_ci(x, rng_for("k")) == bootstrap_ci(x, rng_for("k"))
    assert bootstrap_ci(x, rng_for("k")) != bootstrap_ci(x, rng_for("other key"))


def test_summarize_by_hand():
    s = summarize([1.0, 2.0, 4.0], np.random.default_rng(0))
    assert s["n"] == 3
    assert s["mean"] == pytest.approx(7 / 3)
    # deviations -4/3, -1/3, 5/3: squares sum to 42/9, over n - 1 = 2
    assert s["std"] == pytest.approx(math.sqrt(42 / 18))
    assert 1.0 <= s["ci_low"] < s["mean"] < s["ci_high"] <= 4.0


def test_summarize_single_value_and_nan():
    assert summarize([0.5], np.random.default_rng(0)) == {
        "mean": 0.5, "std": 0.0, "ci_low": 0.5, "ci_high": 0.5, "n": 1}
    s = summarize([0.5, float("nan"), 0.5], np.random.default_rng(0))
    assert s["n"] == 2 and s["mean"] == 0.5 and s["std"] == 0.0
    assert math.isnan(summarize([], np.random.default_rng(0))["mean"])


def test_auc_is_the_mean_over_evaluation_points():
    assert auc([0, 15, 30, 45], [0.0, 0.2, 0.6, 1.0]) == pytest.approx(0.45)
    per_seed = auc([0, 15], np.array([[0.0, 1.0], [0.5, 0.5], [0.2, 0.4]]))
    np.testing.assert_allclose(per_seed, [0.5, 0.5, 0.3])
    with pytest.raises(ValueError):
        auc([0, 15, 15], [0.0, 0.1, 0.2])
    with pytest.raises(ValueError):
        auc([0, 15], [0.0, 0.1, 0.2])


def test_interpolate_curve_by_hand():
    # observation condition: own episodes 0, 10, 20 at evaluation points 0, 15, 30
    np.testing.assert_allclose(
        interpolate_curve([0, 10, 20], [0.0, 0.5, 1.0], [0, 15]), [0.0, 0.75])
    # a repeated abscissa keeps its latest evaluation
    np.testing.assert_allclose(
        interpolate_curve([0, 10, 10, 20], [0.0, 0.2, 0.4, 0.6], [5, 10, 15]), [0.2, 0.4, 0.5])


def test_independent_difference_ci():
    assert independent_difference_ci([1.0, 1.0, 1.0], [0.25, 0.25], np.random.default_rng(0)) == (
        0.75, 0.75)
    assert independent_difference_ci([0.9], [0.4], np.random.default_rng(0)) == (
        pytest.approx(0.5), pytest.approx(0.5))
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 0.1, 30), rng.normal(0.0, 0.1, 30)
    low, high = independent_difference_ci(a, b, np.random.default_rng(0))
    assert low < a.mean() - b.mean() < high and low > 0.9 and high < 1.1
    assert all(math.isnan(v) for v in
               independent_difference_ci([], [1.0], np.random.default_rng(0)))


def test_paired_difference_ci_removes_what_the_pairs_share():
    # Seeds differ a lot, but within each seed the treatment is exactly 0.5 higher: the
    # paired interval is that 0.5 exactly, the independent one is wide.
    b = np.array([0.1, 0.4, 0.7, 0.2, 0.9])
    a = b + 0.5
    assert paired_difference_ci(a, b, np.random.default_rng(0)) == (
        pytest.approx(0.5), pytest.approx(0.5))
    low, high = independent_difference_ci(a, b, np.random.default_rng(0))
    assert high - low > 0.3
    with pytest.raises(ValueError):
        paired_difference_ci([1.0, 2.0], [1.0], np.random.default_rng(0))


def test_seed_difference_ci_pairs_only_matching_seeds():
    a = {0: 1.5, 1: 2.5, 2: 0.5}
    assert seed_difference_ci(a, {0: 1.0, 1: 2.0, 2: 0.0}, np.random.default_rng(0)) == (
        pytest.approx(0.5), pytest.approx(0.5))
    low, high = seed_difference_ci(a, {5: 1.0, 6: 2.0, 7: 0.0}, np.random.default_rng(0))
    assert high - low > 0.5  # different seeds: resampled independently


def test_bootstrap_difference_ci_of_a_statistic():
    a = np.array([[0.0, 1.0], [0.0, 1.0]])
    b = np.array([[0.0, 0.0], [0.0, 0.0]])
    spread = lambda x: x.std(axis=1, ddof=1).mean(axis=1)  # noqa: E731
    assert bootstrap_difference_ci(a, b, spread, np.random.default_rng(0)) == (0.0, 0.0)
    means = lambda x: x.mean(axis=(1, 2))  # noqa: E731
    assert bootstrap_difference_ci(a, b, means, np.random.default_rng(0)) == (0.5, 0.5)
