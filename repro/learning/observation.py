"""Learning by observation: the history of observed trajectories and their attribution to
modules (Takahashi, Tamura & Asada, section II-D; SPEC 1.3).

The observer sees states, never actions. Applying the shared goal predicates to what it sees
tells it when the demonstrator is paid; those rewards go into the modules' reward models once,
when a trajectory is observed (``observe_trajectory_rewards``). Which module a trajectory
teaches is decided again over the whole history after every phase (``attribute``), so
trajectories seen before a module could recognize them count once it can.
"""

from __future__ import annotations

import numpy as np

from repro.learning.module import BehaviorModule
from repro.learning.recognition import period_rate, reliability


def _first_goal_cut(states: np.ndarray, goal: int) -> tuple[np.ndarray, bool]:
    hit = np.flatnonzero(states == goal)
    if len(hit):
        return states[: hit[0] + 1], True
    return states, False


def observe_trajectory_rewards(modules: list[BehaviorModule], state_vars, goals) -> None:
    """Feed the rewards the demonstrator received to every module's reward model.

    For module m (goal column m): reward 1 on the first step where its goal holds, reward 0 on
    every arrival before it; nothing after it, and nothing when the goal already held at the
    first step (that step is no arrival).

    Args:
        modules: behavior m at position m.
        state_vars: (T, n_vars) observed full state-variable vectors.
        goals: (T, n_behaviors) bool goal flags.
    """
    x = np.asarray(state_vars, dtype=float)
    gl = np.asarray(goals, dtype=bool)
    for m, module in enumerate(modules):
        states, _ = _first_goal_cut(module.project(x, gl[:, m]), module.goal)
        for s_next in states[1:]:
            module.observe_reward(int(s_next), 1.0 if s_next == module.goal else 0.0)


class ObservationHistory:
    """Every observed trajectory, as full state-variable vectors and goal flags."""

    def __init__(self):
        self.state_vars: list[np.ndarray] = []
        self.goals: list[np.ndarray] = []

    def add(self, state_vars, goals) -> None:
        """Keep one trajectory.

        Args:
            state_vars: (T, n_vars) float.
            goals: (T, n_behaviors) bool.
        """
        x = np.array(state_vars, dtype=float)
        g = np.array(goals, dtype=bool)
        if x.ndim != 2 or g.ndim != 2 or len(x) != len(g):
            raise ValueError("state_vars (T, n_vars) and goals (T, n_behaviors) must align")
        self.state_vars.append(x)
        self.goals.append(g)

    def __len__(self) -> int:
        return len(self.state_vars)

    def attribute(
        self,
        modules: list[BehaviorModule],
        beta: float = 0.1,
        g0: float = 0.5,
        threshold: float = 0.7,
        collapse_repeats: bool = False,
    ) -> list[list[int]]:
        """Re-attribute the whole history with the modules' current values and rebuild each
        module's ``V^o`` from its trajectories (``set_observed``).

        Trajectory i goes to module m when m's goal holds at some step of it, or when m's
        recognition period rate on it (reliability of ``combined_value``) is at least
        ``threshold``. Rewards are not fed here (see ``observe_trajectory_rewards``).
        ``collapse_repeats`` is passed to ``set_observed``.

        Returns:
            for each module, the indices of the trajectories attributed to it.
        """
        chosen: list[list[int]] = [[] for _ in modules]
        for m, module in enumerate(modules):
            seqs = []
            for i, (x, gl) in enumerate(zip(self.state_vars, self.goals, strict=True)):
                states, reached = _first_goal_cut(module.project(x, gl[:, m]), module.goal)
                if not reached:
                    g = reliability(module.combined_value(states), beta=beta, g0=g0)
                    if period_rate(g, threshold) < threshold:
                        continue
                chosen[m].append(i)
                seqs.append(states)
            module.set_observed(seqs, collapse_repeats=collapse_repeats)
        return chosen
