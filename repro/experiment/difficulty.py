"""How hard a behavior is for random exploration: the paper's own explanation of where
observation helps (a behavior a random learner rarely achieves gains most from watching)."""

from __future__ import annotations

from repro.experiment import seeds
from repro.experiment.protocol import Protocol
from repro.experiment.trial import _Trial


def random_exploration_success(protocol: Protocol, seed_index: int = 0) -> dict[str, float]:
    """Per behavior, the fraction of evaluation placements from which uniformly random actions,
    held as the learner holds its own (``learner.action_hold``, ``max_hold``), reach the goal
    within a learning episode (``learner.episode_steps``): what the learner's first, untrained
    episodes achieve. Seeded by (protocol seed, ``seed_index``)."""
    trial = _Trial(protocol, "self", seed_index)
    rng = seeds.stream(protocol.seed, None, seed_index, "difficulty")
    n_actions = len(trial.world.actions)
    out = {}
    for j, module in enumerate(trial.modules):
        col = trial.goal_col[j]
        wins = 0
        for placement in trial.placements:
            episode = trial.world.new_episode(placement, "learner")
            frame = episode.frame()
            x, flags = trial.world.state_vars(frame), trial.world.goals(frame)
            ok, steps = bool(flags[col]), 0
            while not ok and steps < trial.learn_steps:
                s = module.project(x, False)
                action = int(rng.integers(n_actions))
                x, flags, latched, periods = trial.hold(episode, j, action, s,
                                                        trial.learn_steps - steps)
                steps += periods
                ok = bool(latched[col])
            wins += ok
        out[module.name] = wins / len(trial.placements)
    return out

