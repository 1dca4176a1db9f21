"""Learning by observation: V^o, V', reward reading, attribution, and the central effect."""

import numpy as np
import pytest
from support.gridworld import Grid

from repro.learning import (
    BehaviorModule,
    ObservationHistory,
    Quantizer,
    observe_trajectory_rewards,
)


def line_module(**kw):
    return BehaviorModule("b", (0,), Quantizer([0], [4], [4]), 2, **kw)  # states 0..3, goal 4


def test_observed_chain_value_by_hand():
    m = line_module()
    m.observe_reward(m.goal, 1.0)
    m.observe_reward(3, 1.0)  # paid in 3, which is only seen after a goal: must not count
    G = m.goal
    # 0 -> 1 -> goal; 0 -> 2 -> 2 -> goal; after the first goal nothing counts
    m.set_observed([np.array([0, 1, G, 3, 3]), np.array([0, 2, 2, G])])
    v2 = 0.5 / (1 - 0.45)  # V(2) = .5 * .9 V(2) + .5 * 1
    v0 = 0.5 * 0.9 * 1.0 + 0.5 * 0.9 * v2
    np.testing.assert_allclose(m.observed_value, [v0, 1.0, v2, 0.0, 0.0], atol=1e-9)
    m.set_observed([np.array([0, 2, 2, G])], collapse_repeats=True)
    np.testing.assert_allclose(m.observed_value, [0.9, 0, 1.0, 0, 0], atol=1e-9)
    m.set_observed([])
    np.testing.assert_array_equal(m.observed_value, 0.0)


def test_v_prime_weights_observed_value_by_own_visits():
    m = line_module(untried="zero", eta=0.8)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([0, 1, 2, m.goal])])
    vo = m.observed_value.copy()
    np.testing.assert_allclose(m.combined_value(np.array([0, 1, 2])), vo[:3])  # never left
    for n in range(1, 4):
        m.record(1, 0, 3)  # leads nowhere: V(1) stays 0
        assert m.combined_value(np.array([1]))[0] == pytest.approx(0.8**n * vo[1])
    assert m.combined_value(np.array([m.goal]))[0] == 1.0  # R(goal) where the goal holds


def test_v_prime_never_below_v():
    grid = Grid(6, 6)
    m = grid.module()
    rng = np.random.default_rng(2)
    for _ in range(5):
        grid.episode(m, rng, 0.3, 40, learn=True)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([rng.integers(0, m.n_states, 30) for _ in range(4)])
    states = np.arange(m.n_states)
    assert np.all(m.combined_value(states[:-1]) >= m.V[:-1])
    assert np.any(m.combined_value(states[:-1]) > m.V[:-1])


def test_observe_trajectory_rewards_reads_each_module_goal():
    a, b = line_module(), line_module()
    for m in (a, b):
        m.observe_reward(1, 1.0)  # a prior paid arrival in state 1, to see the zeros count
    x = np.array([[0.5], [1.5], [2.5], [1.5]])
    goals = np.array([[False, False], [False, False], [True, False], [False, False]])
    observe_trajectory_rewards([a, b], x, goals)
    # a: arrival in 1 (reward 0), then its goal (reward 1), nothing after the goal
    np.testing.assert_allclose(a.reward_model, [0, 0.5, 0, 0, 1.0])
    # b: arrivals 1, 2, 1, all unpaid
    np.testing.assert_allclose(b.reward_model, [0, 1 / 3, 0, 0, 0])
    c = line_module()
    observe_trajectory_rewards([c], x[:2], np.array([[True], [False]]))  # goal at the start
    np.testing.assert_array_equal(c.reward_model, 0.0)


def test_attribution_by_goal_or_by_recognition():
    grid = Grid(7, 7)
    fresh, learned = grid.module(), grid.module()
    grid.teach_everything(learned)
    rng = np.random.default_rng(0)
    reaches = grid.demonstration((0, 0), rng)
    climbs = reaches[:-1]  # stops one cell short: 8 rising steps, period rate 6/8
    away = [(3, y) for y in range(5, -1, -1)]  # from beside the goal down to the bottom
    hist = ObservationHistory()
    for cells in (reaches, climbs, away):
        hist.add(*grid.vars_and_goals(cells))
    assert len(hist) == 3
    r_before = learned.reward_model.copy()
    assert hist.attribute([fresh]) == [[0]]
    assert hist.attribute([learned]) == [[0, 1]]
    np.testing.assert_array_equal(learned.reward_model, r_before)  # rewards are not re-fed
    # fresh's V^o: the goal-reaching path, whose goal reward it has not been told: all zero
    np.testing.assert_array_equal(fresh.observed_value, 0.0)
    observe_trajectory_rewards([fresh], *grid.vars_and_goals(reaches))
    hist.attribute([fresh])
    s = grid.state(fresh, reaches[-2])
    assert fresh.observed_value[s] == pytest.approx(1.0)
    assert fresh.observed_value[grid.state(fresh, (0, 0))] == pytest.approx(0.9**8)
    unseen = [c for c in grid.cells() if c not in reaches]
    assert all(fresh.observed_value[grid.state(fresh, c)] == 0.0 for c in unseen)


def test_attribute_uses_its_beta_g0_threshold_and_collapse_by_hand():
    grid = Grid(7, 7)
    m = grid.module()
    grid.teach_everything(m)  # V = 0.9^(d - 1) at d moves from the goal
    # one rise, (3, 2) -> (3, 3), then three steps in place; the goal never reached
    hist = ObservationHistory()
    hist.add(*grid.vars_and_goals([(3, 2)] + [(3, 3)] * 4))
    assert hist.attribute([m]) == [[]]  # g 0.5, 0.6, 0.6, ...: never above 0.7
    assert hist.attribute([m], threshold=0.55) == [[0]]  # above 0.55 at every step after 0
    assert hist.attribute([m], beta=0.2, g0=0.6) == [[0]]  # 0.6, 0.8, ...
    assert hist.attribute([m], beta=0.2, g0=0.3) == [[]]  # 0.3, 0.5, ...
    # a path that reaches the goal, staying once beside it: (3,4) (3,5) (3,5) goal
    hist = ObservationHistory()
    hist.add(*grid.vars_and_goals([(3, 4), (3, 5), (3, 5), (3, 6)]))
    s4, s5 = grid.state(m, (3, 4)), grid.state(m, (3, 5))
    # counted as it is: V^o(s5) = 0.5 (0 + 0.9 V^o(s5)) + 0.5 R(goal) = 0.5 / 0.55
    assert hist.attribute([m]) == [[0]]
    np.testing.assert_allclose(m.observed_value[[s4, s5]], [0.9 * 0.5 / 0.55, 0.5 / 0.55])
    hist.attribute([m], collapse_repeats=True)  # the stay dropped: s5 -> goal only
    np.testing.assert_allclose(m.observed_value[[s4, s5]], [0.9, 1.0])
    hist.assign([m], [[0]])  # assign's own default: counted as it is
    np.testing.assert_allclose(m.observed_value[s5], 0.5 / 0.55)


def test_the_history_keeps_float_states_and_bool_goals_and_refuses_misaligned_ones():
    hist = ObservationHistory()
    hist.add([[0, 1], [2, 3]], [[0], [1]], label="b")  # ints in: kept as float and bool
    assert hist.state_vars[0].dtype == np.float64 and hist.goals[0].dtype == np.bool_
    np.testing.assert_array_equal(hist.goals[0], [[False], [True]])
    assert hist.labels == ["b"] and len(hist) == 1
    message = r"^state_vars \(T, n_vars\) and goals \(T, n_behaviors\) must align$"
    for x, g in (([[0, 1], [2, 3]], [0, 1]),  # goals not (T, n_behaviors)
                 ([0, 1], [[0], [1]]),  # states not (T, n_vars)
                 ([[0, 1], [2, 3]], [[0]])):  # one goal row for two states
        with pytest.raises(ValueError, match=message):
            hist.add(x, g)
    assert len(hist) == 1


def episodes_to_first_success(seed, observe, grid, max_steps=50, max_episodes=30, demos=3):
    """Own learning episodes until the greedy policy first reaches the goal from the start."""
    rng = np.random.default_rng(seed)
    m = grid.module()
    if observe:
        hist = ObservationHistory()
        for _ in range(demos):
            x, g = grid.vars_and_goals(grid.demonstration((int(rng.integers(grid.width)), 0),
                                                          rng))
            observe_trajectory_rewards([m], x, g)
            hist.add(x, g)
        hist.attribute([m])
    for episode in range(1, max_episodes + 1):
        grid.episode(m, rng, 0.2, max_steps, learn=True)
        if grid.episode(m, rng, 0.0, max_steps, learn=False):
            return episode
    return max_episodes + 1


def test_watching_demonstrations_speeds_up_learning():
    # 9x9 grid, start bottom centre, goal top centre (8 moves), 50-step episodes: a random
    # walker rarely finds the goal. 20 seeds per condition, paired by seed.
    grid = Grid(9, 9)
    alone = np.array([episodes_to_first_success(s, False, grid) for s in range(20)])
    watched = np.array([episodes_to_first_success(s, True, grid) for s in range(20)])
    # margin: at least 4 own episodes fewer on average...
    assert alone.mean() - watched.mean() >= 4.0, (alone, watched)
    # ...and a sign test: watched strictly better in >= 14 of 20 pairs (ties count against;
    # P(>= 14 of 20) = 0.058 under a fair coin, and ties make it stricter)
    assert np.sum(watched < alone) >= 14, (alone, watched)


def test_the_labelled_rule_attributes_by_label_or_by_goal():
    from repro.learning.observation import ImplicitImitationRule, LabelledRule
    from repro.learning.recognition import ValueRise

    grid = Grid(3, 3)
    modules = [BehaviorModule(n, (0, 1), grid.quantizer(), 4) for n in ("a", "b")]
    history = ObservationHistory()
    x = np.zeros((2, 2))
    history.add(x, np.array([[False, False], [False, False]]), "a")  # labelled a, no goal
    history.add(x, np.array([[False, False], [True, False]]), "b")  # labelled b, reaches a's
    history.add(x, np.array([[False, False], [False, False]]), "c")  # neither
    got = LabelledRule().attribute(history, modules, ValueRise(), cutoff=0.0)
    assert got == [[0, 1], [1]]
    # The implicit-imitation rule's default confidence is one standard deviation, and it
    # reaches the modules as their backup.
    options = ImplicitImitationRule().module_options()
    assert list(options) == ["backup"] and options["backup"].c == 1.0


def test_the_learner_keeps_the_label_of_what_it_watched():
    from repro.learning.learners import Learner
    from repro.learning.observation import LabelledRule
    from repro.learning.recognition import ValueRise

    grid = Grid(3, 3)
    learner = Learner([BehaviorModule("a", (0, 1), grid.quantizer(), 4)], LabelledRule(),
                      ValueRise())
    learner.observe(np.zeros((2, 2)), np.zeros((2, 1), bool), "a")
    assert learner.history.labels == ["a"]
