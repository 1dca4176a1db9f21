"""The grid world of the paper's Fig. 4 (``grid``): moves and walls, goals, the three kinds of
scripted expert checked against the Manhattan distance computed by hand, parameters refused
with one line, ``repro demonstrate grid``, drawing, and ``repro/Grid-v0``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from repro.cli import main
from repro.errors import ReproError
from repro.worlds import make_world, world_names
from repro.worlds.demofile import read as read_demos
from repro.worlds.expert import demonstrate

UP, DOWN, LEFT, RIGHT = range(4)


def _cell(frame):
    return tuple(int(v) for v in np.floor(frame["agent"]))


def test_registered_with_fig4s_goal_at_the_top_centre():
    assert "grid" in world_names()
    w = make_world("grid")
    assert (w.width, w.height) == (9, 7)
    assert [b.name for b in w.behaviors] == ["top", "left", "right"]
    assert w.goal_cells == ((4, 6), (0, 3), (8, 3))
    assert len(w.evaluation_placements()) == 9 * 7 - 3


def test_moves_walls_and_goal_flags():
    w = make_world("grid", {"width": 3, "height": 3, "goals": {"a": [1, 2]}})
    ep = w.new_episode(w.evaluation_placements()[0])  # cell (0, 0)
    assert _cell(ep.frame()) == (0, 0)
    assert not ep.step(LEFT)[0] and _cell(ep.frame()) == (0, 0)  # the wall stops it
    assert not ep.step(DOWN)[0] and _cell(ep.frame()) == (0, 0)
    ep.step(RIGHT)
    ep.step(UP)
    assert ep.step(UP)[0] and _cell(ep.frame()) == (1, 2)
    assert ep.time == pytest.approx(5 * 0.2)


@pytest.mark.parametrize("start", [(0, 0), (8, 0), (2, 5), (7, 6)])
def test_optimal_expert_takes_exactly_the_manhattan_distance(start):
    for seed in range(5):
        w = make_world("grid", {"expert": "optimal", "expert_seed": seed})
        placement = type(w.evaluation_placements()[0])(points=((start[0] + .5, start[1] + .5),))
        demo = demonstrate(w, 0, placement, np.random.default_rng(0), noise=0.0, tail=0)
        assert demo.success
        assert len(demo.frames) - 1 == abs(start[0] - 4) + abs(start[1] - 6)


def test_optimal_expert_follows_more_than_one_optimal_policy():
    paths = set()
    for seed in range(10):
        w = make_world("grid", {"expert_seed": seed})
        placement = w.evaluation_placements()[0]  # (0, 0): 4 right and 6 up in some order
        demo = demonstrate(w, 0, placement, np.random.default_rng(0), noise=0.0, tail=0)
        paths.add(tuple(_cell(f) for f in demo.frames))
    assert len(paths) > 3


def test_detour_expert_is_suboptimal_but_reaches_the_goal():
    extra, wrong = [], 0
    for seed in range(20):
        w = make_world("grid", {"expert": "detour", "detour": 0.3, "expert_seed": seed})
        placement = w.evaluation_placements()[0]
        demo = demonstrate(w, 0, placement, np.random.default_rng(0), noise=0.0, tail=0,
                           steps=200)
        assert demo.success
        cells = [_cell(f) for f in demo.frames]
        d = [abs(x - 4) + abs(y - 6) for x, y in cells]
        wrong += sum(b > a for a, b in zip(d, d[1:]))
        extra.append(len(cells) - 1 - d[0])
    assert wrong > 0 and np.mean(extra) > 2  # every detour move costs two


def test_random_expert_uses_every_move():
    w = make_world("grid", {"expert": "random"})
    seen = set()
    frame = {"agent": np.array([4.5, 3.5])}
    phase = 0
    for _ in range(200):
        a, phase = w.expert_action(0, frame, phase)
        seen.add(a)
    assert seen == {UP, DOWN, LEFT, RIGHT}


@pytest.mark.parametrize("params, key", [
    ({"width": 1}, "width"),
    ({"expert": "clever"}, "expert"),
    ({"goals": {"top": [9, 0]}}, "goals.top"),
    ({"goals": {"a": [1, 1], "b": [1, 1]}}, "goals.b"),
    ({"goals": {"a": [1.5, 1]}}, "goals.a"),
    ({"detour": 2.0}, "detour"),
])
def test_bad_parameters_name_the_key(params, key):
    with pytest.raises(ReproError) as info:
        make_world("grid", params)
    assert info.value.key == key


def test_bad_parameter_in_a_protocol_is_one_line_with_exit_2(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("name: p\nworld:\n  name: grid\n  params:\n    goals: {top: [4, 9]}\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 2
    out = result.output.strip()
    assert "\n" not in out and "world.params.goals.top" in out and "outside" in out, out


def test_demonstrate_writes_a_readable_file(tmp_path):
    out = tmp_path / "top.jsonl"
    result = CliRunner().invoke(main, ["demonstrate", "grid", "top", "--out", str(out),
                                       "--json", "--set", "expert=optimal"])
    assert result.exit_code == 0, result.output
    info = json.loads(result.output)
    assert info == {"world": "grid", "behavior": "top", "success_rate": 1.0, "n": 60}
    demos = read_demos(out, world="grid", behaviors=["top", "left", "right"], period=0.2)
    assert len(demos) == 60
    first = demos[0]
    assert _cell(first.frames[0]) == (0, 0) and _cell(first.frames[-1]) == (4, 6)


@pytest.mark.slow
def test_draws_a_png_and_a_gif(tmp_path):
    from repro.worlds.render import rgb_array, save_gif

    w = make_world("grid")
    img = rgb_array(w, {"agent": np.array([2.5, 1.5])})
    assert img.shape == (336, 480, 3) and len(np.unique(img.reshape(-1, 3), axis=0)) > 4
    near = type(w.evaluation_placements()[0])(points=((4.5, 5.5),))  # one move below the goal
    demo = demonstrate(w, 0, near, np.random.default_rng(0), noise=0.0)
    assert len(demo.frames) == 1 + 1 + 3  # start, the move, the observer's 3 tail periods
    save_gif(w, demo, tmp_path / "d.gif")
    assert (tmp_path / "d.gif").read_bytes()[:6] == b"GIF89a"


def test_gymnasium_check_env_passes_on_grid_v0():
    gymnasium = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    import repro.envs  # noqa: F401  (registers the environments)

    for observation in ("state", "behavior", "positions"):
        env = gymnasium.make("repro/Grid-v0", observation=observation)
        check_env(env.unwrapped, skip_render_check=True)
    env = gymnasium.make("repro/Grid-v0", behavior="left")
    obs, _ = env.reset(seed=3)
    # the state observation is the agent's cell centre; reaching the goal pays 1 and ends
    x, y = int(obs[0]), int(obs[1])
    moves = [LEFT] * x + ([UP] * (3 - y) if y < 3 else [DOWN] * (y - 3))
    total, terminated = 0.0, False
    for a in moves:
        obs, r, terminated, truncated, _ = env.step(a)
        total += r
    assert terminated and total == 1.0
