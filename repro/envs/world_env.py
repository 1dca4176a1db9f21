"""One behavior of one world as a Gymnasium environment: a thin adapter over ``repro.worlds``.

Everything that happens in the world (physics, controllers, goal predicates, starting
placements, the picture) is the world's own code, called through its public interface; this
module only translates between that interface and Gymnasium's ``reset``/``step``/``render``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import InvalidAction, ResetNeeded, UnsupportedMode

from repro.worlds import Placement, make_world

OBSERVATIONS = ("state", "behavior", "positions")
HOLDS = ("period", "until_change")


class WorldEnv(gym.Env):
    """Practise one behavior of a ``repro`` world (``gymnasium.Env``).

    Args:
        world: a name in ``repro.worlds.WORLDS`` (``"soccer"``, ``"tabletop"``, ...).
        behavior: the behavior practised, by name (its goal gives the reward and ends the
            episode).
        observation: ``"state"`` (default): all the world's state variables, shape
            (n_variables,), in the world's order and ranges; ``"behavior"``: only the
            behavior's own variables, in the behavior's order; ``"positions"``: the raw frame,
            the (x, y) of every ``world.frame_keys`` point flattened, shape (2 * n_points,),
            metres, within the world's ``extent()``. Values are float64 and clipped to the
            Box (the world's ranges already hold them; the clip only guarantees the Box
            contract).
        hold: ``"period"`` (default): one ``step`` is one control period of the world
            (``world.control_period`` seconds, 0.2 s in both worlds); ``"until_change"``: one
            ``step`` holds the action, period by period, until the behavior's binned state
            changes, its goal holds, ``max_hold`` periods pass or the episode's periods run out
            (the learner's own rule; the bins are each variable's ``bins`` over its range).
        max_hold: control periods an action is held at most with ``hold="until_change"``.
        render_mode: ``None`` or ``"rgb_array"`` (the world's own drawing, via
            ``repro.worlds.render.rgb_array``).
        world_params: overrides of the world's ``Params`` fields (e.g. ``{"episode_steps":
            50}``).

    Spaces: ``action_space`` is ``Discrete(len(world.actions))`` over the world's closed-loop
    controllers (``world.actions`` names them); ``observation_space`` a ``Box`` as above.

    Reward 1.0 on the step during which the behavior's goal predicate held at any physics
    substep (the period then ends at that substep), else 0.0; ``terminated`` on that step;
    ``truncated`` once ``world.episode_steps`` control periods have passed without the goal.
    ``info``: ``frame`` (the positions of ``world.frame_keys``, arrays of shape (2,)),
    ``goal_flags`` ((n_behaviors,) bool: which goals held during the step, latched over its
    substeps; at reset, which hold at the start), ``periods`` (control periods this step ran),
    ``elapsed`` (periods since reset); reset adds ``placement``.

    ``reset(seed=...)`` draws a learning start with ``self.np_random`` by the world's own rule
    (``world.random_placement(rng, "learner")``); ``options={"placement": i}`` starts from the
    world's evaluation placement ``i`` instead (or pass a ``Placement``). Physics is
    deterministic, so the same seed and actions give the same episode, bit for bit.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(
        self,
        world: str,
        behavior: str,
        observation: str = "state",
        hold: str = "period",
        max_hold: int = 10,
        render_mode: str | None = None,
        world_params: Mapping[str, Any] | None = None,
    ):
        self.world = make_world(world, dict(world_params or {}))
        names = [b.name for b in self.world.behaviors]
        if behavior not in names:
            raise ValueError(f"behavior must be one of {names} of world {world!r}, "
                             f"got {behavior!r}")
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {OBSERVATIONS}, got {observation!r}")
        if hold not in HOLDS:
            raise ValueError(f"hold must be one of {HOLDS}, got {hold!r}")
        if isinstance(max_hold, bool) or not isinstance(max_hold, int) or max_hold < 1:
            raise ValueError(f"max_hold must be a positive integer, got {max_hold!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UnsupportedMode(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.behavior = behavior
        self.goal_col = names.index(behavior)
        self.observation = observation
        self.hold = hold
        self.max_hold = max_hold if hold == "until_change" else 1
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / self.world.control_period}

        var_names = [v.name for v in self.world.variables]
        self.var_index = tuple(var_names.index(v) for v in self.world.behaviors[self.goal_col]
                               .variables)
        own = [self.world.variables[i] for i in self.var_index]
        # the behavior's bins, for the hold rule: (low, span, bins) per variable
        self._bins = [(float(v.low), float(v.high - v.low), int(v.bins)) for v in own]
        if observation == "positions":
            (x0, x1), (y0, y1) = self.world.extent()
            n = len(self.world.frame_keys)
            low, high = np.tile([x0, y0], n), np.tile([x1, y1], n)
        else:
            chosen = self.world.variables if observation == "state" else own
            low = np.array([v.low for v in chosen], dtype=np.float64)
            high = np.array([v.high for v in chosen], dtype=np.float64)
        self.observation_space = spaces.Box(low.astype(np.float64), high.astype(np.float64),
                                            dtype=np.float64)
        self.action_space = spaces.Discrete(len(self.world.actions))
        self._episode = None
        self._frame = None
        self._elapsed = 0
        self._done = False
        self._placements: list[Placement] | None = None

    # ---- helpers ------------------------------------------------------------------------
    def evaluation_placements(self) -> list[Placement]:
        """The world's fixed evaluation placements for the learner (``options={"placement":
        i}`` indexes this list)."""
        if self._placements is None:
            self._placements = self.world.evaluation_placements("learner")
        return list(self._placements)

    def binned_state(self, state_vars: np.ndarray) -> int:
        """The behavior's flat bin index of a full state-variable vector (row-major, values
        outside a range clipped to its end bins): the state the ``until_change`` hold
        watches."""
        flat = 0
        for i, (lo, span, n) in zip(self.var_index, self._bins):
            k = math.floor((float(state_vars[i]) - lo) / span * n)
            flat = flat * n + (0 if k < 0 else n - 1 if k >= n else k)
        return flat

    def _observe(self, frame) -> np.ndarray:
        if self.observation == "positions":
            obs = np.concatenate([np.asarray(frame[k], dtype=np.float64)
                                  for k in self.world.frame_keys])
        else:
            x = np.asarray(self.world.state_vars(frame), dtype=np.float64)
            obs = x if self.observation == "state" else x[list(self.var_index)]
        return np.clip(obs, self.observation_space.low, self.observation_space.high)

    def _info(self, frame, flags, periods: int) -> dict:
        return {"frame": {k: np.array(v, dtype=float) for k, v in frame.items()},
                "goal_flags": np.array(flags, dtype=bool), "periods": int(periods),
                "elapsed": int(self._elapsed)}

    # ---- the Gymnasium API --------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode (see the class docstring). Returns ``(observation, info)``."""
        super().reset(seed=seed)
        choice = (options or {}).get("placement")
        if choice is None:
            placement = self.world.random_placement(self.np_random, "learner")
        elif isinstance(choice, Placement):
            placement = choice
        else:
            places = self.evaluation_placements()
            if isinstance(choice, bool) or not isinstance(choice, (int, np.integer)) \
                    or not 0 <= int(choice) < len(places):
                raise ValueError(f"options['placement'] must be a Placement or an index in "
                                 f"0..{len(places) - 1}, got {choice!r}")
            placement = places[int(choice)]
        self._episode = self.world.new_episode(placement, "learner")
        self._frame = self._episode.frame()
        self._elapsed = 0
        self._done = False
        info = self._info(self._frame, self.world.goals(self._frame), 0)
        info["placement"] = placement
        return self._observe(self._frame), info

    def step(self, action):
        """Run ``action`` for one control period (or, ``hold="until_change"``, until the
        behavior's binned state changes). Returns ``(observation, reward, terminated,
        truncated, info)``."""
        if self._episode is None:
            raise ResetNeeded("Cannot call env.step() before calling env.reset()")
        if self._done:
            raise ResetNeeded("Cannot call env.step() after the episode ended "
                              "(terminated or truncated); call env.reset()")
        if not self.action_space.contains(action):
            raise InvalidAction(f"action must be an int in 0..{self.action_space.n - 1}, "
                                f"got {action!r}")
        action = int(action)
        col = self.goal_col
        latched = np.zeros(len(self.world.behaviors), dtype=bool)
        steps_left = self.world.episode_steps - self._elapsed
        s_start = self.binned_state(self.world.state_vars(self._frame))
        periods = 0
        # The learner's hold (repro.pipeline.trial.hold), period by period.
        while True:
            latched |= self._episode.step(action, stop_on=col)
            periods += 1
            frame = self._episode.frame()
            if latched[col] or periods >= min(self.max_hold, steps_left):
                break
            if self.binned_state(self.world.state_vars(frame)) != s_start:
                break
        self._frame = frame
        self._elapsed += periods
        terminated = bool(latched[col])
        truncated = not terminated and self._elapsed >= self.world.episode_steps
        self._done = terminated or truncated
        reward = 1.0 if terminated else 0.0
        return (self._observe(frame), reward, terminated, truncated,
                self._info(frame, latched, periods))

    def render(self):
        """The current frame as an (H, W, 3) uint8 image (``render_mode="rgb_array"``), else
        ``None``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; set render_mode='rgb_array'")
            return None
        if self._frame is None:
            raise ResetNeeded("Cannot call env.render() before calling env.reset()")
        from repro.worlds import render

        title = f"{self.behavior}  t = {self._elapsed * self.world.control_period:.1f} s"
        return render.rgb_array(self.world, self._frame, actor="learner", title=title)

    def close(self):
        self._episode = None
