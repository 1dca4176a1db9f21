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

from repro.learning.quantizer import Quantizer
from repro.learning.tabular import LEARNER_KINDS, TabularModule

_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


@LEARNER_KINDS.register("q_learning", help="tabular Q-learning on the same binned states; "
                        "observation as potential-based shaping with the observed value "
                        "(Ng, Harada & Russell 1999)")
class QLearningModule(TabularModule):
    """Tabular Q-learning for one behavior, off-policy from every own transition.

    Args:
        name: the behavior's name.
        var_index: positions of this module's variables in the world's state-variable vector.
        quantizer: bins of those variables; states ``0 .. quantizer.n_states - 1``.
        n_actions: A, the number of actions.
        alpha: step size of the Q update (0 < alpha <= 1).
        options: ``gamma`` (discount, default 0.9) and ``tol`` (tolerance of the ``V^o``
            chain evaluation, default 1e-8), as for ``TabularModule``.

    Attributes:
        goal: index of the extra absorbing goal state (``quantizer.n_states``).
        n_states: ``quantizer.n_states + 1``.
        Q: (n_states, n_actions) the learned (shaped) table; ``Q[goal] = 0`` always.
        observed_value: (n_states,) ``V^o``, the shaping potential; zeros until
            ``set_observed``.
    """

    def __init__(self, name: str, var_index: tuple[int, ...], quantizer: Quantizer,
                 n_actions: int, *, alpha: float = 0.1, **options):
        super().__init__(name, var_index, quantizer, n_actions, **options)
        if not 0.0 < alpha <= 1.0:
            raise ValueError("need 0 < alpha <= 1")
        self.alpha = float(alpha)
        self.Q = np.zeros((self.n_states, self.n_actions))
        # Distinct own transitions in insertion order (Dyna-Q samples its model from them;
        # Q-learning keeps them only for ``stats``): code -> entry, and per entry its parts.
        self._entry: dict[int, int] = {}
        self._src: list[int] = []
        self._act: list[int] = []
        self._dst: list[int] = []
        self._cnt: list[int] = []
        self._rew: list[float] = []  # reward sum per entry
        self.backups = 0  # Q updates done, real and (Dyna-Q) planned

    # ------------------------------------------------------------------ learning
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

    def _add(self, s: int, a: int, s_next: int, count: int, reward_sum: float) -> int:
        """Entry of the own transition ``(s, a) -> s_next``, added with ``count`` and
        ``reward_sum`` when new; its index."""
        code = (s * self.n_actions + a) * self.n_states + s_next
        i = self._entry.get(code)
        if i is None:
            i = self._entry[code] = len(self._src)
            self._src.append(s)
            self._act.append(a)
            self._dst.append(s_next)
            self._cnt.append(count)
            self._rew.append(reward_sum)
            self._new_entry(i)
        return i

    def _new_entry(self, i: int) -> None:
        """Hook: entry ``i`` was just added (Dyna-Q indexes it for sampling)."""

    def _learn(self, s: int, a: int, s_next: int, reward: float) -> None:
        """The online Q update (shaped by ``V^o``) and the reward paid on arrival into the
        reward model."""
        i = self._add(s, a, s_next, 0, 0.0)
        self._cnt[i] += 1
        self._rew[i] += reward
        self.observe_reward(s_next, reward)
        self._backup(s, a, s_next, reward)
        self._after_record()

    def _after_record(self) -> None:
        """Hook: after each real transition (Dyna-Q plans here)."""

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

    # ------------------------------------------------------------------ observation
    @property
    def V(self) -> np.ndarray:
        """(n_states,) ``max_a (Q(s, a) + Phi(s))``, 0 at the goal."""
        v = self.Q.max(axis=1) + self.observed_value
        v[self.goal] = 0.0
        return v

    def combined_value(self, states) -> np.ndarray:
        """The value recognition reads: ``max(V(s), V^o(s))`` with ``V = max_a Q`` (as
        ``q_values`` reports it); ``R(goal)`` at the goal state. (T,) ints -> (T,) floats.
        ``set_observed`` keeps the table: later updates are shaped by the new potential."""
        s = np.asarray(states, dtype=np.int64)
        v = np.maximum(self.V[s], self.observed_value[s])
        return np.where(s == self.goal, self.reward_model[self.goal], v)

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
        return {
            "kind": np.array(LEARNER_KINDS.name_of(self)),
            **self._layout_arrays(),
            "tol": np.array(self.tol),
            **self._hyper(),
            "Q": self.Q.copy(),
            "backups": np.array(self.backups, dtype=np.int64),
            "src": np.array(self._src, dtype=np.int64),
            "action": np.array(self._act, dtype=np.int64),
            "dst": np.array(self._dst, dtype=np.int64),
            "count": np.array(self._cnt, dtype=np.int64),
            "entry_reward": np.array(self._rew, dtype=float),
            **self._reward_arrays(),
            **self._observed_arrays(),
        }

    @classmethod
    def _construct(cls, d, name, var_index, q, n_actions):
        return cls(name, var_index, q, n_actions, gamma=float(d["gamma"]),
                   alpha=float(d["alpha"]), tol=float(d["tol"]))

    @classmethod
    def from_state_dict(cls, d):
        """Rebuild a module from ``state_dict()`` output (a dict or an opened ``.npz``)."""
        kind = LEARNER_KINDS.name_of(cls)
        if str(d["kind"]) != kind:
            raise ValueError(f"a {str(d['kind'])!r} state dict, not {kind!r}")
        m = cls._construct(d, *cls._layout_of(d))
        m.Q = np.array(d["Q"], dtype=float)
        m.backups = int(d["backups"])
        rewards = [float(r) for r in np.asarray(d["entry_reward"], dtype=float)]
        for s, a, sn, c, r in zip(*(np.asarray(d[k]).tolist()
                                    for k in ("src", "action", "dst", "count")), rewards):
            m._add(s, a, sn, c, r)
            m._pair_n[s * m.n_actions + a] += c
            m._total += c
            m._self_loops += c if s == sn else 0
        m._restore_experience(d)
        return m


@LEARNER_KINDS.register("dyna_q", help="Dyna-Q: Q-learning plus planning_steps backups from "
                        "a learned sample model per real step; observation as "
                        "potential-based shaping, as for q_learning")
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
        options: ``alpha``, ``gamma``, ``tol`` as for ``QLearningModule``.
    """

    def __init__(self, name: str, var_index: tuple[int, ...], quantizer: Quantizer,
                 n_actions: int, *, planning_steps: int = 10,
                 rng: int | np.random.Generator | None = 0, **options):
        if isinstance(planning_steps, bool) or int(planning_steps) != planning_steps \
                or planning_steps < 0:
            raise ValueError(f"planning_steps must be a non-negative integer, got "
                             f"{planning_steps!r}")
        self.planning_steps = int(planning_steps)
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self._states: list[int] = []  # visited states, in order of first visit
        self._actions: dict[int, list[int]] = {}  # state -> actions taken, first-use order
        self._succ: dict[int, list[int]] = {}  # pair -> its entries
        super().__init__(name, var_index, quantizer, n_actions, **options)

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
