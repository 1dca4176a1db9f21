"""One trial: a pure function of (protocol, condition, seed index) returning its results.

No file input or output happens here, so a trial runs the same in a process pool, on a Dask
worker or in a test. The loop follows the paper's protocol (section III-A): a condition is a list
of phases (learn N own episodes, or observe N demonstrations), repeated until ``episodes``
episodes of either kind have passed, with an evaluation at episode 0 and after every loop.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from repro.experiment import seeds
from repro.experiment.protocol import Protocol
from repro.experiment.recognize import model_arrays
from repro.learning import (
    BehaviorModule,
    ObservationHistory,
    Quantizer,
    observe_trajectory_rewards,
    period_rate,
    reliability,
    time_above,
)
from repro.worlds import World, make_world
from repro.worlds.expert import demonstrate

METRICS = ("success_rate", "recognition_performance", "recognition_period_rate")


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


def evaluation_points(protocol: Protocol, condition: str) -> list[tuple[int, int]]:
    """(episode, own_episodes) at every evaluation of ``condition``: at 0 and after each loop
    (a last, partial loop is evaluated where ``episodes`` ends)."""
    phases = protocol.conditions[condition]
    points, episode, own = [(0, 0)], 0, 0
    while episode < protocol.episodes:
        for phase in phases:
            n = min(phase.episodes, protocol.episodes - episode)
            episode += n
            own += n if phase.kind == "learn" else 0
        points.append((episode, own))
    return points


def build_modules(protocol: Protocol, world: World) -> list[BehaviorModule]:
    """One behavior module per protocol behavior, each over its own variables and bins."""
    names = [v.name for v in world.variables]
    by_name = {b.name: b for b in world.behaviors}
    bins_spec = protocol.learner.bins
    modules = []
    for bname in protocol.behavior_names():
        behavior = by_name[bname]
        idx = tuple(names.index(v) for v in behavior.variables)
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
        modules.append(
            BehaviorModule(
                bname,
                idx,
                Quantizer(lows, highs, bins),
                len(world.actions),
                gamma=protocol.learner.gamma,
                eta=protocol.learner.eta,
                eta_count=protocol.learner.eta_count,
                untried=protocol.learner.untried,
                tol=protocol.learner.tol,
            )
        )
    return modules


class _Trial:
    """The state of one running trial; methods in the order the protocol runs them."""

    def __init__(self, protocol: Protocol, condition: str, seed_index: int):
        p = protocol
        self.p = p
        self.world = make_world(p.world.name, p.world.params)
        self.modules = build_modules(p, self.world)
        world_names = [b.name for b in self.world.behaviors]
        # Column j of the world's goal flags that belongs to module j.
        self.goal_col = [world_names.index(m.name) for m in self.modules]
        self.shown = [world_names.index(b) for b in p.shown_behaviors()]
        self.history = ObservationHistory()
        self.history_labels: list[str] = []
        self.learn_steps = p.learner.episode_steps or self.world.episode_steps
        self.eval_steps = p.evaluation.steps or self.world.episode_steps
        self.rng_learn = seeds.stream(p.seed, condition, seed_index, "learning")
        self.rng_obs = seeds.stream(p.seed, condition, seed_index, "observation")
        # Shared by the conditions of a seed: at episode 0 they are the same learner, and are
        # evaluated identically (common random numbers sharpen the comparison).
        self.rng_eval = seeds.stream(p.seed, None, seed_index, "evaluation")
        self.own_episodes = 0
        self.observed_episodes = 0
        self.show_queue: list[int] = []
        self.decisions = 0
        self.untried_decisions = 0
        self.eval_cache: dict[tuple[int, int], tuple[tuple, tuple, bool]] = {}
        self.eval_simulated = 0
        self.eval_reused = 0
        placements = self.world.evaluation_placements("learner")
        k = p.evaluation.placements
        stride = 1 if k == "all" else max(1, math.ceil(len(placements) / k))
        self.placements = placements[::stride]
        # Deterministic, seeded tie-breaking for greedy evaluation: a fixed random preference of
        # actions per (module, state), drawn once, so the greedy policy is a function of Q alone
        # (which is what makes re-using an unchanged evaluation rollout exact).
        self.preference = [
            self.rng_eval.random((m.n_states, len(self.world.actions))) for m in self.modules
        ]
        self.demos = self._record_evaluation_demos(seed_index)

    # -- the recognition test set ---------------------------------------------------------
    def _record_evaluation_demos(self, seed_index: int) -> list[tuple[int, np.ndarray, list]]:
        """Expert demonstrations of every behavior, seen once through the noisy observer; the
        same for every condition of this seed. Returns (module index, dt per step, states per
        module) with the states projected once, as they never change."""
        rng = seeds.stream(self.p.seed, None, seed_index, "evaluation_demos")
        demos = []
        for j in range(len(self.modules)):
            for _ in range(self.p.evaluation.demonstrations):
                x, flags, dt = self._watch(self.goal_col[j], rng)
                states = [mod.project(x, flags[:, self.goal_col[i]])
                          for i, mod in enumerate(self.modules)]
                demos.append((j, dt, states))
        return demos

    def _watch(self, behavior: int, rng: np.random.Generator):
        """The expert shows ``behavior`` (world index); the observer's noisy view of it as
        state variables (T, n_vars), goal flags (T, n_behaviors) and step length (s)."""
        placement = self.world.random_placement(rng, actor="other")
        demo = demonstrate(
            self.world, behavior, placement, rng, steps=self.learn_steps,
            noise=self.p.observation.expert_noise, tail=self.p.observation.tail, actor="other",
        )
        seen = [self.world.observe(f, rng) for f in demo.frames]
        x = np.array([self.world.state_vars(f) for f in seen])
        flags = np.array([self.world.goals(f) for f in seen], dtype=bool)
        return x, flags, self.world.control_period

    # -- learning -------------------------------------------------------------------------
    def states(self, x: np.ndarray, flags: np.ndarray) -> list[int]:
        return [m.project(x, bool(flags[c])) for m, c in zip(self.modules, self.goal_col)]

    def hold(self, episode, target: int, action: int, s_target: int, steps_left: int):
        """Run ``action`` for one control period, or (``until_change``) until the target
        module's state changes, its goal holds, ``max_hold`` periods pass or the episode ends.
        Returns (state vars, goal flags now, goal flags latched during the hold, periods)."""
        col = self.goal_col[target]
        latched = np.zeros(len(self.world.behaviors), dtype=bool)
        module = self.modules[target]
        periods = 0
        limit = 1 if self.p.learner.action_hold == "fixed" else self.p.learner.max_hold
        while True:
            latched |= episode.step(action, stop_on=col)
            periods += 1
            frame = episode.frame()
            x = self.world.state_vars(frame)
            if latched[col] or periods >= min(limit, steps_left):
                break
            if module.project(x, False) != s_target:
                break
        return x, self.world.goals(frame), latched, periods

    def learning_episode(self) -> None:
        """One own episode practising the next behavior in round-robin; every module learns
        from every transition in its own projection (shared experience)."""
        target = self.own_episodes % len(self.modules)
        self.own_episodes += 1
        rng = self.rng_learn
        episode = self.world.new_episode(self.world.random_placement(rng, "learner"), "learner")
        frame = episode.frame()
        x, flags = self.world.state_vars(frame), self.world.goals(frame)
        steps = 0
        plan_each_step = self.p.learner.plan_every == "step"
        while steps < self.learn_steps and not flags[self.goal_col[target]]:
            s = self.states(x, flags)
            module = self.modules[target]
            action = module.epsilon_greedy(s[target], self.p.learner.epsilon, rng)
            self.decisions += 1
            self.untried_decisions += not module.tried(s[target])[action]
            x, flags, latched, periods = self.hold(
                episode, target, action, s[target], self.learn_steps - steps
            )
            steps += periods
            for j, m in enumerate(self.modules):
                if s[j] == m.goal:
                    continue  # a step that began at the goal teaches nothing (SPEC.md 1.1)
                nxt = m.goal if latched[self.goal_col[j]] else m.project(x, False)
                m.record(s[j], action, nxt)
            if plan_each_step:
                self.plan()

    def plan(self) -> None:
        for m in self.modules:
            m.plan()

    # -- observation ----------------------------------------------------------------------
    def observation_episode(self) -> None:
        """The demonstrator shows the next behavior of a seeded shuffled cycle (the observer is
        not told which); the observer keeps the trajectory and the rewards it saw paid."""
        if not self.show_queue:
            self.show_queue = list(self.rng_obs.permutation(self.shown))
        behavior = int(self.show_queue.pop(0))
        self.observed_episodes += 1
        x, flags, _ = self._watch(behavior, self.rng_obs)
        self.history.add(x, flags[:, self.goal_col])
        self.history_labels.append(self.world.behaviors[behavior].name)
        observe_trajectory_rewards(self.modules, x, flags[:, self.goal_col])

    def attribute(self) -> list[list[int]]:
        r = self.p.recognition
        return self.history.attribute(self.modules, beta=r.beta, g0=r.g0, threshold=r.threshold,
                                      collapse_repeats=self.p.observation.collapse_repeats)

    # -- evaluation -----------------------------------------------------------------------
    def greedy(self, j: int, s: int) -> int:
        """Greedy action of module j in state s; memoized for one evaluation point, during
        which the values do not change."""
        policy = self.policy[j]
        a = policy.get(s)
        if a is None:
            q = self.modules[j].q_values(s)
            best = q >= q.max() - 1e-12
            a = policy[s] = int(np.argmax(np.where(best, self.preference[j][s], -1.0)))
        return a

    def success(self, j: int, p_index: int) -> bool:
        """Greedy rollout of module j from placement ``p_index``. Physics is deterministic, so a
        rollout whose greedy action is unchanged at every decision it made last time has the
        same outcome and is not simulated again."""
        key = (j, p_index)
        cached = self.eval_cache.get(key)
        if cached is not None:
            visited, actions, ok = cached
            if all(self.greedy(j, s) == a for s, a in zip(visited, actions)):
                self.eval_reused += 1
                return ok
        self.eval_simulated += 1
        module, col = self.modules[j], self.goal_col[j]
        episode = self.world.new_episode(self.placements[p_index], "learner")
        frame = episode.frame()
        x, flags = self.world.state_vars(frame), self.world.goals(frame)
        visited, actions, steps = [], [], 0
        ok = bool(flags[col])
        while not ok and steps < self.eval_steps:
            s = module.project(x, False)
            a = self.greedy(j, s)
            visited.append(s)
            actions.append(a)
            x, flags, latched, periods = self.hold(episode, j, a, s, self.eval_steps - steps)
            steps += periods
            ok = bool(latched[col])
        self.eval_cache[key] = (tuple(visited), tuple(actions), ok)
        return ok

    def evaluate(self, episode: int, own: int, condition: str, seed: int, traces: bool):
        self.policy = [{} for _ in self.modules]
        rows = []
        r = self.p.recognition
        per_behavior: dict[int, list] = {j: [] for j in range(len(self.modules))}
        trace_rows = []
        traced = set()
        for j_demo, dt, states in self.demos:
            m = self.modules[j_demo]
            g = reliability(m.combined_value(states[j_demo]), beta=r.beta, g0=r.g0)
            per_behavior[j_demo].append(
                (time_above(g, r.threshold, dt), period_rate(g, r.threshold))
            )
            if traces and j_demo not in traced:
                traced.add(j_demo)
                for i, mod in enumerate(self.modules):
                    v = mod.combined_value(states[i])
                    gi = reliability(v, beta=r.beta, g0=r.g0)
                    for t in range(len(v)):
                        trace_rows.append({
                            "condition": condition, "seed": seed, "episode": episode,
                            "demo_behavior": m.name, "module": mod.name, "step": t,
                            "t": round(t * dt, 9), "value": float(v[t]),
                            "reliability": float(gi[t]),
                        })
        for j, m in enumerate(self.modules):
            wins = sum(self.success(j, i) for i in range(len(self.placements)))
            rec = per_behavior[j]
            rows.append({
                "condition": condition, "seed": seed, "episode": episode, "own_episodes": own,
                "behavior": m.name,
                "success_rate": wins / len(self.placements),
                "recognition_performance": float(np.mean([a for a, _ in rec])) if rec else 0.0,
                "recognition_period_rate": float(np.mean([b for _, b in rec])) if rec else 0.0,
            })
        return rows, trace_rows


def run_trial(
    protocol: Protocol,
    condition: str,
    seed_index: int,
    progress: Callable[[int], None] | None = None,
) -> TrialResult:
    """Run one trial. ``progress(n)`` is called after each evaluation point with n = 1.

    Returns a ``TrialResult``; identical inputs give identical results, bit for bit."""
    trial = _Trial(protocol, condition, seed_index)
    result = TrialResult(condition=condition, seed=seed_index)
    points = evaluation_points(protocol, condition)
    phases = protocol.conditions[condition]

    def evaluate(episode: int, own: int, last: bool) -> None:
        rows, traces = trial.evaluate(episode, own, condition, seed_index, traces=last)
        result.metrics.extend(rows)
        result.traces.extend(traces)
        if progress is not None:
            progress(1)

    evaluate(0, 0, last=len(points) == 1)
    episode = 0
    while episode < protocol.episodes:
        for phase in phases:
            n = min(phase.episodes, protocol.episodes - episode)
            for _ in range(n):
                if phase.kind == "learn":
                    trial.learning_episode()
                    if protocol.learner.plan_every == "episode":
                        trial.plan()
                else:
                    trial.observation_episode()
            episode += n
            if len(trial.history):
                # Recomputed over the whole history with the current values (SPEC.md 1.3).
                trial.attribute()
                trial.plan()
        evaluate(episode, trial.own_episodes, last=episode >= protocol.episodes)

    attributed = trial.attribute() if len(trial.history) else [[] for _ in trial.modules]
    result.models = model_arrays(trial.modules, protocol.world.name, dict(protocol.world.params),
                                 protocol.recognition.model_dump())
    result.diagnostics = _diagnostics(trial, attributed)
    return result


def _diagnostics(trial: _Trial, attributed: list[list[int]]) -> dict:
    """Mechanism measurements the investigation of the claims needs (SPEC.md 1.3 hazard)."""
    labels = trial.history_labels
    per_module = {}
    for j, m in enumerate(trial.modules):
        stats = m.stats()
        own = [i for i, lab in enumerate(labels) if lab == m.name]
        hits = sum(1 for i in attributed[j] if labels[i] == m.name)
        per_module[m.name] = {
            **{k: float(v) for k, v in stats.items()},
            "observed_of_this_behavior": len(own),
            "attributed": len(attributed[j]),
            "attributed_correctly": hits,
        }
    return {
        "decisions": trial.decisions,
        "untried_share": trial.untried_decisions / max(1, trial.decisions),
        "evaluation_rollouts_simulated": trial.eval_simulated,
        "evaluation_rollouts_reused": trial.eval_reused,
        "modules": per_module,
    }
