"""What a world costs, and whether its scripted expert can do every behavior.

``world_benchmark`` times one macro-step (controller, physics substeps, goal checks at every
substep) against the bare ``pymunk`` substeps of the same space, side by side in one process,
and counts full-length rollouts per second on one core. ``expert_record`` runs the expert with
execution noise from every evaluation placement. Both work for any registered world: the
episode's ``pymunk.Space`` is found among its attributes, and its substeps are counted by
watching ``space.step`` during one macro-step (or read from ``episode.dt`` and
``episode.substeps`` when it has them).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Sequence

import numpy as np
import pymunk

from repro.worlds import advancer, fastpath, make_world, state_reader
from repro.worlds.base import Episode, World
from repro.worlds.expert import demonstrate


def _space_of(episode: Episode) -> pymunk.Space:
    space = getattr(episode, "space", None)
    if isinstance(space, pymunk.Space):
        return space
    for value in vars(episode).values():
        if isinstance(value, pymunk.Space):
            return value
    raise TypeError(f"{type(episode).__name__} holds no pymunk.Space attribute")


def _substeps_of(episode: Episode, space: pymunk.Space) -> tuple[float, int]:
    """``(dt, n)``: the physics step and how many of them one control period runs. Watches
    ``space.step`` during one macro-step unless the episode states ``dt`` and ``substeps``."""
    dt, n = getattr(episode, "dt", None), getattr(episode, "substeps", None)
    if dt is not None and n is not None:
        return float(dt), int(n)
    seen: list[float] = []
    original = space.step

    def watched(step_dt: float) -> None:
        seen.append(step_dt)
        original(step_dt)

    space.step = watched  # an instance attribute shadows the method for one period
    try:
        episode.step(None)
    finally:
        del space.step
    if not seen:
        raise TypeError(f"{type(episode).__name__}.step did not step its space")
    return seen[0], len(seen)


def _held_actions(rng: np.random.Generator, n_actions: int, steps: int) -> list[int]:
    """A learner-like action sequence: random actions, each held 1 to 10 control periods."""
    out: list[int] = []
    while len(out) < steps:
        out.extend([int(rng.integers(n_actions))] * int(rng.integers(1, 11)))
    return out[:steps]


def _side_by_side(world: World, placements, rng, steps: int) -> tuple[float, float, float]:
    """Seconds spent in ``steps`` macro-steps, in the same number of bare physics periods,
    and in as many evaluation macro-steps (``advance`` toward the world's last behavior, then
    ``state``: what a greedy rollout runs per period), alternating in the same spaces: each
    macro-step is followed by one bare period of the scene it left, so all see the same
    contacts. The two macro-steps drive twin episodes with the same actions. A rollout ends
    where its goal first holds, so the evaluation macro-step is timed on the periods that do
    not reach it (all six substeps run) and returned scaled to ``steps`` periods per
    placement, like the other two. Fourth, where ``fastpath.c_stepper`` is available, the
    seconds of one more bare period per macro-step stepped from C (else None)."""
    macro = bare = bare_c = evaluation = 0.0
    whole = 0
    clock = time.perf_counter
    goal = len(world.behaviors) - 1
    for placement in placements:
        episode, twin = world.new_episode(placement), world.new_episode(placement)
        space, twin_space = _space_of(episode), _space_of(twin)
        dt, n = _substeps_of(episode, space)
        _substeps_of(twin, twin_space)  # the same first period, so the twins stay equal
        advance, state = advancer(twin), state_reader(world, twin)
        # The baseline steps the bare physics the cheapest way there is, as the worlds do.
        step, twin_step = fastpath.stepper(space), fastpath.stepper(twin_space)
        in_c, twin_in_c = fastpath.c_stepper(space), fastpath.c_stepper(twin_space)
        for action in _held_actions(rng, len(world.actions), steps):
            t0 = clock()
            episode.step(action)
            t1 = clock()
            for _ in range(n):
                step(dt)
            t2 = clock()
            t3 = clock()
            hit = advance(action, goal)
            state()
            t4 = clock()
            for _ in range(n):
                twin_step(dt)
            t5 = clock()
            if in_c is not None:  # one more bare period each, stepped from C
                in_c(dt, n)
                t6 = clock()
                twin_in_c(dt, n)
                bare_c += t6 - t5
            macro += t1 - t0
            bare += t2 - t1
            if not hit:  # a rollout ends at its goal: only whole periods are its cost
                evaluation += t4 - t3
                whole += 1
    return (macro, bare, evaluation / max(1, whole) * (len(placements) * steps),
            bare_c or None)



def world_benchmark(
    world_name: str,
    repeats: int = 5,
    placements: int = 8,
    steps: int | None = None,
    seed: int = 0,
    params: dict | None = None,
) -> dict:
    """Cost of world ``world_name`` on one core, median over ``repeats``.

    Returns ``{"world", "macro_step_us", "physics_us", "ratio", "evaluation_step_us",
    "evaluation_ratio", "rollouts_per_s", "substeps", "repeats"}``: microseconds per
    macro-step (``step``, every goal checked at every substep) and per bare physics period
    (its substeps alone), their ratio, the same for the evaluation macro-step (``advance``
    and ``state``, see ``_side_by_side``), and rollouts of ``steps`` control periods (default
    the world's ``episode_steps``, no early end) per second, each from a fresh episode;
    actions are random and held for 1 to 10 periods, as a learner's are.

    Also ``"physics_c_us"``, ``"ratio_c"``, ``"evaluation_ratio_c"``: the bare period with
    its substeps called from C (``fastpath.c_stepper``: no Python between them, the true
    floor) and both macro-steps against it; None where the compiled module is not built.
    The Python-stepped baseline costs a call per substep that a period run in C does not
    pay, so against it a compiled period can come out below 1."""
    world = make_world(world_name, params)
    steps = world.episode_steps if steps is None else steps
    every = world.evaluation_placements()
    sample = [every[i] for i in np.linspace(0, len(every) - 1, placements).astype(int)]
    probe = world.new_episode(sample[0])
    _, substeps = _substeps_of(probe, _space_of(probe))
    _side_by_side(world, sample[:1], np.random.default_rng(seed), steps)  # warm-up
    macro_us, physics_us, ratios, rates, eval_us, eval_ratios = [], [], [], [], [], []
    floor_us, floor_ratios, floor_eval_ratios = [], [], []
    for r in range(repeats):
        macro, bare, evaluation, bare_c = _side_by_side(
            world, sample, np.random.default_rng([seed, r]), steps)
        n = len(sample) * steps
        if bare_c is not None:
            floor_us.append(bare_c / n * 1e6)
            floor_ratios.append(macro / bare_c)
            floor_eval_ratios.append(evaluation / bare_c)
        macro_us.append(macro / n * 1e6)
        physics_us.append(bare / n * 1e6)
        ratios.append(macro / bare)
        eval_us.append(evaluation / n * 1e6)
        eval_ratios.append(evaluation / bare)
        rng = np.random.default_rng([seed, r, 1])
        starts = [world.random_placement(rng) for _ in range(placements)]
        plans = [_held_actions(rng, len(world.actions), steps) for _ in starts]
        t0 = time.perf_counter()
        for placement, plan in zip(starts, plans):
            episode = world.new_episode(placement)
            for action in plan:
                episode.step(action)
        rates.append(len(starts) / (time.perf_counter() - t0))
    return {
        "world": world_name,
        "macro_step_us": statistics.median(macro_us),
        "physics_us": statistics.median(physics_us),
        "ratio": statistics.median(ratios),
        "evaluation_step_us": statistics.median(eval_us),
        "evaluation_ratio": statistics.median(eval_ratios),
        "rollouts_per_s": statistics.median(rates),
        "physics_c_us": statistics.median(floor_us) if floor_us else None,
        "ratio_c": statistics.median(floor_ratios) if floor_ratios else None,
        "evaluation_ratio_c": statistics.median(floor_eval_ratios) if floor_eval_ratios
        else None,
        "substeps": substeps,
        "repeats": repeats,
    }


def expert_record(
    world_name: str,
    actor: str = "other",
    behaviors: Sequence[str] | None = None,
    seed: int = 0,
    noise: float = 0.1,
    every: int = 1,
    params: dict | None = None,
) -> dict[str, tuple[float, float]]:
    """The scripted expert, with execution noise ``noise``, from every ``every``-th
    evaluation placement of ``actor``'s seat, within the world's ``episode_steps``: behavior ->
    (fraction of placements where it reached the goal, mean control periods the successful
    demonstrations took). Demonstration ``i`` of behavior ``b`` draws its noise from
    ``default_rng([seed, b, i])``, so any single failure can be replayed."""
    world = make_world(world_name, params)
    names = [b.name for b in world.behaviors]
    chosen = names if behaviors is None else list(behaviors)
    placements = world.evaluation_placements(actor)
    out = {}
    for name in chosen:
        b = names.index(name)
        demos = [
            demonstrate(world, b, placements[i], np.random.default_rng([seed, b, i]),
                        noise=noise, actor=actor, tail=0)
            for i in range(0, len(placements), every)
        ]
        periods = [len(d.frames) - 1 for d in demos if d.success]
        out[name] = (float(np.mean([d.success for d in demos])),
                     float(np.mean(periods)) if periods else float("nan"))
    return out
