"""Recognition by the rise of value: the reliability ``g`` and the measures read off it.

Takahashi, Tamura & Asada, section II-C: a module's reliability for an observed behavior climbs
by ``beta`` while the module's value of the demonstrator's state rises, falls while it drops and
holds while it stays, kept within [0, 1] (docs/method.md#recognition).
"""

from __future__ import annotations

import numpy as np

from repro.registry import Registry
from repro.schema import RECOGNITION_THRESHOLD, RELIABILITY_DECIMALS, TIE_TOL

RECOGNIZERS = Registry("recognition.method")  # the protocol's recognition.method


def reliability(values, beta: float = 0.1, g0: float = 0.5) -> np.ndarray:
    """Reliability sequence of one module over one observed sequence.

    Args:
        values: (T,) the module's ``V'_t`` of the demonstrator's state at each step.
        beta: step of ``g``.
        g0: ``g`` at the first step.

    Returns:
        g: (T,) with ``g[0] = g0``; then ``g`` rises by ``beta`` when ``V'`` rose (and ``g < 1``),
        falls by ``beta`` when it dropped (and ``g > 0``), else stays; clipped to [0, 1].
        Changes within 1e-12 count as equal; ``g`` is rounded to 12 decimals after each update
        so that thresholds compare exactly (0.5 + 0.1 + 0.1 == 0.7).
    """
    v = np.asarray(values, dtype=float).reshape(-1)
    g = np.empty(len(v))
    if len(v) == 0:
        return g
    cur = float(g0)
    g[0] = cur
    for t, dv in enumerate(np.diff(v), start=1):
        if dv > TIE_TOL and cur < 1.0:
            cur = round(min(1.0, cur + beta), RELIABILITY_DECIMALS)
        elif dv < -TIE_TOL and cur > 0.0:
            cur = round(max(0.0, cur - beta), RELIABILITY_DECIMALS)
        g[t] = cur
    return g


def period_rate(g, threshold: float = RECOGNITION_THRESHOLD) -> float:
    """Fraction of the steps t = 1 .. T-1 with ``g[t] > threshold`` (strictly); 0.0 if T < 2.

    Args:
        g: (T,) reliability sequence.
    """
    g = np.asarray(g, dtype=float).reshape(-1)
    if len(g) < 2:
        return 0.0
    return float(np.count_nonzero(g[1:] > threshold)) / (len(g) - 1)


def time_above(g, threshold: float, dt: float) -> float:
    """Seconds during which ``g`` is above ``threshold``: the steps t = 1 .. T-1 with
    ``g[t] > threshold`` times the observation step ``dt`` (seconds).

    Args:
        g: (T,) reliability sequence.
    """
    g = np.asarray(g, dtype=float).reshape(-1)
    return float(np.count_nonzero(g[1:] > threshold)) * float(dt)


class SteppedReliability:
    """What the recognizers that move ``g`` by fixed steps share: the step ``beta`` and the
    start ``g0`` (``ValueRise``, ``ActionMatching``)."""

    def __init__(self, beta: float = 0.1, g0: float = 0.5):
        self.beta = float(beta)
        self.g0 = float(g0)

    def params(self) -> dict:
        """The constructor's keyword arguments."""
        return {"beta": self.beta, "g0": self.g0}


@RECOGNIZERS.register("value_rise", help="the paper's reliability g: up by beta while the "
                      "value read rises, down while it falls (section II-C)")
class ValueRise(SteppedReliability):
    """The paper's recognizer behind one interface with ``InversePlanning``: each module's
    reliability ``g`` of its own ``V'`` along the demonstration (``reliability``).

    Args:
        beta: step of ``g``.
        g0: ``g`` at the first step.
    """

    name = "value_rise"

    def reliabilities(self, modules, states, values) -> np.ndarray:
        """(M, T) ``g`` of every module over one demonstration.

        Args:
            modules: M modules (unused: the values already say what the modules know).
            states: M (T,) state sequences, one per module (unused).
            values: M (T,) sequences, ``values[i]`` module i's ``V'`` along the demonstration.
        """
        rows = [reliability(v, beta=self.beta, g0=self.g0) for v in values]
        return np.array(rows, dtype=float).reshape(len(rows), -1)
