"""What every tabular behavior module shares, whatever it learns with: the binned state with
its extra absorbing goal state, the reward model, the observed chain and ``V^o``, and the
greedy / epsilon-greedy choice over ``q_values``.

Members of ``LEARNER_KINDS`` (``learner.kind``) are the module classes themselves:
``BehaviorModule`` (``model_based``, repro.learning.module), ``QLearningModule`` and
``DynaQModule`` (repro.learning.model_free). A kind supplies ``q_values``, ``plan``, how an own
transition is learned (``_learn``) and what its saved file holds beyond the shared arrays.
"""

from __future__ import annotations

import inspect

import numpy as np

from repro.learning.planning import chain_counts, evaluate_chain_sparse
from repro.learning.quantizer import Quantizer
from repro.registry import Registry
from repro.schema import TIE_TOL

LEARNER_KINDS = Registry("learner.kind")  # the protocol's learner.kind: the module classes


class TabularModule:
    """The shared part of a module for one behavior, learning off-policy from every own
    transition of the world.

    Args:
        name: the behavior's name.
        var_index: positions of this module's variables in the world's state-variable vector.
        quantizer: bins of those variables; states ``0 .. quantizer.n_states - 1``.
        n_actions: A, the number of actions.
        gamma: discount (``0 <= gamma <= 1``).
        tol: tolerance of planning and of the ``V^o`` chain evaluation.

    Attributes:
        goal: index of the extra absorbing goal state (``quantizer.n_states``).
        n_states: ``quantizer.n_states + 1``.
        observed_value: (n_states,) ``V^o``, zeros until ``set_observed``.
    """

    def __init__(self, name: str, var_index: tuple[int, ...], quantizer: Quantizer,
                 n_actions: int, *, gamma: float = 0.9, tol: float = 1e-8):
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"need 0 <= gamma <= 1, got {gamma!r}")
        if len(var_index) != quantizer.n_vars:
            raise ValueError("var_index needs one position per quantizer variable")
        self.name = str(name)
        self.var_index = tuple(int(i) for i in var_index)
        self.quantizer = quantizer
        self.n_actions = int(n_actions)
        self.gamma = float(gamma)
        self.tol = float(tol)
        self.goal = quantizer.n_states
        self.n_states = quantizer.n_states + 1
        S, A = self.n_states, self.n_actions
        self._pair_n = np.zeros(S * A, dtype=np.int64)
        self._r_sum = np.zeros(S)
        self._r_n = np.zeros(S)
        self._R: np.ndarray | None = None
        self._total = 0
        self._self_loops = 0
        self._obs = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.observed_value = np.zeros(S)

    @classmethod
    def from_options(cls, name, var_index, quantizer, n_actions, **options):
        """A module built from the options every kind is offered (the learner's settings,
        the observation rule's ``backup``, an ``rng``), each kind taking those its
        constructor names and leaving the others."""
        keep = {n for k in cls.__mro__ if "__init__" in vars(k)
                for n in inspect.signature(k.__init__).parameters}
        return cls(name, var_index, quantizer, n_actions,
                   **{k: v for k, v in options.items() if k in keep})

    # ------------------------------------------------------------------ states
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

    # ------------------------------------------------------------------ own experience
    @property
    def reward_model(self) -> np.ndarray:
        """(n_states,) ``R(s)``: mean reward observed on arriving in ``s`` (0 where never seen)."""
        if self._R is None:
            self._R = np.divide(self._r_sum, self._r_n, out=np.zeros(self.n_states),
                                where=self._r_n > 0)
        return self._R

    def observe_reward(self, s_next: int, reward: float) -> None:
        """Update only the reward model with a reward paid on arrival in ``s_next`` (paper §II-D;
        docs/method.md#rewards-enter-at-once)."""
        self._r_sum[int(s_next)] += float(reward)
        self._r_n[int(s_next)] += 1.0
        self._R = None

    def record(self, s: int, a: int, s_next: int, reward: float | None = None) -> None:
        """One own transition ``(s, a) -> s_next`` with the reward paid on arrival, by default
        1 on arrival at the goal state, else 0: counted, learned by the kind's rule, and paid
        into the reward model. A step that began in the goal state is not recorded
        (docs/method.md#the-absorbing-goal-state: the goal already held)."""
        s, a, s_next = int(s), int(a), int(s_next)
        if s == self.goal:
            return
        if not (0 <= s < self.n_states and 0 <= s_next < self.n_states
                and 0 <= a < self.n_actions):
            raise ValueError(f"transition ({s}, {a}) -> {s_next} out of range")
        if reward is None:
            reward = 1.0 if s_next == self.goal else 0.0
        self._pair_n[s * self.n_actions + a] += 1
        self._total += 1
        self._self_loops += s_next == s
        self._learn(s, a, s_next, float(reward))

    def _learn(self, s: int, a: int, s_next: int, reward: float) -> None:
        """The kind's own use of a counted transition; it pays ``reward`` into the reward
        model (``observe_reward``) at the point its rule needs."""
        raise NotImplementedError

    def tried(self, s: int) -> np.ndarray:
        """(A,) bool: which actions the learner has taken from ``s`` (none at the goal)."""
        s = int(s)
        return self._pair_n[s * self.n_actions : (s + 1) * self.n_actions] > 0

    # ------------------------------------------------------------------ acting
    def q_values(self, s: int) -> np.ndarray:
        """(A,) ``Q(s, .)`` by the kind's rule; zeros at the goal state."""
        raise NotImplementedError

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
    @property
    def observed_chain(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The attributed observed chain ``src, dst, count`` (each (K,), distinct pairs), as
        ``set_observed`` built it. Read-only."""
        return self._obs

    def set_observed(self, trajectories: list[np.ndarray], collapse_repeats: bool = False) -> None:
        """Rebuild ``P^o`` and ``V^o`` from attributed trajectories (paper eq. 6;
        docs/method.md#po-and-vo).

        Args:
            trajectories: each a (T,) int sequence of this module's states, ``goal`` where its
                goal held. Each is cut after its first goal; consecutive states are counted as
                transitions; the goal is terminal. An empty list gives ``V^o = 0``.
            collapse_repeats: drop steps that stay in the same state (off by default,
                docs/method.md#po-and-vo; useful when own transitions are held until the state
                changes while observation comes once per control period).

        ``V^o`` uses the reward model as it is now; call again after rewards change.
        """
        src, dst, counts = chain_counts(trajectories, self.n_states, self.goal,
                                        collapse_repeats)
        self._obs = (src, dst, counts)
        if len(src) == 0:
            self.observed_value = np.zeros(self.n_states)
            return
        Vo = evaluate_chain_sparse(src, dst, counts, self.reward_model, self.gamma, tol=self.tol)
        Vo[self.goal] = 0.0
        self.observed_value = Vo

    # ------------------------------------------------------------------ files
    def _layout_arrays(self) -> dict[str, np.ndarray]:
        """``name``, ``var_index`` and the quantizer, as a saved file holds them."""
        return {
            "name": np.array(self.name),
            "var_index": np.array(self.var_index, dtype=np.int64),
            "quantizer_lows": self.quantizer.lows.copy(),
            "quantizer_highs": self.quantizer.highs.copy(),
            "quantizer_bins": self.quantizer.bins.copy(),
            "n_actions": np.array(self.n_actions),
            "gamma": np.array(self.gamma),
        }

    def _reward_arrays(self) -> dict[str, np.ndarray]:
        """The reward model, as a saved file holds it."""
        return {"reward_sum": self._r_sum.copy(), "reward_n": self._r_n.copy()}

    def _observed_arrays(self) -> dict[str, np.ndarray]:
        """``V^o`` and the observed chain, as a saved file holds them."""
        o_src, o_dst, o_cnt = self._obs
        return {"observed_value": self.observed_value.copy(), "observed_src": o_src.copy(),
                "observed_dst": o_dst.copy(), "observed_count": o_cnt.copy()}

    @staticmethod
    def _layout_of(d) -> tuple[str, tuple[int, ...], Quantizer, int]:
        """``(name, var_index, quantizer, n_actions)`` of a saved file ``d``."""
        q = Quantizer(d["quantizer_lows"], d["quantizer_highs"], d["quantizer_bins"])
        return str(d["name"]), tuple(int(i) for i in d["var_index"]), q, int(d["n_actions"])

    def _restore_experience(self, d) -> None:
        """The reward model and the observed chain from a saved file ``d``."""
        self._r_sum = np.array(d["reward_sum"], dtype=float)
        self._r_n = np.array(d["reward_n"], dtype=float)
        self.observed_value = np.array(d["observed_value"], dtype=float)
        self._obs = tuple(np.asarray(d[k], dtype=np.int64)
                          for k in ("observed_src", "observed_dst", "observed_count"))
