"""How one held action becomes a transition of every module (shared experience under the
action hold; docs/method.md, "Shared experience"): ``learner.shared_hold``.

The acting module holds its action until *its* state changes (the hold of docs/method.md). A
module that did not choose the action has other variables, and its state may change several
times during that hold, or not at all while the acting module's state changes after one
period. The two members read "a transition of module m" differently:

- ``acting``: the acting module's hold is one transition of every module, from its state when
  the hold began to its state when the hold ended;
- ``own``: each module cuts the stream of control periods where its own hold would end: its
  state changes, its goal holds, ``max_hold`` periods pass, or the episode ends. A piece cut
  short by a change of action before any of those is not a transition of that module's hold
  and is not recorded. The acting module's transitions are the same under both.

A member is told of every decision (``decide``), every control period (``period``), the end of
every hold (``end_hold``) and of the episode (``end_episode``); it records into the modules
with their ``record``. It sees states and goal flags only, never the physics.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from repro.learning.registry import Registry

SHARED_HOLDS = Registry("learner.shared_hold")


@SHARED_HOLDS.register("acting", help="the acting module's hold is one transition of every "
                       "module")
class ActingHold:
    """Every module records (its state at the decision, the action, its state where the
    acting module's hold ended), the goal state where its goal held at some substep."""

    def __init__(self, max_hold: int = 10):
        self.max_hold = int(max_hold)

    def decide(self, modules: Sequence, target: int, states: Sequence[int], action: int) -> None:
        pass

    def period(self, modules: Sequence, state_vars: np.ndarray, latched: np.ndarray) -> None:
        pass

    def end_hold(self, modules: Sequence, states: Sequence[int], action: int,
                 state_vars: np.ndarray, latched: np.ndarray) -> None:
        for j, m in enumerate(modules):
            if states[j] == m.goal:
                continue  # a step that began at the goal teaches nothing (docs/method.md)
            m.record(states[j], action, m.goal if latched[j] else m.project(state_vars, False))

    def end_episode(self, modules: Sequence) -> None:
        pass


@SHARED_HOLDS.register("own", help="each module records a transition where its own hold "
                       "would end: its state changes, its goal holds, max_hold periods pass")
class OwnHold:
    """Per module, an open piece (state it began in, action, periods so far), cut at the
    control period where the module's own hold would end."""

    def __init__(self, max_hold: int = 10):
        if max_hold < 1:
            raise ValueError("max_hold must be at least 1")
        self.max_hold = int(max_hold)
        self.open: dict[int, list] = {}  # module index -> [state, action, periods]

    def decide(self, modules: Sequence, target: int, states: Sequence[int], action: int) -> None:
        for j, m in enumerate(modules):
            piece = self.open.get(j)
            if piece is not None and piece[1] != action:
                del self.open[j]  # cut by another action: not a hold of this module's
                piece = None
            if piece is None and states[j] != m.goal:
                self.open[j] = [int(states[j]), int(action), 0]

    def period(self, modules: Sequence, state_vars: np.ndarray, latched: np.ndarray) -> None:
        for j in list(self.open):
            m, piece = modules[j], self.open[j]
            s0, a = piece[0], piece[1]
            piece[2] += 1
            if latched[j]:
                m.record(s0, a, m.goal)
                del self.open[j]  # the next piece begins at a decision away from the goal
                continue
            s = m.project(state_vars, False)
            if s != s0:
                m.record(s0, a, s)
                self.open[j] = [int(s), a, 0]
            elif piece[2] >= self.max_hold:
                m.record(s0, a, s0)
                self.open[j] = [s0, a, 0]

    def end_hold(self, modules: Sequence, states: Sequence[int], action: int,
                 state_vars: np.ndarray, latched: np.ndarray) -> None:
        pass

    def end_episode(self, modules: Sequence) -> None:
        for j, (s0, a, periods) in self.open.items():
            if periods:  # ran out of the episode's periods, as the acting module's hold does
                modules[j].record(s0, a, s0)
        self.open.clear()
