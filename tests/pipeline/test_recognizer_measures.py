"""The evaluation's recognizer measures (performance, period rate, accuracy, latency) on
reliability traces set by hand, through ``Evaluator.recognizer_measures`` itself."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from repro.pipeline.evaluation import Evaluator

DT = 0.5
# Two demonstrations of behavior 0 (five steps each), none of behavior 1. In the first, module
# 0's g is 0.7 at step 1 (not above the 0.7 threshold), ties module 1 at 0.8 at step 2 (above
# and on top: the first correct step), then leads. In the second, nobody rises above 0.5.
TRACES = [np.array([[0.5, 0.7, 0.8, 0.9, 0.9], [0.5, 0.4, 0.8, 0.3, 0.3]]),
          np.full((2, 5), 0.5)]


class HandRecognition:
    """Returns the traces above in turn; time_above and period_rate are simple reads of g
    (sum * dt, mean) so the expected means can be written down; module 0 is recognized."""

    threshold = 0.7

    def __init__(self):
        self.calls = 0

    def trace(self, modules, state_vars, goals):
        g = TRACES[self.calls]
        self.calls += 1
        return SimpleNamespace(reliability=g)

    @staticmethod
    def time_above(g, dt):
        return float(g.sum()) * dt

    @staticmethod
    def period_rate(g):
        return float(g.mean())

    @staticmethod
    def recognized(g):
        return 0


def test_the_measures_of_hand_traces():
    demo = SimpleNamespace(state_vars=np.zeros((5, 1)), goals=np.zeros((5, 2), bool), dt=DT)
    evaluator = SimpleNamespace(setup=SimpleNamespace(goal_col=[0, 1]),
                                demos=[(0, demo), (0, demo)])
    rows = Evaluator.recognizer_measures(evaluator, HandRecognition(), [object(), object()])
    # Latency: the first demonstration's first correct step is step 2, (1 + 1) * dt = 1.0 s
    # after the start of the rated steps; the second has none: its length, 4 * dt = 2.0 s.
    assert rows[0] == pytest.approx({
        "performance": (3.8 * DT + 2.5 * DT) / 2, "period_rate": (3.8 / 5 + 0.5) / 2,
        "accuracy": 1.0, "latency": (1.0 + 2.0) / 2})
    # No demonstration of behavior 1: zeros, not nan.
    assert rows[1] == {"performance": 0.0, "period_rate": 0.0, "accuracy": 0.0, "latency": 0.0}
