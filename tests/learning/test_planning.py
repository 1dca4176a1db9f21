"""Planning against independent methods: exact policy iteration, Sutton & Barto's gridworld,
dense value iteration on hand-built models, and values worked out by hand."""

import numpy as np
import pytest

from repro.learning import BehaviorModule, Quantizer, evaluate_chain, value_iteration
from repro.learning.planning import evaluate_chain_sparse


def random_mdp(rng, S=9, A=3, n_terminal=2, p_untried=0.25, p_end=0.0):
    """Random sparse MDP; terminal states and untried pairs have all-zero rows. With ``p_end``
    every tried pair ends in a terminal state with at least that probability."""
    P = np.zeros((A, S, S))
    terminal = rng.choice(S, n_terminal, replace=False)
    for a in range(A):
        for s in range(S):
            if s in terminal or rng.random() < p_untried:
                continue
            succ = rng.choice(S, 3, replace=False)
            p = rng.random(3) + 0.1
            P[a, s, succ] = (1 - p_end) * p / p.sum()
            P[a, s, rng.choice(terminal)] += p_end
    R = rng.uniform(-1, 1, S)
    return P, R


def policy_iteration(P, R, gamma):
    """Howard's policy iteration with exact linear solves (independent of value_iteration)."""
    A, S, _ = P.shape
    pi = np.zeros(S, dtype=int)
    for _ in range(1000):
        Ppi = P[pi, np.arange(S)]  # (S, S)
        V = np.linalg.solve(np.eye(S) - gamma * Ppi, Ppi @ R)
        Q = (P @ R + gamma * (P @ V)).T
        better = Q[np.arange(S), pi] < Q.max(axis=1) - 1e-12
        if not better.any():
            return V, Q
        pi = np.where(better, Q.argmax(axis=1), pi)
    raise AssertionError("policy iteration did not converge")


@pytest.mark.parametrize("seed", range(6))
def test_value_iteration_equals_policy_iteration(seed):
    P, R = random_mdp(np.random.default_rng(seed))
    V, Q = value_iteration(P, R, 0.9)
    V_pi, Q_pi = policy_iteration(P, R, 0.9)
    np.testing.assert_allclose(V, V_pi, atol=1e-8)
    np.testing.assert_allclose(Q, Q_pi, atol=1e-8)
    assert Q.shape == (9, 3)


@pytest.mark.parametrize("seed", range(3))
def test_value_iteration_undiscounted_absorbing(seed):
    P, R = random_mdp(np.random.default_rng(100 + seed), p_end=0.2)
    V, _ = value_iteration(P, R, 1.0)
    np.testing.assert_allclose(V, policy_iteration(P, R, 1.0)[0], atol=1e-7)


def test_value_iteration_warm_start_same_fixed_point():
    P, R = random_mdp(np.random.default_rng(7))
    V, _ = value_iteration(P, R, 0.9)
    V2, _ = value_iteration(P, R, 0.9, V0=np.full(9, 5.0))
    np.testing.assert_allclose(V, V2, atol=1e-8)


def test_evaluate_chain_sutton_barto_gridworld():
    # Sutton & Barto, Figure 4.1: 4x4 grid, corners 0 and 15 terminal, -1 per step,
    # equiprobable random policy, undiscounted. Every step arrives somewhere: R = -1 everywhere.
    S = 16
    P = np.zeros((S, S))
    for s in range(1, 15):
        r, c = divmod(s, 4)
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            rr, cc = r + dr, c + dc
            P[s, rr * 4 + cc if 0 <= rr < 4 and 0 <= cc < 4 else s] += 0.25
    V = evaluate_chain(P, -np.ones(S), 1.0)
    expected = [0, -14, -20, -22, -14, -18, -20, -20, -20, -20, -18, -14, -22, -20, -14, 0]
    np.testing.assert_allclose(V, expected, atol=1e-6)


def test_evaluate_chain_sparse_equals_linear_solve():
    rng = np.random.default_rng(3)
    S = 12
    src = rng.integers(0, 10, 40)  # states 10 and 11 are never left: terminal
    dst = rng.integers(0, S, 40)
    code, counts = np.unique(src * S + dst, return_counts=True)
    src, dst = code // S, code % S
    P = np.zeros((S, S))
    P[src, dst] = counts
    P /= np.maximum(P.sum(axis=1, keepdims=True), 1)
    R = rng.random(S)
    V = evaluate_chain_sparse(src, dst, counts, R, 0.9)
    np.testing.assert_allclose(V, np.linalg.solve(np.eye(S) - 0.9 * P, P @ R), atol=1e-8)


def random_module_and_dense(rng, untried):
    """A module fed random transitions, and the dense model built here from the same list."""
    q = Quantizer([0, 0], [1, 1], [3, 4])  # 12 bins + goal
    m = BehaviorModule("b", (0, 1), q, 3, gamma=0.9, untried=untried, tol=1e-12)
    S, A = m.n_states, 3
    counts = np.zeros((A, S, S))
    reward_sum, reward_n = np.zeros(S), np.zeros(S)
    for _ in range(150):
        s = int(rng.integers(0, 12))
        a = int(rng.integers(0, A if s % 4 else 1))  # states 0, 4, 8 try only action 0
        sn = int(rng.choice([m.goal, *rng.integers(0, 12, 3)]))
        r = 1.0 if sn == m.goal else float(rng.choice([0.0, 0.0, 0.3]))
        m.record(s, a, sn, r)
        counts[a, s, sn] += 1
        reward_sum[sn] += r
        reward_n[sn] += 1
    n = counts.sum(axis=2, keepdims=True)
    P = np.divide(counts, n, out=np.zeros_like(counts), where=n > 0)
    if untried == "self_loop":
        for a in range(A):
            for s in range(12):
                if n[a, s, 0] == 0:
                    P[a, s, s] = 1.0
    R = np.divide(reward_sum, reward_n, out=np.zeros(S), where=reward_n > 0)
    return m, P, R


@pytest.mark.parametrize("untried", ["zero", "self_loop"])
@pytest.mark.parametrize("seed", range(4))
def test_sparse_planner_matches_dense_value_iteration(seed, untried):
    m, P, R = random_module_and_dense(np.random.default_rng(seed), untried)
    m.plan()
    V, Q = value_iteration(P, R, 0.9, tol=1e-12)
    np.testing.assert_allclose(m.V, V, atol=1e-9)
    for s in range(12):
        np.testing.assert_allclose(m.q_values(s), Q[s], atol=1e-9)
    np.testing.assert_array_equal(m.q_values(m.goal), 0.0)


def test_warm_start_needs_fewer_sweeps_and_agrees_with_cold():
    m, _, _ = random_module_and_dense(np.random.default_rng(11), "self_loop")
    cold = m.plan(warm_start=False)
    V = m.V.copy()
    m.record(1, 0, 2)
    warm = m.plan()
    warm_V = m.V.copy()
    m.plan(warm_start=False)
    assert warm < cold
    np.testing.assert_allclose(warm_V, m.V, atol=1e-9)
    assert not np.allclose(V, m.V)  # the extra transition did change the model


def hand_module(eta_count, untried):
    """States 0..3 (+ goal 4). Own: (0, a0) -> 1 twice, (0, a0) -> 2 once, and (1, a1) -> 3
    once (a dead end: 3 has no value of any kind). Observed: 1 -> 2 -> goal, paid 1 at the goal; so
    V^o(2) = 1, V^o(1) = 0.9 with gamma = 0.9."""
    m = BehaviorModule("b", (0,), Quantizer([0], [4], [4]), 2, gamma=0.9, eta=0.9,
                       eta_count=eta_count, untried=untried, tol=1e-13)
    m.observe_reward(m.goal, 1.0)
    for sn in (1, 1, 2):
        m.record(0, 0, sn)
    m.record(1, 1, 3)
    m.set_observed([np.array([1, 2, m.goal])])
    return m


@pytest.mark.parametrize(
    "eta_count, untried, q00",
    [
        # P(1) = 2/3, P(2) = 1/3; V(1) = V(2) = 0 (nothing tried there, rule "zero").
        # transition: n = 2, 1  -> 0.9 * (2/3 * 0.81 * 0.9 + 1/3 * 0.9 * 1)
        ("transition", "zero", 0.9 * (2 / 3 * 0.729 + 1 / 3 * 0.9)),
        # pair: n = 3 for both  -> 0.9 * 0.729 * (2/3 * 0.9 + 1/3 * 1)
        ("pair", "zero", 0.9 * 0.729 * (2 / 3 * 0.9 + 1 / 3)),
        # state: n = own transitions from s': 1 from state 1, 0 from state 2
        ("state", "zero", 0.9 * (2 / 3 * 0.81 + 1 / 3)),
        # self_loop: V(1) = 0.9 V^o(1) = 0.81, V(2) = 0.9 > eta^n V^o there
        ("transition", "self_loop", 0.9 * (2 / 3 * 0.81 + 1 / 3 * 0.9)),
    ],
)
def test_planning_with_observed_value_by_hand(eta_count, untried, q00):
    m = hand_module(eta_count, untried)
    np.testing.assert_allclose(m.observed_value, [0, 0.9, 1.0, 0, 0], atol=1e-12)
    m.plan()
    q = m.q_values(0)
    np.testing.assert_allclose(q[0], q00, atol=1e-10)
    untried_q = 0.0 if untried == "zero" else 0.9 * max(m.V[0], 0.0)
    np.testing.assert_allclose(q[1], untried_q, atol=1e-10)
    np.testing.assert_allclose(m.V[0], max(q00, untried_q), atol=1e-10)
    assert m.V[m.goal] == 0.0


def test_without_observation_v_prime_is_v():
    # Same counts, V^o = 0: only the goal reward reaches state 0 through own experience.
    m = BehaviorModule("b", (0,), Quantizer([0], [3], [3]), 2, untried="zero", tol=1e-13)
    m.record(0, 0, 1)
    m.record(1, 1, m.goal)
    m.plan()
    np.testing.assert_allclose(m.V, [0.9, 1.0, 0.0, 0.0], atol=1e-12)


def test_chain_counts_by_hand():
    from repro.learning.planning import chain_counts

    # state 2 is the goal: the trajectory is cut after it; 0->1, 1->1, 1->2 once each, and
    # the second trajectory adds 0->1 again
    src, dst, cnt = chain_counts([[0, 1, 1, 2, 0], [0, 1]], n_states=3, goal=2)
    assert list(zip(src.tolist(), dst.tolist(), cnt.tolist())) == [(0, 1, 2), (1, 1, 1),
                                                                  (1, 2, 1)]
    src, dst, cnt = chain_counts([[0, 1, 1, 2, 0]], 3, 2, collapse_repeats=True)
    assert list(zip(src.tolist(), dst.tolist(), cnt.tolist())) == [(0, 1, 1), (1, 2, 1)]
    assert all(len(a) == 0 for a in chain_counts([[1]], 3, 2))
    with pytest.raises(ValueError):
        chain_counts([[0, 3]], 3, 2)


# -- where the sweeps stop ---------------------------------------------------------------------
# One state that stays put or ends with probability 1/2 each, paid 1 on staying, gamma = 1/2:
# V_{k+1} = 1/2 (1 + V_k / 2) from V_0 = 0 gives 1/2, 5/8, 21/32 (changes 1/2, 1/8, 1/32, all
# exact in binary), then 85/128; the fixed point is 2/3.
HALF_STAY_P = np.array([[0.5, 0.5], [0.0, 0.0]])
HALF_STAY_R = np.array([1.0, 0.0])


def test_the_chain_sweeps_stop_at_the_first_change_within_tol():
    assert evaluate_chain(HALF_STAY_P, HALF_STAY_R, 0.5, tol=1 / 32)[0] == 21 / 32
    assert evaluate_chain(HALF_STAY_P, HALF_STAY_R, 0.5, tol=1 / 64)[0] == 85 / 128
    V = evaluate_chain_sparse(np.array([0, 0]), np.array([0, 1]), np.array([3, 3]),
                              HALF_STAY_R, 0.5, tol=1 / 32)
    assert V.tolist() == [21 / 32, 0.0]


def test_value_iteration_stops_within_tol_and_starts_from_v0():
    P = HALF_STAY_P[None]  # one action
    # Sweeps until the change is 1/32 (V = 21/32), then Q is one more backup of that V.
    V, Q = value_iteration(P, HALF_STAY_R, 0.5, tol=1 / 32)
    assert V[0] == 85 / 128 and Q[0, 0] == 85 / 128
    # From V0 = 2/3, the fixed point: the first sweep changes nothing.
    V, _ = value_iteration(P, HALF_STAY_R, 0.5, tol=1e-3, V0=[2 / 3, 0.0])
    assert V[0] == pytest.approx(2 / 3, abs=1e-15)


def test_an_empty_model_has_empty_values():
    V, Q = value_iteration(np.zeros((2, 0, 0)), np.zeros(0), 0.9)
    assert V.shape == (0,) and Q.shape == (0, 2)
    assert evaluate_chain(np.zeros((0, 0)), np.zeros(0), 0.9).shape == (0,)


@pytest.mark.parametrize("untried", ["zero", "self_loop"])
def test_the_dense_model_is_the_counted_model_by_hand(untried):
    # A three-state chain: 0 and 1, then the goal (2). Own: (0, a0) -> 1 twice, -> goal once;
    # (1, a1) -> goal once. Untried: (0, a1) and (1, a0).
    m = BehaviorModule("b", (0,), Quantizer([0], [2], [2]), 2, gamma=0.9, untried=untried)
    for s, a, d in ((0, 0, 1), (0, 0, 1), (0, 0, m.goal), (1, 1, m.goal)):
        m.record(s, a, d)
    P, R = m.dense_model()
    expected = np.zeros((2, 3, 3))
    expected[0, 0, 1], expected[0, 0, 2], expected[1, 1, 2] = 2 / 3, 1 / 3, 1.0
    if untried == "self_loop":
        expected[1, 0, 0] = expected[0, 1, 1] = 1.0
    np.testing.assert_allclose(P, expected, atol=1e-15)
    np.testing.assert_array_equal(R, [0.0, 0.0, 1.0])
    # And value iteration on it is what the module plans.
    m.plan()
    np.testing.assert_allclose(value_iteration(P, R, 0.9)[0], m.V, atol=1e-9)
