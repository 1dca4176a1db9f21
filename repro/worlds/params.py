"""Validation of a world's parameters, written once for every world.

A world's ``Params`` is a frozen dataclass; its ``__post_init__`` calls ``check_fields`` with
tables saying what each field holds (a point, a list of numbers, a name from a list, an
integer in a range, a number in a range), then the world's own cross-checks (what fits
where). Every fault is a ``ReproError`` keyed by the field's name, which the protocol loader
places at ``world.params.<field>`` of the protocol file.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Collection, Mapping

from repro.errors import ReproError

ACTORS = ("learner", "other")  # who acts in an episode: the learner, or the other agent


def finite(name: str, v) -> float:
    """``v`` as a float; a ``ReproError`` unless it is a finite number (a bool is not)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ReproError(f"must be a finite number (got {v!r})", key=name)
    return float(v)


def numbers(name: str, v) -> tuple[float, ...]:
    """``v``, a non-empty list of finite numbers, as a tuple of floats."""
    if not isinstance(v, (list, tuple)) or not v:
        raise ReproError(f"must be a non-empty list of numbers (got {v!r})", key=name)
    return tuple(finite(name, x) for x in v)


def point(name: str, v) -> tuple[float, float]:
    """``v``, a point ``[x, y]`` of two finite numbers, as a tuple of floats."""
    xy = numbers(name, v)
    if len(xy) != 2:
        raise ReproError(f"must be a point [x, y] (got {list(xy)})", key=name)
    return xy


def choice(name: str, v, options: Collection[str]) -> str:
    """``v``, one of ``options``."""
    if v not in options:
        raise ReproError(f"must be one of {', '.join(options)} (got {v!r})", key=name)
    return v


def integer(name: str, v, lo: int, hi: int) -> int:
    """``v``, an integer in ``lo..hi`` (a bool or a float is not)."""
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise ReproError(f"must be an integer {lo}..{hi} (got {v!r})", key=name)
    return v


def bounded(name: str, v, lo: float, hi: float, low_inclusive: bool = False) -> float:
    """``v``, a finite number with ``lo < v <= hi`` (``lo <= v`` when ``low_inclusive``)."""
    x = finite(name, v)
    if not ((x >= lo if low_inclusive else x > lo) and x <= hi):
        low = f"{lo:g} <=" if low_inclusive else f"{lo:g} <"
        raise ReproError(f"must be {low} value <= {hi:g} (got {v!r})", key=name)
    return x


def check_fields(params, *, points: Collection[str] = (), lists: Collection[str] = (),
                 choices: Mapping[str, Collection[str]] | None = None,
                 integers: Mapping[str, tuple[int, int]] | None = None,
                 ranges: Mapping[str, tuple[float, float]] | None = None,
                 may_be_low: Collection[str] = ()) -> None:
    """Check every field of the frozen dataclass ``params`` by the table that names it and
    store the normalized value (tuples of floats, floats). Each field must be in exactly one
    table: ``points`` ([x, y]), ``lists`` (non-empty lists of numbers), ``choices`` (field ->
    allowed names), ``integers`` (field -> (lo, hi)), ``ranges`` (field -> (lo, hi), numbers
    with ``lo < v <= hi``, or ``lo <= v`` for the fields in ``may_be_low``)."""
    choices, integers, ranges = choices or {}, integers or {}, ranges or {}
    for f in dataclasses.fields(params):
        name, v = f.name, getattr(params, f.name)
        if name in points:
            v = point(name, v)
        elif name in lists:
            v = numbers(name, v)
        elif name in choices:
            v = choice(name, v, choices[name])
        elif name in integers:
            v = integer(name, v, *integers[name])
        elif name in ranges:
            v = bounded(name, v, *ranges[name], low_inclusive=name in may_be_low)
        else:  # a field added without saying what it holds: the world's own mistake
            raise TypeError(f"{type(params).__name__}.{name} is in no validation table")
        object.__setattr__(params, name, v)


def check_actor(actor: str) -> None:
    """``ValueError`` unless ``actor`` is one of ``ACTORS``."""
    if actor not in ACTORS:
        raise ValueError(f"actor must be 'learner' or 'other', got {actor!r}")
