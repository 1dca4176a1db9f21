"""The recognition bundle (repro.learning.recognizers.Recognition): a recognizer, the value
reading, the threshold and the answer rule, on a demonstration up the middle of the 7 x 7 grid
world (tests/support/gridworld.py) whose values and reliabilities are worked out by hand."""

import numpy as np
import pytest
from support.gridworld import UP, Grid

from repro.learning.recognizers import Recognition, ValueRise


def test_the_recognition_bundle_reads_traces_and_measures_them_by_hand():
    grid = Grid(7, 7)
    m = grid.module()
    grid.teach_everything(m)  # V = 0.9^(d - 1) at d moves from the goal, R(goal) = 1
    untaught = grid.module()  # values 0 everywhere, R(goal) = 0: g stays at g0
    cells = [(3, 2)]
    for _ in range(4):  # up the middle: 4, 3, 2, 1 moves from the goal, then the goal
        cells.append(grid.step(cells[-1], UP))
    x, goals = grid.vars_and_goals(cells)
    goals = np.c_[goals, goals]
    rec = Recognition(ValueRise(beta=0.1, g0=0.5), threshold=0.6)
    tr = rec.trace([m, untaught], x, goals)
    np.testing.assert_array_equal(tr.states[0], [grid.state(m, c) for c in cells])
    np.testing.assert_allclose(tr.values, [[0.9 ** 3, 0.9 ** 2, 0.9, 1.0, 1.0], [0.0] * 5])
    g = tr.reliability
    np.testing.assert_allclose(g, [[0.5, 0.6, 0.7, 0.8, 0.8], [0.5] * 5])
    # the bundle's threshold, 0.6, not the default 0.7; strictly above it
    assert rec.period_rate(g[0]) == 3 / 4 and rec.time_above(g[0], 0.2) == pytest.approx(0.6)
    assert rec.recognized_set(g) == [(), (), (0,), (0,), (0,)]
    assert rec.answer(g, goals) == (0,)
    assert rec.recognized(g) == 0 and rec.recognized(g[::-1]) == 1
    assert rec.recognized(g[[1]]) is None  # never above the threshold
    assert rec.recognized(np.zeros((0, 5))) is None  # no module
