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


def test_a_state_dict_keeps_every_non_default_parameter():
    m = BehaviorModule("b", (1,), Quantizer([0], [3], [3]), 2, gamma=0.5, eta=0.7,
                       eta_count="pair", untried="zero", tol=1e-5)
    m.record(0, 1, 2)
    r = BehaviorModule.from_state_dict(m.state_dict())
    assert (r.gamma, r.eta, r.eta_count, r.untried, r.tol) == (0.5, 0.7, "pair", "zero", 1e-5)


# ---- the constructor, the sparse model, planning and files, each against a hand value -----

def test_a_fresh_module_has_empty_int_models_and_zero_stats():
    m = line_module()
    assert m.stats() == {"pairs": 0, "transitions": 0, "successors": 0, "self_loop_share": 0.0}
    for arr in m.forward_model():
        assert arr.dtype == np.int64 and arr.shape == (0,)
    assert m.state_counts.dtype == np.int64 and m.state_counts.shape == (5,)
    np.testing.assert_array_equal(m.V, np.zeros(5))


def test_the_constructor_names_what_is_wrong_and_takes_eta_from_a_paper_backup():
    from repro.learning.backups import ImplicitImitationBackup, PaperBackup

    with pytest.raises(ValueError, match=r"^untried must be one of "):
        line_module(untried="optimistic")
    # with a backup of its own the module still checks eta: 0 and above 1 are refused, 1 is not
    for eta in (0.0, 1.0 + 1e-9):
        with pytest.raises(ValueError, match=r"^need 0 < eta <= 1$"):
            line_module(eta=eta, backup=ImplicitImitationBackup())
    assert line_module(eta=1.0, backup=ImplicitImitationBackup()).eta == 1.0
    m = line_module(eta=0.3, eta_count="transition", backup=PaperBackup(0.6, "pair"))
    assert (m.eta, m.eta_count) == (0.6, "pair")  # the paper backup's own settings win


def test_the_csr_model_is_the_successor_model_entry_for_entry():
    # 6 states x 3 actions, 400 random transitions: many entries per pair, first seen in an
    # order unlike the pairs' order, so an unstable sort by pair would reorder successors
    m = BehaviorModule("b", (0,), Quantizer([0], [6], [6]), 3, untried="zero")
    rng = np.random.default_rng(4)
    for _ in range(400):
        s = int(rng.integers(5))  # state 5 is never left
        a = int(rng.integers(2)) if s == 4 else int(rng.integers(3))  # action 2 never from 4
        m.record(s, a, int(rng.integers(m.n_states)))
    c = m.model_csr()
    assert len(c["pairs"]) == 5 * 3 - 1
    seen = 0
    for pair, start in zip(c["pairs"], c["starts"], strict=True):
        dst, cnt, n_pair = m.successors(*divmod(int(pair), 3))
        stop = start + len(dst)
        np.testing.assert_array_equal(c["dst"][start:stop], dst)  # in the order first seen
        np.testing.assert_array_equal(c["cnt"][start:stop], cnt)
        np.testing.assert_array_equal(c["prob"][start:stop], cnt / n_pair)
        seen += len(dst)
    assert seen == m.stats()["successors"] == len(c["dst"])
    # untried actions: state 4 lacks action 2, state 5 was never left; the goal absorbs
    np.testing.assert_array_equal(c["has_untried"], [False] * 4 + [True, True, False])


def test_plan_without_warm_start_starts_from_zero():
    m = line_module(untried="zero")  # 0 -a0-> 1 -a0-> goal, nothing else tried
    m.record(0, 0, 1)
    m.record(1, 0, m.goal)
    # sweeps from V = 0: [0, 1, ..], then [0.9, 1, ..], then no change: three
    assert m.plan(warm_start=False) == 3
    np.testing.assert_allclose(m.V, [0.9, 1.0, 0.0, 0.0, 0.0])
    assert m.plan() == 1  # warm: already the fixed point
    assert m.plan(warm_start=False) == 3


def test_a_restored_module_keeps_counting_its_old_entries():
    m = line_module()
    for s, a, sn in [(0, 0, 1), (0, 0, 2), (1, 2, m.goal), (2, 1, 2), (3, 2, 0)]:
        m.record(s, a, sn)
    r = BehaviorModule.from_state_dict(m.state_dict())
    for mod in (m, r):  # each transition again: counted on its old entry, none added
        for s, a, sn in [(3, 2, 0), (0, 0, 2), (2, 1, 2), (1, 2, m.goal), (0, 0, 1)]:
            mod.record(s, a, sn)
    assert r.stats() == m.stats() == {"pairs": 4, "transitions": 10, "successors": 5,
                                      "self_loop_share": 0.2}
    src, act, dst, cnt = r.forward_model()
    np.testing.assert_array_equal(np.c_[src, act, dst, cnt],
                                  [[0, 0, 1, 2], [0, 0, 2, 2], [1, 2, 4, 2], [2, 1, 2, 2],
                                   [3, 2, 0, 2]])
    dst, cnt, n_pair = r.successors(0, 0)
    assert (dst.tolist(), cnt.tolist(), n_pair) == ([1, 2], [2, 2], 4)


def test_a_damaged_state_dict_is_refused():
    m = line_module()
    m.record(0, 0, 1)
    m.record(1, 1, 2)
    d = m.state_dict()
    with pytest.raises(ValueError):
        BehaviorModule.from_state_dict({**d, "dst": d["dst"][:1]})  # one successor missing
    with pytest.raises(KeyError):
        BehaviorModule.from_state_dict({k: v for k, v in d.items() if k != "count"})


def test_counting_an_old_transition_again_moves_the_planned_model():
    m = line_module(untried="zero")
    m.record(0, 0, 1)
    m.record(0, 0, m.goal)
    m.plan()
    np.testing.assert_allclose(m.model_csr()["prob"], [0.5, 0.5])
    assert m.V[0] == pytest.approx(0.5)  # half the time paid 1 at the goal, else V(1) = 0
    m.record(0, 0, m.goal)  # no new entry, only a count
    np.testing.assert_allclose(m.model_csr()["prob"], [1 / 3, 2 / 3])
    m.plan()
    assert m.V[0] == pytest.approx(2 / 3)


@pytest.mark.parametrize("kind", ["model_based", "q_learning", "dyna_q"])
def test_every_kind_checks_its_ranges_and_keeps_int_states(kind):
    from repro.learning.tabular import LEARNER_KINDS

    make = LEARNER_KINDS.get(kind)
    for gamma in (0.0, 1.0):  # both ends allowed
        assert make("b", (1,), Quantizer([0], [4], [4]), 3, gamma=gamma).gamma == gamma
    with pytest.raises(ValueError, match=r"^need 0 <= gamma <= 1, got 1\.5$"):
        make("b", (1,), Quantizer([0], [4], [4]), 3, gamma=1.5)
    with pytest.raises(ValueError, match=r"^var_index needs one position per quantizer variable$"):
        make("b", (0, 1), Quantizer([0], [4], [4]), 3)
    m = make("b", (1,), Quantizer([0], [4], [4]), 3)
    for arr in m.observed_chain:  # nothing observed yet: empty int arrays
        assert arr.dtype == np.int64 and arr.shape == (0,)
    x = np.array([[9.0, 0.5], [9.0, 3.9]])
    assert m.project(x, np.array([False, True])).dtype == np.int64
    for s, s_next in ((m.n_states, 0), (0, m.n_states)):  # one past the last state
        with pytest.raises(ValueError, match=r"^transition \(\d+, \d+\) -> \d+ out of range$"):
            m.record(s, 0, s_next)
    m.record(0, 1, 2)  # tried after one transition
    np.testing.assert_array_equal(m.tried(0), [False, True, False])


def test_v_o_of_one_observed_transition_and_at_the_modules_tol():
    m = line_module()
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([3, m.goal])])  # one pair: V^o(3) = R(goal)
    assert m.observed_value[3] == pytest.approx(1.0)
    # 0 stays once, then the goal: V^o(0) = 0.5 (0 + 0.9 V^o(0)) + 0.5 = 0.5 / 0.55 at the
    # default tol; a module with tol 0.5 stops after the first sweep from 0, at 0.5
    m.set_observed([np.array([0, 0, m.goal])])
    assert m.observed_value[0] == pytest.approx(0.5 / 0.55)
    coarse = line_module(tol=0.5)
    coarse.observe_reward(coarse.goal, 1.0)
    coarse.set_observed([np.array([0, 0, coarse.goal])])
    assert coarse.observed_value[0] == pytest.approx(0.5)


def test_greedy_takes_every_action_within_tie_tol():
    from repro.schema import TIE_TOL

    class Fixed(BehaviorModule):
        def q_values(self, s):
            return np.array([1.0, 1.0 - TIE_TOL, 0.5])

    m = Fixed("b", (1,), Quantizer([0], [4], [4]), 3)
    assert {m.greedy(0, np.random.default_rng(k)) for k in range(40)} == {0, 1}
