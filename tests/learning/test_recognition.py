"""Recognition by the rise of value (paper Fig. 4 setting) and the reliability rule."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.gridworld import DOWN, LEFT, Grid

from repro.learning import period_rate, reliability, time_above


@pytest.fixture(scope="module")
def learned():
    grid = Grid(7, 7)
    m = grid.module()
    grid.teach_everything(m)
    return grid, m


def g_of(grid, m, cells):
    x, goals = grid.vars_and_goals(cells)
    return reliability(m.combined_value(m.project(x, goals[:, 0])))


def walk(grid, start, actions):
    cells = [start]
    for a in actions:
        cells.append(grid.step(cells[-1], a))
    return cells


def test_learned_values_climb_toward_the_goal(learned):
    grid, m = learned
    for cell in grid.cells():
        if not grid.at_goal(cell):
            assert m.V[grid.state(m, cell)] == pytest.approx(0.9 ** (grid.distance(cell) - 1))


def test_any_climbing_path_drives_g_to_one(learned):
    grid, m = learned
    rng = np.random.default_rng(0)
    # shortest paths chosen at random (not the module's greedy choice) from the bottom row
    for x0 in range(grid.width):
        g = g_of(grid, m, grid.demonstration((x0, 0), rng))
        assert g[-1] == 1.0
    # a detour: one step away from the goal first, then climbing all the way
    detour = [grid.start_cell] + grid.demonstration(grid.step(grid.start_cell, LEFT), rng)
    g = g_of(grid, m, detour)
    assert g[1] == pytest.approx(0.4) and g[-1] == 1.0


def test_moving_away_drives_g_to_zero_and_standing_still_keeps_it(learned):
    grid, m = learned
    g = g_of(grid, m, walk(grid, (3, 5), [DOWN] * 5))
    np.testing.assert_allclose(g, [0.5, 0.4, 0.3, 0.2, 0.1, 0.0], atol=1e-12)
    np.testing.assert_array_equal(g_of(grid, m, [(1, 2)] * 6), [0.5] * 6)


def test_reliability_rounds_so_thresholds_compare_exactly():
    g = reliability([0.0, 1.0, 2.0])
    assert g[2] == 0.7 and period_rate(g, 0.7) == 0.0
    g = reliability(np.arange(12.0))
    assert g[-1] == 1.0 and g.max() == 1.0
    np.testing.assert_array_equal(reliability([1.0, 1.0 + 1e-13, 1.0]), [0.5] * 3)
    assert len(reliability([])) == 0


def test_period_rate_and_time_above_by_hand():
    g = np.array([0.5, 0.8, 0.7, 0.9])
    assert period_rate(g, 0.7) == pytest.approx(2 / 3)
    assert time_above(g, 0.7, 0.2) == pytest.approx(0.4)
    assert period_rate([0.9], 0.7) == 0.0 and time_above([0.9], 0.7, 0.2) == 0.0
    assert period_rate(np.array([0.9, 0.9]), 0.7) == 1.0  # g[0] is not counted


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False), max_size=60),
       st.sampled_from([0.05, 0.1, 0.3]), st.floats(0.0, 1.0))
def test_g_stays_in_unit_interval(values, beta, g0):
    g = reliability(values, beta=beta, g0=g0)
    assert len(g) == len(values)
    if len(g):
        assert g[0] == g0
        assert np.all((g >= 0.0) & (g <= 1.0))
        step = np.diff(g)
        dv = np.diff(values)
        assert np.all(np.abs(step) <= beta + 1e-12)
        assert np.all(step[dv > 1e-12] >= 0) and np.all(step[dv < -1e-12] <= 0)
        assert np.all(step[np.abs(dv) <= 1e-12] == 0)
