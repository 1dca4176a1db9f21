"""BehaviorModule bookkeeping: recording rules, statistics, action selection, files."""

import numpy as np
import pytest
from gridworld import Grid

from repro.learning import BehaviorModule, Quantizer


def line_module(**kw):
    return BehaviorModule("b", (1,), Quantizer([0], [4], [4]), 3, **kw)  # states 0..3, goal 4


def test_project_uses_own_variables_and_goal_flag():
    m = line_module()
    x = np.array([[9.0, 0.5], [9.0, 2.5], [9.0, 3.9]])
    np.testing.assert_array_equal(m.project(x, np.array([False, False, True])), [0, 2, m.goal])
    assert m.project(x[1], False) == 2 and m.project(x[1], True) == m.goal
    assert m.n_states == 5 and m.goal == 4


def test_record_rules_and_stats():
    m = line_module()
    m.record(0, 0, 1)
    m.record(0, 0, 0)  # self-loop
    m.record(1, 2, m.goal)  # default reward 1 on arrival at the goal
    m.record(m.goal, 1, 2)  # began with the goal holding: not recorded
    m.record(2, 1, 3, reward=0.5)
    assert m.stats() == {"pairs": 3, "transitions": 4, "successors": 4, "self_loop_share": 0.25}
    np.testing.assert_allclose(m.reward_model, [0, 0, 0, 0.5, 1.0])
    np.testing.assert_array_equal(m.tried(0), [True, False, False])
    np.testing.assert_array_equal(m.tried(m.goal), [False] * 3)


def test_observe_reward_updates_reward_only():
    m = line_module()
    m.observe_reward(m.goal, 1.0)
    m.observe_reward(m.goal, 0.0)
    assert m.reward_model[m.goal] == 0.5
    assert m.stats()["transitions"] == 0


def test_greedy_tie_breaking_is_seeded():
    m = line_module(untried="zero")  # nothing tried: the three actions tie at 0
    picks = [m.greedy(0, np.random.default_rng(seed)) for seed in range(30)]
    assert picks == [m.greedy(0, np.random.default_rng(seed)) for seed in range(30)]
    assert set(picks) == {0, 1, 2}
    m.record(0, 2, m.goal)
    m.plan()
    assert all(m.greedy(0, np.random.default_rng(seed)) == 2 for seed in range(10))


def test_epsilon_greedy_frequency():
    m = line_module()
    m.record(0, 1, m.goal)
    m.plan()
    rng = np.random.default_rng(0)
    picks = np.array([m.epsilon_greedy(0, 0.3, rng) for _ in range(6000)])
    # greedy action 1 with prob 0.7 + 0.3/3 = 0.8; each other with 0.1
    assert abs(np.mean(picks == 1) - 0.8) < 0.02
    assert abs(np.mean(picks == 0) - 0.1) < 0.015


def test_state_dict_round_trip_through_npz(tmp_path):
    grid = Grid(5, 5)
    m = grid.module(eta=0.8, eta_count="state")
    rng = np.random.default_rng(1)
    for _ in range(4):
        grid.episode(m, rng, 0.2, 30, learn=True)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([0, 1, 2, m.goal])])
    np.savez(tmp_path / "m.npz", **m.state_dict())
    with np.load(tmp_path / "m.npz", allow_pickle=False) as data:
        r = BehaviorModule.from_state_dict({k: data[k] for k in data.files})
    assert (r.name, r.var_index, r.eta, r.eta_count, r.untried) == (
        m.name, m.var_index, 0.8, "state", "self_loop")
    assert r.stats() == m.stats()
    for a, b in zip(r.forward_model(), m.forward_model(), strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(r.V, m.V)
    np.testing.assert_array_equal(r.observed_value, m.observed_value)
    np.testing.assert_array_equal(r.reward_model, m.reward_model)
    for s in range(m.n_states):
        np.testing.assert_array_equal(r.q_values(s), m.q_values(s))
    for mod in (m, r):
        mod.record(3, 1, 4)
        mod.plan()
    np.testing.assert_array_equal(r.V, m.V)


def test_bad_options_raise():
    with pytest.raises(ValueError):
        line_module(eta_count="visits")
    with pytest.raises(ValueError):
        line_module(untried="optimistic")
    with pytest.raises(ValueError):
        line_module().record(0, 3, 1)


# ---- what every kind shares (repro.learning.tabular.TabularModule) -------------------------

@pytest.mark.parametrize("kind", ["model_based", "q_learning", "dyna_q"])
def test_every_kind_shares_the_states_the_reward_model_and_the_choice(kind):
    from repro.learning.tabular import LEARNER_KINDS, TabularModule

    m = LEARNER_KINDS.get(kind)("b", (1,), Quantizer([0], [4], [4]), 3)
    assert isinstance(m, TabularModule) and (m.n_states, m.goal) == (5, 4)
    x = np.array([[9.0, 0.5], [9.0, 3.9]])
    np.testing.assert_array_equal(m.project(x, np.array([False, True])), [0, m.goal])
    assert m.project_one((9.0, 2.5)) == 2
    m.record(0, 0, 1)
    m.record(0, 0, 1, reward=0.5)
    m.record(1, 2, m.goal)  # 1 on arrival at the goal
    m.record(m.goal, 1, 2)  # began at the goal: not recorded
    m.observe_reward(3, 0.25)  # a watched reward enters only the reward model
    np.testing.assert_allclose(m.reward_model, [0, 0.25, 0, 0.25, 1.0])  # means by hand
    assert m.stats()["transitions"] == 3 and m.stats()["pairs"] == 2
    np.testing.assert_array_equal(m.tried(0), [True, False, False])
    with pytest.raises(ValueError):
        m.record(0, 3, 1)
    with pytest.raises(ValueError):
        LEARNER_KINDS.get(kind)("b", (1,), Quantizer([0], [4], [4]), 3, gamma=1.5)
    with pytest.raises(ValueError):
        LEARNER_KINDS.get(kind)("b", (0, 1), Quantizer([0], [4], [4]), 3)
    # greedy over q_values, ties broken by the generator: state 3 was never left, all tie
    assert np.all(m.q_values(3) == m.q_values(3)[0])
    assert {m.greedy(3, np.random.default_rng(k)) for k in range(40)} == {0, 1, 2}
    rng = np.random.default_rng(0)
    assert abs(np.mean([m.epsilon_greedy(3, 1.0, rng) == 2 for _ in range(3000)]) - 1 / 3) < 0.03
    m.set_observed([np.array([2, 3, m.goal])])  # V^o of the chain 2 -> 3 -> goal, by hand
    g, R = m.gamma, m.reward_model
    v3 = R[m.goal]
    np.testing.assert_allclose(m.observed_value[[2, 3, m.goal]],
                               [R[3] + g * v3, v3, 0.0], atol=1e-7)
