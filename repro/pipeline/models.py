"""Saved models: the final modules of a trial as named arrays (``models/<condition>-seed<k>.npz``),
and back."""

from __future__ import annotations

import json
import os
import zipfile
import zlib

import numpy as np

from repro.errors import ReproError
from repro.learning import BehaviorModule
from repro.learning.learners import module_from_state
from repro.worlds import make_world

META = "_meta"


def saved_recognition(spec) -> dict:
    """The recognition settings a models file keeps (a ``RecognitionSpec``'s fields). The
    answer rule is kept only when it is not the default: it names demonstrations and changes
    no module, so models saved before it existed and models saved with the default are the
    same bytes."""
    data = spec.model_dump()
    if data.get("answer") == type(spec).model_fields["answer"].default:
        data.pop("answer")
    return data


def model_arrays(modules: list[BehaviorModule], world_name: str, world_params: dict,
                 recognition: dict) -> dict[str, np.ndarray]:
    """Everything needed to rebuild ``modules`` and recognize with them, as named arrays."""
    arrays = {}
    for m in modules:
        for k, v in m.state_dict().items():
            arrays[f"{m.name}/{k}"] = v
    arrays[f"{META}/info"] = np.array(json.dumps({
        "world": world_name, "world_params": world_params,
        "behaviors": [m.name for m in modules], "recognition": recognition,
    }, sort_keys=True))
    return arrays


def load_models(path: str | os.PathLike):
    """(world, modules, recognition settings) from a ``models/<condition>-seed<k>.npz``.

    ``ReproError`` naming the file when it is not an archive, is cut short, lacks arrays, or
    records a world its modules do not fit (a behavior the world lacks, other variables, another
    number of actions)."""
    name = str(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise ReproError(f"not a models file written by repro run ({exc})", name) from None
    except zlib.error as exc:  # a member overwritten inside a whole archive
        raise ReproError(f"models file is damaged ({exc})", name) from None
    try:
        info = json.loads(str(arrays[f"{META}/info"]))
        world = make_world(info["world"], info["world_params"])
        modules = []
        for b in info["behaviors"]:
            prefix = f"{b}/"
            modules.append(module_from_state(
                {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}))
        recognition = info["recognition"]
    except ReproError as exc:
        raise ReproError(f"models file records a world that does not load ({exc.message})",
                         name) from None
    except (KeyError, ValueError, TypeError, IndexError, AttributeError) as exc:
        raise ReproError(f"models file is incomplete or damaged ({exc})", name) from None
    fault = _misfit(world, modules)
    if fault:
        raise ReproError(f"models file records world {world.name!r}, but {fault}", name)
    return world, modules, recognition


def _misfit(world, modules) -> str | None:
    """How ``modules`` do not fit ``world`` (None when they do): each must be of one of its
    behaviors, over that behavior's variables, with its number of actions."""
    variables = [v.name for v in world.variables]
    behaviors = {b.name: b for b in world.behaviors}
    for m in modules:
        b = behaviors.get(m.name)
        if b is None:
            return f"module {m.name!r} is not one of its behaviors ({', '.join(behaviors)})"
        expected = tuple(variables.index(v) for v in b.variables)
        if tuple(int(i) for i in m.var_index) != expected:
            return f"module {m.name!r} looks at other state variables than {', '.join(b.variables)}"
        if int(m.n_actions) != len(world.actions):
            return f"module {m.name!r} has {m.n_actions} actions, the world {len(world.actions)}"
    return None
