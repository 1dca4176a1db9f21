"""The simulated worlds (pymunk rigid-body physics). Nothing here imports ``repro.learning``.

``make_world(name, params)`` builds a world from its name and a mapping of parameter overrides;
each world class carries a frozen dataclass ``Params`` whose fields are its parameters."""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Mapping
from typing import Any

from repro.errors import ReproError
from repro.worlds.base import Behavior, Episode, Frame, Placement, Variable, World

_WORLDS = {
    "soccer": ("repro.worlds.soccer", "SoccerWorld"),
    "tabletop": ("repro.worlds.tabletop", "TabletopWorld"),
}

WORLD_NAMES = tuple(_WORLDS)


def world_class(name: str) -> type:
    """The class of world ``name``; ``ReproError`` for an unknown name."""
    if name not in _WORLDS:
        raise ReproError(f"unknown world {name!r} (known: {', '.join(_WORLDS)})")
    module, cls = _WORLDS[name]
    return getattr(importlib.import_module(module), cls)


def make_world(name: str, params: Mapping[str, Any] | None = None) -> World:
    """World ``name`` with ``params`` overriding fields of its ``Params`` dataclass."""
    cls = world_class(name)
    fields = {f.name for f in dataclasses.fields(cls.Params)}
    unknown = sorted(set(params or {}) - fields)
    if unknown:
        raise ReproError(f"unknown parameter(s) {unknown} of world {name!r}")
    return cls(cls.Params(**dict(params or {})))


__all__ = [
    "Behavior",
    "Episode",
    "Frame",
    "Placement",
    "Variable",
    "World",
    "WORLD_NAMES",
    "make_world",
    "world_class",
]
