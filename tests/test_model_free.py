"""Model-free modules (Q-learning, Dyna-Q) against values computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from repro.learning import BehaviorModule, Quantizer
from repro.learning.model_free import DynaQModule, QLearningModule
from repro.learning.tabular import LEARNER_KINDS


def line(cls=QLearningModule, bins=4, actions=3, **kw):
    """States 0..bins-1 over one variable, goal = bins."""
    return cls("b", (0,), Quantizer([0], [bins], [bins]), actions, **kw)


def test_one_q_update_by_hand():
    m = line(alpha=0.5, gamma=0.9)
    m.record(2, 0, m.goal)  # reward 1 on arrival: Q = 0 + 0.5 (1 - 0)
    assert m.Q[2, 0] == 0.5
    m.record(1, 2, 2)  # 0.5 (0 + 0.9 * 0.5 - 0)
    assert m.Q[1, 2] == pytest.approx(0.225, abs=1e-15)
    m.record(1, 2, 2)  # 0.225 + 0.5 (0.45 - 0.225)
    assert m.Q[1, 2] == pytest.approx(0.3375, abs=1e-15)
    m.record(1, 2, 2, reward=0.2)  # 0.3375 + 0.5 (0.2 + 0.45 - 0.3375)
    assert m.Q[1, 2] == pytest.approx(0.49375, abs=1e-15)
    m.record(m.goal, 1, 2)  # began at the goal: ignored
    assert np.all(m.Q[m.goal] == 0) and np.all(m.q_values(m.goal) == 0)
    np.testing.assert_array_equal(m.q_values(1), [0.0, 0.0, m.Q[1, 2]])
    np.testing.assert_array_equal(m.tried(1), [False, False, True])
    assert m.stats() == {"pairs": 2, "transitions": 4, "successors": 2,
                         "self_loop_share": 0.0, "backups": 4}
    np.testing.assert_allclose(m.reward_model, [0, 0, 0.2 / 3, 0, 1.0])
    assert m.plan() == 0


def two_state_chain(m, sweeps):
    """(0, 0) -> 1, (0, 1) -> 0, (1, 0) -> goal paying 1, (1, 1) -> 0; every pair backed up
    once per sweep."""
    for _ in range(sweeps):
        m.record(0, 0, 1)
        m.record(0, 1, 0)
        m.record(1, 0, m.goal)
        m.record(1, 1, 0)


def test_two_state_chain_converges_to_the_analytic_q():
    m = line(bins=2, actions=2, alpha=0.5, gamma=0.9)
    two_state_chain(m, 300)
    # Q*(1,0) = 1; V*(1) = 1; Q*(0,0) = 0.9 V... = 0.9; V*(0) = 0.9; Q*(0,1) = Q*(1,1) = 0.81
    np.testing.assert_allclose(m.Q[:2], [[0.9, 0.81], [1.0, 0.81]], atol=1e-12)
    np.testing.assert_allclose(m.V, [0.9, 1.0, 0.0], atol=1e-12)


def observed_line(cls=QLearningModule, **kw):
    """A line module with V^o from the chain 2 -> 3 -> goal, the demonstrator paid 1 there:
    V^o(3) = R(goal) = 1, V^o(2) = R(3) + 0.9 V^o(3) = 0.9, zero elsewhere."""
    m = line(cls, alpha=0.5, gamma=0.9, **kw)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([2, 3, m.goal, 1])])
    return m


def test_observed_value_is_the_chain_evaluation_and_matches_behavior_module():
    m = observed_line()
    np.testing.assert_allclose(m.observed_value, [0, 0, 0.9, 1.0, 0], atol=1e-12)
    ref = BehaviorModule("b", (0,), Quantizer([0], [4], [4]), 3)
    ref.observe_reward(ref.goal, 1.0)
    ref.set_observed([np.array([2, 3, ref.goal, 1])])
    np.testing.assert_array_equal(m.observed_value, ref.observed_value)
    # recognition: max(V, V^o), R(goal) at the goal
    np.testing.assert_allclose(m.combined_value([0, 2, 3, m.goal]), [0, 0.9, 1.0, 1.0])
    m.set_observed([])
    assert np.all(m.observed_value == 0)


def test_shaped_update_by_hand():
    m = observed_line()
    # s=1 -> s'=2: r + gamma Phi(2) - Phi(1) + gamma max Q(2) = 0 + 0.81 - 0 + 0
    m.record(1, 0, 2)
    assert m.Q[1, 0] == pytest.approx(0.5 * 0.81, abs=1e-15)
    # s=3 -> s'=2: 0 + 0.81 - 1 + 0 = -0.19
    m.record(3, 2, 2)
    assert m.Q[3, 2] == pytest.approx(-0.095, abs=1e-15)
    # s=3 -> goal: 1 + 0 (Phi(goal) = 0, terminal) - 1 = 0: a perfect potential leaves nothing
    m.record(3, 0, m.goal)
    assert m.Q[3, 0] == 0.0
    # q_values add the potential back: the unshaped scale
    np.testing.assert_allclose(m.q_values(3), [1.0, 1.0, 0.905], atol=1e-15)
    assert m.V[3] == pytest.approx(1.0)


def test_dyna_q_does_exactly_planning_steps_backups_per_real_step():
    n, alpha = 5, 0.3
    m = line(DynaQModule, alpha=alpha, planning_steps=n, rng=1)
    m.record(2, 0, m.goal)
    # one visited pair, so every planning backup is Q <- Q + alpha (1 - Q): n + 1 in all
    assert m.Q[2, 0] == pytest.approx(1 - (1 - alpha) ** (n + 1), abs=1e-15)
    m.record(1, 1, 2)
    m.record(0, 2, 1)
    assert m.stats()["backups"] == 3 * (n + 1)
    # no planning: exactly Q-learning on the same transitions
    d0, q = line(DynaQModule, alpha=alpha, planning_steps=0), line(alpha=alpha)
    for mod in (d0, q):
        two_state_chain(mod, 3)
    np.testing.assert_array_equal(d0.Q, q.Q)


def test_dyna_q_samples_its_model_as_sutton_and_barto():
    """A visited state uniformly, an action taken there uniformly, a successor in proportion
    to its count: with states 0 (action 0 -> 1 three times, -> 2 once) and 1 (actions 0 and
    2), planned backups hit (0, 0) half the time, (1, 0) and (1, 2) a quarter each, and
    (0, 0) -> 1 three times in four."""
    m = line(DynaQModule, planning_steps=0, rng=3)
    for s_next in (1, 1, 1, 2):
        m.record(0, 0, s_next)
    m.record(1, 0, 2)
    m.record(1, 2, 0)
    seen = []
    real = m._backup
    m._backup = lambda s, a, s_next, r: (seen.append((s, a, s_next)), real(s, a, s_next, r))
    m.planning_steps = 8000
    m.record(1, 2, 0)
    planned = np.array(seen[1:])
    assert len(planned) == 8000
    pair = planned[:, 0] * 3 + planned[:, 1]
    freq = [np.mean(pair == p) for p in (0, 3, 5)]  # (0, 0), (1, 0), (1, 2)
    np.testing.assert_allclose(freq, [0.5, 0.25, 0.25], atol=0.02)  # about 4 sd
    from_00 = planned[pair == 0, 2]
    assert abs(np.mean(from_00 == 1) - 0.75) < 0.025
    assert set(from_00.tolist()) == {1, 2}


@pytest.mark.parametrize("cls", [QLearningModule, DynaQModule])
def test_state_dict_round_trip_is_exact(cls, tmp_path):
    m = observed_line(cls)
    rng = np.random.default_rng(0)
    for _ in range(40):
        s = int(rng.integers(4))
        m.record(s, int(rng.integers(3)), int(rng.integers(5)))
    d = m.state_dict()
    assert str(d["kind"]) == {QLearningModule: "q_learning", DynaQModule: "dyna_q"}[cls]
    np.savez(tmp_path / "m.npz", **d)
    with np.load(tmp_path / "m.npz", allow_pickle=False) as f:
        r = LEARNER_KINDS.get(str(f["kind"])).from_state_dict({k: f[k] for k in f.files})
    d2 = r.state_dict()
    assert d.keys() == d2.keys()
    for k in d:
        assert np.array_equal(d[k], d2[k]), k
    assert r.stats() == m.stats()
    # and they go on identically (Dyna-Q's model sampling continues the same stream)
    for mod in (m, r):
        mod.record(1, 2, 3)
        mod.record(3, 0, mod.goal)
    np.testing.assert_array_equal(m.Q, r.Q)
    with pytest.raises(ValueError):
        (DynaQModule if cls is QLearningModule else QLearningModule).from_state_dict(d)


def jump_chain(m, sweeps, reward_of=None):
    """States 0..4, goal 5, gamma 0.8. Action 0: right (4 -> goal, paid 1); 1: left (0 stays);
    2: from 0 straight to the goal paid 0.5, elsewhere stay. Optimal: jump at 0 (0.5 beats
    0.8^4 = 0.41), right elsewhere (from 1: 0.8^3 = 0.51 beats 0.8 * 0.5 = 0.4)."""
    for _ in range(sweeps):
        for s in range(5):
            m.record(s, 0, s + 1 if s < 4 else m.goal)
            m.record(s, 1, max(s - 1, 0))
            if s == 0:
                m.record(0, 2, m.goal, reward=0.5)
            else:
                m.record(s, 2, s)


def test_potential_shaping_leaves_the_greedy_policy_unchanged():
    plain = line(bins=5, alpha=0.5, gamma=0.8)
    shaped = line(bins=5, alpha=0.5, gamma=0.8)
    # a misleading potential: high far from the goal, so shaping pays for walking left
    shaped.observed_value = np.array([3.0, 2.0, 1.0, 0.5, 0.2, 0.0])
    jump_chain(plain, 400)
    jump_chain(shaped, 400)
    policy = [int(np.argmax(m.q_values(s))) for m in (plain, shaped) for s in range(5)]
    assert policy == [2, 0, 0, 0, 0] * 2
    # the table learns Q* - Phi; q_values add Phi back, so both report Q*
    for s in range(5):
        np.testing.assert_allclose(shaped.q_values(s), plain.q_values(s), atol=1e-9)
    np.testing.assert_allclose(shaped.Q[1], plain.Q[1] - 2.0, atol=1e-9)
    # Q*(0, .) = (0.8^4, 0.8 V*(0), 0.5) with V*(0) = 0.5
    np.testing.assert_allclose(plain.Q[0], [0.8**4, 0.4, 0.5], atol=1e-9)


def test_acting_and_errors():
    m = line(alpha=0.5)
    m.record(0, 1, m.goal)
    assert all(m.greedy(0, np.random.default_rng(k)) == 1 for k in range(5))
    picks = {m.greedy(3, np.random.default_rng(k)) for k in range(40)}  # all tie at 0
    assert picks == {0, 1, 2}
    rng = np.random.default_rng(0)
    share = np.mean([m.epsilon_greedy(0, 0.3, rng) == 1 for _ in range(4000)])
    assert abs(share - 0.8) < 0.03  # 0.7 + 0.3 / 3
    with pytest.raises(ValueError):
        m.record(0, 3, 1)
    with pytest.raises(ValueError):
        line(alpha=0.0)
    with pytest.raises(ValueError):
        line(DynaQModule, planning_steps=-1)
    with pytest.raises(ValueError):
        LEARNER_KINDS.get("sarsa")
    states = m.project(np.array([[0.5], [3.2]]), np.array([False, True]))
    np.testing.assert_array_equal(states, [0, m.goal])
