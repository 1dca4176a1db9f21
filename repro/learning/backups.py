"""How observation enters planning: one strategy object per rule, held by a ``BehaviorModule``.

A backup plans the module's ``V`` from its own forward model, its reward model and what it
observed, gives the greedy ``Q(s, .)`` and the value recognition reads. Two rules:

- ``PaperBackup``: Takahashi, Tamura & Asada, section II-D
  (docs/method.md#the-switch-rule-and-etan),
  ``V'(s') = max(V(s'), eta^n V^o(s'))`` inside the own backup.
- ``ImplicitImitationBackup``: Price & Boutilier, "Accelerating Reinforcement Learning through
  Implicit Imitation", JAIR 19 (2003), 569-629, section 4 (augmented Bellman backup with
  confidence testing); first in Price & Boutilier, "Implicit Imitation in Multiagent
  Reinforcement Learning", ICML 1999, 325-334.

Reward is paid on arrival throughout (``repro.learning.planning``).
"""

from __future__ import annotations

import numpy as np

from repro.learning.planning import MAX_SWEEPS, segment_starts
from repro.registry import Registry
from repro.schema import TIE_TOL

# How observation enters a model-based module's planning; a saved module records its
# backup's name here and its constructor's arguments (``params()``).
BACKUPS = Registry("backup")
ETA_COUNTS = ("transition", "pair", "state")
MAX_GATE_ROUNDS = 5


def q_row(module, s: int, staying, successor_value) -> np.ndarray:
    """(A,) ``Q(s, a) = sum_s' P(s'|s,a) [R(s') + gamma v(s')]`` over the counted successors
    of every tried pair, ``v = successor_value(dst, cnt, n_pair)`` ((k,) arrays of a pair's
    successors, their counts and the pair's count); an untried pair by the module's
    ``untried`` rule: 0, or ``R(s) + gamma * staying()`` (the pair modelled as staying in
    ``s``). Zeros at the goal state."""
    q = np.zeros(module.n_actions)
    if s == module.goal:
        return q
    R, g = module.reward_model, module.gamma
    untried_q = 0.0 if module.untried == "zero" else R[s] + g * staying()
    for a in range(module.n_actions):
        succ = module.successors(s, a)
        if succ is None:
            q[a] = untried_q
            continue
        dst, cnt, n_pair = succ
        q[a] = np.dot(cnt / n_pair, R[dst] + g * successor_value(dst, cnt, n_pair))
    return q


@BACKUPS.register("paper")
class PaperBackup:
    """The paper's rule: ``Q(s,a) = sum_s' P(s'|s,a) [R(s') + gamma V'(s')]`` with
    ``V'(s') = max(V(s'), eta^n V^o(s'))``.

    Args:
        eta: base of the observation weight ``eta^n`` (``0 < eta <= 1``).
        eta_count: what ``n`` counts for a successor ``s'`` of ``(s, a)``: ``"transition"``
            ``N[s,a,s']``, ``"pair"`` ``N[s,a]``, ``"state"`` own transitions from ``s'``.

    Untried pairs follow the module's ``untried`` rule: ``"zero"``, or ``"self_loop"``
    ``R(s) + gamma * max(V(s), V^o(s))``.
    """

    def __init__(self, eta: float = 0.9, eta_count: str = "transition"):
        if eta_count not in ETA_COUNTS:
            raise ValueError(f"eta_count must be one of {ETA_COUNTS}, got {eta_count!r}")
        if not 0.0 < eta <= 1.0:
            raise ValueError("need 0 < eta <= 1")
        self.eta = float(eta)
        self.eta_count = eta_count

    def params(self) -> dict:
        """The constructor's keyword arguments."""
        return {"eta": self.eta, "eta_count": self.eta_count}

    def _discount(self, module, dst, cnt, pair_n) -> np.ndarray:
        """``eta^n`` for successors ``dst`` given their transition and pair counts."""
        if self.eta_count == "transition":
            n = cnt
        elif self.eta_count == "pair":
            n = pair_n
        else:
            n = module.state_counts[dst]
        return self.eta ** np.asarray(n, dtype=float)

    def _successor_weights(self, module, dst, cnt, pair_n) -> np.ndarray:
        """``eta^n V^o(s')`` for successors ``dst`` given their transition and pair counts."""
        return self._discount(module, dst, cnt, pair_n) * module.observed_value[dst]

    def successor_terms(self, module) -> dict[str, np.ndarray]:
        """The two sides of the rule's max at every successor entry ``(s, a, s')`` of the
        visited pairs, as the next plan sees them: ``prob`` (K,) the entry's ``P(s'|s,a)``,
        ``eta_n`` (K,) the weight ``eta^n``, ``observed`` (K,) ``V^o(s')`` and ``own`` (K,)
        ``V(s')``. The observed value decides an entry's backup where
        ``eta_n * observed > own``."""
        c = module.model_csr()
        dst = c["dst"]
        return {"prob": c["prob"], "eta_n": self._discount(module, dst, c["cnt"], c["pair_n"]),
                "observed": module.observed_value[dst].astype(float), "own": module.V[dst]}

    def observation_share(self, module) -> tuple[float, float]:
        """What observation does in this module's next plan, weighing each successor entry by
        ``P(s'|s,a)`` as the backup does (every visited pair counts once): (the mean ``eta^n``
        over the entries whose ``V^o(s')`` is positive, the share of the backed-up probability
        where ``eta^n V^o(s')`` exceeds ``V(s')``, i.e. where the observed value decides);
        (nan, nan) for an empty model."""
        t = self.successor_terms(module)
        p = t["prob"]
        if not p.sum() > 0:
            return float("nan"), float("nan")
        covered = t["observed"] > 0
        weight = (float(np.sum(p[covered] * t["eta_n"][covered]) / np.sum(p[covered]))
                  if covered.any() else float("nan"))
        decided = float(np.sum(p[t["eta_n"] * t["observed"] > t["own"]]) / np.sum(p))
        return weight, decided

    def plan(self, module, warm_start: bool = True) -> int:
        """Value iteration on ``V'`` over the visited pairs until no value moves by more than
        ``module.tol``; sets ``module.V``. Returns the number of sweeps."""
        c = module.model_csr()
        R, Vo, g = module.reward_model, module.observed_value, module.gamma
        dst, prob, starts = c["dst"], c["prob"], c["starts"]
        w = self._successor_weights(module, dst, c["cnt"], c["pair_n"])  # (K,)
        pr = prob * R[dst]  # (K,)
        gp = g * prob
        has_untried, states, state_starts = c["has_untried"], c["states"], c["state_starts"]
        V = module.V.copy() if warm_start else np.zeros(module.n_states)
        zero_base = np.where(has_untried, 0.0, -np.inf)
        sweeps = 0
        for sweeps in range(1, MAX_SWEEPS + 1):  # noqa: B007 - the count is returned
            if module.untried == "zero":
                new = zero_base.copy()
            else:
                new = np.where(has_untried, R + g * np.maximum(V, Vo), -np.inf)
            if len(dst):
                q = np.add.reduceat(pr + gp * np.maximum(V[dst], w), starts)  # (M,)
                new[states] = np.maximum(new[states], np.maximum.reduceat(q, state_starts))
            new[module.goal] = 0.0
            delta = np.max(np.abs(new - V))
            V = new
            if delta <= module.tol:
                break
        module.V = V
        return sweeps

    def q_values(self, module, s: int) -> np.ndarray:
        """(A,) ``Q(s, .)`` from ``module.V``; zeros at the goal state."""
        V, Vo = module.V, module.observed_value
        s = int(s)
        return q_row(module, s, lambda: max(V[s], Vo[s]), lambda dst, cnt, n_pair: np.maximum(
            V[dst], self._successor_weights(module, dst, cnt, n_pair)))

    def recognition_values(self, module, states) -> np.ndarray:
        """(T,) ``max(V(s), eta^n V^o(s))``, n = own transitions from ``s``; ``R(goal)`` at
        the goal state (the demonstrator is being paid there; docs/method.md#recognition)."""
        s = np.asarray(states, dtype=np.int64)
        weight = self.eta ** module.state_counts[s].astype(float)
        v = np.maximum(module.V[s], weight * module.observed_value[s])
        return np.where(s == module.goal, module.reward_model[module.goal], v)


def dirichlet_mean_sd(prob: np.ndarray, values: np.ndarray, starts: np.ndarray,
                      totals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard deviation of ``sum_t p_t v_t`` for ``p ~ Dirichlet(n_t)``, per row.

    Under ``Dirichlet(n_1..n_k)`` with ``N = sum n_t`` and ``v`` fixed, the mean is
    ``sum n_t v_t / N`` and ``Var = (sum n_t v_t^2 / N - (sum n_t v_t / N)^2) / (N + 1)``
    (the covariances ``-n_s n_t / (N^2 (N+1))`` included).

    Args:
        prob: (K,) ``n_t / N`` of each counted successor, rows contiguous.
        values: (K,) ``v_t`` of each successor.
        starts: (M,) first entry of each row.
        totals: (M,) ``N`` of each row.

    Returns:
        mean, sd: each (M,).
    """
    mean = np.add.reduceat(prob * values, starts)
    second = np.add.reduceat(prob * values * values, starts)
    var = np.maximum(second - mean * mean, 0.0) / (totals + 1.0)
    return mean, np.sqrt(var)


@BACKUPS.register("implicit_imitation")
class ImplicitImitationBackup:
    """Price & Boutilier's augmented Bellman backup with confidence testing (JAIR 2003, sec. 4).

    With the demonstrator's ("mentor's") observed chain ``P_m(t|s)`` (the module's attributed
    observation history in its own states: the counts ``set_observed`` builds) and reward on
    arrival::

        O(s) = max_a Q_o(s,a),   Q_o(s,a) = sum_t P_o(t|s,a) [R(t) + gamma V(t)]
        M(s) = sum_t P_m(t|s) [R(t) + gamma V(t)]
        V(s) = max(O(s), M(s))   where the gate holds at s, else O(s);  V(goal) = 0.

    The gate (their confidence test, as implemented here): with ``sd`` the standard deviation
    of the backed-up value under the Dirichlet posterior of the counts (``v`` held fixed at the
    current ``R + gamma V``; see ``dirichlet_mean_sd``),

        M(s) - c * sd_m(s)  >  Q_o(s,a*) + c * sd_o(s,a*),

    ``a*`` the own greedy action among the *tried* ones (ties within ``TIE_TOL``: the largest
    upper bound among them). Where no own action was tried the right side is ``-inf``: the
    mentor term enters wherever the mentor was seen, which is the method's point (information
    about unvisited parts of the state space). The test is re-evaluated at the planned ``V``
    until it agrees with the gate that ``V`` was planned with (see ``plan``).

    Where this follows P&B: the augmented max of the own action backups and the mentor's
    state-chain backup (their homogeneous-action case, mentor actions unobserved); mentor
    influence suppressed unless its lower bound beats the own upper bound, bounds being mean
    -/+ ``c`` standard deviations of the model-based estimate from Dirichlet counts.
    Where it departs, or may depart (the stored copies of the JAIR paper reachable here, e.g.
    studylib.net doc 13737171 and koineu.com's copy of arXiv 1106.0681, give only its opening
    pages, and the ICML 1999 paper only its abstract, so section 4 could not be checked line by
    line; the points below on their side are from the paper as remembered):

    - the variance is the exact one of ``sum_t p_t v_t`` under ``Dirichlet(n_t)`` (covariances
      included); P&B, as remembered, combine the per-successor variances as if the
      probabilities were independent (``Var(sum c_t X_t) = sum c_t^2 Var X_t``), which drops
      the negative covariances and gives a larger ``sd``, and justify ``c`` by a Chebyshev
      bound;
    - a Dirichlet over only the *seen* successors and no prior pseudo-counts, so one seen
      successor gives ``sd = 0``;
    - value iteration to convergence after every episode instead of prioritized sweeping;
    - reward on arrival (``R(t)`` inside the sums) instead of ``R(s)`` outside;
    - untried own pairs follow the module's ``untried`` rule (``zero``, or ``self_loop``
      ``R(s) + gamma V(s)``) and take no part in the gate.

    The greedy action is ``argmax_a Q_o(s,a)`` with the augmented ``V`` (``q_values``);
    recognition reads the augmented ``V`` (``R(goal)`` at the goal).

    Args:
        c: confidence multiplier (``c >= 0``; 0 turns the gate into a plain comparison of
            means).
    """

    def __init__(self, c: float = 1.0):
        if not c >= 0.0:
            raise ValueError("need c >= 0")
        self.c = float(c)

    def params(self) -> dict:
        """The constructor's keyword arguments."""
        return {"c": self.c}

    @staticmethod
    def _mentor_csr(module) -> dict:
        src, dst, cnt = module.observed_chain
        order = np.argsort(src, kind="stable")
        src, dst, cnt = src[order], dst[order], cnt[order].astype(float)
        starts = segment_starts(src)
        totals = np.add.reduceat(cnt, starts) if len(src) else np.zeros(0)
        lengths = np.diff(np.r_[starts, len(src)])
        return dict(rows=src[starts], dst=dst, starts=starts, totals=totals,
                    prob=cnt / np.repeat(totals, lengths))

    def _sweep(self, module, c: dict, mc: dict, V: np.ndarray,
               fixed_gate: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """One augmented backup of ``V``; returns (new V, (n_states,) bool gate). With
        ``fixed_gate`` that gate is used instead of testing at ``V``."""
        R, g, goal = module.reward_model, module.gamma, module.goal
        target = R + g * V  # (S,) value of arriving in each state
        if module.untried == "zero":
            new = np.where(c["has_untried"], 0.0, -np.inf)
        else:
            new = np.where(c["has_untried"], target, -np.inf)
        upper = np.full(module.n_states, -np.inf)
        if len(c["dst"]):
            q, sd = dirichlet_mean_sd(c["prob"], target[c["dst"]], c["starts"],
                                      c["pair_n"][c["starts"]])
            best = np.maximum.reduceat(q, c["state_starts"])  # (n visited states,)
            states = c["states"]
            new[states] = np.maximum(new[states], best)
            if fixed_gate is None:
                lengths = np.diff(np.r_[c["state_starts"], len(q)])
                is_best = q >= np.repeat(best, lengths) - TIE_TOL
                upper[states] = np.maximum.reduceat(np.where(is_best, q + self.c * sd, -np.inf),
                                                    c["state_starts"])
        gate = np.zeros(module.n_states, dtype=bool)
        if len(mc["dst"]):
            m, sd_m = dirichlet_mean_sd(mc["prob"], target[mc["dst"]], mc["starts"],
                                        mc["totals"])
            rows = mc["rows"]
            if fixed_gate is None:
                gate[rows] = m - self.c * sd_m > upper[rows]
            else:
                gate = fixed_gate.copy()
            open_ = gate[rows]
            new[rows] = np.where(open_, np.maximum(new[rows], m), new[rows])
        new[goal] = 0.0
        gate[goal] = False
        return new, gate

    def plan(self, module, warm_start: bool = True) -> int:
        """Plan ``module.V`` by the augmented backup; returns the number of sweeps.

        The gate depends on ``V`` and, tested in every sweep, can cycle. So planning runs in
        rounds: test the gate at the current ``V``, then iterate the backup with that gate
        fixed (a ``gamma``-contraction) until no value moves by more than ``module.tol``;
        stop when the gate tested at the result is the gate used (a self-consistent fixed
        point). From round ``MAX_GATE_ROUNDS`` on, the gate may only open (it becomes the
        union of the old gate and the tested one), so planning stops at the latest after
        ``n_states`` more rounds, where every state the test opens is open.
        """
        c = module.model_csr()
        mc = self._mentor_csr(module)
        V = module.V.copy() if warm_start else np.zeros(module.n_states)
        total = 0
        gate = self._sweep(module, c, mc, V)[1]
        rounds = 0
        while True:
            rounds += 1
            for _ in range(MAX_SWEEPS):
                new, _ = self._sweep(module, c, mc, V, fixed_gate=gate)
                total += 1
                delta = np.max(np.abs(new - V))
                V = new
                if delta <= module.tol:
                    break
            tested = self._sweep(module, c, mc, V)[1]
            if rounds >= MAX_GATE_ROUNDS:
                # Only opening from here on: the gate grows or planning stops, so at most
                # n_states more rounds.
                tested = tested | gate
            if np.array_equal(tested, gate):
                break
            gate = tested
        module.V = V
        self.last_rounds, self.last_gate = rounds, gate  # diagnostics of the last plan
        return total

    def gate(self, module) -> np.ndarray:
        """(n_states,) bool: where the mentor term passes the confidence test at the current
        ``V`` (for diagnostics and tests)."""
        return self._sweep(module, module.model_csr(), self._mentor_csr(module), module.V)[1]

    def observation_share(self, module) -> tuple[float, float]:
        """What observation does in this module's values: (nan, as this rule has no
        ``eta^n``; the share of the states with an observed chain, the goal aside, where the
        confidence gate lets the mentor term set the value); (nan, nan) with no chain."""
        mentored = np.unique(module.observed_chain[0])
        mentored = mentored[mentored != module.goal]
        if not len(mentored):
            return float("nan"), float("nan")
        return float("nan"), float(np.mean(self.gate(module)[mentored]))

    def q_values(self, module, s: int) -> np.ndarray:
        """(A,) own ``Q_o(s, .)`` with the augmented ``V``; untried pairs by the module's
        ``untried`` rule; zeros at the goal state."""
        V = module.V
        s = int(s)
        return q_row(module, s, lambda: V[s], lambda dst, cnt, n_pair: V[dst])

    def recognition_values(self, module, states) -> np.ndarray:
        """(T,) the augmented ``V(s)``; ``R(goal)`` at the goal state."""
        s = np.asarray(states, dtype=np.int64)
        return np.where(s == module.goal, module.reward_model[module.goal], module.V[s])
