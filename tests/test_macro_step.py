"""The evaluation's fast macro-step changes speed only.

``Episode.advance`` must run the same physics as ``step`` and stop at the same substep,
``Episode.state`` must give the floats of ``state_vars(frame())``, the soccer arc test's
shortcut must answer as sampling does, and ``greedy_rollout`` (built on ``advance``) must
make the same decisions as a rollout built on ``hold`` (the learning side's period loop,
which checks every predicate). Each is checked against the slower path, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.learning import Quantizer
from repro.pipeline.components import build_learner
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.protocol import load_protocol
from repro.pipeline.rollouts import GreedyPolicy, greedy_rollout, hold
from repro.worlds import advancer, make_world, state_reader
from repro.worlds.base import Placement

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
WORLDS = ("soccer", "tabletop")


def _held(rng, n_actions, steps):
    out = []
    while len(out) < steps:
        out.extend([int(rng.integers(n_actions))] * int(rng.integers(1, 8)))
    return out[:steps]


def _positions(episode):
    return tuple(tuple(float(c) for c in v) for v in episode.frame().values())


@pytest.mark.parametrize("name", WORLDS)
def test_advance_runs_the_physics_of_step_and_stops_where_it_does(name):
    world = make_world(name)
    places = world.evaluation_placements()
    rng = np.random.default_rng(7)
    hits = 0
    for goal in range(len(world.behaviors)):
        for k in rng.choice(len(places), size=6, replace=False):
            a = world.new_episode(places[int(k)])
            b = world.new_episode(places[int(k)])
            advance = advancer(b)  # the episode's own, or the fallback through step
            for action in _held(rng, len(world.actions), 60):
                flags = a.step(action, stop_on=goal)
                hit = advance(action, goal)
                assert hit == bool(flags[goal])
                assert _positions(a) == _positions(b)
                assert a.time == b.time
                if hit:  # a rollout ends here; both stopped at the same substep
                    hits += 1
                    break
    assert hits > 0  # the comparison covered stopping substeps, not only full periods


@pytest.mark.parametrize("name", WORLDS)
def test_state_reads_the_floats_of_state_vars(name):
    world = make_world(name)
    rng = np.random.default_rng(3)
    for placement in world.evaluation_placements()[::17]:
        ep = world.new_episode(placement)
        for action in _held(rng, len(world.actions), 25):
            ep.step(action)
            got = ep.state()
            want = world.state_vars(ep.frame())
            assert type(got) is tuple and all(type(v) is float for v in got)
            assert got == tuple(want.tolist())


class _StepOnly:
    """An episode with only ``step`` and ``frame``, as a world outside this repository may
    give: ``advancer`` and ``state_reader`` must fall back to them."""

    def __init__(self, inner):
        self.inner = inner

    def step(self, action, stop_on=None):
        return self.inner.step(action, stop_on)

    def frame(self):
        return self.inner.frame()


class _StateAttribute(_StepOnly):
    """An outside episode whose ``state`` is data, not the method ``state_reader`` wants."""

    state = "running"
    advance = 0


def test_fallbacks_for_episodes_without_advance_or_state():
    world = make_world("soccer")
    placement = world.evaluation_placements()[40]
    fast, plain = world.new_episode(placement), _StepOnly(world.new_episode(placement))
    adv, st_ = advancer(plain), state_reader(world, plain)
    for action in (0, 0, 2, 2, 2, 1):
        assert adv(action, 3) == fast.advance(action, 3)
        assert st_() == fast.state()
    other = _StateAttribute(world.new_episode(placement))
    assert advancer(other)(0, 3) is False and len(state_reader(world, other)()) == 5


def _sampled_arc_free(world, bx, by, rho, phi, delta):
    """The arc test by sampling alone, written out again here."""
    x0, x1, y0, y1 = world._free
    k = max(1, int(abs(delta) / 0.25))
    for i in range(1, k + 1):
        a = phi + delta * i / k
        x, y = bx + rho * math.cos(a), by + rho * math.sin(a)
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return False
    return True


@settings(max_examples=400, deadline=None)
@given(bx=st.floats(-0.5, 6.5), by=st.floats(-0.5, 4.5), rho=st.floats(0.01, 2.0),
       phi=st.floats(-7.0, 7.0), delta=st.floats(-6.3, 6.3))
def test_arc_shortcut_answers_as_sampling(bx, by, rho, phi, delta):
    world = make_world("soccer")
    assert world._arc_free(bx, by, rho, phi, delta) == _sampled_arc_free(
        world, bx, by, rho, phi, delta)


def test_arc_shortcut_at_the_edge_of_the_free_box():
    world = make_world("soccer")
    x0, x1, y0, y1 = world._free
    rho = 0.5
    # circles just inside and just outside the free box, where rounding decides
    for bx in (x0 + rho, math.nextafter(x0 + rho, 0.0), x1 - rho, math.nextafter(x1 - rho, 9.0)):
        for phi in np.linspace(-math.pi, math.pi, 13):
            for delta in (-6.2, -3.0, 0.3, 3.1, 6.2):
                got = world._arc_free(bx, 2.0, rho, float(phi), delta)
                assert got == _sampled_arc_free(world, bx, 2.0, rho, float(phi), delta)


@given(st.lists(st.floats(-3.0, 10.0), min_size=5, max_size=5))
def test_quantizer_index_at_picks_then_bins(values):
    q = Quantizer([0.0, -1.0, 0.5], [6.0, 2.0, 3.0], [11, 4, 7])
    positions = (4, 0, 2)
    assert q.index_at(values, positions) == q.index_one([values[i] for i in positions])
    assert q.index_at(tuple(values), positions) == int(q.index([values[i] for i in positions]))


def _hold_rollout(world, module, col, policy, placement, steps, limit):
    """greedy_rollout as it was written before ``advance``: every period through ``hold``."""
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
        x, _, latched, periods = hold(world, module, col, episode, a, s, steps - done, limit)
        done += periods
        ok = bool(latched[col])
    return tuple(visited), tuple(actions), ok


def _expert_counts(setup, j, module):
    world, col = setup.world, setup.goal_col[j]
    counts = np.zeros((module.n_states, len(world.actions)))
    for placement in setup.placements:
        episode, phase = world.new_episode(placement), 0
        for _ in range(40):
            action, phase = world.expert_action(col, episode.frame(), phase)
            counts[module.project_one(episode.state()), action] += 1.0
            if episode.step(action, stop_on=col)[col]:
                break
    return counts


@pytest.mark.parametrize("name", WORLDS)
def test_greedy_rollout_decides_as_the_hold_loop(name):
    proto = load_protocol(ROOT / "protocols" / f"{name}.yaml", ["evaluation.placements=24"])
    setup = EvaluationSetup(proto, 0)
    learner = build_learner(proto, setup, np.random.default_rng(0))
    rng = np.random.default_rng(11)
    outcomes = set()
    for j, module in enumerate(learner.modules):
        # random values plus the scripted expert's choices counted per module state, so that
        # some rollouts reach the goal and some do not
        table = rng.random((module.n_states, len(setup.world.actions)))
        table = table * 3.0 + _expert_counts(setup, j, module)
        for placement in setup.placements[::2]:
            got = greedy_rollout(setup.world, module, setup.goal_col[j],
                                 GreedyPolicy(lambda s, t=table: t[s], setup.preference[j]),
                                 placement, setup.eval_steps, setup.hold_limit)
            want = _hold_rollout(setup.world, module, setup.goal_col[j],
                                 GreedyPolicy(lambda s, t=table: t[s], setup.preference[j]),
                                 placement, setup.eval_steps, setup.hold_limit)
            assert got == want
            outcomes.add(got[2])
    assert outcomes == {True, False}  # both endings were compared


def test_a_placement_already_at_the_goal_is_a_success_with_no_decision():
    world = make_world("soccer")
    proto = load_protocol(ROOT / "protocols" / "soccer.yaml", ["evaluation.placements=8"])
    setup = EvaluationSetup(proto, 0)
    module = build_learner(proto, setup, np.random.default_rng(0)).modules[0]  # approach_ball
    start = Placement(points=((3.0, 2.0), (3.3, 2.0), (1.0, 1.0)))
    assert world.goals(world.new_episode(start).frame())[0]
    got = greedy_rollout(world, module, 0, lambda s: 0, start, 100, 10)
    assert got == ((), (), True)
