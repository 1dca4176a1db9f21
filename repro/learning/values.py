"""The value the recognizer reads along a demonstration: two readings of ``V'``.

The reliability moves only where the value read changes between control periods. ``binned``
reads ``V'`` of the demonstrator's bin, so it stands still while the demonstrator stays inside
one bin; ``interpolated`` reads ``V'`` multilinearly between bin centres at the demonstrator's
continuous state, so it moves at every step that moves the state (the paper's remark that a
value "increasing with small value" raises the reliability, section II-C).

Both are pure functions of a module (anything offering ``var_index``, ``quantizer``, ``goal``
and ``combined_value``) and the world's state-variable vectors.
"""

from __future__ import annotations

import itertools

import numpy as np

from repro.registry import Registry

VALUE_READINGS = Registry("recognition.value")  # the protocol's recognition.value


def binned(module, state_vars, goal_flags) -> np.ndarray:
    """``V'`` of the demonstrator's bin at every step, ``R(goal)`` where the goal flag holds.

    Args:
        module: a behavior module.
        state_vars: (T, n_vars) the world's full state-variable vectors.
        goal_flags: (T,) bools, whether the module's goal predicate holds.

    Returns:
        (T,) float values.
    """
    x = np.atleast_2d(np.asarray(state_vars, dtype=float))
    flags = np.asarray(goal_flags, dtype=bool).reshape(-1)
    return np.asarray(module.combined_value(module.project(x, flags)), dtype=float)


# Registered by a call, not a decorator: mutmut leaves decorated functions unmutated.
VALUE_READINGS.register("binned", binned, help="V' of the bin the demonstrator's state falls "
                        "in (constant while it stays in a bin)")


def interpolated(module, state_vars, goal_flags) -> np.ndarray:
    """``V'`` interpolated multilinearly between the bin centres of the module's quantizer at
    the continuous state, ``R(goal)`` (the goal state's own value) where the goal flag holds.

    A variable beyond its outermost bin centre reads that centre's value (clamped); a variable
    with one bin is constant. Each of the 2^k surrounding centres contributes its own ``V'``
    (``module.combined_value`` of its bin), weighted by the product over variables of
    ``1 - |u - centre|`` in bin-width units.

    Args:
        module: a behavior module.
        state_vars: (T, n_vars) the world's full state-variable vectors.
        goal_flags: (T,) bools, whether the module's goal predicate holds.

    Returns:
        (T,) float values.
    """
    q = module.quantizer
    x = np.atleast_2d(np.asarray(state_vars, dtype=float))[:, list(module.var_index)]
    flags = np.asarray(goal_flags, dtype=bool).reshape(-1)
    bins = q.bins.astype(np.int64)
    # position in bin-centre units: centre k sits at u = k
    u = (x - q.lows) / (q.highs - q.lows) * bins - 0.5
    u = np.clip(u, 0.0, (bins - 1).astype(float))
    lower = np.minimum(np.floor(u).astype(np.int64), np.maximum(bins - 2, 0))
    frac = u - lower  # in [0, 1]; 0 for a one-bin variable
    total = np.zeros(len(x))
    for corner in itertools.product((0, 1), repeat=q.n_vars):
        step = np.asarray(corner, dtype=np.int64)
        if np.any((step == 1) & (bins == 1)):
            continue  # a one-bin variable has no upper neighbour (and its weight is 0)
        weight = np.prod(np.where(step == 1, frac, 1.0 - frac), axis=1)
        idx = np.ravel_multi_index(tuple((lower + step).T), tuple(bins))
        total += weight * np.asarray(module.combined_value(idx), dtype=float)
    goal_value = float(np.asarray(module.combined_value(np.array([module.goal])))[0])
    return np.where(flags, goal_value, total)


VALUE_READINGS.register("interpolated", interpolated, help="V' interpolated multilinearly "
                        "between bin centres at the demonstrator's continuous state (moves at "
                        "every step)")
