"""The soccer period in C (repro/worlds/_soccer_period.c) changes speed only.

The Python controllers and episode are the reference: the C controllers must give their
doubles on any scene (hypothesis, and the degenerate scenes each branch guards against), and
a C-driven episode must run the physics, stop at the substeps and read the state of an
episode driven through pymunk's public API with every fast path off, bit for bit. `make`
builds the module; a missing build fails here rather than passing slowly."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.worlds import fastpath, soccer_control
from repro.worlds.soccer import ACTIONS, SoccerParams, SoccerWorld, wrap_angle
from repro.worlds.soccer_control import compiled_controllers

READINGS = ("push", "position")


def test_make_builds_the_compiled_period_and_episodes_use_it():
    world = SoccerWorld()
    assert compiled_controllers(world) is not None, (
        "repro/worlds/_soccer_period.c is not built: run `make` (pip install -e .)")
    assert world.new_episode(world.evaluation_placements()[0])._compiled is not None


def _python(world, action, px, py, bx, by, tx, ty, angle):
    vx, vy, heading = world._control(action, px, py, bx, by, tx, ty)
    return vx, vy, angle + wrap_angle(heading - angle)


def _world(reading):
    return SoccerWorld(SoccerParams(ball_actions=reading))


coord_x = st.floats(-0.3, SoccerParams().field_length + 0.3)
coord_y = st.floats(-0.3, SoccerParams().field_width + 0.3)


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(READINGS), coord_x, coord_y, coord_x, coord_y, coord_x, coord_y,
       st.floats(-20.0, 20.0), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.booleans())
def test_the_c_controllers_give_the_python_doubles(reading, px, py, bx, by, tx, ty, angle,
                                                    jx, jy, ball_at_robot):
    world = _world(reading)
    c = compiled_controllers(world)
    if ball_at_robot:  # the push, orbit and staging branches need the ball near the robot
        bx, by = px + jx, py + jy
    for a in range(len(ACTIONS)):
        assert c.control(a, px, py, bx, by, tx, ty, angle) == \
            _python(world, a, px, py, bx, by, tx, ty, angle)


@pytest.mark.parametrize("reading", READINGS)
def test_the_c_controllers_agree_on_degenerate_scenes(reading):
    world = _world(reading)
    c = compiled_controllers(world)
    p = world.params
    x0, x1, y0, y1 = world._free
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
                assert c.control(a, *scene, angle) == _python(world, a, *scene, angle), \
                    (a, scene, angle)


@given(st.floats(allow_nan=False, allow_infinity=False, width=64))
def test_the_c_wrap_is_pythons_float_remainder(a):
    from repro.worlds import _soccer_period

    assert math.copysign(1.0, _soccer_period.wrap(a)) == math.copysign(1.0, wrap_angle(a))
    assert _soccer_period.wrap(a) == wrap_angle(a)


def _positions(episode):
    return tuple(tuple(float(c) for c in v) for v in episode.frame().values())


def _episodes(world, placement):
    """The same placement twice: driven in C, and through pymunk's public API in Python."""
    fast = world.new_episode(placement)
    fastpath.set_enabled(False)
    try:
        slow = world.new_episode(placement)
    finally:
        fastpath.set_enabled(True)
    assert fast._compiled is not None and slow._compiled is None
    return fast, slow


def _same_period(fast, slow, action, goal, rng) -> bool:
    """One period of ``action`` in both episodes, through evaluation's ``advance`` or
    learning's ``step`` (drawn with ``rng``): the same flags, substeps, positions and state.
    Returns whether ``goal`` held."""
    if rng.random() < 0.5:
        hit = fast.advance(action, goal)
        assert hit == slow.advance(action, goal)
    else:
        flags = fast.step(action, stop_on=goal)
        assert (flags == slow.step(action, stop_on=goal)).all()
        hit = bool(flags[goal])
    assert fast.time == slow.time
    assert _positions(fast) == _positions(slow)
    assert fast.state() == slow.state()
    return hit


@pytest.mark.parametrize("reading", READINGS)
def test_a_c_episode_runs_the_physics_of_the_python_one(reading):
    world = _world(reading)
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
                hit = _same_period(fast, slow, action, goal, rng)
                if hit:
                    stops[goal] += 1
                    break
            # learning's step drives through the C command too
            action = int(rng.integers(len(ACTIONS)))
            assert (fast.step(action) == slow.step(action)).all()
            assert _positions(fast) == _positions(slow)
    assert all(stops), stops


@pytest.mark.parametrize("reading", READINGS)
def test_the_c_controllers_agree_where_the_orbit_meets_a_wall(reading):
    # The orbit round the ball is sampled for leaving the free box; a ball near a wall with
    # the robot on its far side is where a sample's place decides which way the robot turns.
    world = _world(reading)
    c = compiled_controllers(world)
    p = world.params
    x0, x1, y0, y1 = world._free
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
            assert c.control(action, px, py, bx, by, tx, ty, 0.5) == \
                _python(world, action, px, py, bx, by, tx, ty, 0.5)


def test_numpy_integers_are_actions_and_bad_actions_or_goals_are_refused():
    world = SoccerWorld()
    place = world.evaluation_placements()[3]
    fast, slow = _episodes(world, place)
    fast.step(0), slow.step(0)  # past the first period: advance runs in C from here
    assert fast.advance(np.int64(2), np.int64(3)) == slow.advance(2, 3)
    assert _positions(fast) == _positions(slow)
    for bad in (4, -1, 99):
        with pytest.raises(ValueError, match="no action"):
            fast.advance(bad, 0)
    with pytest.raises(ValueError, match="no goal"):
        fast.advance(0, 5)
    for bad in (5, -1):
        with pytest.raises(ValueError, match="no goal"):
            fast.step(0, stop_on=bad)
    with pytest.raises(TypeError):
        fast.advance("ball_to_goal", 0)
    with pytest.raises(RuntimeError, match="no episode"):
        compiled_controllers(world).state()


def test_a_failed_probe_leaves_the_python_period_in_use(monkeypatch):
    def broken(world):
        raise AssertionError("C gives other doubles")

    world = SoccerWorld()
    place = world.evaluation_placements()[8]
    reference = world.new_episode(place)  # in C
    monkeypatch.setattr(fastpath, "_probes", {})
    monkeypatch.setattr(soccer_control, "_probe_compiled", broken)
    with pytest.warns(RuntimeWarning, match="compiled soccer period"):
        episode = world.new_episode(place)
    assert episode._compiled is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once per process, not per episode
        assert world.new_episode(place)._compiled is None
    for action in (2, 2, 3, 0, None, 1):
        assert episode.advance(action, 3) == reference.advance(action, 3)
    assert _positions(episode) == _positions(reference)


# ---- the tabletop ----------------------------------------------------------------------------

from repro.worlds import tabletop  # noqa: E402
from repro.worlds.tabletop import TabletopParams, TabletopWorld, compiled_targets  # noqa: E402


def test_make_builds_the_tabletop_period_and_episodes_use_it():
    world = TabletopWorld()
    assert compiled_targets(world) is not None, (
        "repro/worlds/_tabletop_period.c is not built: run `make` (pip install -e .)")
    assert world.new_episode(world.evaluation_placements()[0])._compiled is not None


@pytest.fixture(scope="module")
def table():
    world = TabletopWorld()
    fastpath.set_enabled(False)  # a Python episode whose _target is the reference
    try:
        episode = world.new_episode(world.evaluation_placements()[0])
    finally:
        fastpath.set_enabled(True)
    return world, episode, compiled_targets(world)


def _check_targets(table, px, py, rx, ry, bx, by):
    world, episode, c = table
    for action in range(len(tabletop.ACTIONS)):
        want = episode._target(action, px, py, rx, ry, bx, by)
        grasp = -1 if episode._grasp is None else episode._grasp[0]
        episode._release()
        assert c.target(action, grasp, px, py, rx, ry, bx, by) == want, (action, grasp)


W, D = TabletopParams().table_width, TabletopParams().table_depth


@settings(max_examples=300, deadline=None)
@given(st.floats(-0.05, W + 0.05), st.floats(-0.05, D + 0.05), st.floats(0.0, W),
       st.floats(0.0, D), st.floats(0.0, W), st.floats(0.0, D), st.sampled_from([None, 0, 1]),
       st.floats(-0.12, 0.12), st.floats(-0.12, 0.12))
def test_the_c_targets_give_the_python_doubles(table, px, py, rx, ry, bx, by, at, jx, jy):
    if at is not None:  # the palm at a box: contact, the grasp, overlap
        px, py = ((rx, ry), (bx, by))[at]
        px, py = px + jx, py + jy
    _check_targets(table, px, py, rx, ry, bx, by)


def test_the_c_targets_agree_on_detours_and_degenerate_scenes(table):
    world, _, _ = table
    h = world._h
    rng = np.random.default_rng(9)
    for _ in range(3000):
        # the other box between the palm and the box it reaches for: the detour's corners
        ox, oy = rng.uniform(0.2, W - 0.2), rng.uniform(0.2, D - 0.2)
        a = rng.uniform(-math.pi, math.pi)
        far, near = rng.uniform(0.1, 0.5), rng.uniform(0.05, 0.4)
        px, py = ox + far * math.cos(a), oy + far * math.sin(a)
        tx, ty = ox - near * math.cos(a + rng.normal(0, 0.4)), oy - near * math.sin(a)
        _check_targets(table, px, py, tx, ty, ox, oy)
        _check_targets(table, px, py, ox, oy, tx, ty)
    for scene in [(0.5, 0.5, 0.5, 0.5, 1.0, 1.0),  # the palm at the red box's centre
                  (0.5, 0.5, 0.5 + h, 0.5, 0.5 + 2 * h, 0.5),  # boxes side by side
                  (0.3, 0.3, 0.3, 0.3, 0.3, 0.3),  # everything in one point
                  (0.0, 0.0, W, D, 0.0, D)]:  # corners of the table
        _check_targets(table, *scene)


def _table_run(world, seed, goals=range(4), places=6, periods=60):
    """Both episodes through the same random actions (held, as a learner holds them), every
    period compared: flags, substeps, positions, state, grasp, speed bound violations."""
    every = world.evaluation_placements()
    rng = np.random.default_rng(seed)
    stops = [0] * 4
    for goal in goals:
        for k in rng.choice(len(every), size=places, replace=False):
            fast, slow = _episodes(world, every[int(k)])
            action = 0
            for _ in range(periods):
                if rng.random() < 0.3:
                    action = None if rng.random() < 0.1 else int(rng.integers(4))
                hit = _same_period(fast, slow, action, goal, rng)
                assert fast.grasped == slow.grasped
                assert fast.speed_bound_violations == slow.speed_bound_violations
                if hit:
                    stops[goal] += 1
                    break
    return stops


def test_a_c_tabletop_episode_runs_the_physics_of_the_python_one():
    # the expert's pulls reach the areas: start each behavior with its reach, then its pull
    world = TabletopWorld()
    every = world.evaluation_placements()
    stops = [0] * 4
    for goal in range(4):
        box = 0 if goal < 2 else 1
        for k in range(0, len(every), 9):
            fast, slow = _episodes(world, every[k])
            for action in [box] * 8 + [2 + goal % 2] * 40:
                hit = fast.advance(action, goal)
                assert hit == slow.advance(action, goal)
                assert fast.time == slow.time and _positions(fast) == _positions(slow)
                assert fast.grasped == slow.grasped
                if hit:
                    stops[goal] += 1
                    break
    assert all(stops), stops
    _table_run(world, seed=3)


def test_the_c_tabletop_period_counts_speed_bound_violations_as_python_does():
    # A bound below what a pushed box reaches makes the end-of-period check fire often
    # (validation forbids such a world; it is built past it, for this check alone).
    for bound in (0.005, 0.01, 0.02, 0.05):
        params = TabletopParams()
        object.__setattr__(params, "box_speed_bound", bound)
        _table_run(TabletopWorld(params), seed=4, goals=(0, 3), places=4)
    params = TabletopParams()
    object.__setattr__(params, "box_speed_bound", 0.02)
    world = TabletopWorld(params)
    every = world.evaluation_placements()
    fast, slow = _episodes(world, every[10])
    for action in [0] * 6 + [2] * 20 + [1] * 10 + [3] * 20:
        assert (fast.step(action) == slow.step(action)).all()
    assert fast.speed_bound_violations == slow.speed_bound_violations > 0


def test_the_c_tabletop_period_refuses_what_python_refuses():
    world = TabletopWorld()
    fast, slow = _episodes(world, world.evaluation_placements()[2])
    fast.step(0), slow.step(0)
    for bad in (4, -1, 7):
        with pytest.raises(ValueError, match="unknown action"):
            fast.step(bad)
        with pytest.raises(ValueError, match="unknown action"):
            slow.step(bad)
    assert fast.advance(np.int64(1), np.int64(2)) == slow.advance(1, 2)
    assert _positions(fast) == _positions(slow)
    with pytest.raises(RuntimeError, match="no episode"):
        compiled_targets(world).state()
