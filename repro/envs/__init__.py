"""The worlds as Gymnasium environments (needs the ``gym`` extra: ``pip install repro[gym]``).

``import repro.envs`` (or ``gymnasium.register_envs(repro.envs)`` after it) registers

- ``repro/Soccer-v0``: the soccer world, default behavior ``shoot``;
- ``repro/Tabletop-v0``: the tabletop world, default behavior ``red_to_magenta``;
- ``repro/Grid-v0``: the grid world of the paper's Fig. 4, default behavior ``top``;

so ``gymnasium.make("repro/Soccer-v0", behavior="pass")`` practises one behavior of a world.
Keyword arguments are those of ``WorldEnv`` (observation, hold, max_hold, render_mode,
world_params). One step is one control period of the world (0.2 s) unless ``hold=
"until_change"``. Episodes end at the goal or after ``episode_steps`` control periods, so the
registrations carry no ``max_episode_steps`` of their own.
"""

from __future__ import annotations

import gymnasium

from repro.envs.world_env import HOLDS, OBSERVATIONS, WorldEnv

ENV_IDS = {"repro/Soccer-v0": ("soccer", "shoot"),
           "repro/Tabletop-v0": ("tabletop", "red_to_magenta"),
           "repro/Grid-v0": ("grid", "top")}

for _env_id, (_world, _behavior) in ENV_IDS.items():
    if _env_id not in gymnasium.registry:  # a re-import must not warn about overriding
        gymnasium.register(id=_env_id, entry_point="repro.envs.world_env:WorldEnv",
                           kwargs={"world": _world, "behavior": _behavior})

__all__ = ["ENV_IDS", "HOLDS", "OBSERVATIONS", "WorldEnv"]
