"""BehaviorModule bookkeeping: recording rules, statistics, action selection, files."""

import numpy as np
import pytest
from support.gridworld import Grid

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


def test_a_state_dict_keeps_every_non_default_parameter():
    m = BehaviorModule("b", (1,), Quantizer([0], [3], [3]), 2, gamma=0.5, eta=0.7,
                       eta_count="pair", untried="zero", tol=1e-5)
    m.record(0, 1, 2)
    r = BehaviorModule.from_state_dict(m.state_dict())
    assert (r.gamma, r.eta, r.eta_count, r.untried, r.tol) == (0.5, 0.7, "pair", "zero", 1e-5)
