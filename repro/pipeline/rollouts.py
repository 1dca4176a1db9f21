"""Rollouts: the learner's hold of one action, the greedy policy of a module and a greedy
rollout from one placement, plus the plain-data chunks a worker runs them from
(docs/method.md, "Action duration" and "Evaluation and metrics").

Both sides of a trial act through these: learning holds an action with ``hold`` (every module's
goal flags computed, since every module learns from the period) and evaluation with
``greedy_rollout`` (only the rollout's own goal checked at the substeps).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from repro.learning.learners import module_from_state
from repro.schema import TIE_TOL
from repro.worlds import World, advancer, make_world, state_reader

# A map over chunks, like the builtin ``map``: ``rollout_map(fn, chunks)`` returns (or yields)
# ``fn(chunk)`` for every chunk, in order; where and in what order it runs them is its business.
RolloutMap = Callable[[Callable, Sequence], Iterable]
Rollout = tuple[tuple, tuple, bool]  # (states decided in, greedy actions taken, goal reached)


class GreedyPolicy:
    """Greedy action of one module: max ``Q(s, .)``, ties within ``TIE_TOL`` broken by a fixed
    preference array, so the policy is a function of Q alone. Memoized; valid while the
    module's values do not change (one evaluation point).

    Args:
        q_values: ``s -> (n_actions,)`` the values that rank the actions (a module's
            ``q_values``, or a fixed table's rows).
        preference: (n_states, n_actions) floats in [0, 1), the tie-break order.
        memo: known ``{state: action}`` of these same values, to start from.
    """

    def __init__(self, q_values: Callable[[int], np.ndarray], preference: np.ndarray,
                 memo: dict[int, int] | None = None):
        self.q_values = q_values
        self.preference = preference
        self.memo: dict[int, int] = dict(memo or {})

    def __call__(self, s: int) -> int:
        a = self.memo.get(s)
        if a is None:
            q = self.q_values(s)
            best = q >= q.max() - TIE_TOL
            a = self.memo[s] = int(np.argmax(np.where(best, self.preference[s], -1.0)))
        return a


def hold(world: World, module, col: int, episode, action: int, s_target: int,
         steps_left: int, limit: int, on_period: Callable | None = None):
    """Run ``action`` for one control period, or (``limit`` > 1, ``until_change``) until
    ``module``'s state changes from ``s_target``, its goal (world column ``col``) holds,
    ``limit`` periods pass or ``steps_left`` run out. Returns (state vars (n_vars,), goal flags
    now (n_behaviors,), goal flags latched during the hold (n_behaviors,), periods). The
    learning side's hold: every module learns from the period, so every flag is computed (a
    greedy rollout reads only its own, through ``Episode.advance``). ``on_period(x, flags)``,
    if given, is told every period's state vars and the goal flags latched in that period."""
    latched = np.zeros(len(world.behaviors), dtype=bool)
    periods = 0
    while True:
        now = episode.step(action, stop_on=col)
        latched |= now
        periods += 1
        frame = episode.frame()
        x = world.state_vars(frame)
        if on_period is not None:
            on_period(x, now)
        if latched[col] or periods >= min(limit, steps_left):
            break
        if module.project(x, False) != s_target:
            break
    return x, world.goals(frame), latched, periods


def greedy_rollout(world: World, module, col: int, policy: Callable[[int], int],
                   placement, steps: int, limit: int) -> Rollout:
    """One greedy rollout of ``module`` from ``placement`` for at most ``steps`` periods.

    The same periods and decisions as ``hold`` would give, through the episode's
    ``advance`` and ``state`` (``repro.worlds.advancer``, ``state_reader``): a greedy rollout
    reads only its own goal's flag, so only that predicate is checked at the substeps."""
    episode = world.new_episode(placement, "learner")
    advance, state = advancer(episode), state_reader(world, episode)
    project = module.project_one
    if world.goals(episode.frame())[col]:
        return (), (), True
    visited, actions, done = [], [], 0
    s = None  # the module's state now, once known (a hold that ends on a change knows it)
    while done < steps:
        if s is None:
            s = project(state())
        a = policy(s)
        visited.append(s)
        actions.append(a)
        budget = min(limit, steps - done)
        periods = 0
        while True:  # hold a until the module's state changes, its goal or the budget
            hit = advance(a, col)
            periods += 1
            if hit:
                return tuple(visited), tuple(actions), True
            if periods >= budget:
                s_next = None
                break
            s_next = project(state())
            if s_next != s:
                break
        done += periods
        s = s_next
    return tuple(visited), tuple(actions), False


@dataclass(frozen=True)
class RolloutChunk:
    """Everything a worker needs to run some greedy rollouts of one evaluation point, as plain
    data. ``modules``: module index j -> (the module's ``state_dict()``, its world goal column,
    its (n_states, n_actions) preference array, its greedy choices known so far as
    ``{state: action}``); ``items``: (j, placement) per rollout; ``steps`` and ``limit`` as for
    ``greedy_rollout``."""

    world_name: str
    world_params: dict
    steps: int
    limit: int
    modules: dict
    items: tuple


def simulate_rollouts(chunk: RolloutChunk) -> list[Rollout]:
    """The rollouts of ``chunk.items``, in order: the same ``greedy_rollout`` as in the trial's
    own process, on a rebuilt world and rebuilt modules (physics and values are exact copies,
    so the outcomes are the same bits)."""
    world = make_world(chunk.world_name, chunk.world_params)
    modules, policies, cols = {}, {}, {}
    for j, (state, col, preference, memo) in chunk.modules.items():
        modules[j] = module_from_state(state)
        policies[j] = GreedyPolicy(modules[j].q_values, preference, memo)
        cols[j] = col
    return [greedy_rollout(world, modules[j], cols[j], policies[j], placement, chunk.steps,
                           chunk.limit) for j, placement in chunk.items]
