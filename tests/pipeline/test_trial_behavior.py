"""Behavior tests of the trial loop through ``run_trial`` itself.

They run real trials on the registered ``grid`` test world (tests/support/gridworld_world.py), whose
journal records every episode the trial ran, and check the loop against what really happened in
the world: every own transition reaches every module, the practised behavior cycles, actions are
held until the practised module's state changes, exploration follows epsilon, the expert shows
the behaviors in shuffled cycles, observed rewards and trajectories reach the right modules (by
goal, or by recognition under the attribution cut-off), the saved values are the fixed point of
the saved model, the reported success rates equal an evaluation done here from the saved
modules, and observation lets the learner reach a goal its own exploration never finds. A few
cheap runs on the real worlds check the same accounting there.

tests/breakages/run_breakages.py breaks the loop on purpose and shows which of these tests
catches each breakage.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from support import gridworld_world as gw

from repro.learning import BehaviorModule
from repro.pipeline import seeds
from repro.pipeline.protocol import protocol_from_data
from repro.pipeline.trial import run_trial

GRID = {
    "name": "grid-behavior", "world": {"name": "testgrid"},
    "conditions": {"self": [{"learn": 6}], "observation": [{"observe": 3}, {"learn": 3}]},
    "evaluation": {"demonstrations": 1},
    "observation": {"expert_noise": 0.0},
    # the journal replays below count one transition per decision for every module: the
    # acting reading (tests/learning/test_sharing.py works out the own reading by hand)
    "learner": {"shared_hold": "acting"},
    "episodes": 60, "seeds": 1,
}
WORLD = gw.GridWorld()
NAMES = [b.name for b in WORLD.behaviors]


def trial(data: dict, condition: str, seed_index: int = 0):
    """Run one trial; returns (TrialResult, protocol, journal of the episodes it ran)."""
    protocol = protocol_from_data(data)
    gw.JOURNAL.clear()
    result = run_trial(protocol, condition, seed_index)
    return result, protocol, copy.deepcopy(gw.JOURNAL)


@pytest.fixture(scope="module")
def runs():
    return {c: trial(GRID, c) for c in ("self", "observation")}


# -- an independent reading of the world: module states of cells, episodes of the journal ----
def variables_of(name: str) -> tuple[str, ...]:
    return next(b.variables for b in WORLD.behaviors if b.name == name)


def n_cells(name: str) -> int:
    sizes = {"x": WORLD.width, "y": WORLD.height}
    return int(np.prod([sizes[v] for v in variables_of(name)]))


def state(name: str, cell) -> int:
    """Module ``name``'s bin of ``cell`` (one bin per cell, row-major over its variables)."""
    x, y = cell
    value = {"x": x, "y": y}
    sizes = {"x": WORLD.width, "y": WORLD.height}
    s = 0
    for v in variables_of(name):
        s = s * sizes[v] + value[v]
    return s


def at_goal(name: str, cell) -> bool:
    x, y = cell
    return {"west": x == 0, "east": x == WORLD.width - 1, "north": y == WORLD.height - 1}[name]


def full_state(name: str, cell) -> int:
    return n_cells(name) if at_goal(name, cell) else state(name, cell)


def learning_episodes(journal):
    return [e for e in journal if e["actor"] == "learner" and e["source"] == "random"]


def demonstrations(journal, protocol):
    """(evaluation demos, observed demos): the recognition set is recorded first."""
    demos = [e for e in journal if e["actor"] == "other"]
    n_eval = len(protocol.behavior_names()) * protocol.evaluation.demonstrations
    return demos[:n_eval], demos[n_eval:]


def cells_of(episode) -> list[tuple[int, int]]:
    return [tuple(episode["start"])] + [tuple(c) for _, c, _ in episode["steps"]]


def expected_decisions(episodes, protocol, modules):
    """Replay the loop's rules over the journal: the k-th own episode practises module
    ``k % n`` (round robin); a decision holds its action until the practised module's state
    changes, its goal is reached, ``max_hold`` periods pass or the episode's periods run out;
    the episode ends at the practised module's goal. Returns (number of decisions, per module a
    dict (s, a, s') -> count of the own transitions it must have recorded)."""
    limit = 1 if protocol.learner.action_hold == "fixed" else protocol.learner.max_hold
    steps_max = protocol.learner.episode_steps or WORLD.episode_steps
    counts = {m: {} for m in modules}
    decisions = 0
    for k, ep in enumerate(episodes):
        target = modules[k % len(modules)]
        cell, steps, i = tuple(ep["start"]), ep["steps"], 0
        done = 0
        while done < steps_max and not at_goal(target, cell):
            assert i < len(steps), "the episode stopped before its goal or its last period"
            start = cell
            action = steps[i][0]
            latched = np.zeros(3, dtype=bool)
            periods = 0
            while True:
                a, cell, flags = steps[i]
                assert a == action, "an action changed inside one hold"
                i += 1
                periods += 1
                latched |= flags
                if latched[NAMES.index(target)] or periods >= min(limit, steps_max - done):
                    break
                if state(target, cell) != state(target, start):
                    break
            done += periods
            decisions += 1
            for m in modules:
                if at_goal(m, start):
                    continue
                nxt = n_cells(m) if latched[NAMES.index(m)] else state(m, cell)
                key = (state(m, start), action, nxt)
                counts[m][key] = counts[m].get(key, 0) + 1
        assert i == len(steps), "the episode went on after its practised goal or last period"
    return decisions, counts


def recorded(models, name: str) -> dict:
    src, act, dst, cnt = (models[f"{name}/{k}"] for k in ("src", "action", "dst", "count"))
    return {(int(s), int(a), int(d)): int(c) for s, a, d, c in zip(src, act, dst, cnt)}


def module(models, name: str) -> BehaviorModule:
    prefix = f"{name}/"
    return BehaviorModule.from_state_dict(
        {k[len(prefix):]: v for k, v in models.items() if k.startswith(prefix)})


def final_success(result, name: str) -> float:
    return [r for r in result.metrics if r["behavior"] == name][-1]["success_rate"]


# -- the central effect -------------------------------------------------------------------------
def test_observation_beats_self_on_a_goal_exploration_never_finds(runs):
    self_result, _, self_journal = runs["self"]
    obs_result, protocol, obs_journal = runs["observation"]
    # The premise: in 60 own episodes the learner alone never once reaches the far goal...
    assert not any(flags[NAMES.index("east")] for ep in learning_episodes(self_journal)
                   for _, _, flags in ep["steps"])
    assert all(r["success_rate"] == 0.0 for r in self_result.metrics if r["behavior"] == "east")
    # ... while the demonstrator does, every time it shows it.
    _, observed = demonstrations(obs_journal, protocol)
    east_demos = [ep for ep in observed if ep["steps"] and ep["steps"][0][0] == gw.RIGHT]
    assert east_demos and all(any(f[NAMES.index("east")] for _, _, f in ep["steps"])
                              for ep in east_demos)
    # With half the own episodes, the observer reaches it from every evaluation start.
    assert final_success(obs_result, "east") == 1.0
    # Near goals are learned alone too (planning turns the found goal into a policy).
    assert final_success(self_result, "west") == 1.0
    assert final_success(self_result, "north") == 1.0


# -- every module learns from every own transition, round robin, action hold ---------------------
@pytest.mark.parametrize("condition", ["self", "observation"])
def test_every_module_records_every_own_decision(runs, condition):
    result, protocol, journal = runs[condition]
    modules = list(protocol.behavior_names())
    decisions, expected = expected_decisions(learning_episodes(journal), protocol, modules)
    assert result.diagnostics["decisions"] == decisions
    for name in modules:
        assert recorded(result.models, name) == expected[name], name
        assert result.diagnostics["modules"][name]["transitions"] == sum(expected[name].values())
    # Shared experience: each module counted most decisions, not the third it practised.
    for name in modules:
        assert sum(expected[name].values()) > 0.5 * decisions


def test_fixed_hold_records_one_transition_per_period():
    data = {**GRID, "learner": {"action_hold": "fixed", "shared_hold": "acting"},
            "episodes": 12}
    result, protocol, journal = trial(data, "self")
    episodes = learning_episodes(journal)
    assert result.diagnostics["decisions"] == sum(len(ep["steps"]) for ep in episodes)
    _, expected = expected_decisions(episodes, protocol, list(protocol.behavior_names()))
    for name in protocol.behavior_names():
        assert recorded(result.models, name) == expected[name]


# -- planning --------------------------------------------------------------------------------
def value_iteration(counts: dict, reward: np.ndarray, n_states: int, n_actions: int,
                    gamma: float) -> np.ndarray:
    """V of the counted model with V^o = 0: a tried pair by its empirical successors, an untried
    one as staying put (``untried: self_loop``), the goal (last state) absorbing with V = 0."""
    goal = n_states - 1
    V = np.zeros(n_states)
    pairs: dict = {}
    for (s, a, d), c in counts.items():
        pairs.setdefault((s, a), []).append((d, c))
    for _ in range(10000):
        new = np.zeros(n_states)
        for s in range(goal):
            qs = []
            for a in range(n_actions):
                succ = pairs.get((s, a))
                if succ is None:
                    qs.append(reward[s] + gamma * V[s])
                    continue
                n = sum(c for _, c in succ)
                qs.append(sum(c / n * (reward[d] + gamma * V[d]) for d, c in succ))
            new[s] = max(qs)
        if np.max(np.abs(new - V)) < 1e-12:
            return new
        V = new
    raise AssertionError("value iteration did not converge")


def test_saved_values_are_the_fixed_point_of_the_saved_model(runs):
    result, protocol, _ = runs["self"]
    for name in protocol.behavior_names():
        m = module(result.models, name)
        reward = m.reward_model
        V = value_iteration(recorded(result.models, name), reward, m.n_states, m.n_actions,
                            protocol.learner.gamma)
        if name != "east":  # found alone: the goal's reward propagated back
            assert V.max() > 0.5
        np.testing.assert_allclose(m.V, V, atol=1e-6)


# -- evaluation --------------------------------------------------------------------------------
def greedy_success(result, protocol, seed_index: int = 0) -> dict[str, float]:
    """Success rate of each saved module's greedy policy over the evaluation placements, run
    here on a fresh world: max Q, ties within 1e-12 broken by the seeded preference of the
    evaluation stream (one (n_states, n_actions) draw per module, in module order), each action
    held as in learning."""
    world = gw.GridWorld()
    names = list(protocol.behavior_names())
    modules = [module(result.models, n) for n in names]
    rng = seeds.stream(protocol.seed, None, seed_index, "evaluation")
    prefs = [rng.random((m.n_states, m.n_actions)) for m in modules]
    limit = 1 if protocol.learner.action_hold == "fixed" else protocol.learner.max_hold
    steps = protocol.evaluation.steps or world.episode_steps
    rates = {}
    for name, m, pref in zip(names, modules, prefs):
        wins = 0
        placements = world.evaluation_placements("learner")
        for placement in placements:
            (px, py), = placement.points
            cell = (int(px), int(py))
            done, ok = 0, at_goal(name, cell)
            while not ok and done < steps:
                s = state(name, cell)
                q = m.q_values(s)
                a = int(np.argmax(np.where(q >= q.max() - 1e-12, pref[s], -1.0)))
                periods = 0
                while True:
                    dx, dy = gw.MOVES[a]
                    cell = (min(max(cell[0] + dx, 0), world.width - 1),
                            min(max(cell[1] + dy, 0), world.height - 1))
                    periods += 1
                    ok = at_goal(name, cell)
                    if ok or periods >= min(limit, steps - done) or state(name, cell) != s:
                        break
                done += periods
            wins += ok
        rates[name] = wins / len(placements)
    return rates


@pytest.mark.parametrize("condition", ["self", "observation"])
def test_reported_success_equals_a_fresh_greedy_evaluation(runs, condition):
    result, protocol, journal = runs[condition]
    fresh = greedy_success(result, protocol)
    reported = {n: final_success(result, n) for n in protocol.behavior_names()}
    assert reported == fresh
    # The run did reuse rollouts (so the cache is what is being checked) ...
    assert result.diagnostics["evaluation_rollouts_reused"] > 0
    # ... and the rollouts it did simulate are the world's evaluation episodes, one each.
    evals = [e for e in journal if e["source"] == "evaluation"]
    assert len(evals) == result.diagnostics["evaluation_rollouts_simulated"]


def test_success_rises_from_zero_and_each_point_is_evaluated(runs):
    result, protocol, _ = runs["self"]
    for name in ("west", "north"):
        curve = [r["success_rate"] for r in result.metrics if r["behavior"] == name]
        assert len(curve) == protocol.episodes // 6 + 1
        assert curve[0] == 0.0 and curve[-1] == 1.0


# -- exploration -------------------------------------------------------------------------------
def action_shares(journal) -> np.ndarray:
    acts = [a for ep in learning_episodes(journal) for a, _, _ in ep["steps"]]
    return np.bincount(acts, minlength=4) / len(acts), len(acts)


def left_share_once_learned(journal) -> tuple[float, int]:
    """Share of "left" among the decisions at column 1 of the own episodes that follow the
    first one in which "left" from column 1 reached the goal. From then on left is the
    module's unique greedy action there (Q = R(goal) = 1, every other Q <= gamma), so the share
    is 1 - 3 epsilon / 4."""
    episodes = learning_episodes(journal)
    known, lefts, n = False, 0, 0
    for ep in episodes:
        cells = cells_of(ep)
        for (a, _, _), before in zip(ep["steps"], cells):
            if known and before[0] == 1:
                n += 1
                lefts += a == gw.LEFT
        known = known or any(a == gw.LEFT and c[0] == 1 for (a, _, _), c in zip(ep["steps"],
                                                                                 cells))
    return lefts / n, n


@pytest.mark.parametrize("epsilon", [0.0, 0.5, 1.0])
def test_exploration_happens_at_the_configured_rate(epsilon):
    data = {**GRID, "behaviors": ["west"], "episodes": 80,
            "learner": {"action_hold": "fixed", "epsilon": epsilon, "shared_hold": "acting"},
            "conditions": {"self": [{"learn": 20}]}}
    result, _, journal = trial(data, "self")
    share, n = left_share_once_learned(journal)
    expected = 1 - 0.75 * epsilon
    assert n >= 60
    assert abs(share - expected) <= 4 * np.sqrt(expected * (1 - expected) / n)
    if epsilon == 1.0:  # uniformly random everywhere, whatever was learned
        acts = [a for ep in learning_episodes(journal) for a, _, _ in ep["steps"]]
        shares = np.bincount(acts, minlength=4) / len(acts)
        assert np.all(np.abs(shares - 0.25) < 4 * np.sqrt(0.25 * 0.75 / len(acts)))


# -- observation: rewards, attribution, V^o -----------------------------------------------------
def observed_chain(name: str, episode) -> list[int]:
    """Module ``name``'s states along a demonstration, cut after the first goal."""
    chain = []
    for cell in cells_of(episode):
        chain.append(full_state(name, cell))
        if at_goal(name, cell):
            break
    return chain


def observed_transitions(name: str, episodes) -> dict:
    """(s, s') -> count along module ``name``'s chains of ``episodes`` (its ``P^o`` counts)."""
    counts: dict = {}
    for ep in episodes:
        chain = observed_chain(name, ep)
        for s, d in zip(chain[:-1], chain[1:]):
            counts[s, d] = counts.get((s, d), 0) + 1
    return counts


def saved_observed_transitions(models, name: str) -> dict:
    return {(int(s), int(d)): int(c) for s, d, c in zip(
        models[f"{name}/observed_src"], models[f"{name}/observed_dst"],
        models[f"{name}/observed_count"])}


def test_attribution_sends_each_demonstration_to_the_module_whose_goal_it_reached(runs):
    result, protocol, journal = runs["observation"]
    _, observed = demonstrations(journal, protocol)
    assert len(observed) == 30
    for name in protocol.behavior_names():
        diag = result.diagnostics["modules"][name]
        reached = [ep for ep in observed if at_goal(name, cells_of(ep)[-1])]
        assert diag["observed_of_this_behavior"] == len(reached) > 0
        assert diag["attributed"] == diag["attributed_correctly"] == len(reached)
        # P^o: exactly the transitions of the demonstrations that reached this goal.
        assert saved_observed_transitions(result.models, name) == observed_transitions(
            name, reached)


def test_a_zero_cutoff_attributes_every_demonstration_to_every_module():
    # Every period rate is >= 0, so with observation.attribution_cutoff 0 recognition lets
    # every demonstration teach every module, whatever recognition.threshold (0.7 here) says.
    data = {**GRID, "episodes": 12,
            "observation": {"expert_noise": 0.0, "attribution_cutoff": 0.0}}
    result, protocol, journal = trial(data, "observation")
    assert protocol.recognition.threshold == 0.7
    _, observed = demonstrations(journal, protocol)
    assert len(observed) == 6
    for name in protocol.behavior_names():
        diag = result.diagnostics["modules"][name]
        assert diag["attributed"] == len(observed)
        assert saved_observed_transitions(result.models, name) == observed_transitions(
            name, observed), name


def shown_behavior(episode) -> int:
    """The behavior a noiseless expert demonstration shows, read from its first action."""
    return {gw.LEFT: gw.WEST, gw.RIGHT: gw.EAST, gw.UP: gw.NORTH}[episode["steps"][0][0]]


def test_the_expert_shows_the_behaviors_in_shuffled_cycles(runs):
    _, protocol, journal = runs["observation"]
    _, observed = demonstrations(journal, protocol)
    order = [shown_behavior(ep) for ep in observed]
    n = len(NAMES)
    cycles = [tuple(order[k:k + n]) for k in range(0, len(order), n)]
    assert len(cycles) == 10
    assert all(sorted(c) == list(range(n)) for c in cycles), cycles  # each once per cycle
    assert len(set(cycles)) > 1  # shuffled: not one fixed order (chance 6^-9 if shuffled)


def test_observed_rewards_enter_the_reward_model(runs):
    result, protocol, journal = runs["observation"]
    _, observed = demonstrations(journal, protocol)
    for name in protocol.behavior_names():
        n_states = n_cells(name) + 1
        arrivals = np.zeros(n_states)
        paid = np.zeros(n_states)
        for (_, _, d), c in recorded(result.models, name).items():
            arrivals[d] += c
            paid[d] += c * (d == n_states - 1)
        for ep in observed:  # every demonstration pays every module: 0 per step, 1 at its goal
            for d in observed_chain(name, ep)[1:]:
                arrivals[d] += 1
                paid[d] += d == n_states - 1
        np.testing.assert_array_equal(result.models[f"{name}/reward_n"], arrivals)
        np.testing.assert_array_equal(result.models[f"{name}/reward_sum"], paid)


def test_observed_value_is_the_discounted_return_along_the_demonstrations(runs):
    result, protocol, journal = runs["observation"]
    gamma = protocol.learner.gamma
    m = module(result.models, "east")
    # Every east demonstration walks the bottom row to the goal: V^o(x) = gamma^(steps - 1).
    for x in range(1, WORLD.width - 1):
        s = state("east", (x, 0))
        assert m.observed_value[s] == pytest.approx(gamma ** (WORLD.width - 2 - x), rel=1e-6)
    # And planning used it: the saved V along the row is positive, the value of a module that
    # never reached the goal itself.
    assert all(m.V[state("east", (x, 0))] > 0 for x in range(1, WORLD.width - 1))


# -- seed streams ---------------------------------------------------------------------------------
def test_conditions_learn_from_their_own_streams_and_share_the_test_set():
    data = {**GRID, "episodes": 6, "conditions": {"a": [{"learn": 3}], "b": [{"learn": 3}]}}
    a, protocol, ja = trial(data, "a")
    b, _, jb = trial(data, "b")
    eval_a, _ = demonstrations(ja, protocol)
    eval_b, _ = demonstrations(jb, protocol)
    assert eval_a == eval_b  # the recognition set is shared by the conditions of a seed
    n_first = len(WORLD.evaluation_placements()) * len(NAMES)  # episode 0: the same learner
    first = [e for e in ja if e["source"] == "evaluation"][:n_first]
    assert first == [e for e in jb if e["source"] == "evaluation"][:n_first]
    assert learning_episodes(ja) != learning_episodes(jb)  # each condition its own stream
    again, _, jr = trial(data, "a")
    assert learning_episodes(jr) == learning_episodes(ja)
    assert again.metrics == a.metrics
    _, _, js = trial(data, "a", seed_index=1)
    assert learning_episodes(js) != learning_episodes(ja)  # and each seed


# -- the real worlds, cheaply ---------------------------------------------------------------------
@pytest.mark.parametrize("world,behaviors", [
    ("soccer", ["approach_ball", "approach_goal", "shoot"]),
    ("tabletop", ["blue_to_magenta", "blue_to_cyan"]),
])
def test_real_worlds_share_experience_and_attribute_by_goal(world, behaviors):
    data = {"name": "tiny-real", "world": {"name": world}, "behaviors": behaviors,
            "conditions": {"observation": [{"observe": 2}, {"learn": 2}]},
            "evaluation": {"placements": 4, "demonstrations": 1, "steps": 30},
            "learner": {"episode_steps": 30, "shared_hold": "acting"}, "episodes": 4,
            "seeds": 1}
    result = run_trial(protocol_from_data(data), "observation", 0)
    diag = result.diagnostics
    assert diag["decisions"] > 0
    for name in behaviors:
        # No goal held at a decision in these few episodes: every module counted every one.
        assert diag["modules"][name]["transitions"] == diag["decisions"]
        assert int(result.models[f"{name}/count"].sum()) == diag["decisions"]
        mod = diag["modules"][name]
        assert mod["attributed_correctly"] == mod["observed_of_this_behavior"]
    assert sum(diag["modules"][n]["attributed"] for n in behaviors) > 0


def test_learning_course_replays_the_trial_and_finds_the_first_paid_episode(tmp_path):
    # The course replays the saved learner's learning without evaluating; the episode in which
    # each module was first paid is checked against the world's own journal of that learning.
    import csv

    from repro.pipeline.runner import run_protocol
    from repro.studies.mechanisms import learning_course

    protocol = protocol_from_data({**GRID, "episodes": 30})
    out = tmp_path / "grid"
    gw.JOURNAL.clear()
    run_protocol(protocol, out, jobs=1, progress=False, plots=False)
    journal = copy.deepcopy(gw.JOURNAL)
    gw.JOURNAL.clear()
    rows = learning_course(out, "observation")
    # self ran first (30 own episodes), then observation (3 of every 6 episodes are own: 15)
    learned = learning_episodes(journal)
    assert len(learned) == 30 + 15
    own_episodes = learned[30:]
    last = {r["behavior"]: r for r in rows if r["episode"] == 30}
    for j, name in enumerate(NAMES):
        paid = [any(flags[j] for _, _, flags in e["steps"]) for e in own_episodes]
        want = paid.index(True) + 1 if any(paid) else ""
        assert last[name]["first_paid_own_episode"] == want
        assert last[name]["paid_own_episodes"] == sum(paid)
    with open(out / "metrics.csv") as fh:
        points = sorted({int(r["episode"]) for r in csv.DictReader(fh)} - {0})
    assert sorted({r["episode"] for r in rows}) == points


# -- a goal passed through inside one hold --------------------------------------------------------
CORRIDOR = {
    "name": "corridor", "world": {"name": "corridor"},
    "conditions": {"self": [{"learn": 1}], "observation": [{"observe": 1}, {"learn": 1}]},
    "evaluation": {"demonstrations": 1},
    "observation": {"expert_noise": 0.0},
    "episodes": 4, "seeds": 1,
}


def test_a_goal_held_at_a_substep_of_another_modules_hold_is_recorded():
    # The corridor (tests/support/corridor_world.py): every start is column 1, one action
    # (right), and both modules have one state (0) besides their goal (1). Episodes 0 and 2
    # practise gate: one hold of 2 periods ends at the gate (3); end records 0 -> 0. Episodes 1
    # and 3 practise end: one hold of 6 periods runs through the gate to column 7; gate's goal
    # held at the hold's second substep, not at its end, and the gate module must still record
    # its goal (paper: rewards are paid on the step a goal holds).
    result, protocol, journal = trial(CORRIDOR, "self")
    episodes = learning_episodes(journal)
    assert [[c for _, c, _ in ep["steps"]] for ep in episodes] == [
        [(2, 0), (3, 0)], [(2, 0), (3, 0), (4, 0), (5, 0), (6, 0), (7, 0)]] * 2
    assert recorded(result.models, "gate") == {(0, 0, 1): 4}
    assert recorded(result.models, "end") == {(0, 0, 1): 2, (0, 0, 0): 2}
    # V(0) by hand: gate always reaches its goal (1); end half the time, else stays:
    # V = 0.5 * 1 + 0.5 * 0.9 * V, so V = 0.5 / 0.55.
    assert module(result.models, "gate").V[0] == pytest.approx(1.0, abs=1e-6)
    assert module(result.models, "end").V[0] == pytest.approx(0.5 / 0.55, abs=1e-6)


def test_evaluation_points_by_hand():
    from repro.pipeline.trial import evaluation_points

    data = {**GRID, "conditions": {"self": [{"learn": 15}],
                                   "observation": [{"observe": 5}, {"learn": 10}]},
            "episodes": 32}
    protocol = protocol_from_data(data)
    # At 0, after each loop of 15 episodes, and where the episodes end (a partial loop: 2 of
    # the 5 observed episodes, no learning).
    assert evaluation_points(protocol, "self") == [(0, 0), (15, 15), (30, 30), (32, 32)]
    assert evaluation_points(protocol, "observation") == [(0, 0), (15, 10), (30, 20), (32, 20)]


@pytest.mark.parametrize("plan_every", ["step", "episode"])
def test_the_learner_counts_untried_decisions_and_plans_when_told(plan_every):
    from repro.pipeline.components import build_learner
    from repro.pipeline.evaluation import EvaluationSetup

    protocol = protocol_from_data({**GRID, "learner": {"plan_every": plan_every,
                                                          "shared_hold": "acting"}})
    setup = EvaluationSetup(protocol, 0)
    learner = build_learner(protocol, setup, np.random.default_rng(0))
    rng = np.random.default_rng(1)
    x = np.array([1.5, 0.5])  # cell (1, 0): no goal holds
    s = learner.states(x, np.zeros(3, bool))
    for _ in range(3):  # nothing tried yet: every decision is an untried action
        learner.act(0, s, 0.0, rng)
    assert (learner.decisions, learner.untried_decisions) == (3, 3)
    # One step left into column 0, west's goal: with plan_every step west's value of (1, 0)
    # is planned at once (gamma * 0 + R(goal) = 1 by the step's own model), else only at the
    # episode's end.
    learner.update(s, gw.LEFT, np.array([0.5, 0.5]), np.array([True, False, False]))
    west = learner.modules[0]
    assert west.V[s[0]] == (1.0 if plan_every == "step" else 0.0)
    learner.end_episode()
    assert west.V[s[0]] == 1.0
