"""The soccer world: physics, state variables, goals, controllers, starts, determinism."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from repro.worlds import make_world
from repro.worlds.base import Placement
from repro.worlds.soccer import (
    ACTIONS,
    APPROACH_BALL,
    APPROACH_GOAL,
    APPROACH_TEAMMATE,
    BALL_TO_GOAL,
    BALL_TO_TEAMMATE,
    PASS,
    SHOOT,
    TO_GOAL,
    TO_TEAMMATE,
    SoccerWorld,
)


@pytest.fixture(scope="module")
def world() -> SoccerWorld:
    # the pushing reading of the ball actions: these tests are of its controllers (the
    # positioning reading, the default, has its own in test_soccer_position.py)
    return make_world("soccer", {"ball_actions": "push"})


def frame(d, b, t):
    return {"demonstrator": np.array(d, float), "ball": np.array(b, float),
            "teammate": np.array(t, float)}


def test_interface_shape(world):
    assert world.name == "soccer"
    assert world.frame_keys == ("demonstrator", "ball", "teammate")
    assert [v.name for v in world.variables] == ["d_b", "d_g", "d_r", "theta_bg", "theta_br"]
    assert all(v.bins == 11 for v in world.variables)
    assert world.variables[3].high == pytest.approx(math.pi)
    assert [b.name for b in world.behaviors] == [
        "approach_ball", "approach_goal", "approach_teammate", "shoot", "pass"]
    assert world.behaviors[3].variables == ("d_b", "d_g", "theta_bg")
    assert world.behaviors[4].variables == ("d_b", "d_r", "theta_br")
    assert world.actions == ("to_goal", "to_teammate", "ball_to_goal", "ball_to_teammate")
    assert world.control_period == 0.2 and world.episode_steps == 100
    assert world.dt <= 1 / 30 + 1e-12
    assert world.substeps * world.dt == pytest.approx(world.control_period)


def test_params_override_and_defaults():
    w = make_world("soccer", {"episode_steps": 50, "bins": 7})
    assert w.episode_steps == 50 and all(v.bins == 7 for v in w.variables)
    assert all(f.default is not dataclasses.MISSING for f in dataclasses.fields(w.Params))
    with pytest.raises(dataclasses.FrozenInstanceError):
        w.params.ball_mass = 1.0  # type: ignore[misc]


def test_state_vars_hand_geometry(world):
    # ball straight ahead (+x), teammate straight up: theta_br is a right angle
    s = world.state_vars(frame((1, 1), (2, 1), (1, 3)))
    assert s == pytest.approx([1.0, math.hypot(5, 1), 2.0, math.atan2(1, 5), math.pi / 2])
    # ball behind the robot, goal and teammate ahead: both angles are pi
    s = world.state_vars(frame((3, 2), (2, 2), (4, 2)))
    assert s == pytest.approx([1.0, 3.0, 1.0, math.pi, math.pi])
    # ball on the line to the goal: theta_bg = 0; goal point right-angled to the ball
    s = world.state_vars(frame((4, 2), (5, 2), (4, 0.5)))
    assert s[3] == pytest.approx(0.0) and s[4] == pytest.approx(math.pi / 2)
    s = world.state_vars(frame((6, 0.5), (5, 0.5), (1, 1)))
    assert s[1] == pytest.approx(1.5) and s[3] == pytest.approx(math.pi / 2)
    assert s.shape == (5,)


def test_goal_predicates_hand_geometry(world):
    g = world.goals(frame((1, 1), (1.40, 1), (3, 3)))  # robot-ball gap 0.04
    assert g.dtype == bool and g.shape == (5,)
    assert g[APPROACH_BALL] and not g[APPROACH_GOAL] and not g[PASS]
    assert not world.goals(frame((1, 1), (1.42, 1), (3, 3)))[APPROACH_BALL]  # gap 0.06
    assert world.goals(frame((5.4, 2.3), (1, 1), (3, 3)))[APPROACH_GOAL]  # 0.67 from (6, 2)
    assert not world.goals(frame((5.2, 2.3), (1, 1), (3, 3)))[APPROACH_GOAL]
    assert world.goals(frame((1, 1), (3, 3), (1.59, 1)))[APPROACH_TEAMMATE]  # gap 0.09
    assert not world.goals(frame((1, 1), (3, 3), (1.61, 1)))[APPROACH_TEAMMATE]
    assert world.goals(frame((1, 1), (6.2, 2.0), (3, 3)))[SHOOT]
    assert not world.goals(frame((1, 1), (5.95, 2.0), (3, 3)))[SHOOT]  # not yet in
    assert not world.goals(frame((1, 1), (6.2, 1.2), (3, 3)))[SHOOT]  # beside the mouth
    assert world.goals(frame((1, 1), (3, 3), (3.4, 3)))[PASS]  # ball-teammate gap 0.04
    assert not world.goals(frame((1, 1), (3, 3), (3.42, 3)))[PASS]


def test_evaluation_placements(world):
    for actor in ("learner", "other"):
        pl = world.evaluation_placements(actor)
        assert len(pl) == 504 and len(set(pl)) == 504
        assert pl == world.evaluation_placements(actor)
        assert all(len(set(p.points)) == 3 for p in pl)
    xs = {x for p in pl for x, _ in p.points}
    ys = {round(y, 6) for p in pl for _, y in p.points}
    assert xs == {1.0, 3.0, 5.0} and ys == {round(2 / 3, 6), 2.0, round(10 / 3, 6)}
    with pytest.raises(ValueError):
        world.evaluation_placements("nobody")


def test_random_placement(world):
    a = [world.random_placement(np.random.default_rng(5)) for _ in range(2)]
    assert a[0] == a[1]
    rng = np.random.default_rng(0)
    cells = [(x, y) for x in (1, 3, 5) for y in (2 / 3, 2, 10 / 3)]
    for _ in range(200):
        pts = world.random_placement(rng, actor="other").points
        near = [min(range(9), key=lambda c: math.dist(cells[c], q)) for q in pts]
        assert len(set(near)) == 3
        for q, c in zip(pts, near):
            assert abs(q[0] - cells[c][0]) <= 0.3 and abs(q[1] - cells[c][1]) <= 0.3


def test_frame_follows_actor(world):
    pl = Placement(((1.0, 1.0), (3.0, 2.0), (5.0, 3.0)))
    for actor in ("learner", "other"):
        ep = world.new_episode(pl, actor=actor)
        f = ep.frame()
        assert list(f) == list(world.frame_keys)
        assert all(v.shape == (2,) and v.dtype == float for v in f.values())
        assert np.allclose(f["demonstrator"], (1, 1)) and np.allclose(f["teammate"], (5, 3))
        assert ep.time == 0.0
        ep.step(TO_GOAL)
        assert np.array_equal(f["demonstrator"], (1, 1))  # a frame is a copy, not a view
        assert ep.time == pytest.approx(0.2)
        assert np.allclose(ep.frame()["teammate"], (5, 3), atol=1e-6)  # stands still


def test_ball_rolls_to_a_stop(world):
    ep = world.new_episode(Placement(((1.0, 3.5), (2.0, 2.0), (5.0, 3.5))))
    ep.ball.velocity = (1.0, 0.0)
    for _ in range(20):
        ep.step(None)
    assert ep.ball.velocity.length < 1e-3
    moved = ep.frame()["ball"][0] - 2.0
    expected = 1.0 / (2 * world.params.ball_mu * 9.81)  # v^2 / (2 mu g)
    assert moved == pytest.approx(expected, rel=0.1)


def test_pushing_the_ball_from_behind_scores(world):
    ep = world.new_episode(Placement(((4.4, 2.0), (5.0, 2.0), (1.0, 0.7))))
    fired = np.zeros(5, bool)
    for _ in range(20):
        fired |= ep.step(TO_GOAL)  # drives straight at the ball, which is in front
        if fired[SHOOT]:
            break
    assert fired[SHOOT] and fired[APPROACH_BALL]
    assert 6.0 < ep.frame()["ball"][0] <= 6.4


def test_stop_on_ends_the_period_at_the_goal(world):
    ep = world.new_episode(Placement(((1.0, 2.0), (1.5, 2.0), (5.0, 0.7))))
    flags = ep.step(BALL_TO_GOAL, stop_on=APPROACH_BALL)
    assert flags[APPROACH_BALL]
    assert 0.0 < ep.time < 0.2 - 1e-9
    assert world.goals(ep.frame())[APPROACH_BALL]


def _inside(world, f, dent):
    """Every body inside the walled area (the field, or the goal box beyond the mouth), its
    surface at most ``dent`` into a wall. A fast ball (squeezed out between two robots) may
    dent a wall for a substep by up to its speed times the physics step; the 0.5 m walls are
    thick enough that nothing passes one."""
    p = world.params
    for key, rad in (("demonstrator", p.robot_radius), ("teammate", p.robot_radius),
                     ("ball", p.ball_radius)):
        x, y = f[key]
        m = rad - dent
        assert m <= y <= p.field_width - m, (key, x, y)
        assert m <= x <= p.field_length + p.goal_depth - m, (key, x, y)
        if x > p.field_length - m:
            assert p.goal_low + m <= y <= p.goal_high - m, (key, x, y)


def test_bodies_stay_inside_the_walls(world):
    rng = np.random.default_rng(3)
    for _ in range(4):
        ep = world.new_episode(world.random_placement(rng), actor="learner")
        action = 0
        for k in range(100):
            if k % 3 == 0:
                action = int(rng.integers(len(ACTIONS)))
            ep.step(action)
            _inside(world, ep.frame(), dent=0.2)
        for _ in range(10):  # at rest, everything is back inside (up to the collision slop)
            ep.step(None)
        _inside(world, ep.frame(), dent=0.01)
    # a ball against the wall with a robot pushing into it at full drive force
    ep = world.new_episode(Placement(((3.0, 3.3), (3.0, 3.75), (1.0, 0.7))))
    for _ in range(15):
        ep._drive.command(0.0, 1.0)
        for _ in range(ep.substeps):
            ep.space.step(ep.dt)
        _inside(world, ep.frame(), dent=0.2)
    _inside(world, ep.frame(), dent=0.01)  # held there: pressed in by the slop only
    assert ep.frame()["ball"][1] > 3.85  # and it is the wall that holds it


def _run(world, placement, action, periods=100, stop_on=None, actor="learner"):
    ep = world.new_episode(placement, actor=actor)
    frames = [ep.frame()]
    fired = np.zeros(5, bool)
    for _ in range(periods):
        fired |= ep.step(action, stop_on=stop_on)
        frames.append(ep.frame())
        if stop_on is not None and fired[stop_on]:
            break
    return frames, fired


SAMPLE = [0, 61, 123, 250, 377, 440, 503]


@pytest.mark.parametrize("i", SAMPLE)
def test_to_goal_and_to_teammate_close_in(world, i):
    pl = world.evaluation_placements()[i]
    frames, fired = _run(world, pl, TO_GOAL, periods=5)
    d_g = [world.state_vars(f)[1] for f in frames]
    assert d_g[-1] < d_g[0] - 0.5 or fired[APPROACH_GOAL]
    frames, fired = _run(world, pl, TO_TEAMMATE, periods=5)
    d_r = [world.state_vars(f)[2] for f in frames]
    assert d_r[-1] < d_r[0] - 0.5 or fired[APPROACH_TEAMMATE]
    _, fired = _run(world, pl, TO_GOAL, stop_on=APPROACH_GOAL)
    assert fired[APPROACH_GOAL]
    _, fired = _run(world, pl, TO_TEAMMATE, stop_on=APPROACH_TEAMMATE)
    assert fired[APPROACH_TEAMMATE]


@pytest.mark.parametrize("i", SAMPLE)
def test_ball_controllers_deliver_the_ball(world, i):
    pl = world.evaluation_placements()[i]
    frames, fired = _run(world, pl, BALL_TO_GOAL, stop_on=SHOOT)
    assert fired[SHOOT] and fired[APPROACH_BALL]
    assert world.goals(frames[-1])[SHOOT]
    frames, fired = _run(world, pl, BALL_TO_TEAMMATE, stop_on=PASS, actor="other")
    assert fired[PASS]


def test_determinism_bit_for_bit(world):
    rng = np.random.default_rng(11)
    pl = world.random_placement(rng)
    actions = [None if a == 4 else int(a) for a in rng.integers(0, 5, size=60)]

    def rollout():
        ep = world.new_episode(pl)
        out = []
        for a in actions:
            out.append(ep.step(a))
            out.extend(ep.frame().values())
        return out

    first = rollout()
    world.new_episode(world.evaluation_placements()[7]).step(BALL_TO_TEAMMATE)  # unrelated run
    second = rollout()
    assert len(first) == len(second)
    assert all(np.array_equal(a, b) for a, b in zip(first, second))
    assert all(a.tobytes() == b.tobytes() for a, b in zip(first, second))


def test_observe_adds_gaussian_noise(world):
    f = frame((1, 1), (2, 2), (3, 3))
    o1 = world.observe(f, np.random.default_rng(4))
    o2 = world.observe(f, np.random.default_rng(4))
    assert all(np.array_equal(o1[k], o2[k]) for k in f)
    assert np.array_equal(f["ball"], (2, 2))  # input untouched
    rng = np.random.default_rng(0)
    err = np.array([world.observe(f, rng)["ball"] - f["ball"] for _ in range(4000)])
    assert err.mean(axis=0) == pytest.approx([0, 0], abs=0.005)
    assert err.std(axis=0) == pytest.approx([0.05, 0.05], rel=0.08)


def test_expert_action_mapping(world):
    f = frame((1, 1), (3, 2), (5, 3))
    assert world.expert_action(APPROACH_GOAL, f, 0) == (TO_GOAL, 0)
    assert world.expert_action(APPROACH_TEAMMATE, f, 0) == (TO_TEAMMATE, 0)
    assert world.expert_action(SHOOT, f, 0) == (BALL_TO_GOAL, 0)
    assert world.expert_action(PASS, f, 0) == (BALL_TO_TEAMMATE, 0)
    a, phase = world.expert_action(APPROACH_BALL, f, 0)
    assert a in (BALL_TO_GOAL, BALL_TO_TEAMMATE) and phase in (1, 2)
    assert world.expert_action(APPROACH_BALL, frame((9, 9), (3, 2), (5, 3)), phase) == (a, phase)
    # behind the ball as seen from the goal: the push to the goal is the short way
    assert world.expert_action(APPROACH_BALL, frame((2, 2), (3, 2), (3, 0.7)), 0)[0] == (
        BALL_TO_GOAL)


def test_latched_flags_agree_with_goals(world):
    """The inlined per-substep checks of step() are the predicates of goals(frame)."""
    rng = np.random.default_rng(8)
    seen = np.zeros(5, bool)
    for _ in range(6):
        ep = world.new_episode(world.random_placement(rng))
        for a in _held(rng, 60):
            flags = ep.step(a)
            now = world.goals(ep.frame())
            assert not np.any(now & ~flags)  # what holds at the period's end was latched
            seen |= flags
    assert seen.sum() >= 3


def _held(rng, n):
    out = []
    while len(out) < n:
        out += [int(rng.integers(len(ACTIONS)))] * int(rng.integers(1, 8))
    return out[:n]


def test_in_place_position_reads_match_pymunk(world):
    """step() reads positions straight from Chipmunk's memory; they must be Body.position."""
    ep = world.new_episode(world.evaluation_placements()[77])
    for a in (BALL_TO_GOAL,) * 10 + (TO_TEAMMATE,) * 5:
        ep.step(a)
        if ep._views is not None:
            for view, body in zip(ep._views, (ep.robot, ep.ball, ep.idle)):
                assert tuple(view) == tuple(body.position)


@pytest.mark.parametrize("bad", [
    {"ball_mass": 0}, {"robot_speed": -1.0}, {"physics_dt": 0.05}, {"episode_steps": 2.5},
    {"bins": True}, {"goal_point": [6.0]}, {"cell_x": "135"}, {"goal_low": 3.0},
    {"ball_mu": float("nan")}, {"control_period": "0.2"},
])
def test_bad_parameters_are_one_line_errors(bad):
    from repro.errors import ReproError

    with pytest.raises(ReproError) as err:
        make_world("soccer", bad)
    head = str(err.value).split(":")[0]
    assert "\n" not in str(err.value) and next(iter(bad)) in head


def test_list_parameters_from_yaml_become_tuples():
    w = make_world("soccer", {"goal_point": [6, 2], "cell_x": [1, 3, 5], "ball_mu": 0})
    assert w.params.goal_point == (6.0, 2.0) and w.params.cell_x == (1.0, 3.0, 5.0)
    assert hash(w.params)  # still a frozen, hashable value
