"""The soccer rules run compiled (Cython, soccer_control.py itself) or interpreted (the same
file as plain Python, the reference): the same doubles either way.

The compiled controllers must give the reference's doubles on any scene (hypothesis, and the
degenerate scenes each branch guards against), and a compiled episode must move every body,
stop at the substeps and read the state of an episode driven through pymunk's public API by
the interpreted module, bit for bit, every period. `make` builds the module; a missing build
fails here rather than passing slowly."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.worlds import fastpath, soccer, soccer_control
from repro.worlds.soccer import ACTIONS, SoccerParams, SoccerWorld

READINGS = ("push", "position")


def _reference():
    return soccer.reference_module()


def test_make_builds_the_compiled_rules_and_episodes_use_them():
    assert soccer._is_compiled(soccer_control), (
        "repro/worlds/soccer_control.py is not compiled: run `make` (pip install -e .)")
    assert _reference() is not soccer_control
    assert not soccer._is_compiled(_reference())
    world = SoccerWorld()
    assert soccer._is_compiled(type(world.rules))
    assert world.new_episode(world.evaluation_placements()[0]).compiled


def _pair(reading):
    """The compiled rules and the reference rules of one world."""
    world = SoccerWorld(SoccerParams(ball_actions=reading))
    return world, world.rules, world.reference_rules()


coord_x = st.floats(-0.3, SoccerParams().field_length + 0.3)
coord_y = st.floats(-0.3, SoccerParams().field_width + 0.3)


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(READINGS), coord_x, coord_y, coord_x, coord_y, coord_x, coord_y,
       st.floats(-20.0, 20.0), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.booleans())
def test_the_compiled_controllers_give_the_reference_doubles(reading, px, py, bx, by, tx, ty,
                                                             angle, jx, jy, ball_at_robot):
    _, fast, slow = _pair(reading)
    if ball_at_robot:  # the push, orbit and staging branches need the ball near the robot
        bx, by = px + jx, py + jy
    for a in range(len(ACTIONS)):
        scene = (a, px, py, bx, by, tx, ty, angle)
        assert fast.command(*scene) == slow.command(*scene)
    assert fast.state(px, py, bx, by, tx, ty) == slow.state(px, py, bx, by, tx, ty)
    assert fast.flags(px, py, bx, by, tx, ty) == slow.flags(px, py, bx, by, tx, ty)
    for to_goal in (True, False):
        assert fast.behind(px, py, bx, by, tx, ty, to_goal) == \
            slow.behind(px, py, bx, by, tx, ty, to_goal)


@pytest.mark.parametrize("reading", READINGS)
def test_the_compiled_controllers_agree_on_degenerate_scenes(reading):
    world, fast, slow = _pair(reading)
    p = world.params
    x0, x1, y0, y1 = fast.free
    gx, gy = p.goal_point
    hx, hy = p.shoot_target
    scenes = [
        (1.0, 1.0, 1.0, 1.0, 2.0, 2.0),  # the ball under the robot
        (1.0, 1.0, 2.0, 2.0, 2.0, 2.0),  # the ball on the teammate (the push target)
        (2.0, 2.0, 1.0, 1.0, 2.0, 2.0),  # the robot on the teammate
        (gx, gy, 3.0, 2.0, 1.0, 1.0),  # the robot on the goal point
        (1.0, 1.0, hx, hy, 2.0, 2.0),  # the ball on the shoot target
        (x0, y0, x0, y0 + 0.3, x1, y1),  # on the free box's corner and edges
        (x1, y1, x1, y1 - 0.25, x0, y0),
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),  # everything in one point, outside the free box
        (1.0, 1.0, 1.0 + 1e-12, 1.0, 3.0, 1.0),
    ]
    for scene in scenes:
        for angle in (0.0, math.pi, -math.pi, 7.0, -0.0):
            for a in range(len(ACTIONS)):
                got, want = fast.command(a, *scene, angle), slow.command(a, *scene, angle)
                assert got == want, (a, scene, angle)
                assert [math.copysign(1.0, v) for v in got] == \
                    [math.copysign(1.0, v) for v in want]  # signed zeros too


@given(st.floats(allow_nan=False, allow_infinity=False, width=64))
def test_the_compiled_wrap_is_pythons_float_remainder(a):
    ref = _reference()
    assert soccer_control.wrap_angle(a) == ref.wrap_angle(a) == (a + math.pi) % (2 * math.pi) \
        - math.pi
    assert math.copysign(1.0, soccer_control.wrap_angle(a)) == \
        math.copysign(1.0, ref.wrap_angle(a))


def _positions(episode):
    return tuple(tuple(float(c) for c in v) for v in episode.frame().values())


def _episodes(world, placement):
    """The same placement twice: compiled, and interpreted through pymunk's public API."""
    fast = world.new_episode(placement)
    fastpath.set_enabled(False)
    try:
        slow = world.new_episode(placement)
    finally:
        fastpath.set_enabled(True)
    assert fast.compiled and not slow.compiled
    assert not fastpath.is_fast(slow._views[0])
    return fast, slow


def _same_period(fast, slow, action, goal, rng) -> bool:
    """One period of ``action`` in both episodes, through evaluation's ``advance`` or
    learning's ``step`` (drawn with ``rng``): the same flags, substeps, every body's
    position, velocity, angle and spin, and state. Returns whether ``goal`` held."""
    if rng.random() < 0.5:
        hit = fast.advance(action, goal)
        assert hit == slow.advance(action, goal)
    else:
        flags = fast.step(action, stop_on=goal)
        assert (flags == slow.step(action, stop_on=goal)).all()
        hit = bool(flags[goal])
    assert fast.time == slow.time
    assert soccer._bodies(fast) == soccer._bodies(slow)
    assert fast.state() == slow.state()
    return hit


@pytest.mark.slow
@pytest.mark.parametrize("reading", READINGS)
def test_a_compiled_episode_runs_the_physics_of_the_reference(reading):
    world = SoccerWorld(SoccerParams(ball_actions=reading))
    places = world.evaluation_placements()
    rng = np.random.default_rng(17)
    stops = [0] * len(world.behaviors)
    # mostly the action that reaches each goal (approach_ball, approach_goal,
    # approach_teammate, shoot, pass), so that every goal's check stops some periods
    towards = (2, 0, 1, 2, 3)
    for goal in range(len(world.behaviors)):
        for k in rng.choice(len(places), size=6, replace=False):
            fast, slow = _episodes(world, places[int(k)])
            for _ in range(70):
                u = rng.random()
                action = (None if u < 0.05 else towards[goal] if u < 0.8
                          else int(rng.integers(len(ACTIONS))))
                if _same_period(fast, slow, action, goal, rng):
                    stops[goal] += 1
                    break
            action = int(rng.integers(len(ACTIONS)))  # learning's step, never stopping
            assert (fast.step(action) == slow.step(action)).all()
            assert soccer._bodies(fast) == soccer._bodies(slow)
    assert all(stops), stops


@pytest.mark.parametrize("reading", READINGS)
def test_the_compiled_controllers_agree_where_the_orbit_meets_a_wall(reading):
    # The orbit round the ball is sampled for leaving the free box; a ball near a wall with
    # the robot on its far side is where a sample's place decides which way the robot turns.
    world, fast, slow = _pair(reading)
    p = world.params
    x0, x1, y0, y1 = fast.free
    rng = np.random.default_rng(5)
    for _ in range(4000):
        wall = rng.integers(4)
        along_x, along_y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        inset = rng.uniform(-0.05, 0.45)
        bx, by = ((x0 + inset, along_y), (x1 - inset, along_y),
                  (along_x, y0 + inset), (along_x, y1 - inset))[wall]
        r, a = rng.uniform(0.1, 0.7), rng.uniform(-math.pi, math.pi)
        px, py = bx + r * math.cos(a), by + r * math.sin(a)
        tx, ty = rng.uniform(0.0, p.field_length), rng.uniform(0.0, p.field_width)
        for action in (2, 3):
            scene = (action, px, py, bx, by, tx, ty, 0.5)
            assert fast.command(*scene) == slow.command(*scene)


def test_numpy_integers_are_actions_and_bad_actions_or_goals_are_refused():
    world = SoccerWorld()
    place = world.evaluation_placements()[3]
    fast, slow = _episodes(world, place)
    fast.step(0), slow.step(0)
    assert fast.advance(np.int64(2), np.int64(3)) == slow.advance(2, 3)
    assert _positions(fast) == _positions(slow)
    for episode in (fast, slow):
        for bad in (4, -1, 99):
            with pytest.raises(ValueError, match="no action"):
                episode.advance(bad, 0)
        with pytest.raises(ValueError, match="no goal"):
            episode.advance(0, 5)
        for bad in (5, -1):
            with pytest.raises(ValueError, match="no goal"):
                episode.step(0, stop_on=bad)
        with pytest.raises(TypeError):
            episode.advance("ball_to_goal", 0)


def test_the_goal_predicates_are_the_worlds():
    # world.goals (observed frames) and the period's checks are one function: a frame at
    # each goal's threshold, worked out by hand, holds exactly that goal
    world = SoccerWorld()
    p = world.params
    rr, rb = p.robot_radius, p.ball_radius
    for e, holds in ((-1e-6, True), (1e-6, False)):  # just inside each threshold, just out
        at = {  # goal -> (actor, ball, teammate) at its threshold, the others far off
            0: ((1.0, 1.0), (1.0 + rr + rb + p.ball_gap + e, 1.0), (4.0, 3.0)),
            1: ((6.0 - p.goal_radius - e, 2.0), (3.0, 3.0), (1.0, 3.0)),
            2: ((1.0, 1.0), (4.0, 3.0), (1.0, 1.0 + 2 * rr + p.teammate_gap + e)),
            3: ((3.0, 3.0), (6.0 - e, 2.0), (1.0, 1.0)),
            4: ((3.0, 3.0), (1.0, 1.0 + rr + rb + p.pass_gap + e), (1.0, 1.0)),
        }
        for goal, (a, b, t) in at.items():
            frame = {"demonstrator": np.array(a), "ball": np.array(b),
                     "teammate": np.array(t)}
            want = np.zeros(5, dtype=bool)
            want[goal] = holds
            assert (world.goals(frame) == want).all(), (goal, e)
            for rules in (world.rules, world.reference_rules()):
                assert rules.flags(*a, *b, *t) == int(holds) << goal


def test_a_failed_probe_leaves_the_reference_in_use(monkeypatch):
    def broken():
        raise AssertionError("compiled gives other doubles")

    world = SoccerWorld()
    place = world.evaluation_placements()[8]
    compiled = world.new_episode(place)
    monkeypatch.setattr(fastpath, "_probes", {})
    monkeypatch.setattr(soccer, "probe_compiled", broken)
    with pytest.warns(RuntimeWarning, match="compiled soccer period"):
        other = SoccerWorld()
    assert not soccer._is_compiled(type(other.rules))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once per process, not per world
        episode = SoccerWorld().new_episode(place)
    assert not episode.compiled
    for action in (2, 2, 3, 0, None, 1):
        assert episode.advance(action, 3) == compiled.advance(action, 3)
    assert soccer._bodies(episode) == soccer._bodies(compiled)


def test_the_probe_fails_on_a_reference_that_differs(monkeypatch):
    # The probe compares whole episodes: one goal's threshold moved by a hair in the
    # reference makes some period differ (the probe raises; rules_module then warns and
    # keeps the reference)
    ref = _reference()
    real = ref.SoccerRules.__init__

    def nudged(self, params, control_period):
        real(self, params, control_period)
        self.ball_d2 *= 1.02

    monkeypatch.setattr(ref.SoccerRules, "__init__", nudged)
    with pytest.raises(AssertionError, match="differs from its reference"):
        soccer.probe_compiled()


def test_the_compiled_chipmunk_calls_are_wired_by_name_and_type():
    from repro.worlds import _chipmunk_calls

    assert set(_chipmunk_calls.SIGNATURES) == {"cpSpaceStep", "cpBodySetVelocity",
                                               "cpBodySetAngle"}
    fastpath._probe_compiled_calls()  # raises on any difference from cffi's calls


def test_a_chipmunk_function_of_another_type_is_refused(monkeypatch):
    # wired by name and C type: a signature other than the declared one is an error at
    # construction (the probe's failure), never a call through the wrong type
    import pymunk

    from repro.worlds import _chipmunk_calls

    space = pymunk.Space()
    _chipmunk_calls.SpaceStep(space).step(0.01)  # the real signature passes
    monkeypatch.setitem(_chipmunk_calls.SIGNATURES, "cpSpaceStep", "void(*)(struct cpSpace *)")
    with pytest.raises(TypeError, match="cpSpaceStep is void"):
        _chipmunk_calls.SpaceStep(space)
    monkeypatch.setitem(_chipmunk_calls.SIGNATURES, "cpBodySetAngle", "void(*)(double)")
    with pytest.raises(TypeError, match="cpBodySetAngle"):
        _chipmunk_calls.ControlDrive(pymunk.Body(body_type=pymunk.Body.KINEMATIC))
