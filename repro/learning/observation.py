"""Learning by observation: the history of observed trajectories, their attribution to modules,
and the observation rules that choose how (Takahashi, Tamura & Asada, section II-D;
docs/method.md, "Learning by observation").

The observer sees states, never actions. Applying the shared goal predicates to what it sees
tells it when the demonstrator is paid; those rewards go into the modules' reward models once,
when a trajectory is observed (``observe_trajectory_rewards``). Which module a trajectory
teaches is decided again over the whole history after every phase (an observation rule's
``attribute``), so trajectories seen before a module could recognize them count once it can.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from repro.learning.backups import ImplicitImitationBackup
from repro.learning.module import BehaviorModule
from repro.learning.recognizers import Recognition, ValueRise, binned
from repro.learning.registry import Registry
from repro.schema import RECOGNITION_THRESHOLD

OBSERVATION_RULES = Registry("learner.observation_rule")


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
    """Every observed trajectory, as full state-variable vectors, goal flags and (for rules
    that are told it) the label of what was shown."""

    def __init__(self):
        self.state_vars: list[np.ndarray] = []
        self.goals: list[np.ndarray] = []
        self.labels: list[str | None] = []

    def add(self, state_vars, goals, label: str | None = None) -> None:
        """Keep one trajectory.

        Args:
            state_vars: (T, n_vars) float.
            goals: (T, n_behaviors) bool.
            label: the behavior shown, if known (only rules that are told it read it).
        """
        x = np.array(state_vars, dtype=float)
        g = np.array(goals, dtype=bool)
        if x.ndim != 2 or g.ndim != 2 or len(x) != len(g):
            raise ValueError("state_vars (T, n_vars) and goals (T, n_behaviors) must align")
        self.state_vars.append(x)
        self.goals.append(g)
        self.labels.append(label)

    def __len__(self) -> int:
        return len(self.state_vars)

    def attribute(
        self,
        modules: list[BehaviorModule],
        beta: float = 0.1,
        g0: float = 0.5,
        threshold: float = RECOGNITION_THRESHOLD,
        collapse_repeats: bool = False,
    ) -> list[list[int]]:
        """The paper's attribution with the paper's recognizer (``PaperRule``), then each
        module's ``V^o`` rebuilt from its trajectories. Returns, for each module, the indices
        of the trajectories attributed to it."""
        rule = PaperRule()
        chosen = rule.attribute(self, modules, Recognition(ValueRise(beta, g0), binned,
                                                           threshold), cutoff=threshold)
        self.assign(modules, chosen, collapse_repeats)
        return chosen

    def reached(self, modules: Sequence) -> list[list[bool]]:
        """``[i][m]``: whether module m's goal holds at some step of trajectory i."""
        return [[bool(np.any(g[:, m])) for m in range(len(modules))] for g in self.goals]

    def assign(self, modules: Sequence, chosen: list[list[int]],
               collapse_repeats: bool = False) -> None:
        """Rebuild every module's ``V^o`` from the trajectories ``chosen[m]`` (each cut after
        its first goal; ``collapse_repeats`` as for ``BehaviorModule.set_observed``)."""
        for m, module in enumerate(modules):
            seqs = [_first_goal_cut(module.project(self.state_vars[i], self.goals[i][:, m]),
                                    module.goal)[0] for i in chosen[m]]
            module.set_observed(seqs, collapse_repeats=collapse_repeats)


@OBSERVATION_RULES.register("paper")
class PaperRule:
    """The paper's rule: a trajectory teaches the modules whose goal it reached or that
    recognize it; V' = max(V, eta^n V^o) inside planning (section II-D)."""

    def module_options(self) -> dict:
        """Keyword arguments for the modules' constructor (the paper's rule needs none)."""
        return {}

    def attribute(self, history: ObservationHistory, modules: Sequence,
                  recognition: Recognition, cutoff: float) -> list[list[int]]:
        """Trajectory i goes to module m when m's goal holds at some step of it, or when m's
        recognition period rate on it is at least ``cutoff``."""
        chosen: list[list[int]] = [[] for _ in modules]
        for i, reached in enumerate(history.reached(modules)):
            rates = None
            for m in range(len(modules)):
                if not reached[m]:
                    if rates is None:
                        g = recognition.trace(modules, history.state_vars[i],
                                              history.goals[i]).reliability
                        rates = [recognition.period_rate(row) for row in g]
                    if rates[m] < cutoff:
                        continue
                chosen[m].append(i)
        return chosen


@OBSERVATION_RULES.register("labelled")
class LabelledRule(PaperRule):
    """The observer is told what it watched: a trajectory teaches the module of its label (and
    those whose goal it reached), never by recognition — the ceiling of better attribution."""

    def attribute(self, history: ObservationHistory, modules: Sequence,
                  recognition: Recognition, cutoff: float) -> list[list[int]]:
        reached = history.reached(modules)
        return [[i for i, label in enumerate(history.labels)
                 if reached[i][m] or label == module.name] for m, module in enumerate(modules)]


@OBSERVATION_RULES.register("implicit_imitation")
class ImplicitImitationRule(PaperRule):
    """Price & Boutilier's implicit imitation (JAIR 2003): trajectories attributed as by the
    paper's rule; the demonstrator's observed chain enters an augmented Bellman backup, gated
    by a confidence test with ``c`` standard deviations (``ImplicitImitationBackup``)."""

    def __init__(self, c: float = 1.0):
        self.c = float(c)

    def module_options(self) -> dict:
        return {"backup": ImplicitImitationBackup(self.c)}
