"""The world contract: what every world gives, so that the experiment, the Gymnasium adapter
and the play window treat every world alike and never ask which one they hold.

A world knows physics, actions, state variables, goal predicates, an observer model, a scripted
expert, its extent and its picture. It knows nothing of learning: the experiment layer reads
state variables and goal flags and chooses action indices. ``World`` below lists the contract;
tests/test_world_contract.py checks it over every member of ``repro.worlds.WORLDS``, and
``repro.worlds.params`` validates the parameters of every world.

Central notion, the *frame*: the positions (metres, world coordinates) of the named points that
define the state from the acting agent's own view, as a ``dict[str, numpy.ndarray(2,)]`` keyed by
``World.frame_keys`` (soccer: ``demonstrator``, ``ball``, ``teammate``; tabletop: ``palm``,
``red_box``, ``blue_box``). The acting agent is called ``demonstrator`` / ``palm`` whoever it is.
State variables and goal predicates are pure functions of a frame, so they apply equally to a live
rollout, to a noisy observation and to a recorded demonstration file.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

Frame = dict[str, np.ndarray]


@dataclass(frozen=True)
class Variable:
    """A state variable: name, the range it is quantized over (world units), default bin count."""

    name: str
    low: float
    high: float
    bins: int


@dataclass(frozen=True)
class Behavior:
    """A behavior: its name and the state variables its module sees (names, in order)."""

    name: str
    variables: tuple[str, ...]


@dataclass(frozen=True)
class Placement:
    """A start configuration: a position (metres) for each of ``World.frame_keys`` (the acting
    agent first), as a tuple of (x, y) pairs in that order. Worlds may add fields of their own by
    subclassing (e.g. the idle agent's position)."""

    points: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class Command:
    """A direct drive command, given to ``Episode.step`` in place of an action index (a person
    at the controls): velocity ``(vx, vy)`` in m/s, world frame, capped at the actor's top
    speed; for the tabletop also ``grasp``: hold (or take, where the palm touches a box) a
    grasp when true, release it when false. The soccer world ignores ``grasp``."""

    vx: float = 0.0
    vy: float = 0.0
    grasp: bool = False


class Episode(Protocol):
    """One rollout in a fresh ``pymunk.Space``. The non-acting agent stands still."""

    time: float  # seconds simulated so far

    def frame(self) -> Frame:
        """True positions now, from the acting agent's view."""

    def step(self, action: int | Command | None, stop_on: int | None = None) -> np.ndarray:
        """Run one control period with action index ``action`` (``None``: the actor stands
        still; a ``Command``: that drive, held for the period); the controller is recomputed
        at the start of the period. Goal predicates are checked at every physics substep; if
        ``stop_on`` (a behavior index) holds, the period ends at that substep.

        Returns a bool array of shape (n_behaviors,): which goal predicates held at any substep
        of this period (latched).

        An episode may also offer ``advance(action, goal) -> bool`` (``step`` with
        ``stop_on=goal`` that checks only that predicate) and ``state() -> tuple`` (the state
        variables now); ``advancer`` and ``state_reader`` fall back to ``step`` and ``frame``
        where it does not."""


def noisy_frame(frame: Frame, keys: tuple[str, ...], sigma: float,
                rng: np.random.Generator) -> Frame:
    """``frame`` with independent Gaussian noise of standard deviation ``sigma`` (metres) on
    every coordinate of the points ``keys``, drawn in that order: the observer model of a
    world that sees positions with noise."""
    return {k: np.asarray(frame[k], dtype=float) + rng.normal(0.0, sigma, 2) for k in keys}


def advancer(episode) -> Callable[[int | None, int], bool]:
    """``advance(action, goal) -> bool`` for ``episode``: one control period as
    ``episode.step(action, stop_on=goal)``, returning only whether ``goal``'s predicate held
    at a substep. The episode's own ``advance`` where it has one (a world may check just that
    predicate, with the same physics and the same stopping substep), else through ``step``."""
    own = getattr(episode, "advance", None)
    if callable(own):
        return own
    return lambda action, goal: bool(episode.step(action, stop_on=goal)[goal])


def state_reader(world, episode) -> Callable[[], tuple[float, ...]]:
    """``state() -> tuple`` of floats for ``episode``: ``world.state_vars(episode.frame())``
    now, in ``world.variables`` order. The episode's own ``state`` where it has one (read in
    place, no frame built), else through the frame."""
    own = getattr(episode, "state", None)
    if callable(own):  # an attribute of that name that is not a method is not this
        return own
    return lambda: tuple(float(v) for v in world.state_vars(episode.frame()))


Bounds = tuple[tuple[float, float], tuple[float, float]]  # ((x_low, x_high), (y_low, y_high)), m


@dataclass(frozen=True)
class Shape:
    """One primitive of a world's picture, world metres, world y up.

    ``kind``: ``"rect"`` (``xy`` its lower-left corner, ``size`` its (width, height)),
    ``"disc"`` (``xy`` its centre, ``size`` (radius, radius)) or ``"line"`` (from ``xy`` to
    ``size``). ``fill`` and ``edge``: (r, g, b) 0..255, or ``None`` for none; ``width``: the
    edge's width, pixels; ``label``: a letter written at the centre in colour ``ink``."""

    kind: str
    xy: tuple[float, float]
    size: tuple[float, float]
    fill: tuple[int, int, int] | None = None
    edge: tuple[int, int, int] | None = None
    width: int = 1
    label: str = ""
    ink: tuple[int, int, int] = (255, 255, 255)

    def centre(self) -> tuple[float, float]:
        """Where the label goes: a disc's centre, a rectangle's or a line's middle."""
        if self.kind == "disc":
            return self.xy
        if self.kind == "rect":
            return (self.xy[0] + self.size[0] / 2, self.xy[1] + self.size[1] / 2)
        return ((self.xy[0] + self.size[0]) / 2, (self.xy[1] + self.size[1]) / 2)


class World(Protocol):
    """The world contract. Members: ``repro.worlds.WORLDS`` (``SoccerWorld``,
    ``TabletopWorld``, ...); built by ``make_world(name, overrides)`` as
    ``cls(cls.Params(**overrides))``.

    ``Params`` is a frozen dataclass of every parameter with its default; its
    ``__post_init__`` validates them (``repro.worlds.params.check_fields``, then the world's
    cross-checks) and raises ``ReproError`` keyed by the field's name."""

    Params: type
    params: Any  # the world's ``Params``
    name: str
    frame_keys: tuple[str, ...]
    variables: tuple[Variable, ...]
    behaviors: tuple[Behavior, ...]
    actions: tuple[str, ...]
    control_period: float  # seconds
    episode_steps: int  # default limit of a learning/evaluation episode, control periods

    def state_vars(self, frame: Frame) -> np.ndarray:
        """State variables of ``frame``, shape (n_variables,), in ``variables`` order."""

    def goals(self, frame: Frame) -> np.ndarray:
        """Goal predicates of ``frame``, bool array of shape (n_behaviors,)."""

    def evaluation_placements(self, actor: str = "learner") -> list[Placement]:
        """The fixed list of evaluation placements for an episode acted by ``actor``
        (``"learner"`` or ``"other"``; they differ where the world is not symmetric, e.g. the
        tabletop players sit on opposite sides), same order every call."""

    def random_placement(self, rng: np.random.Generator, actor: str = "learner") -> Placement:
        """A learning (``actor="learner"``) or demonstration (``"other"``) start drawn with
        ``rng``."""

    def new_episode(self, placement: Placement, actor: str = "learner") -> Episode:
        """A fresh rollout from ``placement``. ``actor`` is ``"learner"`` (the learner acts, the
        other agent idles) or ``"other"`` (the other agent demonstrates, the learner watches
        standing still / resting). Physics is deterministic given placement and actions."""

    def observe(self, frame: Frame, rng: np.random.Generator) -> Frame:
        """The observer's noisy estimate of ``frame`` (already in the demonstrator's view)."""

    def expert_action(self, behavior: int, frame: Frame, phase: int) -> tuple[int, int]:
        """The scripted expert's action for ``behavior`` at ``frame``: returns ``(action,
        new_phase)``; ``phase`` starts at 0 and lets sequences (reach, then pull) advance.
        Execution noise is applied by the caller (see ``repro.worlds.expert``)."""

    # ---- extent, drive and picture: what the Gymnasium adapter and the play window need
    top_speed: float  # m/s, the acting agent's top speed under a ``Command``
    grasps: bool  # whether ``Command.grasp`` does anything in this world

    def extent(self) -> Bounds:
        """The region every point of every frame stays in, metres."""

    def view(self) -> Bounds:
        """The region a picture of the world shows, metres."""

    def sketch(self, frame: Frame, actor: str = "other") -> list[Shape]:
        """The picture of ``frame`` as primitives, back to front, drawn by matplotlib
        (``repro.worlds.render``) and by pygame (``repro.play.draw``) alike; ``actor`` says
        whose agent the frame's first point is."""
