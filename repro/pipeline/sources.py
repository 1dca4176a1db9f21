"""Sources of demonstrations for observation episodes: the scripted expert, or a recorded file
(a person's or another robot's demonstrations, docs/method.md "Demonstrators").

A source hands the learner what the observer saw of one demonstration, never the actions: an
``Observed``. Both sources replay through the world's observer model, so a file written by
``repro demonstrate`` is seen exactly as the expert's live demonstrations are.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from repro.learning.registry import Registry
from repro.worlds import World
from repro.worlds.expert import Demonstration, demonstrate

SOURCES = Registry("observation.source")


@dataclass(frozen=True)
class Observed:
    """One demonstration as the observer saw it: ``state_vars`` (T, n_vars) of its noisy view,
    ``goals`` (T, n_behaviors) the world's goal predicates on that view, ``label`` the behavior
    shown (known to the experiment, told to the learner only by rules that are told it) and
    ``dt`` seconds per step."""

    state_vars: np.ndarray
    goals: np.ndarray
    label: str | None
    dt: float


def seen(world: World, frames: Sequence, rng: np.random.Generator | None,
         label: str | None) -> Observed:
    """Frames (true positions, the demonstrator's view) through the observer: with ``rng``,
    the world's noisy observer model; without, as they are."""
    view = [world.observe(f, rng) for f in frames] if rng is not None else list(frames)
    x = np.array([world.state_vars(f) for f in view])
    flags = np.array([world.goals(f) for f in view], dtype=bool)
    return Observed(x, flags, label, world.control_period)


@SOURCES.register("expert")
class ExpertSource:
    """The world's scripted expert shows the behaviors ``shown`` (world indices) one at a time,
    in a seeded shuffled cycle, each from a random demonstration start.

    Args:
        steps: control periods the expert may take; noise: its random-action probability;
        tail: periods the observer keeps watching after it stops.
    """

    def __init__(self, world: World, shown: Sequence[int], steps: int, noise: float,
                 tail: int):
        self.world, self.shown = world, list(shown)
        self.steps, self.noise, self.tail = steps, noise, tail
        self._queue: list[int] = []

    def watch(self, behavior: int, rng: np.random.Generator) -> Observed:
        """One demonstration of ``behavior`` (world index), seen through the noisy observer."""
        w = self.world
        demo = demonstrate(w, behavior, w.random_placement(rng, actor="other"), rng,
                           steps=self.steps, noise=self.noise, tail=self.tail, actor="other")
        return seen(w, demo.frames, rng, w.behaviors[behavior].name)

    def next(self, rng: np.random.Generator) -> Observed:
        """The next behavior of the shuffled cycle, demonstrated."""
        if not self._queue:
            self._queue = list(rng.permutation(self.shown))
        return self.watch(int(self._queue.pop(0)), rng)


@SOURCES.register("file")
class RecordedSource:
    """Recorded demonstrations (a demonstration file, read and validated before any trial),
    taken in a seeded shuffled cycle and seen through the noisy observer."""

    def __init__(self, world: World, demonstrations: Sequence[Demonstration]):
        if not demonstrations:
            raise ValueError("a recorded source needs at least one demonstration")
        self.world, self.demos = world, list(demonstrations)
        self._queue: list[int] = []

    def next(self, rng: np.random.Generator) -> Observed:
        if not self._queue:
            self._queue = [int(i) for i in rng.permutation(len(self.demos))]
        demo = self.demos[self._queue.pop(0)]
        return seen(self.world, demo.frames, rng, demo.label)
