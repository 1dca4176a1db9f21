"""A tiny discrete grid world for the learning tests (the paper's Fig. 4 setting).

Cells ``(x, y)`` with ``0 <= x < width``, ``0 <= y < height``; ``y = height - 1`` is the top
row and the goal is its centre cell. Four moves (up, down, left, right); a move into a wall
stays put. The state-variable vector is ``(x, y)`` as floats; one goal flag, set in the goal cell.
A module over it uses ``var_index=(0, 1)`` and ``grid_quantizer``: state ``x * height + y``.
"""

from __future__ import annotations

import numpy as np

from repro.learning import BehaviorModule, Quantizer

MOVES = np.array([(0, 1), (0, -1), (-1, 0), (1, 0)])  # up, down, left, right
UP, DOWN, LEFT, RIGHT = range(4)


class Grid:
    def __init__(self, width: int = 7, height: int = 7):
        self.width, self.height = width, height
        self.goal_cell = (width // 2, height - 1)
        self.start_cell = (width // 2, 0)

    def step(self, cell, action: int) -> tuple[int, int]:
        x, y = np.clip(np.asarray(cell) + MOVES[action], 0, [self.width - 1, self.height - 1])
        return int(x), int(y)

    def at_goal(self, cell) -> bool:
        return tuple(cell) == self.goal_cell

    def distance(self, cell) -> int:
        """Moves needed to reach the goal."""
        return abs(cell[0] - self.goal_cell[0]) + abs(cell[1] - self.goal_cell[1])

    def quantizer(self) -> Quantizer:
        return Quantizer([0, 0], [self.width, self.height], [self.width, self.height])

    def module(self, **kwargs) -> BehaviorModule:
        return BehaviorModule("reach_top", (0, 1), self.quantizer(), 4, **kwargs)

    def cells(self):
        return [(x, y) for x in range(self.width) for y in range(self.height)]

    def vars_and_goals(self, cells) -> tuple[np.ndarray, np.ndarray]:
        """(T, 2) float state variables and (T, 1) goal flags of a cell sequence."""
        x = np.array(cells, dtype=float) + 0.5  # bin centres
        return x, np.array([[self.at_goal(c)] for c in cells])

    def state(self, module: BehaviorModule, cell) -> int:
        x, g = self.vars_and_goals([cell])
        return module.project(x[0], g[0, 0])

    def demonstration(self, start, rng: np.random.Generator) -> list[tuple[int, int]]:
        """A shortest path from ``start`` to the goal, choosing at random among moves that get
        closer (the demonstrator's actions are never shown, only this cell sequence)."""
        path = [tuple(start)]
        while not self.at_goal(path[-1]):
            good = [a for a in range(4) if self.distance(self.step(path[-1], a))
                    < self.distance(path[-1])]
            path.append(self.step(path[-1], good[rng.integers(len(good))]))
        return path

    def teach_everything(self, module: BehaviorModule) -> None:
        """Record every move from every non-goal cell once and plan: a fully learned module."""
        for cell in self.cells():
            if self.at_goal(cell):
                continue
            for a in range(4):
                nxt = self.step(cell, a)
                module.record(self.state(module, cell), a, self.state(module, nxt))
        module.plan()

    def episode(self, module, rng, epsilon: float, max_steps: int, learn: bool) -> bool:
        """One episode from the start cell; records and plans when ``learn``. True on success."""
        cell = self.start_cell
        for _ in range(max_steps):
            s = self.state(module, cell)
            a = module.epsilon_greedy(s, epsilon, rng) if learn else module.greedy(s, rng)
            nxt = self.step(cell, a)
            if learn:
                module.record(s, a, self.state(module, nxt))
            cell = nxt
            if self.at_goal(cell):
                break
        if learn:
            module.plan()
        return self.at_goal(cell)
