"""Bayesian inverse-planning recognition and the value-rise recognizer, by hand."""

import math

import numpy as np
import pytest

from repro.learning import BehaviorModule, Quantizer, period_rate
from repro.learning.inverse_planning import InversePlanning, boltzmann
from repro.learning.recognition import ValueRise


class FakeModule:
    """Two actions in a line of states: a0 moves one state on, a1 two (deterministic).
    ``q`` is the action-value pair at every state."""

    n_actions = 2

    def __init__(self, q):
        self.q = np.array(q, dtype=float)

    def q_values(self, s):
        return self.q

    def successor_probs(self, s, s_next):
        return np.array([float(s_next == s + 1), float(s_next == s + 2)])


# beta = ln 3 makes the Boltzmann odds exactly 3 : 1 between Q = 1 and Q = 0.
BETA = math.log(3.0)
GOALS = [FakeModule([1.0, 0.0]), FakeModule([0.0, 1.0])]  # goal A prefers a0, goal B a1


def test_boltzmann_by_hand():
    np.testing.assert_allclose(boltzmann([1.0, 0.0], BETA), [0.75, 0.25])
    np.testing.assert_allclose(boltzmann([1000.0, 0.0], 1.0), [1.0, 0.0], atol=1e-300)  # finite


def test_two_goal_posterior_step_by_hand():
    # Demonstration 0, 1, 2, 4: steps +1, +1, +2. Likelihood of +1: A 3/4, B 1/4; of +2 the
    # other way round.
    # t=1: prior (1/2, 1/2) -> (3/8, 1/8) / (4/8) = (3/4, 1/4).
    # t=2: (3/4, 1/4) -> (9/16, 1/16) / (10/16) = (9/10, 1/10).
    # t=3: (9/10, 1/10) -> (9/40, 3/40) / (12/40) = (3/4, 1/4).
    ip = InversePlanning(beta=BETA, switch=0.0, floor=1e-6)
    seq = np.array([0, 1, 2, 4])
    post = ip.reliabilities(GOALS, [seq, seq], None)
    np.testing.assert_allclose(post, [[0.5, 0.75, 0.9, 0.75], [0.5, 0.25, 0.1, 0.25]])
    assert ip.likelihood(GOALS[0], 0, 1) == pytest.approx(0.75)
    assert ip.likelihood(GOALS[1], 0, 2) == pytest.approx(0.75)


def test_switching_probability_by_hand():
    # Demonstration 0, 1, 1, 1: after the first step only repeats, which neither model ever
    # saw (both at the floor: equal likelihoods), so only switching moves the posterior.
    # switch = 0.2, M = 2:
    # t=1: prior (1/2, 1/2), post (3/4, 1/4).
    # t=2: prior 0.8 (3/4, 1/4) + 0.1 = (0.7, 0.3), equal likelihoods: post (0.7, 0.3).
    # t=3: prior 0.8 (0.7, 0.3) + 0.1 = (0.66, 0.34).
    ip = InversePlanning(beta=BETA, switch=0.2, floor=1e-6)
    seq = np.array([0, 1, 1, 1])
    post = ip.reliabilities(GOALS, [seq, seq], None)
    np.testing.assert_allclose(post, [[0.5, 0.75, 0.7, 0.66], [0.5, 0.25, 0.3, 0.34]])
    np.testing.assert_allclose(post.sum(axis=0), 1.0)


def test_floor_keeps_a_goal_alive():
    # Goal A's states see 0 -> 1 (likelihood 3/4); goal B's own projection sees 0 -> 3, which
    # its model never saw: likelihood floor = 0.01. Post = (0.375, 0.005) / 0.38.
    # Without the floor B would be 0 for good; with switch = 0 it stays at 0.005/0.38.
    ip = InversePlanning(beta=BETA, switch=0.0, floor=0.01)
    post = ip.reliabilities(GOALS, [np.array([0, 1]), np.array([0, 3])], None)
    np.testing.assert_allclose(post[:, 1], [0.375 / 0.38, 0.005 / 0.38])
    # Both at the floor: no evidence, the posterior stays at the prior.
    post = ip.reliabilities(GOALS, [np.array([0, 3]), np.array([0, 3])], None)
    np.testing.assert_allclose(post[:, 1], [0.5, 0.5])


def test_period_rate_of_the_shown_behavior():
    ip = InversePlanning(beta=BETA, switch=0.0, floor=1e-6)
    seq = np.array([0, 1, 1, 1, 1])
    post = ip.reliabilities(GOALS, [seq, seq], None)
    # Goal A's posterior is 0.75 from t = 1 on: above 0.7 at all 4 steps, B's at none.
    assert period_rate(post[0], 0.7) == 1.0 and period_rate(post[1], 0.7) == 0.0


def test_inverse_planning_on_a_real_module():
    # A BehaviorModule: from 0, a0 -> 1 (twice), a1 -> 0 (once); goal-ward Q prefers a0.
    m = BehaviorModule("b", (0,), Quantizer([0], [2], [2]), 2, gamma=0.9, untried="zero")
    m.record(0, 0, 1)
    m.record(0, 0, 1)
    m.record(0, 1, 0)
    m.record(1, 0, m.goal)
    m.plan()
    # Q(0) = (0.9 * V(1), 0.9 * V(0)) = (0.9, 0.81) with V(1) = 1, V(0) = 0.9.
    np.testing.assert_allclose(m.q_values(0), [0.9, 0.81], atol=1e-8)
    ip = InversePlanning(beta=10.0, switch=0.0, floor=1e-3)
    pi = np.exp(10 * np.array([0.9, 0.81]))
    pi /= pi.sum()
    assert ip.likelihood(m, 0, 1) == pytest.approx(pi[0], rel=1e-7)
    assert ip.likelihood(m, 0, 0) == pytest.approx(pi[1], rel=1e-7)
    # From 1: a0 -> goal (Q = 1), a1 untried ("zero": Q = 0, never reaches the goal).
    assert ip.likelihood(m, 1, m.goal) == pytest.approx(1 / (1 + math.exp(-10)), rel=1e-9)
    assert ip.likelihood(m, m.goal, m.goal) == pytest.approx(1.0)  # the goal absorbs
    assert ip.likelihood(m, m.goal, 0) == pytest.approx(1e-3)


def test_value_rise_rows_by_hand():
    vr = ValueRise(beta=0.1, g0=0.5)
    g = vr.reliabilities([None, None], [None, None],
                         [np.array([0.0, 1.0, 2.0, 2.0, 1.0]), np.array([3.0, 2.0, 1.0, 1.0, 0.0])])
    np.testing.assert_allclose(g, [[0.5, 0.6, 0.7, 0.7, 0.6], [0.5, 0.4, 0.3, 0.3, 0.2]])


def test_bad_inverse_planning_input():
    with pytest.raises(ValueError):
        InversePlanning(floor=0.0)
    with pytest.raises(ValueError):
        InversePlanning(switch=1.5)
    with pytest.raises(ValueError):
        InversePlanning().reliabilities(GOALS, [np.array([0, 1])], None)


def test_skipped_repeats_by_hand():
    # Goal A's projection: 0, 1, 1, 2 (a repeat at t = 2); goal B's: 0, 2, 3, 3 (a repeat at
    # t = 3). Likelihoods: +1 is 3/4 under A and 1/4 under B, +2 the other way round.
    # "score": the repeats are never-seen steps, at the floor f = 0.01.
    #   t=1: (1/2 * 3/4, 1/2 * 3/4) -> (1/2, 1/2)
    #   t=2: A repeat f, B +1 1/4: (f/2, 1/8) / (f/2 + 1/8) -> A = 0.005 / 0.13
    # "skip": a repeat has likelihood 1 for its own goal.
    #   t=2: A 1, B 1/4: (1/2, 1/8) / (5/8) = (4/5, 1/5)
    #   t=3: A +1 3/4, B repeat 1: (3/5, 1/5) / (4/5) = (3/4, 1/4)
    a, b = np.array([0, 1, 1, 2]), np.array([0, 2, 3, 3])
    scored = InversePlanning(beta=BETA, switch=0.0, floor=0.01).reliabilities(GOALS, [a, b])
    np.testing.assert_allclose(scored[:, 1], [0.5, 0.5])
    np.testing.assert_allclose(scored[0, 2], 0.005 / 0.13)
    skipped = InversePlanning(beta=BETA, switch=0.0, floor=0.01, repeats="skip").reliabilities(
        GOALS, [a, b])
    np.testing.assert_allclose(skipped, [[0.5, 0.5, 0.8, 0.75], [0.5, 0.5, 0.2, 0.25]])
    with pytest.raises(ValueError, match="repeats"):
        InversePlanning(repeats="drop")


def test_value_rise_params_are_its_constructor_keywords():
    rec = ValueRise(beta=0.25, g0=0.75)
    assert rec.params() == {"beta": 0.25, "g0": 0.75}
    assert ValueRise(**rec.params()).params() == rec.params()


def test_inverse_planning_params_are_its_constructor_keywords():
    rec = InversePlanning(beta=2.0, switch=0.25, floor=0.5, repeats="skip")
    assert rec.params() == {"beta": 2.0, "switch": 0.25, "floor": 0.5, "repeats": "skip"}
