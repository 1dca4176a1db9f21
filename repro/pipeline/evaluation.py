"""Evaluation: greedy success over fixed placements and recognition of a fixed set of expert
demonstrations (docs/method.md, "Evaluation and metrics").

``EvaluationSetup`` is everything an evaluation depends on besides the learner — world,
placements, tie-break preferences, rollout length, action hold, the recognition test set —
built from (protocol, seed) alone, so commands other than ``repro run`` (mechanisms,
difficulty, bench) evaluate exactly as a trial would without running one. ``Evaluator`` turns a
learner into the rows of metrics.csv and traces.csv; the learner never formats a row.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from repro.learning import Quantizer
from repro.learning.answers import named_right
from repro.learning.recognizers import Recognition, Trace
from repro.pipeline import seeds
from repro.pipeline.protocol import Protocol
from repro.pipeline.rollouts import (
    GreedyPolicy,
    Rollout,
    RolloutChunk,
    RolloutMap,
    greedy_rollout,
    simulate_rollouts,
)
from repro.pipeline.sources import ExpertSource, Observed
from repro.schema import ANSWER_ACCURACY
from repro.worlds import World, make_world


@dataclass(frozen=True)
class ModuleLayout:
    """Where a behavior's module looks: its name, the positions of its variables in the
    world's state vector, and its quantizer."""

    name: str
    var_index: tuple[int, ...]
    quantizer: Quantizer

    @property
    def n_states(self) -> int:
        return self.quantizer.n_states + 1  # the extra absorbing goal state

    def project(self, state_vars, goal_flag: bool = False) -> int:
        """The module state of one full state-variable vector (the goal state when
        ``goal_flag``), as a module of this layout would compute it."""
        if goal_flag:
            return self.quantizer.n_states
        return self.quantizer.index_one([float(state_vars[i]) for i in self.var_index])


def module_layouts(protocol: Protocol, world: World) -> list[ModuleLayout]:
    """One layout per protocol behavior, each over its own variables, ranges and bins."""
    names = [v.name for v in world.variables]
    by_name = {b.name: b for b in world.behaviors}
    bins_spec = protocol.learner.bins
    out = []
    for bname in protocol.behavior_names():
        idx = tuple(names.index(v) for v in by_name[bname].variables)
        lows, highs, bins = [], [], []
        for i in idx:
            var = world.variables[i]
            lo, hi = protocol.learner.ranges.get(var.name, (var.low, var.high))
            if isinstance(bins_spec, dict):
                n = bins_spec.get(var.name, var.bins)
            else:
                n = bins_spec if bins_spec is not None else var.bins
            lows.append(lo)
            highs.append(hi)
            bins.append(n)
        out.append(ModuleLayout(bname, idx, Quantizer(lows, highs, bins)))
    return out


@dataclass
class EvaluationSetup:
    """What an evaluation of (protocol, seed) depends on besides the learner.

    Attributes:
        world: the world (built from the protocol's world parameters).
        layouts: one ``ModuleLayout`` per protocol behavior.
        goal_col: column of the world's goal flags that belongs to module j.
        placements: the evaluation placements used (every placement, or a spread-out subset).
        preference: per module, (n_states, n_actions) tie-break preferences in [0, 1).
        learn_steps, eval_steps: control periods of a learning episode / evaluation rollout.
        hold_limit: control periods an action is held at most (1 for ``action_hold: fixed``).
    """

    protocol: Protocol
    seed_index: int
    world: World = field(init=False)
    layouts: list[ModuleLayout] = field(init=False)
    goal_col: list[int] = field(init=False)
    placements: list = field(init=False)
    preference: list[np.ndarray] = field(init=False)
    learn_steps: int = field(init=False)
    eval_steps: int = field(init=False)
    hold_limit: int = field(init=False)

    def __post_init__(self):
        p = self.protocol
        self.world = make_world(p.world.name, p.world.params)
        self.layouts = module_layouts(p, self.world)
        names = [b.name for b in self.world.behaviors]
        self.goal_col = [names.index(lay.name) for lay in self.layouts]
        self.learn_steps = p.learner.episode_steps or self.world.episode_steps
        self.eval_steps = p.evaluation.steps or self.world.episode_steps
        self.hold_limit = 1 if p.learner.action_hold == "fixed" else p.learner.max_hold
        placements = self.world.evaluation_placements("learner")
        k = p.evaluation.placements
        stride = 1 if k == "all" else max(1, math.ceil(len(placements) / k))
        self.placements = placements[::stride]
        # Shared by the conditions of a seed: at episode 0 they are the same learner, and are
        # evaluated identically (common random numbers sharpen the comparison). A fixed random
        # preference per (module, state) makes the greedy policy a function of Q alone, which
        # is what makes re-using an unchanged evaluation rollout exact.
        rng = seeds.stream(p.seed, None, self.seed_index, "evaluation")
        n_actions = len(self.world.actions)
        self.preference = [rng.random((lay.n_states, n_actions)) for lay in self.layouts]

    def test_demonstrations(self) -> list[tuple[int, Observed]]:
        """The recognition test set: ``evaluation.demonstrations`` expert demonstrations of
        every behavior, seen once through the noisy observer, the same for every condition of
        this seed. Returns (module index shown, what was seen) pairs."""
        p = self.protocol
        rng = seeds.stream(p.seed, None, self.seed_index, "evaluation_demos")
        expert = ExpertSource(self.world, [], self.learn_steps, p.observation.expert_noise,
                              p.observation.tail)
        return [(j, expert.watch(col, rng)) for j, col in enumerate(self.goal_col)
                for _ in range(p.evaluation.demonstrations)]


class Evaluator:
    """Evaluates a learner at each evaluation point of one trial.

    Physics is deterministic, so a rollout whose greedy action is unchanged at every decision
    it made last time has the same outcome and is not simulated again (``cache``); the others
    run here or, with a ``rollout_map``, as ``rollout_chunks`` chunks elsewhere.
    """

    def __init__(self, setup: EvaluationSetup, recognition: Recognition,
                 rollout_map: RolloutMap | None = None, rollout_chunks: int = 1,
                 cache: bool = True, also: dict[str, Recognition] | None = None):
        self.setup = setup
        self.recognition = recognition
        self.also = dict(also or {})  # recognizers measured besides the learner's own
        self.rollout_map = rollout_map
        self.rollout_chunks = rollout_chunks
        self.use_cache = cache
        self.cache: dict[tuple[int, int], Rollout] = {}
        self.simulated = 0
        self.reused = 0
        self.demos = setup.test_demonstrations()

    def evaluate(self, modules: Sequence, episode: int, own: int, condition: str, seed: int,
                 traces: bool) -> tuple[list[dict], list[dict]]:
        """The metrics rows (one per module) and, with ``traces``, the trace rows (V' and g of
        every module along the first test demonstration of each behavior)."""
        s = self.setup
        recog = self.recognition
        per_behavior: dict[int, list] = {j: [] for j in range(len(modules))}
        trace_rows = []
        for j_demo, demo in self.demos:
            tr, answer = self.read(modules, demo)
            g = tr.reliability[j_demo]
            per_behavior[j_demo].append((recog.time_above(g, demo.dt), recog.period_rate(g),
                                         float(named_right(answer, j_demo))))
            if traces and not any(r["demo_behavior"] == modules[j_demo].name
                                  for r in trace_rows):
                for i, mod in enumerate(modules):
                    v, gi = tr.values[i], tr.reliability[i]
                    trace_rows.extend({
                        "condition": condition, "seed": seed, "episode": episode,
                        "demo_behavior": modules[j_demo].name, "module": mod.name, "step": t,
                        "t": round(t * demo.dt, 9), "value": float(v[t]),
                        "reliability": float(gi[t]),
                    } for t in range(len(v)))
        rows = []
        extra = {name: self.recognizer_measures(r, modules) for name, r in self.also.items()}
        for j, (m, wins) in enumerate(zip(modules, self.successes(modules))):
            rec = per_behavior[j]
            row = {
                "condition": condition, "seed": seed, "episode": episode, "own_episodes": own,
                "behavior": m.name,
                "success_rate": wins / len(s.placements),
                "recognition_performance": float(np.mean([a for a, _, _ in rec])) if rec else 0.0,
                "recognition_period_rate": float(np.mean([b for _, b, _ in rec])) if rec else 0.0,
                ANSWER_ACCURACY: float(np.mean([c for _, _, c in rec])) if rec else 0.0,
            }
            for name, measures in extra.items():
                for key, value in measures[j].items():
                    row[f"{name}_{key}"] = value
            rows.append(row)
        return rows, trace_rows

    def read(self, modules: Sequence, demo: Observed) -> tuple[Trace, tuple[int, ...]]:
        """One test demonstration as the learner's recognition reads it: its trace, and the
        answer its ``recognition.answer`` rule names (module indices: one, a tie, or none)."""
        goals = demo.goals[:, [self.setup.goal_col[i] for i in range(len(modules))]]
        tr = self.recognition.trace(modules, demo.state_vars, goals)
        return tr, self.recognition.answer(tr.reliability, goals)

    def answers(self, modules: Sequence) -> list[tuple[int, tuple[int, ...]]]:
        """(module shown, answer named) for every test demonstration, in order: what the
        ``recognition_answer_accuracy`` column counts, and ``repro report``'s confusion."""
        return [(j, self.read(modules, demo)[1]) for j, demo in self.demos]

    def recognizer_measures(self, recognition: Recognition, modules: Sequence) -> list[dict]:
        """Per module j, the means over the test demonstrations of behavior j of the measures
        of ``repro.schema.RECOGNIZER_MEASURES`` under ``recognition``."""
        cols = [self.setup.goal_col[i] for i in range(len(modules))]
        per: list[list[tuple]] = [[] for _ in modules]
        for j, demo in self.demos:
            g = recognition.trace(modules, demo.state_vars, demo.goals[:, cols]).reliability
            shown = g[j]
            above = shown > recognition.threshold
            top = shown >= g.max(axis=0)
            correct = np.flatnonzero((above & top)[1:])
            length = (len(shown) - 1) * demo.dt
            per[j].append((recognition.time_above(shown, demo.dt), recognition.period_rate(shown),
                           float(recognition.recognized(g) == j),
                           float(correct[0] + 1) * demo.dt if len(correct) else length))
        keys = ("performance", "period_rate", "accuracy", "latency")
        return [{k: float(np.mean([v[i] for v in rows])) if rows else 0.0
                 for i, k in enumerate(keys)} for rows in per]

    def successes(self, modules: Sequence) -> list[int]:
        """Per module, the number of evaluation placements its greedy rollout reaches the goal
        from."""
        s = self.setup
        self.policies = [GreedyPolicy(m.q_values, pref) for m, pref in zip(modules, s.preference)]
        n = len(s.placements)
        outcome: dict[tuple[int, int], bool] = {}
        todo = []
        for j in range(len(modules)):
            policy = self.policies[j]
            for i in range(n):
                cached = self.cache.get((j, i)) if self.use_cache else None
                if cached is not None:
                    visited, actions, ok = cached
                    if all(policy(st) == a for st, a in zip(visited, actions)):
                        self.reused += 1
                        outcome[j, i] = ok
                        continue
                todo.append((j, i))
        self.simulated += len(todo)
        for key, rollout in zip(todo, self.simulate(modules, todo), strict=True):
            self.cache[key] = rollout
            outcome[key] = rollout[2]
        return [sum(outcome[j, i] for i in range(n)) for j in range(len(modules))]

    def simulate(self, modules: Sequence, todo: list[tuple[int, int]]) -> list[Rollout]:
        """Greedy rollouts of (module j, placement i) for each of ``todo``, in order."""
        s = self.setup
        n_chunks = min(self.rollout_chunks, len(todo))
        if self.rollout_map is None or n_chunks < 2:
            return [greedy_rollout(s.world, modules[j], s.goal_col[j], self.policies[j],
                                   s.placements[i], s.eval_steps, s.hold_limit)
                    for j, i in todo]
        # Dealt round-robin: ``todo`` is ordered by module, and one module's rollouts tend to
        # cost alike (all failing at full length, say), so contiguous slices would be uneven.
        parts = [todo[k::n_chunks] for k in range(n_chunks)]
        states: dict = {}
        chunks = []
        for part in parts:
            needed = sorted({j for j, _ in part})
            for j in needed:
                if j not in states:
                    states[j] = modules[j].state_dict()
            chunks.append(RolloutChunk(
                world_name=s.protocol.world.name, world_params=dict(s.protocol.world.params),
                steps=s.eval_steps, limit=s.hold_limit,
                modules={j: (states[j], s.goal_col[j], s.preference[j],
                             dict(self.policies[j].memo)) for j in needed},
                items=tuple((j, s.placements[i]) for j, i in part)))
        results = [list(r) for r in self.rollout_map(simulate_rollouts, chunks)]
        if [len(r) for r in results] != [len(part) for part in parts]:
            raise RuntimeError("rollout_map returned a different number of rollouts")
        out: list[Rollout] = [None] * len(todo)  # type: ignore[list-item]
        for k, r in enumerate(results):
            out[k::n_chunks] = [(tuple(v), tuple(a), bool(ok)) for v, a, ok in r]
        return out


def diagnostics(learner, evaluator: Evaluator) -> dict:
    """Mechanism measurements the investigation of the claims needs (docs/method.md,
    "Untried actions"): decisions by untried actions, reused rollouts, and per module its
    model's size and what observation attributed to it."""
    labels = learner.history.labels
    per_module = {}
    for j, m in enumerate(learner.modules):
        own = [i for i, lab in enumerate(labels) if lab == m.name]
        attributed = learner.attributed[j]
        per_module[m.name] = {
            **{k: float(v) for k, v in m.stats().items()},
            "observed_of_this_behavior": len(own),
            "attributed": len(attributed),
            "attributed_correctly": sum(1 for i in attributed if labels[i] == m.name),
        }
    return {
        "decisions": learner.decisions,
        "untried_share": learner.untried_decisions / max(1, learner.decisions),
        "evaluation_rollouts_simulated": evaluator.simulated,
        "evaluation_rollouts_reused": evaluator.reused,
        "modules": per_module,
    }
