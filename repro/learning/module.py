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

from repro.learning.backups import BACKUPS, ETA_COUNTS, TIE_TOL, PaperBackup
from repro.learning.planning import segment_starts
from repro.learning.quantizer import Quantizer
from repro.learning.tabular import LEARNER_KINDS, TabularModule

__all__ = ["ETA_COUNTS", "TIE_TOL", "UNTRIED_RULES", "BehaviorModule"]

UNTRIED_RULES = ("self_loop", "zero")


@LEARNER_KINDS.register("model_based", help="the paper's modules: forward and reward models, "
                        "planned by value iteration")
class BehaviorModule(TabularModule):
    """A module for one behavior, learning off-policy from every own transition of the world:
    the paper's model-based module (``learner.kind: model_based``).

    Args:
        name: the behavior's name.
        var_index: positions of this module's variables in the world's state-variable vector.
        quantizer: bins of those variables; states ``0 .. quantizer.n_states - 1``.
        n_actions: A, the number of actions.
        eta: base of the observation weight ``eta^n`` (``0 < eta <= 1``).
        eta_count: what ``n`` counts for a successor ``s'`` of ``(s, a)``: ``"transition"``
            ``N[s,a,s']``, ``"pair"`` ``N[s,a]``, ``"state"`` own transitions from ``s'``.
        untried: ``Q`` of a never-tried pair: ``"zero"``, or ``"self_loop"``
            ``R(s) + gamma * max(V(s), V^o(s))`` (the pair modelled as staying in ``s``, n = 0).
        backup: how observation enters planning (``repro.learning.backups``); by default
            ``PaperBackup(eta, eta_count)``, the paper's rule.
        options: ``gamma`` (discount, default 0.9) and ``tol`` (planning stops when no value
            changes by more than ``tol`` in a sweep, default 1e-8), as for ``TabularModule``.

    Attributes:
        goal: index of the extra absorbing goal state (``quantizer.n_states``).
        n_states: ``quantizer.n_states + 1``.
        V: (n_states,) own value, ``V[goal] = 0``.
        observed_value: (n_states,) ``V^o``, zeros until ``set_observed``.
    """

    def __init__(self, name: str, var_index: tuple[int, ...], quantizer: Quantizer,
                 n_actions: int, *, eta: float = 0.9, eta_count: str = "transition",
                 untried: str = "self_loop", backup=None, **options):
        if backup is None:
            backup = PaperBackup(eta, eta_count)
        elif isinstance(backup, PaperBackup):
            eta, eta_count = backup.eta, backup.eta_count
        if untried not in UNTRIED_RULES:
            raise ValueError(f"untried must be one of {UNTRIED_RULES}, got {untried!r}")
        if not 0.0 < eta <= 1.0:
            raise ValueError("need 0 < eta <= 1")
        super().__init__(name, var_index, quantizer, n_actions, **options)
        self.eta = float(eta)
        self.eta_count = eta_count
        self.untried = untried
        self.backup = backup

        S = self.n_states
        self._entry: dict[int, int] = {}
        self._succ: dict[int, list[int]] = {}
        self._k = 0
        self._src = np.zeros(64, dtype=np.int64)
        self._act = np.zeros(64, dtype=np.int64)
        self._dst = np.zeros(64, dtype=np.int64)
        self._cnt = np.zeros(64, dtype=np.int64)
        self._from_n = np.zeros(S, dtype=np.int64)
        self._csr: dict | None = None
        self._counts_dirty = True
        self.V = np.zeros(S)

    # ------------------------------------------------------------------ models
    def forward_model(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The counted own transitions: ``src, action, dst, count``, each (K,), K distinct."""
        k = self._k
        return (self._src[:k].copy(), self._act[:k].copy(), self._dst[:k].copy(),
                self._cnt[:k].copy())

    def _learn(self, s: int, a: int, s_next: int, reward: float) -> None:
        """Count ``(s, a) -> s_next`` in the forward model and pay ``reward`` into the reward
        model; planning is ``plan``'s."""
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
        self._from_n[s] += 1
        self._counts_dirty = True
        self.observe_reward(s_next, reward)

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
        return {
            **self._layout_arrays(),
            "eta": np.array(self.eta),
            "eta_count": np.array(self.eta_count),
            "untried": np.array(self.untried),
            "tol": np.array(self.tol),
            "backup_name": np.array(BACKUPS.name_of(self.backup)),
            "backup_params": np.array(json.dumps(self.backup.params(), sort_keys=True)),
            "src": src, "action": act, "dst": dst, "count": cnt,
            **self._reward_arrays(),
            "V": self.V.copy(),
            **self._observed_arrays(),
        }

    @classmethod
    def from_state_dict(cls, d) -> BehaviorModule:
        """Rebuild a module from ``state_dict()`` output (a dict or an opened ``.npz``).
        Files without ``backup_name`` (written before backups existed) get the paper rule."""
        backup = None
        if "backup_name" in d:
            backup = BACKUPS.make(str(d["backup_name"]), **json.loads(str(d["backup_params"])))
        m = cls(*cls._layout_of(d), gamma=float(d["gamma"]), eta=float(d["eta"]),
                eta_count=str(d["eta_count"]), untried=str(d["untried"]), tol=float(d["tol"]),
                backup=backup)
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
        m._restore_experience(d)
        m.V = np.array(d["V"], dtype=float)
        return m
