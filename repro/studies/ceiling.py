"""The ceiling of a protocol's state space: how well the greedy policy does when its
model is estimated from far more experience than a trial has.

``explore`` runs ``episodes`` learning episodes of the protocol's learner with every action
drawn at random (epsilon = 1), the practised behavior in round robin as in a trial, so every
module learns from every episode (shared experience) under the protocol's hold and sharing
readings, and plans once at the end. ``ceiling_rows`` then measures each module's greedy
success over the evaluation placements (the trial's own rollouts and tie-breaks of seed 0)
beside the learner's final success in a results directory and the scripted expert's success
from the same placements. What the explored policy cannot do, the state space (bins, variables,
hold) cannot express; what it does and a trial's learner does not, learning has not yet found.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from repro.pipeline import seeds
from repro.pipeline.components import build_learner
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.protocol import Protocol
from repro.pipeline.rollouts import GreedyPolicy, greedy_rollout
from repro.pipeline.trial import learning_episode
from repro.worlds.expert import demonstrate

CONDITION = "ceiling"  # the streams' condition key: none of a trial's
COLUMNS = ("behavior", "explored_episodes", "explored_success", "learner_self",
           "learner_observation", "learner_episode", "expert_success", "n")


def explore(protocol: Protocol, episodes: int, seed: int = 0,
            progress: Callable[[int], None] | None = None):
    """A learner after ``episodes`` exploratory episodes (random actions, round-robin
    practice, planning once at the end). Returns (setup, learner)."""
    setup = EvaluationSetup(protocol, seed)
    learner = build_learner(protocol, setup, seeds.stream(protocol.seed, CONDITION, seed,
                                                          "modules"))
    learner.plan_every = "never"  # one plan at the end: epsilon = 1 never reads the values
    rng = seeds.stream(protocol.seed, CONDITION, seed, "learning")
    for k in range(episodes):
        learning_episode(setup, learner, k % len(learner.modules), 1.0, rng)
        if progress is not None:
            progress(k + 1)
    learner.plan()
    return setup, learner


def greedy_success(setup: EvaluationSetup, learner) -> list[float]:
    """Per module, its greedy success over the setup's placements."""
    out = []
    for j, m in enumerate(learner.modules):
        policy = GreedyPolicy(m.q_values, setup.preference[j])
        wins = sum(greedy_rollout(setup.world, m, setup.goal_col[j], policy, p, setup.eval_steps,
                                  setup.hold_limit)[2] for p in setup.placements)
        out.append(wins / len(setup.placements))
    return out


def expert_success(setup: EvaluationSetup) -> list[float]:
    """Per module, the scripted expert's success from the setup's placements in the learner's
    seat, with the protocol's expert noise; placement i's noise keyed by (0, i)."""
    p = setup.protocol
    out = []
    for col in setup.goal_col:
        wins = 0
        for i, placement in enumerate(setup.placements):
            rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(0, spawn_key=(i,))))
            wins += demonstrate(setup.world, col, placement, rng, steps=setup.eval_steps,
                                noise=p.observation.expert_noise, tail=0,
                                actor="learner").success
        out.append(wins / len(setup.placements))
    return out


def learner_final(results_dir: str | os.PathLike, behaviors) -> tuple[dict, int]:
    """Mean final success per (condition, behavior) over the seeds of a results directory's
    metrics.csv, and the episode of that last evaluation point."""
    with open(Path(results_dir) / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    last = max(int(r["episode"]) for r in rows)
    out = {}
    for cond in ("self", "observation"):
        for b in behaviors:
            vals = [float(r["success_rate"]) for r in rows if r["condition"] == cond
                    and r["behavior"] == b and int(r["episode"]) == last]
            out[cond, b] = float(np.mean(vals)) if vals else float("nan")
    return out, last


def ceiling_rows(protocol: Protocol, episodes: int, results_dir: str | os.PathLike | None,
                 progress: Callable[[int], None] | None = None) -> list[dict]:
    """One row per behavior with ``COLUMNS`` (see the module docstring); the learner columns
    are empty without ``results_dir``."""
    setup, learner = explore(protocol, episodes, progress=progress)
    explored = greedy_success(setup, learner)
    expert = expert_success(setup)
    names = [m.name for m in learner.modules]
    final, last = learner_final(results_dir, names) if results_dir else ({}, "")
    return [{"behavior": b, "explored_episodes": episodes, "explored_success": explored[j],
             "learner_self": final.get(("self", b), ""),
             "learner_observation": final.get(("observation", b), ""),
             "learner_episode": last, "expert_success": expert[j],
             "n": len(setup.placements)} for j, b in enumerate(names)]


def ceiling_markdown(rows: list[dict], title: str) -> str:
    """The rows as a Markdown table."""
    def cell(x):
        return "–" if x == "" or x != x else f"{x:.2f}"

    ep = rows[0]["learner_episode"] if rows else ""
    lines = [f"## {title}", "",
             f"| behavior | greedy on {rows[0]['explored_episodes'] if rows else ''} explored "
             f"episodes | learner alone, episode {ep} | learner with observation, episode {ep} "
             "| scripted expert |", "|---|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['behavior']} | {cell(r['explored_success'])} | "
                     f"{cell(r['learner_self'])} | {cell(r['learner_observation'])} | "
                     f"{cell(r['expert_success'])} |")
    n = rows[0]["n"] if rows else 0
    return "\n".join(lines) + f"\n\nSuccess over {n} evaluation placements.\n"
