"""Model-free learners with the ``BehaviorModule`` interface: tabular Q-learning and Dyna-Q.

The model-free baselines: what the paper's model-based modules (Takahashi, Tamura & Asada,
section II-A) buy over learners that keep no model (Q-learning) or a model used only for
sampled backups (Dyna-Q, Sutton & Barto, "Reinforcement Learning", 2nd ed., section 8.2). Both
work on the same binned states, with the same extra absorbing goal state (value 0, reward paid
on arrival), and plug into the same trial loop.

Observation enters model-free learning as potential-based reward shaping (Ng, Harada & Russell
1999) with the potential ``Phi = V^o``: a transition ``s -> s'`` with reward ``r`` is learned
with ``r + gamma Phi(s') - Phi(s)``, ``Phi(goal) = 0``. ``V^o`` is built exactly as
``BehaviorModule`` builds it (a Markov-chain evaluation of the attributed observed chains with
the reward model, ``evaluate_chain_sparse``). Shaping changes what the table holds, not the
optimal policy: the table converges to ``Q*(s, a) - Phi(s)``. ``q_values`` therefore reports
``Q(s, a) + Phi(s)`` -- the same ranking of actions in every state, and a value on the scale of
the unshaped return, which is what recognition reads (Wiewiora 2003: shaping with ``Phi`` is
learning from the initial table ``Phi(s)``).
"""

from __future__ import annotations

import json

import numpy as np

from repro.learning.module import TIE_TOL
from repro.learning.planning import chain_counts, evaluate_chain_sparse
from repro.learning.quantizer import Quantizer

KINDS = ("q_learning", "dyna_q")
_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


class QLearningModule:
    """Tabular Q-learning for one behavior, off-policy from every own transition.

    Args:
        name: the behavior's name.
        var_index: positions of this module's variables in the world's state-variable vector.
        quantizer: bins of those variables; states ``0 .. quantizer.n_states - 1``.
        n_actions: A, the number of actions.
        gamma: discount.
        alpha: step size of the Q update (0 < alpha <= 1).
        tol: tolerance of the ``V^o`` chain evaluation.

    Attributes:
        goal: index of the extra absorbing goal state (``quantizer.n_states``).
        n_states: ``quantizer.n_states + 1``.
        Q: (n_states, n_actions) the learned (shaped) table; ``Q[goal] = 0`` always.
        observed_value: (n_states,) ``V^o``, the shaping potential; zeros until
            ``set_observed``.
    """

    kind = "q_learning"

    def __init__(
        self,
        name: str,
        var_index: tuple[int, ...],
        quantizer: Quantizer,
        n_actions: int,
        *,
        gamma: float = 0.9,
        alpha: float = 0.1,
        tol: float = 1e-8,
    ):
        if not 0.0 <= gamma <= 1.0:
            raise ValueError("need 0 <= gamma <= 1")
        if not 0.0 < alpha <= 1.0:
            raise ValueError("need 0 < alpha <= 1")
        if len(var_index) != quantizer.n_vars:
            raise ValueError("var_index needs one position per quantizer variable")
        self.name = str(name)
        self.var_index = tuple(int(i) for i in var_index)
        self.quantizer = quantizer
        self.n_actions = int(n_actions)
        self.gamma = float(gamma)
        self.alpha = float(alpha)
        self.tol = float(tol)
        self.goal = quantizer.n_states
        self.n_states = quantizer.n_states + 1
        S, A = self.n_states, self.n_actions
        self.Q = np.zeros((S, A))
        self.observed_value = np.zeros(S)
        self._pair_n = np.zeros(S * A, dtype=np.int64)
        self._r_sum = np.zeros(S)
        self._r_n = np.zeros(S)
        self._R: np.ndarray | None = None
        self._obs = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        # Distinct own transitions in insertion order (Dyna-Q samples its model from them;
        # Q-learning keeps them only for ``stats``): code -> entry, and per entry its parts.
        self._entry: dict[int, int] = {}
        self._src: list[int] = []
        self._act: list[int] = []
        self._dst: list[int] = []
        self._cnt: list[int] = []
        self._rew: list[float] = []  # reward sum per entry
        self._total = 0
        self._self_loops = 0
        self.backups = 0  # Q updates done, real and (Dyna-Q) planned

    # ------------------------------------------------------------------ models
    @property
    def reward_model(self) -> np.ndarray:
        """(n_states,) ``R(s)``: mean reward observed on arriving in ``s`` (0 where never seen);
        what ``V^o`` is evaluated with."""
        if self._R is None:
            self._R = np.divide(self._r_sum, self._r_n, out=np.zeros(self.n_states),
                                where=self._r_n > 0)
        return self._R

    def project_one(self, state_vars) -> int:
        """This module's (non-goal) state of one full state-variable vector, a tuple or
        (n_vars,) array of floats: ``project(state_vars, False)`` for one point, faster."""
        return self.quantizer.index_at(state_vars, self.var_index)

    def project(self, state_vars, goal_flag) -> int | np.ndarray:
        """This module's state of full state-variable vectors: (n_vars,) -> int, (T, n_vars)
        with (T,) flags -> (T,) int64; ``goal`` where the flag holds."""
        x = np.asarray(state_vars, dtype=float)
        if x.ndim == 1:
            if bool(goal_flag):
                return self.goal
            return self.quantizer.index_one([float(x[i]) for i in self.var_index])
        idx = self.quantizer.index(x[..., list(self.var_index)])
        flag = np.asarray(goal_flag, dtype=bool)
        return np.where(flag, self.goal, idx).astype(np.int64)

    def _backup(self, s: int, a: int, s_next: int, reward: float) -> None:
        """One Q-learning update of ``Q[s, a]`` with the shaped reward
        ``reward + gamma Phi(s_next) - Phi(s)``; the goal is terminal (no bootstrap)."""
        phi = self.observed_value
        g = self.gamma
        if s_next == self.goal:
            target = reward - phi[s]
        else:
            target = reward + g * phi[s_next] - phi[s] + g * max(self.Q[s_next].tolist())
        q = float(self.Q[s, a])
        self.Q[s, a] = q + self.alpha * (target - q)
        self.backups += 1

    def _count(self, s: int, a: int, s_next: int, reward: float) -> None:
        code = (s * self.n_actions + a) * self.n_states + s_next
        i = self._entry.get(code)
        if i is None:
            i = self._entry[code] = len(self._src)
            self._src.append(s)
            self._act.append(a)
            self._dst.append(s_next)
            self._cnt.append(0)
            self._rew.append(0.0)
            self._new_entry(i)
        self._cnt[i] += 1
        self._rew[i] += reward
        self._pair_n[s * self.n_actions + a] += 1
        self._total += 1
        self._self_loops += s_next == s

    def _new_entry(self, i: int) -> None:
        """Hook: entry ``i`` was just added (Dyna-Q indexes it for sampling)."""

    def record(self, s: int, a: int, s_next: int, reward: float | None = None) -> None:
        """One own transition ``(s, a) -> s_next``: the online Q update (shaped by ``V^o``)
        and the reward paid on arrival into the reward model. ``reward`` defaults to 1 on
        arrival at the goal, else 0. A step that began in the goal state is ignored."""
        s, a, s_next = int(s), int(a), int(s_next)
        if s == self.goal:
            return
        if not (0 <= s < self.n_states and 0 <= s_next < self.n_states
                and 0 <= a < self.n_actions):
            raise ValueError(f"transition ({s}, {a}) -> {s_next} out of range")
        if reward is None:
            reward = 1.0 if s_next == self.goal else 0.0
        reward = float(reward)
        self._count(s, a, s_next, reward)
        self.observe_reward(s_next, reward)
        self._backup(s, a, s_next, reward)
        self._after_record()

    def _after_record(self) -> None:
        """Hook: after each real transition (Dyna-Q plans here)."""

    def observe_reward(self, s_next: int, reward: float) -> None:
        """Update only the reward model with a reward paid on arrival in ``s_next``."""
        self._r_sum[int(s_next)] += float(reward)
        self._r_n[int(s_next)] += 1.0
        self._R = None

    def plan(self) -> int:
        """Nothing to plan: Q-learning learns in ``record``. Returns 0 (sweeps)."""
        return 0

    # ------------------------------------------------------------------ acting
    def q_values(self, s: int) -> np.ndarray:
        """(A,) ``Q(s, .) + Phi(s)``: the table plus the shaping potential (the same ranking
        as the table; on the scale of the unshaped return). Zeros at the goal state."""
        s = int(s)
        if s == self.goal:
            return np.zeros(self.n_actions)
        return self.Q[s] + self.observed_value[s]

    def tried(self, s: int) -> np.ndarray:
        """(A,) bool: which actions the learner has taken from ``s`` (none at the goal)."""
        s = int(s)
        return self._pair_n[s * self.n_actions : (s + 1) * self.n_actions] > 0

    def greedy(self, s: int, rng: np.random.Generator) -> int:
        """An action of maximal ``Q(s, .)``; ties (within 1e-12) broken uniformly by ``rng``."""
        q = self.q_values(s)
        best = np.flatnonzero(q >= q.max() - TIE_TOL)
        return int(best[rng.integers(len(best))])

    def epsilon_greedy(self, s: int, epsilon: float, rng: np.random.Generator) -> int:
        """With probability ``epsilon`` a uniformly random action, else ``greedy``."""
        if rng.random() < epsilon:
            return int(rng.integers(self.n_actions))
        return self.greedy(s, rng)

    # ------------------------------------------------------------------ observation
    @property
    def V(self) -> np.ndarray:
        """(n_states,) ``max_a (Q(s, a) + Phi(s))``, 0 at the goal."""
        v = self.Q.max(axis=1) + self.observed_value
        v[self.goal] = 0.0
        return v

    def combined_value(self, states) -> np.ndarray:
        """The value recognition reads: ``max(V(s), V^o(s))`` with ``V = max_a Q`` (as
        ``q_values`` reports it); ``R(goal)`` at the goal state. (T,) ints -> (T,) floats."""
        s = np.asarray(states, dtype=np.int64)
        v = np.maximum(self.V[s], self.observed_value[s])
        return np.where(s == self.goal, self.reward_model[self.goal], v)

    def set_observed(self, trajectories: list[np.ndarray], collapse_repeats: bool = False) -> None:
        """Rebuild the observed chain counts and ``V^o`` (the shaping potential) from
        attributed trajectories, as ``BehaviorModule.set_observed`` does: each (T,) int chain
        is cut after its first goal, consecutive states count as transitions, the goal is
        terminal; ``collapse_repeats`` drops steps that stay in their state. The table is kept:
        later updates are shaped by the new potential."""
        src, dst, counts = chain_counts(trajectories, self.n_states, self.goal,
                                        collapse_repeats)
        self._obs = (src, dst, counts)
        if len(src) == 0:
            self.observed_value = np.zeros(self.n_states)
            return
        Vo = evaluate_chain_sparse(src, dst, counts, self.reward_model, self.gamma, tol=self.tol)
        Vo[self.goal] = 0.0
        self.observed_value = Vo

    # ------------------------------------------------------------------ reporting, files
    def stats(self) -> dict:
        """``pairs``: visited (s, a); ``transitions``: own transitions recorded;
        ``successors``: distinct (s, a, s'); ``self_loop_share``: share of own transitions
        that stayed in their state; ``backups``: Q updates done (real and planned)."""
        return {
            "pairs": int(np.count_nonzero(self._pair_n)),
            "transitions": int(self._total),
            "successors": len(self._src),
            "self_loop_share": self._self_loops / self._total if self._total else 0.0,
            "backups": int(self.backups),
        }

    def _hyper(self) -> dict[str, np.ndarray]:
        return {"alpha": np.array(self.alpha)}

    def state_dict(self) -> dict[str, np.ndarray]:
        """Everything as arrays (for ``numpy.savez``), with ``kind``; ``from_state_dict``
        restores it exactly."""
        o_src, o_dst, o_cnt = self._obs
        return {
            "kind": np.array(self.kind),
            "name": np.array(self.name),
            "var_index": np.array(self.var_index, dtype=np.int64),
            "quantizer_lows": self.quantizer.lows.copy(),
            "quantizer_highs": self.quantizer.highs.copy(),
            "quantizer_bins": self.quantizer.bins.copy(),
            "n_actions": np.array(self.n_actions),
            "gamma": np.array(self.gamma),
            "tol": np.array(self.tol),
            **self._hyper(),
            "Q": self.Q.copy(),
            "backups": np.array(self.backups, dtype=np.int64),
            "src": np.array(self._src, dtype=np.int64),
            "action": np.array(self._act, dtype=np.int64),
            "dst": np.array(self._dst, dtype=np.int64),
            "count": np.array(self._cnt, dtype=np.int64),
            "entry_reward": np.array(self._rew, dtype=float),
            "reward_sum": self._r_sum.copy(), "reward_n": self._r_n.copy(),
            "observed_value": self.observed_value.copy(),
            "observed_src": o_src.copy(), "observed_dst": o_dst.copy(),
            "observed_count": o_cnt.copy(),
        }

    @classmethod
    def _construct(cls, d, name, var_index, q, n_actions):
        return cls(name, var_index, q, n_actions, gamma=float(d["gamma"]),
                   alpha=float(d["alpha"]), tol=float(d["tol"]))

    @classmethod
    def from_state_dict(cls, d):
        """Rebuild a module from ``state_dict()`` output (a dict or an opened ``.npz``)."""
        if str(d["kind"]) != cls.kind:
            raise ValueError(f"a {str(d['kind'])!r} state dict, not {cls.kind!r}")
        q = Quantizer(d["quantizer_lows"], d["quantizer_highs"], d["quantizer_bins"])
        m = cls._construct(d, str(d["name"]), tuple(int(i) for i in d["var_index"]), q,
                           int(d["n_actions"]))
        m.Q = np.array(d["Q"], dtype=float)
        m.backups = int(d["backups"])
        rewards = [float(r) for r in np.asarray(d["entry_reward"], dtype=float)]
        for s, a, sn, c, r in zip(*(np.asarray(d[k]).tolist()
                                    for k in ("src", "action", "dst", "count")), rewards):
            i = m._entry[(s * m.n_actions + a) * m.n_states + sn] = len(m._src)
            m._src.append(s)
            m._act.append(a)
            m._dst.append(sn)
            m._cnt.append(c)
            m._rew.append(r)
            m._new_entry(i)
            m._pair_n[s * m.n_actions + a] += c
            m._total += c
            m._self_loops += c if s == sn else 0
        m._r_sum = np.array(d["reward_sum"], dtype=float)
        m._r_n = np.array(d["reward_n"], dtype=float)
        m.observed_value = np.array(d["observed_value"], dtype=float)
        m._obs = tuple(np.asarray(d[k], dtype=np.int64)
                       for k in ("observed_src", "observed_dst", "observed_count"))
        return m


class DynaQModule(QLearningModule):
    """Dyna-Q: Q-learning plus ``planning_steps`` backups from a learned sample model after
    every real transition (Sutton & Barto, section 8.2).

    The model is the counted own transitions: a planning backup draws a previously visited
    state uniformly, an action taken there uniformly, a successor in proportion to its count
    (the worlds are stochastic in binned states, so the model keeps every successor, not the
    last one) and the mean reward recorded on that transition, and applies the same (shaped)
    update as a real step. Planning happens in ``record``, as in the tabular algorithm: the
    trial loop calls ``plan`` once per episode (or step) and the n backups per real step are
    what makes Dyna-Q's cost comparable across settings. ``plan`` is a no-op.

    Args:
        planning_steps: model backups after each real transition (default 10).
        rng: seed or ``numpy.random.Generator`` for the model sampling (default seed 0).
        (the others as ``QLearningModule``)
    """

    kind = "dyna_q"

    def __init__(
        self,
        name: str,
        var_index: tuple[int, ...],
        quantizer: Quantizer,
        n_actions: int,
        *,
        gamma: float = 0.9,
        alpha: float = 0.1,
        tol: float = 1e-8,
        planning_steps: int = 10,
        rng: int | np.random.Generator | None = 0,
    ):
        if isinstance(planning_steps, bool) or int(planning_steps) != planning_steps \
                or planning_steps < 0:
            raise ValueError(f"planning_steps must be a non-negative integer, got "
                             f"{planning_steps!r}")
        self.planning_steps = int(planning_steps)
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self._states: list[int] = []  # visited states, in order of first visit
        self._actions: dict[int, list[int]] = {}  # state -> actions taken, first-use order
        self._succ: dict[int, list[int]] = {}  # pair -> its entries
        super().__init__(name, var_index, quantizer, n_actions, gamma=gamma, alpha=alpha,
                         tol=tol)

    def _new_entry(self, i: int) -> None:
        s, a = self._src[i], self._act[i]
        if s not in self._actions:
            self._states.append(s)
            self._actions[s] = []
        pair = s * self.n_actions + a
        if pair not in self._succ:
            self._actions[s].append(a)
            self._succ[pair] = []
        self._succ[pair].append(i)

    def _after_record(self) -> None:
        if not self.planning_steps:
            return
        # One draw of three uniforms per backup (state, action, successor), as a block: one
        # Generator call per real step instead of three per backup.
        u = self.rng.random((self.planning_steps, 3)).tolist()
        A = self.n_actions
        for us, ua, un in u:
            states = self._states
            s = states[min(int(us * len(states)), len(states) - 1)]
            acts = self._actions[s]
            a = acts[min(int(ua * len(acts)), len(acts) - 1)]
            n = int(self._pair_n[s * A + a])
            k = min(int(un * n), n - 1)  # a transition of the pair, uniformly by count
            for i in self._succ[s * A + a]:
                k -= self._cnt[i]
                if k < 0:
                    break
            self._backup(s, a, self._dst[i], self._rew[i] / self._cnt[i])

    def _hyper(self) -> dict[str, np.ndarray]:
        return {"alpha": np.array(self.alpha),
                "planning_steps": np.array(self.planning_steps, dtype=np.int64),
                "rng_state": np.array(json.dumps(self.rng.bit_generator.state,
                                                 sort_keys=True)),
                "rng_bit_generator": np.array(type(self.rng.bit_generator).__name__)}

    @classmethod
    def _construct(cls, d, name, var_index, q, n_actions):
        kind = str(d["rng_bit_generator"])
        if kind not in _BIT_GENERATORS:
            raise ValueError(f"unknown bit generator {kind!r} in a dyna_q state dict")
        bitgen = getattr(np.random, kind)()
        bitgen.state = json.loads(str(d["rng_state"]))
        return cls(name, var_index, q, n_actions, gamma=float(d["gamma"]),
                   alpha=float(d["alpha"]), tol=float(d["tol"]),
                   planning_steps=int(d["planning_steps"]),
                   rng=np.random.Generator(bitgen))


def module_class(kind: str) -> type:
    """The module class of learner ``kind`` (``"q_learning"`` or ``"dyna_q"``)."""
    if kind == "q_learning":
        return QLearningModule
    if kind == "dyna_q":
        return DynaQModule
    raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
