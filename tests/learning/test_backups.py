"""Backups (how observation enters planning), checked against values worked out by hand."""

import numpy as np
import pytest

from repro.learning import BehaviorModule, Quantizer
from repro.learning.backups import (
    ImplicitImitationBackup,
    PaperBackup,
    dirichlet_mean_sd,
)


def chain_module(backup=None, untried="zero", n_actions=1):
    """States 0, 1 and the goal 2; gamma 0.9."""
    return BehaviorModule("b", (0,), Quantizer([0], [2], [2]), n_actions, gamma=0.9,
                          untried=untried, tol=1e-13, backup=backup)


def test_dirichlet_variance_by_hand():
    # Counts (3, 1) on values (1, 0): mean 3/4; E[v^2] = 3/4; Var = (3/4 - 9/16) / 5 = 3/80.
    mean, sd = dirichlet_mean_sd(np.array([0.75, 0.25]), np.array([1.0, 0.0]),
                                 np.array([0]), np.array([4.0]))
    np.testing.assert_allclose(mean, [0.75], atol=1e-15)
    np.testing.assert_allclose(sd, [np.sqrt(3 / 80)], atol=1e-15)
    # The same by the Dirichlet marginals and covariances: p1 ~ Beta(3, 1), Var p1 = 3/80.
    np.testing.assert_allclose(3 * 1 / (4**2 * 5), 3 / 80)


@pytest.mark.parametrize("c", [0.0, 1.0])
def test_augmented_backup_three_state_chain_fixed_point(c):
    # Own: (0, a0) -> 0 four times (state 0 is fully tried and stays); nothing from 1.
    # Mentor: 0 -> 0 -> 1 -> goal, paid 1 at the goal: P_m(0|0) = P_m(1|0) = 1/2, P_m(g|1) = 1.
    # V(1) = M(1) = R(g) + 0.9 V(g) = 1 (no own action tried at 1: the gate's right side is -inf).
    # V(0) = max(O, M) with O = 0.9 V(0), M = 1/2 (0.9 V(0)) + 1/2 (0 + 0.9 * 1):
    #   V(0) = 0.45 V(0) + 0.45  ->  V(0) = 9/11.
    # Gate at the fixed point: own sd = 0 (one successor), upper = 0.9 * 9/11 = 81/110;
    # mentor values 81/110 and 99/110, mean 90/110, sd = (9/110) / sqrt(3) = 0.0472:
    # lower = 0.8182 - c * 0.0472 > 0.7364 for c = 0 and c = 1.
    m = chain_module(ImplicitImitationBackup(c))
    for _ in range(4):
        m.record(0, 0, 0)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([0, 0, 1, m.goal])])
    m.plan()
    np.testing.assert_allclose(m.V, [9 / 11, 1.0, 0.0], atol=1e-11)
    np.testing.assert_allclose(m.q_values(0), [0.9 * 9 / 11], atol=1e-11)
    np.testing.assert_allclose(m.combined_value([0, 1, m.goal]), [9 / 11, 1.0, 1.0], atol=1e-11)
    assert list(m.backup.gate(m)) == [True, True, False]
    # The course's measure: both states with an observed chain (0 and 1) have the gate open.
    from repro.studies.mechanisms import successor_observation

    weight, decided = successor_observation(m)
    assert np.isnan(weight) and decided == 1.0


def test_augmented_backup_gate_closed_keeps_own_value():
    # As above with c = 2. At V(0) = 9/11 the lower bound 0.8182 - 2 * 0.0472 = 0.7237 is below
    # 0.7364; at V(0) = 0 (own value: a self-loop pays nothing) the mentor values are 0 and 0.9,
    # mean 0.45, sd 0.45 / sqrt(3) = 0.2598, lower -0.0696 < upper 0: the gate stays shut.
    m = chain_module(ImplicitImitationBackup(2.0))
    for _ in range(4):
        m.record(0, 0, 0)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([0, 0, 1, m.goal])])
    m.plan()
    np.testing.assert_allclose(m.V, [0.0, 1.0, 0.0], atol=1e-12)
    assert list(m.backup.gate(m)) == [False, True, False]


@pytest.mark.parametrize("k, opens", [(3, False), (4, True)])
def test_confidence_gate_switches_at_count_by_hand(k, opens):
    # Own: (0, a0) -> 1 once, paid 0.5 there; nothing tried from 1 (untried "zero": V(1) = 0).
    # So Q_o(0) = 0.5 exactly (one successor, sd 0): the own upper bound is 0.5.
    # Mentor from 0: to the goal k times (value 1), to 1 once (value 0.5); N = k + 1.
    #   mean = 1 - 0.5/(k+1);  Var = p q (1 - 0.5)^2 / (N + 1) = 0.25 k / ((k+1)^2 (k+2)).
    # Gate: mean - c sd > 0.5  <=>  0.5 k/(k+1) > c 0.5 sqrt(k/(k+2)) / (k+1)
    #   <=>  k > c sqrt(k/(k+2))  <=>  k (k+2) > c^2.
    # With c = 4: k = 3 gives 15 < 16 (shut), k = 4 gives 24 > 16 (open).
    m = chain_module(ImplicitImitationBackup(4.0))
    m.record(0, 0, 1, reward=0.5)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([0, m.goal])] * k + [np.array([0, 1])])
    m.plan()
    assert bool(m.backup.gate(m)[0]) is opens
    np.testing.assert_allclose(m.V[0], 1 - 0.5 / (k + 1) if opens else 0.5, atol=1e-12)


def test_implicit_imitation_self_loop_untried_reads_augmented_value():
    # Two actions, only a0 tried from 0 (-> 1, paid 0); mentor 1 -> goal. V(1) = 1 (mentor),
    # a1 untried under self_loop: R(0) + 0.9 V(0). V(0) = max(0.9 * 1, 0.9 V(0)) = 0.9.
    m = chain_module(ImplicitImitationBackup(1.0), untried="self_loop", n_actions=2)
    m.record(0, 0, 1)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([1, m.goal])])
    m.plan()
    np.testing.assert_allclose(m.V, [0.9, 1.0, 0.0], atol=1e-11)
    np.testing.assert_allclose(m.q_values(0), [0.9, 0.81], atol=1e-11)


def hand_module(backup=None, **kw):
    """The data of tests/learning/test_planning.py::hand_module: states 0..3 (+ goal 4); own
    (0, a0) -> 1 twice, -> 2 once, (1, a1) -> 3 once; observed 1 -> 2 -> goal."""
    m = BehaviorModule("b", (0,), Quantizer([0], [4], [4]), 2, gamma=0.9, untried="zero",
                       tol=1e-13, backup=backup, **kw)
    m.observe_reward(m.goal, 1.0)
    for sn in (1, 1, 2):
        m.record(0, 0, sn)
    m.record(1, 1, 3)
    m.set_observed([np.array([1, 2, m.goal])])
    return m


@pytest.mark.parametrize(
    "eta_count, q00",
    [("transition", 0.9 * (2 / 3 * 0.729 + 1 / 3 * 0.9)),
     ("pair", 0.9 * 0.729 * (2 / 3 * 0.9 + 1 / 3)),
     ("state", 0.9 * (2 / 3 * 0.81 + 1 / 3))],
)
def test_paper_backup_matches_hand_values_and_default(eta_count, q00):
    explicit = hand_module(PaperBackup(0.9, eta_count))
    default = hand_module(eta=0.9, eta_count=eta_count)
    for m in (explicit, default):
        m.plan()
        np.testing.assert_allclose(m.q_values(0)[0], q00, atol=1e-10)
    assert explicit.V.tobytes() == default.V.tobytes()
    assert (explicit.eta, explicit.eta_count) == (0.9, eta_count)


def test_state_dict_keeps_the_backup(tmp_path):
    m = hand_module(ImplicitImitationBackup(2.5))
    m.plan()
    np.savez(tmp_path / "m.npz", **m.state_dict())
    with np.load(tmp_path / "m.npz") as data:
        r = BehaviorModule.from_state_dict({k: data[k] for k in data.files})
    assert isinstance(r.backup, ImplicitImitationBackup) and r.backup.c == 2.5
    assert r.V.tobytes() == m.V.tobytes()
    r.plan()
    np.testing.assert_array_equal(r.V, m.V)
    # A file written before backups existed loads as the paper rule with its eta.
    old = {k: v for k, v in hand_module(eta=0.7, eta_count="pair").state_dict().items()
           if not k.startswith("backup_")}
    r = BehaviorModule.from_state_dict(old)
    assert isinstance(r.backup, PaperBackup)
    assert (r.backup.eta, r.backup.eta_count) == (0.7, "pair")


def test_successor_probs_by_hand():
    m = BehaviorModule("b", (0,), Quantizer([0], [4], [4]), 3, untried="self_loop")
    for sn in (1, 1, 2):
        m.record(0, 0, sn)
    m.record(0, 1, 0)
    # a0: 1 w.p. 2/3, 2 w.p. 1/3; a1: stays; a2 untried (self-loop under "self_loop").
    np.testing.assert_allclose(m.successor_probs(0, 1), [2 / 3, 0, 0])
    np.testing.assert_allclose(m.successor_probs(0, 2), [1 / 3, 0, 0])
    np.testing.assert_allclose(m.successor_probs(0, 0), [0, 1, 1])
    np.testing.assert_allclose(m.successor_probs(3, 3), [1, 1, 1])  # nothing tried at 3
    np.testing.assert_allclose(m.successor_probs(3, 2), [0, 0, 0])
    np.testing.assert_allclose(m.successor_probs(m.goal, m.goal), [1, 1, 1])  # absorbs
    np.testing.assert_allclose(m.successor_probs(m.goal, 0), [0, 0, 0])
    z = BehaviorModule("b", (0,), Quantizer([0], [4], [4]), 2, untried="zero")
    np.testing.assert_allclose(z.successor_probs(3, 3), [0, 0])


def test_bad_parameters():
    with pytest.raises(ValueError):
        ImplicitImitationBackup(-1.0)
    with pytest.raises(ValueError):
        PaperBackup(0.0)
    with pytest.raises(ValueError):
        PaperBackup(0.9, "sometimes")


@pytest.mark.parametrize("seed", [4, 8])
def test_gate_that_cycles_still_ends_planning(seed):
    # Random own models and mentor chains where testing the gate at each planned V alternates
    # (found by search). Planning must end with V the fixed point of the backup under the
    # gate it used, and with every state the test opens at that V open.
    rng = np.random.default_rng(seed)
    backup = ImplicitImitationBackup(float(rng.choice([0.5, 1, 2])))
    m = BehaviorModule("b", (0,), Quantizer([0], [60], [60]), 4, gamma=0.9, tol=1e-8,
                       backup=backup, untried=str(rng.choice(["zero", "self_loop"])))
    for _ in range(800):
        s, a = rng.integers(60), rng.integers(4)
        sn = m.goal if rng.random() < 0.03 else int(np.clip(s + rng.integers(-2, 3), 0, 59))
        m.record(s, a, sn)
    trajs = []
    for _ in range(10):
        s = rng.integers(60)
        t = [s]
        while s != m.goal and len(t) < 80:
            s = m.goal if (s > 50 and rng.random() < 0.3) else min(59, s + rng.integers(0, 3))
            t.append(s)
        trajs.append(np.array(t))
    m.set_observed(trajs)
    m.plan(warm_start=False)
    assert backup.last_rounds > 1
    used = backup.last_gate
    assert not np.any(backup.gate(m) & ~used)
    # One more backup with the used gate, written out by hand: max over own actions and
    # (where open) the mentor's chain value.
    R, V, g = m.reward_model, m.V, m.gamma
    src, dst, cnt = m.observed_chain
    for s in range(m.goal):
        q = m.q_values(s)
        best = q.max()
        if used[s]:
            sel = src == s
            best = max(best, np.dot(cnt[sel] / cnt[sel].sum(), R[dst[sel]] + g * V[dst[sel]]))
        assert abs(best - V[s]) < 1e-7


def test_successor_terms_and_the_share_observation_decides_by_hand():
    from repro.studies.mechanisms import successor_observation

    # Own: (0, a0) -> 1 three times and -> 0 once; (1, a0) -> 1 once. eta = 1/2, n = N[s,a,s'].
    # Observed chain 0 -> 1 -> goal paid 1: V^o = [0.9, 1, 0]. V set by hand to [0.5, 0.2, 0].
    m = chain_module(PaperBackup(eta=0.5))
    for _ in range(3):
        m.record(0, 0, 1)
    m.record(0, 0, 0)
    m.record(1, 0, 1)
    m.observe_reward(m.goal, 1.0)
    m.set_observed([np.array([0, 1, m.goal])])
    np.testing.assert_allclose(m.observed_value, [0.9, 1.0, 0.0])
    m.V = np.array([0.5, 0.2, 0.0])
    t = m.backup.successor_terms(m)
    got = sorted(zip(t["prob"], t["eta_n"], t["observed"], t["own"]))
    want = sorted([(0.75, 0.125, 1.0, 0.2), (0.25, 0.5, 0.9, 0.5), (1.0, 0.5, 1.0, 0.2)])
    np.testing.assert_allclose(got, want)
    # Decides: 0.125 * 1 < 0.2 no; 0.45 < 0.5 no; 0.5 > 0.2 yes -> 1 of the 2 units of pair
    # probability. eta^n over covered successors: (0.75/8 + 0.25/2 + 1/2) / 2 = 0.359375.
    weight, decided = successor_observation(m)
    assert weight == pytest.approx(0.359375) and decided == pytest.approx(0.5)
    # The same entries plan V: the backup of (1, a0) uses eta^n V^o(1) = 0.5 over V(1) = 0.2.
    np.testing.assert_allclose(m.q_values(1), [0.9 * 0.5])


def test_the_share_observation_decides_counts_ties_and_unobserved_successors_by_hand():
    # hand_module's entries, eta^n = 0.9^N[s,a,s']: (0,a0)->1 p 2/3, eta^n 0.81, V^o 0.9;
    # (0,a0)->2 p 1/3, eta^n 0.9, V^o 1; (1,a1)->3 p 1, eta^n 0.9, V^o 0. Planned V is 0 on
    # 1, 2 and 3 (rule zero: nothing pays there but the observed value in the backup of 0).
    m = hand_module(PaperBackup(0.9, "transition"))
    m.plan()
    np.testing.assert_allclose(m.V[1:4], 0.0, atol=1e-15)
    weight, decided = m.backup.observation_share(m)
    # eta^n over the entries with V^o > 0 only (3 has none): (2/3 0.81 + 1/3 0.9) / 1.
    assert weight == pytest.approx(0.84)
    # Observation decides where eta^n V^o > V strictly: entries to 1 and 2, not the tie 0 = 0
    # at 3: 1 of the 2 units of pair probability.
    assert decided == pytest.approx(0.5)


def test_the_share_observation_decides_on_one_entry_and_on_none():
    m = chain_module(PaperBackup(eta=0.5))
    assert all(np.isnan(m.backup.observation_share(m)))  # an empty model
    m.record(0, 0, 1)  # one entry, probability 1, and nothing observed: V^o = 0 there
    weight, decided = m.backup.observation_share(m)
    assert np.isnan(weight) and decided == 0.0
