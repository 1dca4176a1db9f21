"""The learner: every behavior module of one robot, learning together (section II-A of the
paper; docs/method.md, "The learner").

The trial loop talks to a ``Learner`` through five calls, in the order it runs them: ``states``
(the modules' states of what the robot sees), ``act`` (the target module's exploring choice),
``update`` (one own transition, taught to every module: shared experience), ``end_episode``
and, for what it watched, ``observe`` then ``assimilate`` (attribution of the whole history and
planning). ``period`` reports each control period of a held action. What kind of module
learns (``learner.kind``), how observation enters it (``learner.observation_rule``), where a
shared transition ends (``learner.shared_hold``) and how it recognizes (``recognition``) are
members of registries; the loop never asks which.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from repro.learning.module import BehaviorModule
from repro.learning.observation import ObservationHistory, observe_trajectory_rewards
from repro.learning.recognizers import Recognition
from repro.learning.sharing import ActingHold
from repro.learning.tabular import LEARNER_KINDS
from repro.schema import RECOGNITION_THRESHOLD

__all__ = ["LEARNER_KINDS", "Learner", "module_from_state"]


def module_from_state(state) -> object:
    """Rebuild a module of any kind from its ``state_dict()``: its ``kind`` entry names the
    member of ``LEARNER_KINDS``; the paper's model-based module's files carry none."""
    kind = str(state["kind"]) if "kind" in state else LEARNER_KINDS.name_of(BehaviorModule)
    return LEARNER_KINDS.get(kind).from_state_dict(state)


class Learner:
    """The behavior modules of one robot, one per behavior.

    Args:
        modules: module i learns behavior i; each has the module interface of
            ``BehaviorModule`` (``project``, ``record``, ``plan``, ``q_values`` ...).
        rule: the observation rule (a member of ``OBSERVATION_RULES``).
        recognition: how the learner recognizes what it watches (used for attribution).
        cutoff: a trajectory is attributed by recognition when the module's period rate on
            it is at least this.
        plan_every: ``"episode"``, ``"step"`` or ``"never"`` (the caller plans).
        collapse_repeats: passed to ``set_observed``.
        sharing: how a hold becomes every module's transitions (a member of
            ``SHARED_HOLDS``, ``learner.shared_hold``); by default ``ActingHold()``.
    """

    def __init__(self, modules: Sequence, rule, recognition: Recognition,
                 cutoff: float = RECOGNITION_THRESHOLD, plan_every: str = "episode",
                 collapse_repeats: bool = False, sharing=None):
        self.modules = list(modules)
        self.rule = rule
        self.recognition = recognition
        self.cutoff = float(cutoff)
        self.plan_every = plan_every
        self.collapse_repeats = collapse_repeats
        self.sharing = sharing if sharing is not None else ActingHold()
        self.history = ObservationHistory()
        self.attributed: list[list[int]] = [[] for _ in self.modules]
        self.decisions = 0
        self.untried_decisions = 0

    # -- own experience -------------------------------------------------------------------
    def states(self, state_vars: np.ndarray, goals: np.ndarray) -> list[int]:
        """Every module's state of one frame. ``state_vars`` (n_vars,); ``goals`` (M,) bool in
        module order."""
        return [m.project(state_vars, bool(goals[j])) for j, m in enumerate(self.modules)]

    def act(self, target: int, states: Sequence[int], epsilon: float,
            rng: np.random.Generator) -> int:
        """The epsilon-greedy choice of module ``target`` in its state."""
        module = self.modules[target]
        action = module.epsilon_greedy(states[target], epsilon, rng)
        self.decisions += 1
        self.untried_decisions += not module.tried(states[target])[action]
        self.sharing.decide(self.modules, target, states, action)
        return action

    def period(self, state_vars: np.ndarray, latched: np.ndarray) -> None:
        """One control period of the held action: ``state_vars`` (n_vars,) at its end,
        ``latched`` (M,) bool in module order, the goals that held at some substep of it."""
        self.sharing.period(self.modules, state_vars, latched)

    def update(self, states: Sequence[int], action: int, state_vars: np.ndarray,
               latched: np.ndarray) -> None:
        """The end of one held action: one own transition, taught to every module in its own
        projection (how, ``self.sharing`` says).

        Args:
            states: each module's state when the action began.
            action: the action held.
            state_vars: (n_vars,) where the hold ended.
            latched: (M,) bool, in module order: which goals held at some substep of it.
        """
        self.sharing.end_hold(self.modules, states, action, state_vars, latched)
        if self.plan_every == "step":
            self.plan()

    def end_episode(self) -> None:
        self.sharing.end_episode(self.modules)
        if self.plan_every == "episode":
            self.plan()

    def plan(self) -> None:
        for m in self.modules:
            m.plan()

    # -- observation ----------------------------------------------------------------------
    def observe(self, state_vars: np.ndarray, goals: np.ndarray, label: str | None) -> None:
        """Keep one watched trajectory and feed the rewards the demonstrator was paid.
        ``state_vars`` (T, n_vars); ``goals`` (T, M) in module order; ``label`` is kept for
        rules that are told it."""
        self.history.add(state_vars, goals, label)
        observe_trajectory_rewards(self.modules, state_vars, goals)

    def assimilate(self) -> None:
        """Attribute the whole history with the current values, rebuild each module's observed
        value from its trajectories, and plan (after every phase, when anything was watched)."""
        if not len(self.history):
            return
        self.attributed = self.rule.attribute(self.history, self.modules, self.recognition,
                                              self.cutoff)
        self.history.assign(self.modules, self.attributed, self.collapse_repeats)
        self.plan()
