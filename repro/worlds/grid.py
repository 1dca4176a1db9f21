"""The grid world of Takahashi, Tamura & Asada's Fig. 4: one agent moving cell by cell toward a
goal cell, the world in which the paper argues for recognition by the rise of value.

A discrete world, no physics: a move is instantaneous and exact, so the only thing that differs
between two demonstrations is the path. Registered as ``grid`` (``repro.worlds``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from repro.errors import ReproError
from repro.worlds.base import Behavior, Command, Frame, Placement, Shape, Variable
from repro.worlds.params import check_actor

MOVES = ((0, 1), (0, -1), (-1, 0), (1, 0))  # up, down, left, right: (dx, dy) in cells
EXPERTS = ("optimal", "detour", "random")
_INTEGERS = {"width": (2, 100), "height": (2, 100), "episode_steps": (1, 100000),
             "expert_seed": (0, 2**62)}


def _default_goals(width: int, height: int) -> tuple[tuple[str, int, int], ...]:
    # Fig. 4's goal at the top centre, and two more on the side walls' middles, so that
    # recognition has behaviors to tell apart
    return (("top", width // 2, height - 1), ("left", 0, height // 2),
            ("right", width - 1, height // 2))


@dataclass(frozen=True)
class Params:
    """Parameters of the grid world (a protocol's ``world.params``)."""

    width: int = 9  # cells along x
    height: int = 7  # cells along y
    # behavior name -> goal cell [x, y]; default: top (Fig. 4's top centre), left, right
    goals: Mapping | None = None
    episode_steps: int = 40  # default episode length, control periods (moves)
    control_period: float = 0.2  # seconds per move, as in the other worlds' time axes
    observe_noise: float = 0.0  # observer's Gaussian position noise, cells
    # the scripted expert: "optimal" (uniform among the moves that shorten the way to the
    # goal: one of the many optimal policies), "detour" (with probability `detour`, a move that
    # does not shorten it, else an optimal move: suboptimal but goal-directed), "random"
    expert: str = "optimal"
    detour: float = 0.3
    expert_seed: int = 0  # the expert's own choices (ties, detours) derive from this

    def __post_init__(self):
        for name, (lo, hi) in _INTEGERS.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise ReproError(f"must be an integer {lo}..{hi} (got {v!r})", key=name)
        for name, hi in (("control_period", 5.0), ("observe_noise", 10.0), ("detour", 1.0)):
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
            if not ok or not (0 <= v <= hi) or (name == "control_period" and v == 0):
                raise ReproError(f"must be a number in {'(0' if name == 'control_period' else '[0'}"
                                 f", {hi:g}] (got {v!r})", key=name)
        if self.expert not in EXPERTS:
            raise ReproError(f"must be one of {', '.join(EXPERTS)} (got {self.expert!r})",
                             key="expert")
        object.__setattr__(self, "goals", self._checked_goals())

    def _checked_goals(self) -> tuple[tuple[str, int, int], ...]:
        if self.goals is None:
            return _default_goals(self.width, self.height)
        if isinstance(self.goals, tuple) and all(isinstance(g, tuple) for g in self.goals):
            items = [(g[0], g[1:]) for g in self.goals]  # already checked (a copy of Params)
        elif isinstance(self.goals, Mapping) and self.goals:
            items = list(self.goals.items())
        else:
            raise ReproError(f"must be a mapping of behavior name to cell [x, y] (got "
                             f"{self.goals!r})", key="goals")
        out, cells = [], set()
        for name, cell in items:
            ok = (isinstance(cell, (list, tuple)) and len(cell) == 2
                  and all(isinstance(c, int) and not isinstance(c, bool) for c in cell))
            if not isinstance(name, str) or not name.isidentifier() or not ok:
                raise ReproError(f"must be a cell [x, y] of integers (got {cell!r})",
                                 key=f"goals.{name}")
            x, y = cell
            if not (0 <= x < self.width and 0 <= y < self.height):
                raise ReproError(f"cell [{x}, {y}] is outside the {self.width} x {self.height} "
                                 "grid", key=f"goals.{name}")
            if (x, y) in cells:
                raise ReproError(f"cell [{x}, {y}] is another behavior's goal",
                                 key=f"goals.{name}")
            cells.add((x, y))
            out.append((name, int(x), int(y)))
        return tuple(out)


class GridWorld:
    """An agent on a walled ``width`` x ``height`` grid of cells, moving one cell per step.

    ## Description
    Fig. 4 of Takahashi, Tamura & Asada, "Mutual Development of Behavior Acquisition and
    Recognition based on Value System" (section II-C): the only reward is at a goal cell at the
    top centre, and many optimal and suboptimal paths lead there. Both agents (learner and
    demonstrator) are the same kind of point; one acts at a time, and the frame holds only the
    actor, so ``actor`` changes nothing but who is said to act. No physics: a move is exact.

    ## Cells and units
    Cell ``(i, j)``, ``0 <= i < width``, ``0 <= j < height``, ``j`` up; its centre is the point
    ``(i + 0.5, j + 0.5)`` in cell units. The frame's one point, ``agent``, is the centre of the
    agent's cell.

    ## Actions
    | index | name    | move        |
    |-------|---------|-------------|
    | 0     | `up`    | (0, +1)     |
    | 1     | `down`  | (0, -1)     |
    | 2     | `left`  | (-1, 0)     |
    | 3     | `right` | (+1, 0)     |

    A move into the outer wall leaves the agent where it is. ``None`` stands still; a
    ``Command`` moves along its larger velocity component (a person at the arrow keys).

    ## State variables
    ``x``, ``y``: the agent's position, ranges [0, width] and [0, height], one bin per cell (a
    module's state is the agent's cell).

    ## Behaviors and goals
    One per entry of ``goals`` (name -> cell): the goal holds while the agent is on that cell.
    Default ``top`` at (width // 2, height - 1) (Fig. 4), ``left`` at (0, height // 2),
    ``right`` at (width - 1, height // 2). Every module sees ``(x, y)``.

    ## Starts
    Learning, demonstration and evaluation starts: every cell that is no behavior's goal
    (evaluation: all of them, in row-major order from the bottom left; learning and
    demonstration: one drawn uniformly).

    ## Observer model
    The observer sees the agent's cell centre, with Gaussian noise of ``observe_noise`` cells
    (default 0: a grid observer sees the cell).

    ## Scripted expert
    ``expert``: ``optimal`` takes, uniformly, one of the moves that shorten the Manhattan
    distance to the goal (with no inner walls, exactly the optimal moves: the set of all
    optimal policies); ``detour`` takes, with probability ``detour``, one of the other moves
    that stay on the grid, else an optimal one (suboptimal, still reaching the goal);
    ``random`` takes any of the four. The choices are drawn from a generator carried in the
    expert's ``phase`` (seeded by ``expert_seed`` and the start cell), so a demonstration is a
    function of its start, the parameters and the caller's execution noise.
    """

    name = "grid"
    frame_keys = ("agent",)
    actions = ("up", "down", "left", "right")
    Params = Params

    def __init__(self, params: Params | None = None):
        self.params = params or Params()
        p = self.params
        self.width, self.height = p.width, p.height
        self.variables = (Variable("x", 0.0, float(p.width), p.width),
                          Variable("y", 0.0, float(p.height), p.height))
        self.goal_cells = tuple((x, y) for _, x, y in p.goals)
        self.behaviors = tuple(Behavior(name, ("x", "y")) for name, _, _ in p.goals)
        self.control_period = float(p.control_period)
        self.episode_steps = int(p.episode_steps)

    # -- frames ------------------------------------------------------------------------------
    @staticmethod
    def cell(frame: Frame) -> tuple[int, int]:
        """The cell ``(i, j)`` the frame's agent is in."""
        x, y = np.floor(np.asarray(frame["agent"], dtype=float)).astype(int)
        return int(x), int(y)

    @staticmethod
    def centre(cell: tuple[int, int]) -> np.ndarray:
        """(2,) the centre of ``cell``."""
        return np.array([cell[0] + 0.5, cell[1] + 0.5])

    def state_vars(self, frame: Frame) -> np.ndarray:
        """(2,) the agent's ``x, y``."""
        return np.asarray(frame["agent"], dtype=float).copy()

    def goals(self, frame: Frame) -> np.ndarray:
        """(n_behaviors,) bool: the agent is on behavior i's goal cell."""
        here = self.cell(frame)
        return np.array([here == g for g in self.goal_cells], dtype=bool)

    def moved(self, cell: tuple[int, int], action: int) -> tuple[int, int]:
        """The cell after ``action`` from ``cell`` (walls stop the move)."""
        dx, dy = MOVES[action]
        return (min(max(cell[0] + dx, 0), self.width - 1),
                min(max(cell[1] + dy, 0), self.height - 1))

    def distance(self, cell: tuple[int, int], behavior: int) -> int:
        """Moves from ``cell`` to ``behavior``'s goal on the shortest path (Manhattan)."""
        gx, gy = self.goal_cells[behavior]
        return abs(cell[0] - gx) + abs(cell[1] - gy)

    # -- placements and episodes -------------------------------------------------------------
    def start_cells(self) -> list[tuple[int, int]]:
        """Every cell that is no goal, row by row from the bottom left."""
        return [(i, j) for j in range(self.height) for i in range(self.width)
                if (i, j) not in self.goal_cells]

    def evaluation_placements(self, actor: str = "learner") -> list[Placement]:
        check_actor(actor)
        return [Placement(points=(tuple(self.centre(c)),)) for c in self.start_cells()]

    def random_placement(self, rng: np.random.Generator, actor: str = "learner") -> Placement:
        check_actor(actor)
        cells = self.start_cells()
        return Placement(points=(tuple(self.centre(cells[int(rng.integers(len(cells)))])),))

    def new_episode(self, placement: Placement, actor: str = "learner") -> GridEpisode:
        check_actor(actor)
        return GridEpisode(self, placement)

    def observe(self, frame: Frame, rng: np.random.Generator) -> Frame:
        """``frame`` with Gaussian noise of ``observe_noise`` cells (none by default; then no
        random number is drawn)."""
        s = self.params.observe_noise
        if s == 0:
            return {k: np.asarray(frame[k], dtype=float).copy() for k in self.frame_keys}
        return {k: np.asarray(frame[k], dtype=float) + rng.normal(0.0, s, 2)
                for k in self.frame_keys}

    # -- the scripted expert -----------------------------------------------------------------
    def expert_moves(self, behavior: int, cell: tuple[int, int]) -> tuple[list[int], list[int]]:
        """(optimal moves, the other moves that leave ``cell``) toward ``behavior``'s goal."""
        d = self.distance(cell, behavior)
        closer, other = [], []
        for a in range(len(MOVES)):
            nxt = self.moved(cell, a)
            if nxt == cell:
                continue
            (closer if self.distance(nxt, behavior) < d else other).append(a)
        return closer, other

    def expert_action(self, behavior: int, frame: Frame, phase: int) -> tuple[int, int]:
        """The ``expert`` policy's move for ``behavior``; ``phase`` (0 at the start) carries
        the state of the expert's random generator between steps."""
        cell = self.cell(frame)
        if phase == 0:  # the first step: seed from expert_seed, the behavior and the start
            phase = int(np.random.SeedSequence(
                (self.params.expert_seed, behavior, *cell)).generate_state(1, np.uint64)[0])
        rng = np.random.Generator(np.random.PCG64(phase))
        closer, other = self.expert_moves(behavior, cell)
        kind = self.params.expert
        if kind == "random" or not closer:
            choices = list(range(len(MOVES)))
        elif kind == "detour" and other and rng.random() < self.params.detour:
            choices = other
        else:
            choices = closer
        action = choices[int(rng.integers(len(choices)))]
        return action, int(rng.integers(1, 2**62))

    # -- extent, drive and picture (the world contract) -------------------------------------
    @property
    def top_speed(self) -> float:
        """One cell per control period, in cells per second: a ``Command`` moves one cell."""
        return 1.0 / self.control_period

    grasps = False  # nothing to grasp on the grid

    def extent(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Every point is a cell centre inside the walls: x in [0, width], y in [0, height]."""
        return (0.0, float(self.width)), (0.0, float(self.height))

    def view(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The grid with a fifth of a cell around it."""
        return (-0.2, self.width + 0.2), (-0.2, self.height + 0.2)

    def sketch(self, frame: Frame, actor: str = "other") -> list[Shape]:
        """The floor, the goal cells (lettered with their behavior's initial), the cell lines,
        the walls and the agent of ``frame`` (learner tan, other grey), back to front."""
        check_actor(actor)
        w, h = self.width, self.height
        line = (176, 168, 144)
        out = [Shape("rect", (0.0, 0.0), (float(w), float(h)), fill=(244, 241, 234))]
        for (name, x, y) in self.params.goals:
            out.append(Shape("rect", (float(x), float(y)), (1.0, 1.0), fill=(255, 215, 0),
                             label=name[:1].upper(), ink=(0, 0, 0)))
        out += [Shape("line", (float(i), 0.0), (float(i), float(h)), edge=line)
                for i in range(w + 1)]
        out += [Shape("line", (0.0, float(j)), (float(w), float(j)), edge=line)
                for j in range(h + 1)]
        out.append(Shape("rect", (0.0, 0.0), (float(w), float(h)), edge=(74, 64, 48), width=3))
        ax, ay = (float(v) for v in frame["agent"])
        fill = (200, 161, 101) if actor == "learner" else (128, 128, 128)
        out.append(Shape("disc", (ax, ay), (0.3, 0.3), fill=fill, edge=(0, 0, 0),
                         label=actor[0].upper(), ink=(0, 0, 0)))
        return out


class GridEpisode:
    """One rollout on the grid: the agent's cell and the time."""

    def __init__(self, world: GridWorld, placement: Placement):
        self.world = world
        (x, y), = placement.points
        self.pos = (int(np.floor(x)), int(np.floor(y)))
        if not (0 <= self.pos[0] < world.width and 0 <= self.pos[1] < world.height):
            raise ValueError(f"start {placement.points[0]} is outside the grid")
        self.time = 0.0

    def frame(self) -> Frame:
        return {"agent": self.world.centre(self.pos)}

    def step(self, action: int | Command | None, stop_on: int | None = None) -> np.ndarray:
        """One move (one control period); returns the goal flags after it."""
        if isinstance(action, Command):
            if action.vx or action.vy:
                if abs(action.vx) >= abs(action.vy):
                    action = 3 if action.vx > 0 else 2
                else:
                    action = 0 if action.vy > 0 else 1
            else:
                action = None
        if action is not None:
            self.pos = self.world.moved(self.pos, int(action))
        self.time += self.world.control_period
        return self.world.goals(self.frame())

