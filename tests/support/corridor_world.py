"""A two-goal corridor with the ``World`` interface, registered as ``corridor``: the smallest
world in which a held action passes through one module's goal and leaves it again.

One row of ``width`` cells and one action, ``right`` (into the far wall it stays put). Two
behaviors, both over the variable ``lane`` (one bin: each module has one state besides its
goal), so a held action is never cut short by a change of state:

- ``gate``: the agent is in column ``gate``;
- ``end``: the agent is in the last column.

Every start is column 1. Practising ``gate``, one hold of ``gate - 1`` periods ends at the gate;
practising ``end``, one hold of ``width - 2`` periods runs through the gate (``gate``'s goal
holds at one substep, and no longer at the end of the hold) to the end. Cells, frames and the
journal are those of the ``grid`` world (support.gridworld_world).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.worlds import WORLDS
from repro.worlds.base import Behavior, Frame, Placement, Variable
from repro.worlds.params import check_actor, check_fields
from support.gridworld_world import GridEpisode, GridPlacement, GridWorld

GATE, END = range(2)


class CorridorWorld(GridWorld):
    """The ``corridor`` world; ``Params`` are its parameters."""

    name = "corridor"
    actions = ("right",)
    moves = ((1, 0),)

    @dataclass(frozen=True)
    class Params:
        """``width`` cells in one row, the ``gate`` column, ``episode_steps`` control periods of
        ``control_period`` s; ``observe_noise`` as in the grid world."""

        width: int = 8
        gate: int = 3
        episode_steps: int = 20
        control_period: float = 0.2
        observe_noise: float = 0.0

        def __post_init__(self):
            check_fields(self, integers={"width": (3, 1000), "gate": (1, 998),
                                         "episode_steps": (1, 100000)},
                         ranges={"control_period": (0.0, 5.0), "observe_noise": (0.0, 10.0)},
                         may_be_low=("observe_noise",))

    def __init__(self, params: CorridorWorld.Params | None = None):
        self.params = params or CorridorWorld.Params()
        p = self.params
        self.width, self.height, self.gate = int(p.width), 1, int(p.gate)
        self.variables = (Variable("x", 0.0, float(self.width), self.width),
                          Variable("lane", 0.0, 1.0, 1))
        self.behaviors = (Behavior("gate", ("lane",)), Behavior("end", ("lane",)))
        self.control_period = float(p.control_period)
        self.episode_steps = int(p.episode_steps)

    def goals(self, frame: Frame) -> np.ndarray:
        x, _ = self.cell(frame)
        return np.array([x == self.gate, x == self.width - 1], dtype=bool)

    def evaluation_placements(self, actor: str = "learner") -> list[Placement]:
        check_actor(actor)
        return [GridPlacement(points=((1.5, 0.5),), source="evaluation")]

    def random_placement(self, rng: np.random.Generator, actor: str = "learner") -> Placement:
        check_actor(actor)
        return GridPlacement(points=((1.5, 0.5),), source="random")

    def new_episode(self, placement: Placement, actor: str = "learner") -> GridEpisode:
        check_actor(actor)
        return GridEpisode(self, placement, actor)

    def expert_action(self, behavior: int, frame: Frame, phase: int) -> tuple[int, int]:
        return 0, phase


WORLDS.register("corridor", f"{__name__}:CorridorWorld",
                help="the test's two-goal corridor: a hold runs through one goal to the other")
