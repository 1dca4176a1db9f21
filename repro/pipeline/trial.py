"""One trial: a pure function of (protocol, condition, seed index) returning its results.

No file input or output happens here, so a trial runs the same in a process pool, on a Dask
worker or in a test. The loop follows the paper's protocol (section III-A): a condition is a list
of phases (learn N own episodes, or observe N demonstrations), repeated until ``episodes``
episodes of either kind have passed (a phase marked ``once`` runs in the first pass only),
with an evaluation at episode 0 and after every loop. What learns, what it watches and how it
recognizes are built by name from the protocol (``repro.pipeline.components``); the loop only
calls their interfaces.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from repro.learning.learners import Learner
from repro.pipeline import seeds
from repro.pipeline.components import build_learner, build_recognition, build_source
from repro.pipeline.evaluation import EvaluationSetup, Evaluator, diagnostics
from repro.pipeline.models import model_arrays, saved_recognition
from repro.pipeline.protocol import Protocol
from repro.pipeline.rollouts import RolloutMap, hold


@dataclass
class TrialResult:
    """What one trial produced. ``metrics``: one dict per (evaluation point, behavior) with the
    columns of metrics.csv; ``traces``: V' and g of every module during one demonstration of each
    behavior at the last evaluation point; ``models``: arrays of the final modules (for .npz);
    ``diagnostics``: mechanism measurements (self-loops, untried choices, attribution)."""

    condition: str
    seed: int
    metrics: list[dict] = field(default_factory=list)
    traces: list[dict] = field(default_factory=list)
    models: dict[str, np.ndarray] = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)


def loop_pass(protocol: Protocol, condition: str, first: bool) -> tuple:
    """The phases of one pass of ``condition``'s loop: all of them in the first pass, then
    those without ``once``."""
    return tuple(p for p in protocol.conditions[condition] if first or not p.once)


def evaluation_points(protocol: Protocol, condition: str) -> list[tuple[int, int]]:
    """(episode, own_episodes) at every evaluation of ``condition``: at 0 and after each loop
    (a last, partial loop is evaluated where ``episodes`` ends)."""
    points, episode, own = [(0, 0)], 0, 0
    while episode < protocol.episodes:
        for phase in loop_pass(protocol, condition, first=episode == 0):
            n = min(phase.episodes, protocol.episodes - episode)
            episode += n
            own += n if phase.kind == "learn" else 0
        points.append((episode, own))
    return points


def learning_episode(setup: EvaluationSetup, learner: Learner, target: int, epsilon: float,
                     rng: np.random.Generator) -> np.ndarray:
    """One own episode practising behavior ``target`` from a random start; every module learns
    from every transition (shared experience). Ends at the target's goal or after
    ``setup.learn_steps`` control periods. Returns (n_modules,) bools: whose goal was reached
    at some period of the episode (the rewards the modules were paid)."""
    world, cols = setup.world, setup.goal_col
    episode = world.new_episode(world.random_placement(rng, "learner"), "learner")
    frame = episode.frame()
    x, flags = world.state_vars(frame), world.goals(frame)[cols]
    steps, paid = 0, np.zeros(len(cols), dtype=bool)

    def period(x_now: np.ndarray, flags_now: np.ndarray) -> None:
        learner.period(x_now, flags_now[cols])

    while steps < setup.learn_steps and not flags[target]:
        s = learner.states(x, flags)
        action = learner.act(target, s, epsilon, rng)
        x, now, latched, periods = hold(world, learner.modules[target], cols[target], episode,
                                        action, s[target], setup.learn_steps - steps,
                                        setup.hold_limit, period)
        steps += periods
        flags = now[cols]
        learner.update(s, action, x, latched[cols])
        paid |= latched[cols]
    learner.end_episode()
    return paid


def run_phases(protocol: Protocol, condition: str, seed_index: int, setup: EvaluationSetup,
               learner: Learner, source, journal: list | None = None) -> Iterator[tuple[int, int]]:
    """The condition's phases (learn N own episodes, or observe N demonstrations), looped until
    ``protocol.episodes`` episodes have passed; yields (episode, own episodes) after every loop,
    once the learner has assimilated it. ``journal``, if given, gets (own episode index, target,
    the episode's paid flags) per own episode. The randomness is the trial's own streams, so a
    replay without evaluation learns exactly what the trial learned."""
    rng_learn = seeds.stream(protocol.seed, condition, seed_index, "learning")
    rng_obs = seeds.stream(protocol.seed, condition, seed_index, "observation")
    episode = own = 0
    while episode < protocol.episodes:
        for phase in loop_pass(protocol, condition, first=episode == 0):
            n = min(phase.episodes, protocol.episodes - episode)
            for _ in range(n):
                if phase.kind == "learn":
                    target = own % len(learner.modules)  # round-robin over the behaviors
                    paid = learning_episode(setup, learner, target, protocol.learner.epsilon,
                                            rng_learn)
                    if journal is not None:
                        journal.append((own, target, paid))
                    own += 1
                else:
                    seen = source.next(rng_obs)
                    learner.observe(seen.state_vars, seen.goals[:, setup.goal_col], seen.label)
            episode += n
            learner.assimilate()  # the whole history, with the current values
        yield episode, own


def run_trial(
    protocol: Protocol,
    condition: str,
    seed_index: int,
    progress: Callable[[int], None] | None = None,
    rollout_map: RolloutMap | None = None,
    rollout_chunks: int = 1,
) -> TrialResult:
    """Run one trial. ``progress(n)`` is called after each evaluation point with n = 1.
    ``rollout_map`` (a map like the builtin, e.g. onto other workers) runs each evaluation
    point's simulated rollouts as ``rollout_chunks`` chunks; without it they run here.

    Returns a ``TrialResult``; identical inputs give identical results, bit for bit, whatever
    the map and the chunk count."""
    setup = EvaluationSetup(protocol, seed_index)
    learner = build_learner(protocol, setup,
                            seeds.stream(protocol.seed, condition, seed_index, "modules"))
    source = build_source(protocol, setup)
    evaluator = Evaluator(setup, learner.recognition, rollout_map, rollout_chunks, also={
        m: build_recognition(protocol.recognition, m) for m in protocol.evaluation.recognizers})
    result = TrialResult(condition=condition, seed=seed_index)
    last_point = evaluation_points(protocol, condition)[-1][0]

    def evaluate(episode: int, own: int) -> None:
        rows, traces = evaluator.evaluate(learner.modules, episode, own, condition, seed_index,
                                          traces=episode == last_point)
        result.metrics.extend(rows)
        result.traces.extend(traces)
        if progress is not None:
            progress(1)

    evaluate(0, 0)
    for episode, own in run_phases(protocol, condition, seed_index, setup, learner, source):
        evaluate(episode, own)

    result.models = model_arrays(learner.modules, protocol.world.name,
                                 dict(protocol.world.params),
                                 saved_recognition(protocol.recognition))
    result.diagnostics = diagnostics(learner, evaluator)
    return result
