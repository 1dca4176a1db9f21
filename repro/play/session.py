"""A person's demonstrations, one control period at a time (no window here: ``repro.play.window``
turns keys and the mouse into ``Command``s and shows what this records)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from repro.errors import ReproError
from repro.fileio import atomic_write_bytes
from repro.worlds import demofile
from repro.worlds.base import Command, Frame, World
from repro.worlds.expert import Demonstration


class PlaySession:
    """Demonstrations by a person acting as the other robot (actor ``"other"``, the learner
    watching), each from a placement drawn with ``numpy.random.default_rng(seed)`` in turn.

    ``advance(command)`` runs one control period and records the frame after it; a
    demonstration ends by ``finish()`` (a key) or by itself when ``behavior``'s goal is
    reached. Finished demonstrations are appended to ``out`` (when given) at once."""

    def __init__(self, world: World, seed: int = 0, behavior: str | None = None,
                 out: str | os.PathLike | None = None):
        self.world = world
        self.rng = np.random.default_rng(seed)
        names = [b.name for b in world.behaviors]
        if behavior is not None and behavior not in names:
            raise ReproError(f"unknown behavior {behavior!r} of world {world.name!r} "
                             f"(known: {', '.join(names)})")
        self.behavior = behavior
        self._b = None if behavior is None else names.index(behavior)
        self.out = None if out is None else Path(out)
        if self.out is not None and not self.out.parent.is_dir():
            raise ReproError("no such folder for the demonstration file", str(self.out))
        if self.out is not None and self.out.exists() and self.out.stat().st_size > 0:
            demofile.read(self.out, world=world.name, behaviors=names)  # refuse a bad file now
        self.done: list[Demonstration] = []
        self.start()

    def start(self) -> None:
        """A new demonstration from the next placement (redrawn while the goal already holds)."""
        while True:
            placement = self.world.random_placement(self.rng, actor="other")
            self.episode = self.world.new_episode(placement, actor="other")
            first = self.episode.frame()
            if self._b is None or not self.world.goals(first)[self._b]:
                break
        self.frames: list[Frame] = [first]
        self.times: list[float] = [self.episode.time]
        self.goal_reached = False

    @property
    def frame(self) -> Frame:
        """The latest recorded frame."""
        return self.frames[-1]

    def advance(self, command: Command | None) -> bool:
        """One control period of ``command``; True when it reached the behavior's goal (the
        demonstration is then finished and the next one started)."""
        latched = self.episode.step(command, stop_on=self._b)
        self.frames.append(self.episode.frame())
        self.times.append(self.episode.time)
        if self._b is not None and latched[self._b]:
            self.goal_reached = True
            self.finish()
            return True
        return False

    def finish(self) -> Demonstration:
        """End the demonstration in progress: keep it (append it to ``out``) and start the
        next one."""
        demo = Demonstration(world=self.world.name, label=self.behavior,
                             times=tuple(self.times), frames=tuple(self.frames),
                             success=self.goal_reached)
        if self.out is not None:
            old = self.out.read_bytes() if self.out.exists() else b""
            if old and not old.endswith(b"\n"):
                old += b"\n"
            atomic_write_bytes(self.out, old + (demofile.dumps(demo) + "\n").encode("utf-8"))
        self.done.append(demo)
        self.start()
        return demo

    def discard(self) -> None:
        """Drop the demonstration in progress and start the next one."""
        self.start()
