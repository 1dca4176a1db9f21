"""A discrete grid world with the ``World`` interface (repro/worlds/base.py), registered as
``testgrid`` (the user-facing ``grid`` is repro/worlds/grid.py), so the behavior tests can run
the real trial loop (``run_trial``) in milliseconds.

Cells ``(x, y)``, ``0 <= x < width``, ``0 <= y < height``; four moves (up, down, left, right), a
move into a wall stays put; one move per control period (one "substep"). Frames hold the cell
centre ``agent = (x + 0.5, y + 0.5)``. Three behaviors, chosen so that their goals never lie on
each other's expert paths:

- ``west``: reach column 0 (variables ``x``) -- near the start region, found by chance;
- ``east``: reach column ``width - 1`` (variables ``x, y``) -- far: a random walk of
  ``episode_steps`` periods from the start region practically never gets there, the expert
  (always "right") does;
- ``north``: reach the top row (variables ``x, y``) -- near.

Starts (learning, demonstration, evaluation) lie in columns ``1 .. start_columns`` below the top
row. Both agents are the same point: ``actor`` only changes who is said to act.

``JOURNAL`` is the test's instrument: every episode appends a dict (``actor``, ``source`` of its
placement -- ``"random"`` or ``"evaluation"`` --, ``start`` cell, ``steps``: one ``(action, cell
after, latched goal flags)`` per period). Tests clear it before a trial and read it afterwards
to check the loop against what really happened in the world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.worlds import WORLDS
from repro.worlds.base import Behavior, Command, Frame, Placement, Shape, Variable
from repro.worlds.params import check_actor, check_fields

MOVES = ((0, 1), (0, -1), (-1, 0), (1, 0))  # up, down, left, right
UP, DOWN, LEFT, RIGHT = range(4)
WEST, EAST, NORTH = range(3)
JOURNAL: list[dict] = []


@dataclass(frozen=True)
class GridPlacement(Placement):
    """A start cell; ``source`` says which list it came from (for the journal)."""

    source: str = "random"


class GridWorld:
    """The ``grid`` world; ``Params`` are its parameters."""

    name = "testgrid"
    frame_keys = ("agent",)
    actions = ("up", "down", "left", "right")
    moves = MOVES  # (dx, dy) of each action

    @dataclass(frozen=True)
    class Params:
        """``width`` x ``height`` cells; starts in columns 1 .. ``start_columns``;
        ``episode_steps`` control periods of ``control_period`` s; ``observe_noise``: standard
        deviation (cells) of the observer's position estimate."""

        width: int = 14
        height: int = 2
        start_columns: int = 2
        episode_steps: int = 40
        control_period: float = 0.2
        observe_noise: float = 0.0

        def __post_init__(self):
            check_fields(self, integers={"width": (3, 1000), "height": (2, 1000),
                                         "start_columns": (1, 1000),
                                         "episode_steps": (1, 100000)},
                         ranges={"control_period": (0.0, 5.0), "observe_noise": (0.0, 10.0)},
                         may_be_low=("observe_noise",))

    grasps = False

    def __init__(self, params: GridWorld.Params | None = None):
        self.params = params or GridWorld.Params()
        p = self.params
        self.width, self.height = int(p.width), int(p.height)
        self.variables = (Variable("x", 0.0, float(self.width), self.width),
                          Variable("y", 0.0, float(self.height), self.height))
        self.behaviors = (Behavior("west", ("x",)), Behavior("east", ("x", "y")),
                          Behavior("north", ("x", "y")))
        self.control_period = float(p.control_period)
        self.episode_steps = int(p.episode_steps)

    # -- frames ------------------------------------------------------------------------------
    @staticmethod
    def cell(frame: Frame) -> tuple[int, int]:
        x, y = np.floor(frame["agent"]).astype(int)
        return int(x), int(y)

    def state_vars(self, frame: Frame) -> np.ndarray:
        return np.array(frame["agent"], dtype=float)

    def goals(self, frame: Frame) -> np.ndarray:
        x, y = self.cell(frame)
        return np.array([x == 0, x == self.width - 1, y == self.height - 1], dtype=bool)

    # -- placements and episodes -------------------------------------------------------------
    def evaluation_placements(self, actor: str = "learner") -> list[Placement]:
        check_actor(actor)
        return [GridPlacement(points=((x + 0.5, y + 0.5),), source="evaluation")
                for x in range(1, self.params.start_columns + 1)
                for y in range(self.height - 1)]

    def random_placement(self, rng: np.random.Generator, actor: str = "learner") -> Placement:
        check_actor(actor)
        x = int(rng.integers(1, self.params.start_columns + 1))
        y = int(rng.integers(0, self.height - 1))
        return GridPlacement(points=((x + 0.5, y + 0.5),), source="random")

    def new_episode(self, placement: Placement, actor: str = "learner") -> GridEpisode:
        check_actor(actor)
        return GridEpisode(self, placement, actor)

    def observe(self, frame: Frame, rng: np.random.Generator) -> Frame:
        noise = self.params.observe_noise
        if noise == 0:
            return {k: np.array(v, dtype=float) for k, v in frame.items()}
        return {k: np.asarray(v, float) + rng.normal(0.0, noise, 2) for k, v in frame.items()}

    def expert_action(self, behavior: int, frame: Frame, phase: int) -> tuple[int, int]:
        return (LEFT, RIGHT, UP)[behavior], phase

    # -- extent, drive, picture ----------------------------------------------------------------
    @property
    def top_speed(self) -> float:
        """One cell per control period."""
        return 1.0 / self.control_period

    def extent(self):
        return (0.0, float(self.width)), (0.0, float(self.height))

    def view(self):
        return (-0.5, self.width + 0.5), (-0.5, self.height + 0.5)

    def sketch(self, frame: Frame, actor: str = "other") -> list[Shape]:
        check_actor(actor)
        x, y = (float(v) for v in frame["agent"])
        return [Shape("rect", (0.0, 0.0), (float(self.width), float(self.height)),
                      fill=(240, 240, 240), edge=(0, 0, 0)),
                Shape("disc", (x, y), (0.3, 0.3), fill=(31, 119, 180), label=actor[0].upper())]


class GridEpisode:
    """One rollout; appends its record to ``JOURNAL``."""

    def __init__(self, world: GridWorld, placement: Placement, actor: str):
        self.world = world
        (x, y), = placement.points
        self.pos = (int(np.floor(x)), int(np.floor(y)))
        self.time = 0.0
        self.record = {"actor": actor, "source": getattr(placement, "source", "random"),
                       "start": self.pos, "steps": []}
        JOURNAL.append(self.record)

    def frame(self) -> Frame:
        return {"agent": np.array([self.pos[0] + 0.5, self.pos[1] + 0.5])}

    def step(self, action: int | Command | None, stop_on: int | None = None) -> np.ndarray:
        if isinstance(action, Command):  # a drive: one cell, the move most along it
            along = [dx * action.vx + dy * action.vy for dx, dy in self.world.moves]
            best = int(np.argmax(along))
            action = best if along[best] > 0 else None
        if action is not None:
            dx, dy = self.world.moves[action]
            self.pos = (min(max(self.pos[0] + dx, 0), self.world.width - 1),
                        min(max(self.pos[1] + dy, 0), self.world.height - 1))
        self.time += self.world.control_period
        latched = self.world.goals(self.frame())
        self.record["steps"].append((action, self.pos, tuple(bool(f) for f in latched)))
        return latched


WORLDS.register("testgrid", f"{__name__}:GridWorld",
                help="the test's discrete grid world")
