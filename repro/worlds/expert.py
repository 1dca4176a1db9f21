"""Scripted demonstrations: a world's expert controller run with execution noise."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.worlds.base import Frame, Placement, World


@dataclass(frozen=True)
class Demonstration:
    """One demonstration: true frames at t = 0 and after every control period (the expert's steps
    and then ``tail`` idle periods), their times in seconds, and whether the goal was reached."""

    world: str
    label: str | None
    times: tuple[float, ...]
    frames: tuple[Frame, ...]
    success: bool


def demonstrate(
    world: World,
    behavior: int,
    placement: Placement,
    rng: np.random.Generator,
    steps: int | None = None,
    noise: float = 0.1,
    tail: int = 3,
    actor: str = "other",
) -> Demonstration:
    """Run the expert for ``behavior`` (index) from ``placement``, ``actor`` acting (by default
    the other agent, the learner watching).

    Each control period the expert's action is replaced by a uniformly random one with
    probability ``noise``. The demonstration stops at the first substep where the behavior's goal
    holds, or after ``steps`` control periods (default ``world.episode_steps``); then the actor
    idles for ``tail`` more periods, which the observer keeps watching."""
    steps = world.episode_steps if steps is None else steps
    episode = world.new_episode(placement, actor=actor)
    frames = [episode.frame()]
    times = [episode.time]
    phase = 0
    success = bool(world.goals(frames[0])[behavior])
    n_actions = len(world.actions)
    for _ in range(steps):
        if success:
            break
        action, phase = world.expert_action(behavior, frames[-1], phase)
        if rng.random() < noise:
            action = int(rng.integers(n_actions))
        latched = episode.step(action, stop_on=behavior)
        frames.append(episode.frame())
        times.append(episode.time)
        success = bool(latched[behavior])
    for _ in range(tail):
        episode.step(None)
        frames.append(episode.frame())
        times.append(episode.time)
    return Demonstration(
        world=world.name,
        label=world.behaviors[behavior].name,
        times=tuple(times),
        frames=tuple(frames),
        success=success,
    )


def demonstrate_all(
    world: World, behavior: int, seed: int = 0, actor: str = "other", noise: float = 0.1,
    tail: int = 3,
) -> list[Demonstration]:
    """The expert for ``behavior`` from every evaluation placement of ``actor``'s seat, in
    placement order. Demonstration i draws its noise from a generator keyed by (``seed``, i),
    so the list is the same on every call."""
    demos = []
    for i, placement in enumerate(world.evaluation_placements(actor)):
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(i,))))
        demos.append(demonstrate(world, behavior, placement, rng, noise=noise, tail=tail,
                                 actor=actor))
    return demos
