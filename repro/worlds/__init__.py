"""The simulated worlds (pymunk rigid-body physics). Nothing here imports ``repro.learning``.

``make_world(name, params)`` builds a world from its name and a mapping of parameter overrides;
each world class carries a frozen dataclass ``Params`` whose fields are its parameters."""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Mapping
from typing import Any

from repro.errors import ReproError
from repro.worlds.base import (
    Behavior,
    Command,
    Episode,
    Frame,
    Placement,
    Variable,
    World,
    advancer,
    state_reader,
)

# The one list of worlds: name -> "module:Class". The protocol's choices, the CLI's choices and
# the demonstration file's frame keys all derive from it (``register_world`` adds one, e.g. a
# test world).
_WORLDS: dict[str, str] = {
    "soccer": "repro.worlds.soccer:SoccerWorld",
    "tabletop": "repro.worlds.tabletop:TabletopWorld",
    "grid": "repro.worlds.grid:GridWorld",
}


def register_world(name: str, entry_point: str) -> None:
    """Make world ``name`` available to protocols and commands; ``entry_point`` is
    ``"package.module:ClassName"`` of a class with the ``World`` interface and a ``Params``
    dataclass. Registering a name again replaces it."""
    if ":" not in entry_point:
        raise ValueError("entry_point must be 'module:Class'")
    _WORLDS[str(name)] = entry_point


def world_names() -> tuple[str, ...]:
    """The registered world names, in registration order."""
    return tuple(_WORLDS)


def world_class(name: str) -> type:
    """The class of world ``name``; ``ReproError`` for an unknown name."""
    if name not in _WORLDS:
        raise ReproError(f"unknown world {name!r} (known: {', '.join(_WORLDS)})")
    module, cls = _WORLDS[name].split(":")
    return getattr(importlib.import_module(module), cls)


def frame_keys(name: str) -> tuple[str, ...]:
    """The named points of world ``name``'s frames (the acting agent first)."""
    return tuple(world_class(name).frame_keys)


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
    "Command",
    "Episode",
    "Frame",
    "Placement",
    "Variable",
    "World",
    "advancer",
    "frame_keys",
    "make_world",
    "register_world",
    "state_reader",
    "world_class",
    "world_names",
]
