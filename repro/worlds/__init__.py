"""The simulated worlds (pymunk rigid-body physics). Nothing here imports ``repro.learning``.

``make_world(name, params)`` builds a world from its name and a mapping of parameter overrides;
each world class carries a frozen dataclass ``Params`` whose fields are its parameters."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from repro.errors import ReproError
from repro.registry import Registry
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

# The one list of worlds. The protocol's choices, the CLI's choices and help, and the
# demonstration file's frame keys all derive from it. Entry points, so that naming the worlds
# imports no physics; ``WORLDS.register(name, "module:Class", help=...)`` adds one (a test
# world, say). Every member has the ``World`` contract of ``repro.worlds.base``.
WORLDS = Registry("world", error=ReproError)
WORLDS.register("soccer", "repro.worlds.soccer:SoccerWorld",
                help="two robots and a ball on a walled 6 x 4 m field (the paper's section III)")
WORLDS.register("tabletop", "repro.worlds.tabletop:TabletopWorld",
                help="two players pull a red and a blue box onto coloured areas (section III-E)")
WORLDS.register("grid", "repro.worlds.grid:GridWorld",
                help="an agent moves cell by cell toward goal cells of a walled grid (Fig. 4)")


def register_world(name: str, entry_point: str, help: str = "") -> None:
    """``WORLDS.register(name, entry_point, help=help)``: world ``name`` for protocols and
    commands; ``entry_point`` is ``"package.module:ClassName"`` of a class with the ``World``
    contract. Registering a name again replaces it."""
    WORLDS.register(name, entry_point, help=help)


def world_names() -> tuple[str, ...]:
    """The registered world names, in registration order."""
    return WORLDS.names()


def world_class(name: str) -> type:
    """The class of world ``name``; ``ReproError`` for an unknown name."""
    return WORLDS.get(name)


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
    "WORLDS",
    "World",
    "advancer",
    "frame_keys",
    "make_world",
    "register_world",
    "state_reader",
    "world_class",
    "world_names",
]
