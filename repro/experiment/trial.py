"""One trial: a pure function of (protocol, condition, seed index) returning its results.

No file input or output happens here, so a trial runs the same in a process pool, on a Dask
worker or in a test. The loop follows the paper's protocol (section III-A): a condition is a list
of phases (learn N own episodes, or observe N demonstrations), repeated until ``episodes``
episodes of either kind have passed, with an evaluation at episode 0 and after every loop.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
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


# -- greedy evaluation rollouts: one code path for this process and for other workers ---------
# A map over chunks, like the builtin ``map``: ``rollout_map(fn, chunks)`` returns (or yields)
# ``fn(chunk)`` for every chunk, in order; where and in what order it runs them is its business.
RolloutMap = Callable[[Callable, Sequence], Iterable]
Rollout = tuple[tuple, tuple, bool]  # (states decided in, greedy actions taken, goal reached)


class GreedyPolicy:
    """Greedy action of one module: max ``Q(s, .)``, ties within 1e-12 broken by a fixed
    preference array, so the policy is a function of Q alone. Memoized; valid while the
    module's values do not change (one evaluation point).

    Args:
        module: the module whose ``q_values`` rank the actions.
        preference: (n_states, n_actions) floats in [0, 1), the tie-break order.
        memo: known ``{state: action}`` of these same values, to start from.
    """

    def __init__(self, module: BehaviorModule, preference: np.ndarray,
                 memo: dict[int, int] | None = None):
        self.module = module
        self.preference = preference
        self.memo: dict[int, int] = dict(memo or {})

    def __call__(self, s: int) -> int:
        a = self.memo.get(s)
        if a is None:
            q = self.module.q_values(s)
            best = q >= q.max() - 1e-12
            a = self.memo[s] = int(np.argmax(np.where(best, self.preference[s], -1.0)))
        return a


def hold(world: World, module: BehaviorModule, col: int, episode, action: int, s_target: int,
         steps_left: int, limit: int):
    """Run ``action`` for one control period, or (``limit`` > 1, ``until_change``) until
    ``module``'s state changes from ``s_target``, its goal (world column ``col``) holds,
    ``limit`` periods pass or ``steps_left`` run out. Returns (state vars (n_vars,), goal flags
    now (n_behaviors,), goal flags latched during the hold (n_behaviors,), periods)."""
    latched = np.zeros(len(world.behaviors), dtype=bool)
    periods = 0
    while True:
        latched |= episode.step(action, stop_on=col)
        periods += 1
        frame = episode.frame()
        x = world.state_vars(frame)
        if latched[col] or periods >= min(limit, steps_left):
            break
        if module.project(x, False) != s_target:
            break
    return x, world.goals(frame), latched, periods


def greedy_rollout(world: World, module: BehaviorModule, col: int, policy: GreedyPolicy,
                   placement, steps: int, limit: int) -> Rollout:
    """One greedy rollout of ``module`` from ``placement`` for at most ``steps`` periods."""
    episode = world.new_episode(placement, "learner")
    frame = episode.frame()
    x, flags = world.state_vars(frame), world.goals(frame)
    visited, actions, done = [], [], 0
    ok = bool(flags[col])
    while not ok and done < steps:
        s = module.project(x, False)
        a = policy(s)
        visited.append(s)
        actions.append(a)
        x, flags, latched, periods = hold(world, module, col, episode, a, s, steps - done, limit)
        done += periods
        ok = bool(latched[col])
    return tuple(visited), tuple(actions), ok


@dataclass(frozen=True)
class RolloutChunk:
    """Everything a worker needs to run some greedy rollouts of one evaluation point, as plain
    data. ``modules``: module index j -> (``BehaviorModule.state_dict()``, the module's world
    goal column, its (n_states, n_actions) preference array, its greedy choices known so far
    as ``{state: action}``); ``items``: (j, placement) per rollout; ``steps`` and ``limit``
    as for ``greedy_rollout``."""

    world_name: str
    world_params: dict
    steps: int
    limit: int
    modules: dict
    items: tuple


def simulate_rollouts(chunk: RolloutChunk) -> list[Rollout]:
    """The rollouts of ``chunk.items``, in order: the same ``greedy_rollout`` as in the trial's
    own process, on a rebuilt world and rebuilt modules (physics and values are exact copies,
    so the outcomes are the same bits)."""
    world = make_world(chunk.world_name, chunk.world_params)
    modules, policies, cols = {}, {}, {}
    for j, (state, col, preference, memo) in chunk.modules.items():
        modules[j] = BehaviorModule.from_state_dict(state)
        policies[j] = GreedyPolicy(modules[j], preference, memo)
        cols[j] = col
    return [greedy_rollout(world, modules[j], cols[j], policies[j], placement, chunk.steps,
                           chunk.limit) for j, placement in chunk.items]


class _Trial:
    """The state of one running trial; methods in the order the protocol runs them."""

    def __init__(self, protocol: Protocol, condition: str, seed_index: int,
                 rollout_map: RolloutMap | None = None, rollout_chunks: int = 1):
        p = protocol
        self.p = p
        self.rollout_map = rollout_map
        self.rollout_chunks = rollout_chunks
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
        self.hold_limit = 1 if p.learner.action_hold == "fixed" else p.learner.max_hold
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
        return hold(self.world, self.modules[target], self.goal_col[target], episode, action,
                    s_target, steps_left, self.hold_limit)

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
        return self.policy[j](s)

    def successes(self) -> list[int]:
        """Per module, the number of evaluation placements its greedy rollout reaches the goal
        from. Physics is deterministic, so a rollout whose greedy action is unchanged at every
        decision it made last time has the same outcome and is not simulated again; all the
        others are simulated by ``simulate``."""
        n = len(self.placements)
        outcome: dict[tuple[int, int], bool] = {}
        todo = []
        for j in range(len(self.modules)):
            for i in range(n):
                cached = self.eval_cache.get((j, i))
                if cached is not None:
                    visited, actions, ok = cached
                    if all(self.greedy(j, s) == a for s, a in zip(visited, actions)):
                        self.eval_reused += 1
                        outcome[j, i] = ok
                        continue
                todo.append((j, i))
        self.eval_simulated += len(todo)
        for key, rollout in zip(todo, self.simulate(todo), strict=True):
            self.eval_cache[key] = rollout
            outcome[key] = rollout[2]
        return [sum(outcome[j, i] for i in range(n)) for j in range(len(self.modules))]

    def simulate(self, todo: list[tuple[int, int]]) -> list[Rollout]:
        """Greedy rollouts of (module j, placement i) for each of ``todo``, in order. Without
        a ``rollout_map`` (or with too little to split) they run here on the live modules;
        otherwise as ``rollout_chunks`` chunks through ``rollout_map(simulate_rollouts, .)``."""
        n_chunks = min(self.rollout_chunks, len(todo))
        if self.rollout_map is None or n_chunks < 2:
            return [greedy_rollout(self.world, self.modules[j], self.goal_col[j], self.policy[j],
                                   self.placements[i], self.eval_steps, self.hold_limit)
                    for j, i in todo]
        # Dealt round-robin: ``todo`` is ordered by module, and one module's rollouts tend to
        # cost alike (all failing at full length, say), so contiguous slices would be uneven.
        parts = [todo[k::n_chunks] for k in range(n_chunks)]
        states = {}
        chunks = []
        for part in parts:
            needed = sorted({j for j, _ in part})
            for j in needed:
                if j not in states:
                    states[j] = self.modules[j].state_dict()
            chunks.append(RolloutChunk(
                world_name=self.p.world.name, world_params=dict(self.p.world.params),
                steps=self.eval_steps, limit=self.hold_limit,
                modules={j: (states[j], self.goal_col[j], self.preference[j],
                             dict(self.policy[j].memo)) for j in needed},
                items=tuple((j, self.placements[i]) for j, i in part)))
        results = [list(r) for r in self.rollout_map(simulate_rollouts, chunks)]
        if [len(r) for r in results] != [len(part) for part in parts]:
            raise RuntimeError("rollout_map returned a different number of rollouts")
        out: list[Rollout] = [None] * len(todo)  # type: ignore[list-item]
        for k, r in enumerate(results):
            out[k::n_chunks] = [(tuple(v), tuple(a), bool(ok)) for v, a, ok in r]
        return out

    def evaluate(self, episode: int, own: int, condition: str, seed: int, traces: bool):
        self.policy = [GreedyPolicy(m, pref) for m, pref in zip(self.modules, self.preference)]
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
        for j, (m, wins) in enumerate(zip(self.modules, self.successes())):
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
    rollout_map: RolloutMap | None = None,
    rollout_chunks: int = 1,
) -> TrialResult:
    """Run one trial. ``progress(n)`` is called after each evaluation point with n = 1.
    ``rollout_map`` (a map like the builtin, e.g. onto other workers) runs each evaluation
    point's simulated rollouts as ``rollout_chunks`` chunks of ``simulate_rollouts``; without
    it they run in this process.

    Returns a ``TrialResult``; identical inputs give identical results, bit for bit, whatever
    the map and the chunk count."""
    trial = _Trial(protocol, condition, seed_index, rollout_map, rollout_chunks)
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
