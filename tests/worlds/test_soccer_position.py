"""Soccer's ball actions read as positioning (``ball_actions="position"``): the controller
stands at the staging point behind the ball, the expert's two-step sequence, ``demonstrate
--set``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from repro.cli import main
from repro.errors import ReproError
from repro.worlds import make_world
from repro.worlds.base import Placement
from repro.worlds.expert import demonstrate
from repro.worlds.soccer import BALL_TO_GOAL, BALL_TO_TEAMMATE, TO_GOAL


@pytest.fixture(scope="module")
def world():
    return make_world("soccer", {"ball_actions": "position"})


# (learner, ball, teammate): the ball mid-field, the staging point clear of walls and teammate
STARTS = [
    ((1.0, 1.0), (3.0, 2.0), (1.0, 3.3)),  # learner on the target's side for neither action
    ((5.0, 3.3), (3.0, 2.0), (1.0, 0.7)),  # learner beyond the ball: it must circle round
    ((3.0, 0.7), (3.2, 2.4), (4.5, 3.3)),
]


@pytest.mark.parametrize("action", [BALL_TO_GOAL, BALL_TO_TEAMMATE])
@pytest.mark.parametrize("start", STARTS)
def test_positioning_stops_behind_the_ball_and_holds(world, start, action):
    p = world.params
    episode = world.new_episode(Placement(points=start))
    for _ in range(40):
        episode.step(action)
    held = episode.frame()
    for _ in range(10):
        episode.step(action)
    after = episode.frame()
    (rx, ry), (bx, by) = after["demonstrator"], after["ball"]
    # the ball travelled at most a brush on the way round, and not at all while held
    assert math.dist(start[1], (bx, by)) < 0.01
    assert np.max(np.abs(after["ball"] - held["ball"])) < 1e-9
    assert np.max(np.abs(after["demonstrator"] - held["demonstrator"])) < 1e-4
    # the staging point by hand: approach_gap from the ball's surface, on the line from the
    # target through the ball, on its far side from the target
    tx, ty = p.shoot_target if action == BALL_TO_GOAL else start[2]
    n = math.hypot(bx - tx, by - ty)
    reach = p.robot_radius + p.ball_radius + p.approach_gap
    sx, sy = bx + (bx - tx) / n * reach, by + (by - ty) / n * reach
    assert math.hypot(rx - sx, ry - sy) < 0.01
    # facing the target
    heading = episode.robot.angle
    want = math.atan2(ty - ry, tx - rx)
    assert abs((heading - want + math.pi) % (2 * math.pi) - math.pi) < 0.05
    assert world.behind_ball(after, "goal" if action == BALL_TO_GOAL else "teammate")


def test_push_reading_moves_the_ball_from_the_same_start():
    push = make_world("soccer", {"ball_actions": "push"})
    episode = push.new_episode(Placement(points=STARTS[0]))
    for _ in range(40):
        episode.step(BALL_TO_GOAL)
    assert math.dist(episode.frame()["ball"], STARTS[0][1]) > 1.0


def test_to_goal_still_pushes_a_ball_in_its_way(world):
    episode = world.new_episode(Placement(points=((3.0, 2.0), (3.6, 2.0), (1.0, 0.7))))
    for _ in range(15):
        episode.step(TO_GOAL)
    assert episode.frame()["ball"][0] > 4.5  # carried toward the goal, along y = 2


@pytest.mark.parametrize("actor", ["other", "learner"])
def test_expert_two_step_sequence_succeeds_on_a_sample(world, actor):
    placements = world.evaluation_placements(actor)
    sample = range(2, len(placements), 9)  # 56 placements
    for b, behavior in enumerate(world.behaviors):
        wins = [demonstrate(world, b, placements[i], np.random.default_rng([1, b, i]),
                            actor=actor).success for i in sample]
        assert np.mean(wins) >= 0.9, (behavior.name, np.mean(wins))


def test_expert_drives_once_behind_the_ball(world):
    frame = {"demonstrator": np.array([2.64, 2.0]), "ball": np.array([3.0, 2.0]),
             "teammate": np.array([1.0, 0.7])}
    assert world.expert_action(3, frame, 0)[0] == TO_GOAL  # behind the ball: drive on
    frame["demonstrator"] = np.array([3.0, 1.4])  # beside it: take position first
    assert world.expert_action(3, frame, 0)[0] == BALL_TO_GOAL


@pytest.mark.parametrize("bad", ["shove", 1, None])
def test_bad_reading_is_a_one_line_error(bad):
    with pytest.raises(ReproError) as err:
        make_world("soccer", {"ball_actions": bad})
    assert str(err.value).startswith("ball_actions: must be one of push, position")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.mark.parametrize("sets, message", [
    (["ball_actions=shove"],
     "--set ball_actions=shove: world.params.ball_actions: must be one of push, position"),
    (["goal_low=1.5", "goal_high=1.0"],
     "--set goal_low=1.5: world.params.goal_low: need 0 < goal_low < goal_high"),
    (["kicker=1"], "--set kicker=1: world.params: unknown parameter(s) ['kicker']"),
    (["ball_actions"], "--set ball_actions: expected key.path=value"),
    (["bins=2.5"], "--set bins=2.5: world.params.bins: must be an integer 1..1000"),
])
def test_demonstrate_set_errors_are_one_line(tmp_path, sets, message):
    out = tmp_path / "d.jsonl"
    args = [a for s in sets for a in ("--set", s)]
    result = run("demonstrate", "soccer", "approach_ball", "--out", out, *args)
    assert result.exit_code == 2
    assert result.output.startswith(f"repro: error: {message}"), result.output
    assert result.output.count("\n") == 1 and not out.exists()


def test_demonstrate_set_changes_the_world(tmp_path):
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    assert run("demonstrate", "soccer", "approach_ball", "--out", a).exit_code == 0
    result = run("demonstrate", "soccer", "approach_ball", "--out", b,
                 "--set", "ball_actions=push", "--json")
    assert result.exit_code == 0, result.output
    assert '"success_rate": 1.0' in result.output
    assert a.read_bytes() != b.read_bytes()  # the pushing approach takes another path
