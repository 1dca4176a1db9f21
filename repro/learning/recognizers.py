"""Recognition of an observed behavior: the value a module reads along a demonstration, and the
recognizer that turns values (or the modules themselves) into per-step reliabilities.

Two families, each a registry (``repro.registry``), every member registered where it is
defined: ``VALUE_READINGS`` (``recognition.value``, ``repro.learning.values``: which ``V'`` a
module reads at the demonstrator's estimated state) and ``RECOGNIZERS``
(``recognition.method``, ``repro.learning.recognition`` and its siblings; a module defining a
recognizer is imported here, so that the registry is complete once this module is).
``Recognition`` bundles one of each with the threshold, and is the one place where "project
the demonstration, read the values, compute the reliabilities" happens: in evaluation, in
attribution, in ``repro recognize`` and in the live window.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from repro.learning import (
    action_matching,  # noqa: F401 - registers action_matching
    inverse_planning,  # noqa: F401 - registers inverse_planning
)
from repro.learning.answers import by_reward, recognized_set
from repro.learning.recognition import RECOGNIZERS, ValueRise, period_rate, time_above
from repro.learning.values import VALUE_READINGS, binned
from repro.schema import RECOGNITION_THRESHOLD

__all__ = ["RECOGNIZERS", "VALUE_READINGS", "Recognition", "Trace", "ValueRise", "binned"]


@dataclass(frozen=True)
class Trace:
    """One demonstration as the modules saw it: ``states[i]`` (T,) module i's states,
    ``values`` (M, T) the value read, ``reliability`` (M, T) the recognizer's output."""

    states: list[np.ndarray]
    values: np.ndarray
    reliability: np.ndarray


@dataclass(frozen=True)
class Recognition:
    """A recognizer, the value reading it uses, the threshold of "recognized" and the rule
    that names one behavior per demonstration (``repro.learning.answers``)."""

    recognizer: object
    reading: Callable = binned
    threshold: float = RECOGNITION_THRESHOLD
    answer_rule: Callable = by_reward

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

    def recognized_set(self, g: np.ndarray) -> list[tuple[int, ...]]:
        """The paper's set at every step: the modules with ``g`` above the threshold.
        ``g``: (M, T)."""
        return recognized_set(g, self.threshold)

    def answer(self, g: np.ndarray, goals: np.ndarray) -> tuple[int, ...]:
        """The named answer for a whole demonstration: ``()`` none, one module index, or a
        tie of several. ``g``: (M, T) reliabilities; ``goals``: (T, M) observed goal flags."""
        return self.answer_rule(g, goals, self.threshold)

    def recognized(self, g: np.ndarray) -> int | None:
        """Index of the behavior with the highest period rate (the first on a tie), or ``None``
        when no behavior is ever above the threshold. ``g``: (M, T)."""
        rates = [self.period_rate(row) for row in g]
        best = max(rates, default=0.0)
        return None if best <= 0.0 else rates.index(best)
