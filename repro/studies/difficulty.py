"""How hard a behavior is for random exploration: the paper's own explanation of where
observation helps (a behavior a random learner rarely achieves gains most from watching)."""

from __future__ import annotations

from repro.pipeline import seeds
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.protocol import Protocol
from repro.pipeline.rollouts import hold


def random_exploration_success(protocol: Protocol, seed_index: int = 0) -> dict[str, float]:
    """Per behavior, the fraction of evaluation placements from which uniformly random actions,
    held as the learner holds its own (``learner.action_hold``, ``max_hold``), reach the goal
    within a learning episode (``learner.episode_steps``): what the learner's first, untrained
    episodes achieve. Seeded by (protocol seed, ``seed_index``)."""
    setup = EvaluationSetup(protocol, seed_index)
    world = setup.world
    rng = seeds.stream(protocol.seed, None, seed_index, "difficulty")
    n_actions = len(world.actions)
    out = {}
    for layout, col in zip(setup.layouts, setup.goal_col):
        wins = 0
        for placement in setup.placements:
            episode = world.new_episode(placement, "learner")
            frame = episode.frame()
            x, flags = world.state_vars(frame), world.goals(frame)
            ok, steps = bool(flags[col]), 0
            while not ok and steps < setup.learn_steps:
                s = layout.project(x)
                action = int(rng.integers(n_actions))
                x, flags, latched, periods = hold(world, layout, col, episode, action, s,
                                                  setup.learn_steps - steps, setup.hold_limit)
                steps += periods
                ok = bool(latched[col])
            wins += ok
        out[layout.name] = wins / len(setup.placements)
    return out
