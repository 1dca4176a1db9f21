"""Recognition by matching the observed moves against a module's own greedy moves: the
alternative that Takahashi, Tamura & Asada argue against with their grid world (section II-C,
Fig. 4), here to measure the argument.

A module's reliability ``g`` climbs by ``beta`` at a step whose state change one of the
module's greedy actions explains, falls by ``beta`` at a state change that none explains, and
holds while the module's state stays (no move seen), kept within [0, 1] as the value-rise ``g``
is. The observer sees no actions, so "the observed move" is inferred with the module's own
forward model: the actions of highest ``P(s'|s, a)`` (``successor_probs``, positive) for the
seen change ``s -> s'``. It matches when one of them is among the greedy actions of ``s`` (every
action within ``TIE_TOL`` of ``max_a Q(s, a)``: all of the module's optimal policies at once,
the most generous reading). A change the module's model has never seen explains no action, and
so counts against the module.
"""

from __future__ import annotations

import numpy as np

from repro.learning.recognition import RECOGNIZERS, SteppedReliability, reliability
from repro.schema import TIE_TOL


def matches(module, s: int, s_next: int) -> int:
    """+1 if a greedy action of ``module`` at ``s`` is a most likely cause of ``s -> s_next``,
    -1 if none is (or nothing explains it), 0 if ``s == s_next``."""
    s, s_next = int(s), int(s_next)
    if s == s_next:
        return 0
    q = np.asarray(module.q_values(s), dtype=float)
    greedy = q >= q.max() - TIE_TOL
    p = np.asarray(module.successor_probs(s, s_next), dtype=float)
    if not p.max() > 0.0:
        return -1
    cause = p >= p.max() - TIE_TOL
    return 1 if np.any(cause & greedy) else -1


@RECOGNIZERS.register("action_matching", help="g up by beta where the observed move is one of "
                      "the module's greedy moves, down where it is not: the alternative the "
                      "paper argues against (section II-C, Fig. 4)")
class ActionMatching(SteppedReliability):
    """Each module's reliability from matching the inferred moves against its greedy ones.

    Args:
        beta: step of ``g``.
        g0: ``g`` at the first step.
    """

    name = "action_matching"

    def reliabilities(self, modules, states, values=None) -> np.ndarray:
        """(M, T) ``g`` of every module over one demonstration.

        Args:
            modules: M modules offering ``q_values(s) -> (A,)`` and
                ``successor_probs(s, s_next) -> (A,)``.
            states: M (T,) int sequences, ``states[i]`` the demonstration in module i's states.
            values: unused (the signature is shared with ``ValueRise``).
        """
        rows = []
        for m, seq in zip(modules, states, strict=True):
            seq = np.asarray(seq, dtype=np.int64).reshape(-1)
            signs = [matches(m, a, b) for a, b in zip(seq[:-1], seq[1:], strict=True)]
            # the value-rise rule on a sequence that rises at a match and falls at a mismatch:
            # the same steps, clipping and rounding, written once
            rows.append(reliability(np.concatenate([[0.0], np.cumsum(signs)]),
                                    beta=self.beta, g0=self.g0) if len(seq) else np.empty(0))
        return np.array(rows, dtype=float).reshape(len(rows), -1)
