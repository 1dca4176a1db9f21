"""Recognition of an observed behavior: the value a module reads along a demonstration, and the
recognizer that turns values (or the modules themselves) into per-step reliabilities.

Two families, each a registry: ``VALUE_READINGS`` (``recognition.value``: which ``V'`` a
module reads at the demonstrator's estimated state) and ``RECOGNIZERS``
(``recognition.method``). ``Recognition`` bundles one of each with the threshold, and is the
one place where "project the demonstration, read the values, compute the reliabilities"
happens: in evaluation, in attribution, in ``repro recognize`` and in the live window.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from repro.learning import values
from repro.learning.action_matching import ActionMatching
from repro.learning.inverse_planning import InversePlanning
from repro.learning.recognition import ValueRise, period_rate, time_above
from repro.learning.registry import Registry

VALUE_READINGS = Registry("recognition.value")
RECOGNIZERS = Registry("recognition.method")


VALUE_READINGS.register("binned", "V' of the bin the demonstrator's state falls in "
                        "(constant while it stays in a bin)")(values.binned)
VALUE_READINGS.register("interpolated", "V' interpolated multilinearly between bin centres "
                        "at the demonstrator's continuous state (moves at every step)")(
    values.interpolated)
binned = values.binned


RECOGNIZERS.register("value_rise", "the paper's reliability g: up by beta while the value "
                     "read rises, down while it falls (section II-C)")(ValueRise)
RECOGNIZERS.register("inverse_planning", "Bayesian inverse planning (Baker, Saxe & Tenenbaum "
                     "2009): the posterior over goals of a Boltzmann-rational demonstrator")(
    InversePlanning)
RECOGNIZERS.register("action_matching", "g up by beta where the observed move is one of the "
                     "module's greedy moves, down where it is not: the alternative the paper "
                     "argues against (section II-C, Fig. 4)")(ActionMatching)


@dataclass(frozen=True)
class Trace:
    """One demonstration as the modules saw it: ``states[i]`` (T,) module i's states,
    ``values`` (M, T) the value read, ``reliability`` (M, T) the recognizer's output."""

    states: list[np.ndarray]
    values: np.ndarray
    reliability: np.ndarray


@dataclass(frozen=True)
class Recognition:
    """A recognizer, the value reading it uses, and the threshold of "recognized"."""

    recognizer: object
    reading: Callable = binned
    threshold: float = 0.7

    def trace(self, modules: Sequence, state_vars: np.ndarray, goals: np.ndarray) -> Trace:
        """Read one demonstration.

        Args:
            modules: the M behavior modules.
            state_vars: (T, n_vars) the observer's estimate of the demonstrator's state.
            goals: (T, M) bool, each module's goal predicate.
        """
        x = np.asarray(state_vars, dtype=float)
        gl = np.asarray(goals, dtype=bool)
        states = [m.project(x, gl[:, i]) for i, m in enumerate(modules)]
        values = np.array([self.reading(m, x, gl[:, i]) for i, m in enumerate(modules)])
        return Trace(states, values, self.recognizer.reliabilities(modules, states, values))

    def period_rate(self, g: np.ndarray) -> float:
        """Share of steps 1..T-1 with ``g`` above the threshold."""
        return period_rate(g, self.threshold)

    def time_above(self, g: np.ndarray, dt: float) -> float:
        """Seconds with ``g`` above the threshold (``dt`` seconds per step)."""
        return time_above(g, self.threshold, dt)

    def recognized(self, g: np.ndarray) -> int | None:
        """Index of the behavior with the highest period rate (the first on a tie), or ``None``
        when no behavior is ever above the threshold. ``g``: (M, T)."""
        rates = [self.period_rate(row) for row in g]
        best = max(rates, default=0.0)
        return None if best <= 0.0 else rates.index(best)
