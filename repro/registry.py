"""One registry mechanism for every family of variants (worlds, learner kinds, backups,
observation rules, recognizers, value readings, demonstration sources): each member is
registered once by name, and everything else — the protocol's allowed values, the CLI's
choices and help text, the saved name of a member — derives from it (the pattern of
Gymnasium's ``register``/``make``).

Every member is registered the same way, ``FAMILY.register(name, help=...)`` as a decorator
on the class or function that builds it. A member whose module is costly to import (a world
and its physics) may instead be named by its entry point, ``FAMILY.register(name,
"package.module:Attr", help=...)``, imported on first use.

This module imports nothing of ``repro``'s packages, so the learning core and the worlds can
both use it without importing each other.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


class Member:
    """A registered variant: its ``name``, one line of ``help`` and the ``factory`` (the
    class or function that builds it; an entry point is imported when first asked for)."""

    def __init__(self, name: str, entry: Callable[..., Any] | str, help: str = ""):
        self.name = name
        self._entry = entry
        self._help = help

    @property
    def factory(self) -> Callable[..., Any]:
        if isinstance(self._entry, str):
            module, attr = self._entry.split(":")
            self._entry = getattr(importlib.import_module(module), attr)
        return self._entry

    @property
    def help(self) -> str:
        """The help given at registration, else the first line of the factory's docstring."""
        if self._help:
            return self._help
        return (self.factory.__doc__ or "").strip().split("\n")[0]


class Registry:
    """The members of one family, in registration order.

    Args:
        family: what the family's names choose, as the user meets it (the protocol key, e.g.
            ``"recognition.method"``, or ``"world"``); used in messages.
        error: the exception type raised for an unknown name.
    """

    def __init__(self, family: str, error: type[Exception] = ValueError):
        self.family = family
        self._error = error
        self._members: dict[str, Member] = {}

    def register(self, name: str, entry: Callable[..., Any] | str | None = None, *,
                 help: str = "") -> Callable:
        """Register member ``name``: as a decorator of the class or function that builds it
        (``entry`` omitted; the decorated object is returned unchanged), or with ``entry``
        given, an object or a ``"package.module:Attr"`` entry point. Registering a name again
        replaces the member. ``help`` defaults to the first line of the factory's
        docstring."""
        if isinstance(entry, str) and entry.count(":") != 1:
            raise ValueError(f"entry point {entry!r} must be 'package.module:Attr'")

        def add(factory):
            self._members[str(name)] = Member(str(name), factory, help)
            return factory

        return add if entry is None else add(entry)

    def names(self) -> tuple[str, ...]:
        """The registered names, in registration order."""
        return tuple(self._members)

    def __contains__(self, name: object) -> bool:
        return name in self._members

    def member(self, name: str) -> Member:
        """The member ``name``; the registry's error naming the known ones otherwise."""
        if name not in self._members:
            raise self._error(f"unknown {self.family} {name!r} "
                              f"(known: {', '.join(self._members)})")
        return self._members[name]

    def get(self, name: str) -> Callable[..., Any]:
        """The class or function registered as ``name``."""
        return self.member(name).factory

    def make(self, name: str, *args, **kwargs) -> Any:
        """Build member ``name`` with its factory's arguments."""
        return self.get(name)(*args, **kwargs)

    def name_of(self, obj: Any) -> str:
        """The name under which ``obj``'s class (or ``obj``, a class) is registered, exactly
        that class, not a base: what a saved file records to be rebuilt by ``get``."""
        cls = obj if isinstance(obj, type) else type(obj)
        point = f"{cls.__module__}:{cls.__qualname__}"
        for m in self._members.values():
            if m._entry is cls or m._entry == point:
                return m.name
        raise self._error(f"{cls.__qualname__} is not a registered {self.family}")

    def help_text(self) -> str:
        """``name: help`` for every member, one per line (the CLI's --help, the docs)."""
        return "\n".join(f"{m.name}: {m.help}" for m in self._members.values())
