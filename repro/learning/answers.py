"""The named answer: which behavior a whole demonstration showed, from what recognition saw.

The paper recognizes an observed behavior as the *set* of behaviors whose values are rising
(section II-C: the selector keeps the modules whose state values go up); ``recognized_set``
gives that set at every observation step, the behaviors whose reliability ``g`` is above the
threshold. A user asking "what did it do?" wants one name, and the set holds several for most
demonstrations: a pass holds approach_ball early and approach_teammate later (the paper's
account of Fig. 7), a pull of the red box holds every red-box behavior while the palm reaches
the box. An answer rule (``recognition.answer``, one registry) turns a demonstration's
reliabilities and observed goal flags into the answer:

- ``rewarded`` (default): among the behaviors of the set (above the threshold at some step),
  the one whose goal the demonstrator was seen to reach last; when no member of the set was
  seen paid, the member with the highest period rate. The paper's observer reads the rewards
  the demonstrator receives by applying the shared goal predicates to what it sees (section
  II-D), and defines behaviors by the goals they achieve (section IV); a goal reached and then
  left behind for another (touching the ball on the way to a pass) marks a stage, not the
  behavior.
- ``period_rate``: the behavior with the highest period rate.
- ``final``: the behavior of the set at the last step with the highest reliability there.

Each rule returns a tuple of module indices: ``()`` names nothing, one index names one
behavior, several are a tie, reported as a tie and never broken by the modules' order.
"""

from __future__ import annotations

import numpy as np

from repro.learning.recognition import period_rate
from repro.registry import Registry

ANSWERS = Registry("recognition.answer")


def recognized_set(g: np.ndarray, threshold: float) -> list[tuple[int, ...]]:
    """The paper's set at every step: ``out[t]`` the indices of the modules whose reliability
    is above ``threshold`` at step ``t``. ``g``: (M, T)."""
    g = np.asarray(g, dtype=float)
    above = g > threshold
    return [tuple(int(i) for i in np.flatnonzero(above[:, t])) for t in range(g.shape[1])]


def named_right(answer: tuple[int, ...], shown: int) -> bool:
    """Whether ``answer`` (a rule's tuple of module indices) names exactly module ``shown``:
    a tie, even one that includes it, and no answer are wrong."""
    return tuple(answer) == (shown,)


def answer_label(answer: tuple[int, ...], names) -> str:
    """The answer as one word for tables: the behavior's name, ``tie`` or ``none``."""
    if not answer:
        return "none"
    return names[answer[0]] if len(answer) == 1 else "tie"


def _argmax_all(scores: dict[int, float]) -> tuple[int, ...]:
    """Every key with the highest score (exact comparison: the scores are counts over the
    same length, or reliabilities rounded to a fixed number of decimals)."""
    if not scores:
        return ()
    best = max(scores.values())
    return tuple(sorted(i for i, v in scores.items() if v == best))


def by_period_rate(g: np.ndarray, goals: np.ndarray, threshold: float) -> tuple[int, ...]:
    """Args: ``g`` (M, T) reliabilities; ``goals`` (T, M) the observed goal flags (unused);
    ``threshold``: recognized while g is above it."""
    rates = {i: period_rate(row, threshold) for i, row in enumerate(np.asarray(g, dtype=float))}
    return _argmax_all({i: r for i, r in rates.items() if r > 0.0})


# Registered by a call, not a decorator: mutmut leaves decorated functions unmutated.
ANSWERS.register("period_rate", by_period_rate, help="the behavior with the highest period "
                 "rate (share of steps with g above the threshold); none when no g ever is")


def by_final(g: np.ndarray, goals: np.ndarray, threshold: float) -> tuple[int, ...]:
    """Args as for ``by_period_rate``."""
    g = np.asarray(g, dtype=float)
    if g.shape[1] < 2:
        return ()
    last = g[:, -1]
    return _argmax_all({i: float(last[i]) for i in np.flatnonzero(last > threshold)})


ANSWERS.register("final", by_final, help="the behavior of the set at the demonstration's last "
                 "step with the highest reliability there")


def by_reward(g: np.ndarray, goals: np.ndarray, threshold: float) -> tuple[int, ...]:
    """Args as for ``by_period_rate``; ``goals[t, i]`` is module i's goal predicate on what the
    observer saw at step t (the reward it estimates the demonstrator receives)."""
    g = np.asarray(g, dtype=float)
    flags = np.asarray(goals, dtype=bool).reshape(g.shape[1], g.shape[0])
    rates = {i: period_rate(row, threshold) for i, row in enumerate(g)}
    members = [i for i, r in rates.items() if r > 0.0]
    first_paid = {i: int(np.argmax(flags[:, i])) for i in members if flags[:, i].any()}
    if first_paid:
        return _argmax_all({i: float(t) for i, t in first_paid.items()})
    return _argmax_all({i: rates[i] for i in members})


ANSWERS.register("rewarded", by_reward, help="of the behaviors in the set at some step, the one "
                 "whose goal the demonstrator was seen to reach last; else the highest period rate")


DEFAULT_ANSWER = "rewarded"
