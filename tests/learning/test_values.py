"""The two readings of V' along a demonstration (repro.learning.values), against values
worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from repro.learning import BehaviorModule, Quantizer
from repro.learning.recognizers import VALUE_READINGS
from repro.learning.values import binned, interpolated


def one_var_module():
    # d in [0, 10], 5 bins: centres 1, 3, 5, 7, 9
    m = BehaviorModule("m", (0,), Quantizer([0.0], [10.0], [5]), 2)
    m.record(4, 0, m.goal)  # pays R(goal) = 1 on arrival; n = 1 from bin 4
    m.V = np.array([0.0, 0.1, 0.4, 0.5, 0.9, 0.0])
    return m


def two_var_module():
    # world vector (b, unused, a); the module reads (a, b): a in [0, 4] 4 bins (centres 0.5,
    # 1.5, 2.5, 3.5), b in [0, 3] 3 bins (centres 0.5, 1.5, 2.5); flat index 3 i + j
    m = BehaviorModule("m", (2, 0), Quantizer([0.0, 0.0], [4.0, 3.0], [4, 3]), 2)
    m.record(0, 1, m.goal)
    i, j = np.divmod(np.arange(12), 3)
    m.V = np.append(np.where(i * j == 2, 5.0, 0.0) + 0.1 * i, 0.0)  # V[i=1, j=2] = 5.1
    return m


def test_one_variable_by_hand():
    m = one_var_module()
    x = np.array([[2.0], [4.5], [0.3], [10.0], [9.5], [7.0], [8.0]])
    want = [0.05, 0.1 * 0.25 + 0.4 * 0.75, 0.0, 0.9, 0.9, 0.5, 0.7]
    np.testing.assert_allclose(interpolated(m, x, np.zeros(7, bool)), want, atol=1e-12)
    # the observed value enters through V' at each centre: max(V, eta^0 V^o) = 0.3 at bin 0
    m.observed_value = np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(interpolated(m, [[2.0]], [False]), [(0.3 + 0.1) / 2])
    # bin 4 was left once (n = 1): eta^1 V^o = 0.9 * 2 = 1.8 there
    m.observed_value = np.array([0.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    np.testing.assert_allclose(interpolated(m, [[8.0]], [False]), [(0.5 + 1.8) / 2])


def test_two_variables_by_hand():
    m = two_var_module()
    # (b, -, a) rows
    x = np.array([
        [2.0, 99.0, 1.0],   # a at u=0.5 (i 0..1), b at u=1.5 (j 1..2)
        [2.5, 99.0, 1.5],   # exactly the centre (i=1, j=2)
        [0.1, 99.0, 4.0],   # clamped to i=3, j=0
        [1.5, 99.0, 2.25],  # u_a = 1.75 (i 1..2), u_b = 1.0 (j=1 exactly)
    ])
    # row 0: corners (0,1)=0, (0,2)=0, (1,1)=0.1, (1,2)=5.1, each weight 1/4
    # row 3: (1,1)=0.1 w .25, (2,1)=5.2 w .75 (i*j == 2 at i=2, j=1), j=2 weights 0
    want = [(0.0 + 0.0 + 0.1 + 5.1) / 4, 5.1, 0.3, 0.25 * 0.1 + 0.75 * 5.2]
    np.testing.assert_allclose(interpolated(m, x, np.zeros(4, bool)), want, atol=1e-12)


@pytest.mark.parametrize("make", [one_var_module, two_var_module])
def test_equals_binned_at_bin_centres(make):
    m = make()
    m.V[:-1] = np.random.default_rng(3).uniform(0, 1, m.goal)
    q = m.quantizer
    centres = [q.lows[k] + (np.arange(q.bins[k]) + 0.5) * (q.highs[k] - q.lows[k]) / q.bins[k]
               for k in range(q.n_vars)]
    grid = np.array(np.meshgrid(*centres, indexing="ij")).reshape(q.n_vars, -1).T
    x = np.zeros((len(grid), max(m.var_index) + 1))
    x[:, list(m.var_index)] = grid
    flags = np.zeros(len(x), bool)
    np.testing.assert_allclose(interpolated(m, x, flags), binned(m, x, flags), atol=1e-12)
    np.testing.assert_allclose(binned(m, x, flags), m.V[:-1], atol=0)  # every bin, in order


def test_goal_rows_keep_the_goal_value():
    m = one_var_module()
    x = np.array([[2.0], [2.0], [9.0]])
    flags = np.array([False, True, True])
    np.testing.assert_allclose(interpolated(m, x, flags), [0.05, 1.0, 1.0])
    np.testing.assert_allclose(binned(m, x, flags), [0.1, 1.0, 1.0])  # x = 2 is in bin 1
    reading = VALUE_READINGS.member("interpolated").factory  # chosen by name, as a protocol does
    np.testing.assert_allclose(reading(m, x, flags), [0.05, 1.0, 1.0])
    with pytest.raises(ValueError):
        VALUE_READINGS.member("smoothed")


def test_one_bin_variable_is_constant():
    m = BehaviorModule("m", (0, 1), Quantizer([0.0, 0.0], [1.0, 2.0], [1, 2]), 2)
    m.V = np.array([0.2, 0.6, 0.0])
    x = np.array([[0.1, 1.0], [0.9, 0.5], [0.5, 1.5]])
    np.testing.assert_allclose(interpolated(m, x, np.zeros(3, bool)), [0.4, 0.2, 0.6])


def test_a_one_bin_variable_read_after_a_binned_one_is_constant_too():
    # the one-bin variable last: the corners that step in it are skipped, not the ones after
    m = BehaviorModule("m", (0, 1), Quantizer([0.0, 0.0], [2.0, 1.0], [2, 1]), 2)
    m.V = np.array([0.2, 0.6, 0.0])
    x = np.array([[0.5, 0.5], [1.0, 0.3], [1.5, 0.9], [1.25, 0.0]])
    np.testing.assert_allclose(interpolated(m, x, np.zeros(4, bool)), [0.2, 0.4, 0.6, 0.5])


@pytest.mark.parametrize("reading", [binned, interpolated])
def test_goal_flags_as_a_column_read_like_a_row(reading):
    m = one_var_module()
    x = np.array([[2.0], [5.0], [9.0]])
    flags = np.array([False, False, True])
    want = reading(m, x, flags)
    assert want.shape == (3,) and want[2] == 1.0
    np.testing.assert_array_equal(reading(m, x, flags.reshape(-1, 1)), want)


def test_a_range_that_does_not_start_at_zero_by_hand():
    # d in [2, 12], 5 bins: centres 3, 5, 7, 9, 11
    m = BehaviorModule("m", (0,), Quantizer([2.0], [12.0], [5]), 2)
    m.V = np.array([0.0, 0.1, 0.4, 0.5, 0.9, 0.0])
    x = np.array([[4.0], [6.5], [11.0], [2.5]])
    np.testing.assert_allclose(interpolated(m, x, np.zeros(4, bool)),
                               [0.05, 0.1 * 0.25 + 0.4 * 0.75, 0.9, 0.0], atol=1e-12)
