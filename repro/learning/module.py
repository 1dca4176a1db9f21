"""One behavior module: quantizer, forward model, reward model, planner and the observed value.

Follows Takahashi, Tamura & Asada, section II-A (model-based learning), II-C (the value read
for recognition) and II-D (``V^o`` and ``V'``), with docs/method.md settling what the paper
leaves open: the extra absorbing goal state, the transition count behind ``eta^n`` and the value
of a pair the learner has never tried.

Storage is sparse. Each counted transition ``(s, a) -> s'`` is one *entry* in flat, growing
arrays (insertion order), found through a dict keyed by ``(s*A + a)*S + s'``; each visited pair
keeps its list of entries (its successors). ``plan()`` sorts the entries by pair once per change
of the model into CSR form (pair -> successors, probabilities, counts) and then sweeps with
``numpy.add.reduceat``/``numpy.maximum.reduceat``, so a sweep costs O(entries + S).
"""

from __future__ import annotations

import json

import numpy as np

from repro.learning.backups import ETA_COUNTS, TIE_TOL, PaperBackup, make_backup
from repro.learning.planning import chain_counts, evaluate_chain_sparse, segment_starts
from repro.learning.quantizer import Quantizer

__all__ = ["ETA_COUNTS", "TIE_TOL", "UNTRIED_RULES", "BehaviorModule"]

UNTRIED_RULES = ("self_loop", "zero")


class BehaviorModule:
    """A module for one behavior, learning off-policy from every own transition of the world.

    Args:
        name: the behavior's name.
        var_index: positions of this module's variables in the world's state-variable vector.
        quantizer: bins of those variables; states ``0 .. quantizer.n_states - 1``.
        n_actions: A, the number of actions.
        gamma: discount.
        eta: base of the observation weight ``eta^n`` (``0 < eta <= 1``).
        eta_count: what ``n`` counts for a successor ``s'`` of ``(s, a)``: ``"transition"``
            ``N[s,a,s']``, ``"pair"`` ``N[s,a]``, ``"state"`` own transitions from ``s'``.
        untried: ``Q`` of a never-tried pair: ``"zero"``, or ``"self_loop"``
            ``R(s) + gamma * max(V(s), V^o(s))`` (the pair modelled as staying in ``s``, n = 0).
        tol: planning stops when no value changes by more than ``tol`` in a sweep.
        backup: how observation enters planning (``repro.learning.backups``); by default
            ``PaperBackup(eta, eta_count)``, the paper's rule.

    Attributes:
        goal: index of the extra absorbing goal state (``quantizer.n_states``).
        n_states: ``quantizer.n_states + 1``.
        V: (n_states,) own value, ``V[goal] = 0``.
        observed_value: (n_states,) ``V^o``, zeros until ``set_observed``.
    """

    def __init__(
        self,
        name: str,
        var_index: tuple[int, ...],
        quantizer: Quantizer,
        n_actions: int,
        *,
        gamma: float = 0.9,
        eta: float = 0.9,
        eta_count: str = "transition",
        untried: str = "self_loop",
        tol: float = 1e-8,
        backup=None,
    ):
        if backup is None:
            backup = PaperBackup(eta, eta_count)
        elif isinstance(backup, PaperBackup):
            eta, eta_count = backup.eta, backup.eta_count
        if untried not in UNTRIED_RULES:
            raise ValueError(f"untried must be one of {UNTRIED_RULES}, got {untried!r}")
        if not 0.0 <= gamma <= 1.0 or not 0.0 < eta <= 1.0:
            raise ValueError("need 0 <= gamma <= 1 and 0 < eta <= 1")
        if len(var_index) != quantizer.n_vars:
            raise ValueError("var_index needs one position per quantizer variable")
        self.name = str(name)
        self.var_index = tuple(int(i) for i in var_index)
        self.quantizer = quantizer
        self.n_actions = int(n_actions)
        self.gamma = float(gamma)
        self.eta = float(eta)
        self.eta_count = eta_count
        self.untried = untried
        self.tol = float(tol)
        self.backup = backup
        self.goal = quantizer.n_states
        self.n_states = quantizer.n_states + 1

        S, A = self.n_states, self.n_actions
        self._entry: dict[int, int] = {}
        self._succ: dict[int, list[int]] = {}
        self._k = 0
        self._src = np.zeros(64, dtype=np.int64)
        self._act = np.zeros(64, dtype=np.int64)
        self._dst = np.zeros(64, dtype=np.int64)
        self._cnt = np.zeros(64, dtype=np.int64)
        self._pair_n = np.zeros(S * A, dtype=np.int64)
        self._from_n = np.zeros(S, dtype=np.int64)
        self._r_sum = np.zeros(S)
        self._r_n = np.zeros(S)
        self._total = 0
        self._self_loops = 0
        self._obs = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        self._R: np.ndarray | None = None
        self._csr: dict | None = None
        self._counts_dirty = True
        self.V = np.zeros(S)
        self.observed_value = np.zeros(S)

    # ------------------------------------------------------------------ models
    @property
    def reward_model(self) -> np.ndarray:
        """(n_states,) ``R(s)``: mean reward observed on arriving in ``s`` (0 where never seen)."""
        if self._R is None:
            self._R = np.divide(self._r_sum, self._r_n, out=np.zeros(self.n_states),
                                where=self._r_n > 0)
        return self._R

    def forward_model(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The counted own transitions: ``src, action, dst, count``, each (K,), K distinct."""
        k = self._k
        return (self._src[:k].copy(), self._act[:k].copy(), self._dst[:k].copy(),
                self._cnt[:k].copy())

    def project_one(self, state_vars) -> int:
        """This module's (non-goal) state of one full state-variable vector, a tuple or
        (n_vars,) array of floats: ``project(state_vars, False)`` for one point, faster."""
        return self.quantizer.index_at(state_vars, self.var_index)

    def project(self, state_vars, goal_flag) -> int | np.ndarray:
        """This module's state of full state-variable vectors.

        Args:
            state_vars: (n_vars,) or (T, n_vars), the world's full vector(s).
            goal_flag: bool, or (T,) bools: whether this module's goal predicate holds.

        Returns:
            int, or (T,) int64: the bin index, or ``goal`` where the flag holds.
        """
        x = np.asarray(state_vars, dtype=float)
        if x.ndim == 1:
            if bool(goal_flag):
                return self.goal
            return self.quantizer.index_one([float(x[i]) for i in self.var_index])
        idx = self.quantizer.index(x[..., list(self.var_index)])
        flag = np.asarray(goal_flag, dtype=bool)
        return np.where(flag, self.goal, idx).astype(np.int64)

    def record(self, s: int, a: int, s_next: int, reward: float | None = None) -> None:
        """Count one own transition ``(s, a) -> s_next`` and the reward paid on arrival.

        ``reward`` defaults to 1 on arrival at the goal state, else 0. A step that began in the
        goal state is not recorded (docs/method.md#the-absorbing-goal-state: the goal already held).
        """
        s, a, s_next = int(s), int(a), int(s_next)
        if s == self.goal:
            return
        if not (0 <= s < self.n_states and 0 <= s_next < self.n_states
                and 0 <= a < self.n_actions):
            raise ValueError(f"transition ({s}, {a}) -> {s_next} out of range")
        if reward is None:
            reward = 1.0 if s_next == self.goal else 0.0
        pair = s * self.n_actions + a
        code = pair * self.n_states + s_next
        i = self._entry.get(code)
        if i is None:
            i = self._k
            if i == len(self._src):
                for attr in ("_src", "_act", "_dst", "_cnt"):
                    arr = getattr(self, attr)
                    setattr(self, attr, np.concatenate([arr, np.zeros_like(arr)]))
            self._src[i], self._act[i], self._dst[i] = s, a, s_next
            self._entry[code] = i
            self._succ.setdefault(pair, []).append(i)
            self._k += 1
            self._csr = None
        self._cnt[i] += 1
        self._pair_n[pair] += 1
        self._from_n[s] += 1
        self._total += 1
        self._self_loops += s_next == s
        self._counts_dirty = True
        self.observe_reward(s_next, reward)

    def observe_reward(self, s_next: int, reward: float) -> None:
        """Update only the reward model with a reward paid on arrival in ``s_next`` (paper §II-D;
        docs/method.md#rewards-enter-at-once)."""
        self._r_sum[int(s_next)] += float(reward)
        self._r_n[int(s_next)] += 1.0
        self._R = None

    # ------------------------------------------------------------------ planning
    def _build(self) -> dict:
        """CSR form of the forward model, rebuilt only when entries were added or counted."""
        if self._csr is None:
            k = self._k
            pair = self._src[:k] * self.n_actions + self._act[:k]
            order = np.argsort(pair, kind="stable")
            pair = pair[order]
            starts = segment_starts(pair)
            pairs = pair[starts]
            lengths = np.diff(np.r_[starts, k])
            pair_state = pairs // self.n_actions
            state_starts = segment_starts(pair_state)
            states = pair_state[state_starts]
            full = np.zeros(self.n_states, dtype=bool)
            full[states] = np.diff(np.r_[state_starts, len(pairs)]) == self.n_actions
            has_untried = ~full
            has_untried[self.goal] = False
            self._csr = dict(order=order, dst=self._dst[:k][order], starts=starts, pairs=pairs,
                             lengths=lengths, state_starts=state_starts, states=states,
                             has_untried=has_untried)
            self._counts_dirty = True
        c = self._csr
        if self._counts_dirty:
            cnt = self._cnt[: self._k][c["order"]].astype(float)
            pair_n = np.repeat(self._pair_n[c["pairs"]], c["lengths"]).astype(float)
            c["cnt"], c["pair_n"], c["prob"] = cnt, pair_n, cnt / pair_n
            self._counts_dirty = False
        return c

    def model_csr(self) -> dict:
        """The forward model in CSR form, for backups: ``dst``, ``prob``, ``cnt``, ``pair_n``
        (K,) per counted successor, grouped by pair; ``starts``, ``pairs`` (M,) per visited
        pair; ``state_starts``, ``states`` per visited state; ``has_untried`` (n_states,).
        Read-only."""
        return self._build()

    def successors(self, s: int, a: int):
        """``(dst, cnt, n_pair)`` of the pair ``(s, a)``: (k,) successor states, (k,) their
        counts and the pair's count; ``None`` if the pair was never tried."""
        pair = int(s) * self.n_actions + int(a)
        idx = self._succ.get(pair)
        if idx is None:
            return None
        return self._dst[idx], self._cnt[idx], self._pair_n[pair]

    @property
    def state_counts(self) -> np.ndarray:
        """(n_states,) own transitions recorded from each state. Read-only."""
        return self._from_n

    @property
    def observed_chain(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The attributed observed chain ``src, dst, count`` (each (K,), distinct pairs), as
        ``set_observed`` built it. Read-only."""
        return self._obs

    def plan(self, warm_start: bool = True) -> int:
        """Plan ``V`` with the module's backup (paper rule: value iteration on ``V'``, paper
        eq. 7) over the visited pairs, until no value moves by more than ``tol``. Starts from
        the last ``V`` unless ``warm_start`` is False.

        Returns the number of sweeps.
        """
        return self.backup.plan(self, warm_start)

    def q_values(self, s: int) -> np.ndarray:
        """(A,) ``Q(s, .)`` from the current ``V`` by the module's backup, untried pairs by the
        ``untried`` rule; zeros at the goal state."""
        return self.backup.q_values(self, s)

    def successor_probs(self, s: int, s_next: int) -> np.ndarray:
        """(A,) ``P(s_next | s, a)`` for every action from the own counts: 0 where never seen;
        for untried pairs under ``self_loop`` 1.0 where ``s_next == s`` (the pair modelled as
        staying); at the goal state 1.0 for every action where ``s_next`` is the goal (it
        absorbs), else 0."""
        s, s_next = int(s), int(s_next)
        p = np.zeros(self.n_actions)
        if s == self.goal:
            p[:] = float(s_next == self.goal)
            return p
        for a in range(self.n_actions):
            succ = self.successors(s, a)
            if succ is None:
                p[a] = float(self.untried == "self_loop" and s_next == s)
                continue
            dst, cnt, n_pair = succ
            p[a] = float(cnt[dst == s_next].sum()) / float(n_pair)
        return p

    def tried(self, s: int) -> np.ndarray:
        """(A,) bool: which actions the learner has taken from ``s`` (none at the goal)."""
        s = int(s)
        return self._pair_n[s * self.n_actions : (s + 1) * self.n_actions] > 0

    def greedy(self, s: int, rng: np.random.Generator) -> int:
        """An action of maximal ``Q(s, .)``; ties (within ``TIE_TOL``) broken uniformly by
        ``rng``."""
        q = self.q_values(s)
        best = np.flatnonzero(q >= q.max() - TIE_TOL)
        return int(best[rng.integers(len(best))])

    def epsilon_greedy(self, s: int, epsilon: float, rng: np.random.Generator) -> int:
        """With probability ``epsilon`` a uniformly random action, else ``greedy``."""
        if rng.random() < epsilon:
            return int(rng.integers(self.n_actions))
        return self.greedy(s, rng)

    # ------------------------------------------------------------------ observation
    def combined_value(self, states) -> np.ndarray:
        """The value recognition reads, by the module's backup (paper rule:
        ``max(V(s), eta^n V^o(s))``, n = own transitions from ``s``); ``R(goal)`` at the goal
        state (the demonstrator is being paid there; docs/method.md#recognition).

        Args:
            states: (T,) int state indices (or one int).

        Returns:
            (T,) float values (0-d for one int).
        """
        return self.backup.recognition_values(self, states)

    def set_observed(self, trajectories: list[np.ndarray], collapse_repeats: bool = False) -> None:
        """Rebuild ``P^o`` and ``V^o`` from attributed trajectories (paper eq. 6;
        docs/method.md#po-and-vo).

        Args:
            trajectories: each a (T,) int sequence of this module's states, ``goal`` where its
                goal held. Each is cut after its first goal; consecutive states are counted as
                transitions; the goal is terminal. An empty list gives ``V^o = 0``.
            collapse_repeats: drop steps that stay in the same state (off by default,
                docs/method.md#po-and-vo;
                useful when own transitions are held until the state changes while observation
                comes once per control period).

        ``V^o`` uses the reward model as it is now; call again after rewards change.
        """
        src, dst, counts = chain_counts(trajectories, self.n_states, self.goal,
                                        collapse_repeats)
        self._obs = (src, dst, counts)
        if len(src) == 0:
            self.observed_value = np.zeros(self.n_states)
            return
        self._evaluate_observed()

    def _evaluate_observed(self) -> None:
        src, dst, counts = self._obs
        Vo = evaluate_chain_sparse(src, dst, counts, self.reward_model, self.gamma, tol=self.tol)
        Vo[self.goal] = 0.0
        self.observed_value = Vo

    # ------------------------------------------------------------------ reporting, files
    def stats(self) -> dict:
        """``pairs``: visited (s, a); ``transitions``: own transitions recorded;
        ``successors``: distinct (s, a, s'); ``self_loop_share``: share of own transitions that
        stayed in their state."""
        return {
            "pairs": int(np.count_nonzero(self._pair_n)),
            "transitions": int(self._total),
            "successors": int(self._k),
            "self_loop_share": self._self_loops / self._total if self._total else 0.0,
        }

    def dense_model(self) -> tuple[np.ndarray, np.ndarray]:
        """The model as dense arrays for ``value_iteration``: P (A, n_states, n_states), R
        (n_states,). Untried pairs are zero rows (``zero``) or self-loops (``self_loop``); the
        goal row is zero. Equivalent to ``plan()`` only while ``observed_value`` is zero."""
        S, A = self.n_states, self.n_actions
        P = np.zeros((A, S, S))
        src, act, dst, cnt = self.forward_model()
        np.add.at(P, (act, src, dst), cnt / self._pair_n[src * A + act])
        if self.untried == "self_loop":
            s = np.arange(self.goal)
            for a in range(A):
                untried = self._pair_n[s * A + a] == 0
                P[a, s[untried], s[untried]] = 1.0
        return P, self.reward_model.copy()

    def state_dict(self) -> dict[str, np.ndarray]:
        """Everything as arrays (for ``numpy.savez``); ``from_state_dict`` restores it exactly."""
        src, act, dst, cnt = self.forward_model()
        o_src, o_dst, o_cnt = self._obs
        return {
            "name": np.array(self.name),
            "var_index": np.array(self.var_index, dtype=np.int64),
            "quantizer_lows": self.quantizer.lows.copy(),
            "quantizer_highs": self.quantizer.highs.copy(),
            "quantizer_bins": self.quantizer.bins.copy(),
            "n_actions": np.array(self.n_actions),
            "gamma": np.array(self.gamma),
            "eta": np.array(self.eta),
            "eta_count": np.array(self.eta_count),
            "untried": np.array(self.untried),
            "tol": np.array(self.tol),
            "backup_name": np.array(self.backup.name),
            "backup_params": np.array(json.dumps(self.backup.params(), sort_keys=True)),
            "src": src, "action": act, "dst": dst, "count": cnt,
            "reward_sum": self._r_sum.copy(), "reward_n": self._r_n.copy(),
            "V": self.V.copy(), "observed_value": self.observed_value.copy(),
            "observed_src": o_src.copy(), "observed_dst": o_dst.copy(),
            "observed_count": o_cnt.copy(),
        }

    @classmethod
    def from_state_dict(cls, d) -> BehaviorModule:
        """Rebuild a module from ``state_dict()`` output (a dict or an opened ``.npz``).
        Files without ``backup_name`` (written before backups existed) get the paper rule."""
        q = Quantizer(d["quantizer_lows"], d["quantizer_highs"], d["quantizer_bins"])
        backup = None
        if "backup_name" in d:
            backup = make_backup(str(d["backup_name"]), json.loads(str(d["backup_params"])))
        m = cls(str(d["name"]), tuple(int(i) for i in d["var_index"]), q, int(d["n_actions"]),
                gamma=float(d["gamma"]), eta=float(d["eta"]), eta_count=str(d["eta_count"]),
                untried=str(d["untried"]), tol=float(d["tol"]), backup=backup)
        src, act, dst = (np.asarray(d[k], dtype=np.int64) for k in ("src", "action", "dst"))
        cnt = np.asarray(d["count"], dtype=np.int64)
        k = len(src)
        cap = max(64, k)
        for attr, arr in (("_src", src), ("_act", act), ("_dst", dst), ("_cnt", cnt)):
            full = np.zeros(cap, dtype=np.int64)
            full[:k] = arr
            setattr(m, attr, full)
        m._k = k
        A, S = m.n_actions, m.n_states
        for i, (s, a, sn) in enumerate(zip(src.tolist(), act.tolist(), dst.tolist(), strict=True)):
            m._entry[(s * A + a) * S + sn] = i
            m._succ.setdefault(s * A + a, []).append(i)
        np.add.at(m._pair_n, src * A + act, cnt)
        np.add.at(m._from_n, src, cnt)
        m._total = int(cnt.sum())
        m._self_loops = int(cnt[src == dst].sum())
        m._r_sum = np.array(d["reward_sum"], dtype=float)
        m._r_n = np.array(d["reward_n"], dtype=float)
        m.V = np.array(d["V"], dtype=float)
        m.observed_value = np.array(d["observed_value"], dtype=float)
        m._obs = tuple(np.asarray(d[k], dtype=np.int64)
                       for k in ("observed_src", "observed_dst", "observed_count"))
        return m
