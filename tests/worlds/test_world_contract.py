"""The world contract (repro/worlds/base.py), checked over every registered world: soccer,
tabletop, the test grid world (tests/gridworld_world.py) and any world registered later.

Each check holds by the contract's words and fails for a world that breaks them: a parameter
that is not validated, a placement or frame outside the world's extent, a drive faster than
its top speed, a picture that leaves out a body, a rollout that is not deterministic."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
import support.gridworld_world  # noqa: F401 - registers the test world "testgrid"
from matplotlib.figure import Figure

from repro.errors import ReproError
from repro.worlds import WORLDS, make_world, params
from repro.worlds.base import Command, Placement, Shape
from repro.worlds.render import draw_world

NAMES = WORLDS.names()


def inside(xy, bounds, slack=1e-9) -> bool:
    (x0, x1), (y0, y1) = bounds
    return x0 - slack <= float(xy[0]) <= x1 + slack and y0 - slack <= float(xy[1]) <= y1 + slack


@pytest.fixture(scope="module", params=NAMES)
def world(request):
    return make_world(request.param)


def test_the_registry_lists_the_three_worlds_and_builds_each_under_its_name():
    assert {"soccer", "tabletop", "grid"} <= set(NAMES)
    for name in NAMES:
        assert make_world(name).name == name
        assert WORLDS.member(name).help  # the CLI lists it with a line of help
    with pytest.raises(ReproError, match=r"unknown world 'nowhere' \(known: soccer, tabletop"):
        make_world("nowhere")


def test_the_names_fit_together(world):
    var_names = [v.name for v in world.variables]
    assert world.frame_keys and world.actions and world.behaviors
    assert len(set(var_names)) == len(var_names)
    for v in world.variables:
        assert v.low < v.high and v.bins >= 1
    for b in world.behaviors:
        assert b.variables and set(b.variables) <= set(var_names)
    assert world.control_period > 0 and world.episode_steps >= 1
    assert isinstance(world.grasps, bool)
    assert world.top_speed > 0


def test_every_parameter_is_validated_and_blamed_by_its_name(world):
    defaults = world.Params()
    assert dataclasses.is_dataclass(defaults) and defaults == world.params
    for f in dataclasses.fields(defaults):
        with pytest.raises(ReproError) as err:
            make_world(world.name, {f.name: "not a value"})
        assert err.value.key == f.name, f.name
    with pytest.raises(ReproError, match="unknown parameter"):
        make_world(world.name, {"no_such_parameter": 1})
    with pytest.raises(dataclasses.FrozenInstanceError):
        defaults.__setattr__(dataclasses.fields(defaults)[0].name, 0)


@pytest.mark.parametrize("actor", ["learner", "other"])
def test_placements_are_fixed_and_inside_the_extent(world, actor):
    first, again = world.evaluation_placements(actor), world.evaluation_placements(actor)
    assert first and first == again
    n = len(world.frame_keys)
    drawn = [world.random_placement(np.random.default_rng(7), actor) for _ in range(2)]
    assert drawn[0] == drawn[1]
    for p in [*first, *drawn]:
        assert isinstance(p, Placement) and len(p.points) == n
        assert all(inside(xy, world.extent()) and inside(xy, world.view()) for xy in p.points)
    with pytest.raises(ValueError):
        world.evaluation_placements("referee")


def rollout(world, placement, actor, periods):
    """Frames and latched goal flags of ``periods`` control periods of the scripted expert
    for behavior 0 (its actions, noise-free)."""
    ep = world.new_episode(placement, actor)
    frames, flags, phase = [ep.frame()], [], 0
    t0 = ep.time
    for _ in range(periods):
        action, phase = world.expert_action(0, frames[-1], phase)
        assert 0 <= action < len(world.actions)
        flags.append(ep.step(action))
        frames.append(ep.frame())
    return frames, flags, ep.time - t0


@pytest.mark.parametrize("actor", ["learner", "other"])
def test_episodes_are_deterministic_and_stay_in_the_extent(world, actor):
    placement = world.evaluation_placements(actor)[0]
    frames, flags, elapsed = rollout(world, placement, actor, 5)
    again, flags2, _ = rollout(world, placement, actor, 5)
    assert elapsed == pytest.approx(5 * world.control_period)
    for f, g in zip(frames, again, strict=True):
        assert list(f) == list(world.frame_keys)
        for k in world.frame_keys:
            assert np.asarray(f[k]).shape == (2,)
            assert np.array_equal(f[k], g[k])
            assert inside(f[k], world.extent())
        x = world.state_vars(f)
        assert x.shape == (len(world.variables),)
        lows = np.array([v.low for v in world.variables])
        highs = np.array([v.high for v in world.variables])
        assert np.all(x >= lows - 1e-9) and np.all(x <= highs + 1e-9)
        goals = world.goals(f)
        assert goals.dtype == bool and goals.shape == (len(world.behaviors),)
    for a, b in zip(flags, flags2, strict=True):
        assert a.dtype == bool and a.shape == (len(world.behaviors),)
        assert np.array_equal(a, b)


def test_the_observer_keeps_the_keys_and_follows_its_generator(world):
    frame = world.new_episode(world.evaluation_placements()[0]).frame()
    a = world.observe(frame, np.random.default_rng(3))
    b = world.observe(frame, np.random.default_rng(3))
    assert list(a) == list(world.frame_keys)
    for k in world.frame_keys:
        assert np.array_equal(a[k], b[k])


def test_no_drive_outruns_the_top_speed(world):
    """A drive command far above the top speed moves the actor at most ``top_speed`` per
    second, and (after a period to accelerate) at least half of it."""
    placement = world.evaluation_placements()[0]
    ep = world.new_episode(placement)
    key = world.frame_keys[0]
    (x0, x1), (y0, y1) = world.extent()
    centre = ((x0 + x1) / 2, (y0 + y1) / 2)
    start = np.asarray(ep.frame()[key], dtype=float)
    d = np.subtract(centre, start)
    d = d / (np.linalg.norm(d) or 1.0)
    steps = []
    for _ in range(3):
        before = np.asarray(ep.frame()[key], dtype=float)
        ep.step(Command(float(d[0]) * 50 * world.top_speed, float(d[1]) * 50 * world.top_speed))
        steps.append(float(np.linalg.norm(np.asarray(ep.frame()[key]) - before)))
    limit = world.top_speed * world.control_period
    assert max(steps) <= limit * 1.02 + 1e-9
    assert steps[-1] >= 0.5 * limit


def test_the_picture_shows_every_body_inside_the_view(world):
    frame = world.new_episode(world.evaluation_placements()[0]).frame()
    shapes = world.sketch(frame, "other")
    assert shapes and all(isinstance(s, Shape) for s in shapes)
    for s in shapes:
        assert s.kind in ("rect", "disc", "line")
        for colour in (s.fill, s.edge):
            assert colour is None or (len(colour) == 3 and all(0 <= c <= 255 for c in colour))
    centres = [s.xy if s.kind == "disc" else (s.xy[0] + s.size[0] / 2, s.xy[1] + s.size[1] / 2)
               for s in shapes if s.kind != "line"]
    for k in world.frame_keys:  # every point of the frame is the centre of a drawn shape
        assert any(math.dist(c, frame[k]) < 1e-9 for c in centres), k
    ax = draw_world(Figure().add_subplot(), world, frame, "other")
    (vx0, vx1), (vy0, vy1) = world.view()
    assert ax.get_xlim() == pytest.approx((vx0, vx1)) and ax.get_ylim() == pytest.approx((vy0,
                                                                                          vy1))
    assert len(ax.patches) >= len(world.frame_keys)


def test_no_code_outside_the_worlds_asks_which_world_it_holds():
    root = Path(__file__).resolve().parents[2] / "repro"
    # a world's name compared with a literal, or used as the key of a table of world facts
    asks = re.compile(r"\bworld\.name\s*(==|!=|in)\s*[\"'(\[{]|\[\s*(self\.)?world\.name\s*\]")
    offenders = [f"{p.relative_to(root)}:{i}" for p in root.rglob("*.py")
                 if "worlds" not in p.relative_to(root).parts[:1]
                 for i, line in enumerate(p.read_text().splitlines(), 1) if asks.search(line)]
    assert offenders == []


# ---- the shared validation, by hand ---------------------------------------------------------

def test_the_shared_checks_accept_what_they_promise_and_blame_the_field():
    assert params.point("p", [1, 2]) == (1.0, 2.0)
    assert params.numbers("xs", (0, 0.5)) == (0.0, 0.5)
    assert params.bounded("r", 0, 0.0, 1.0, low_inclusive=True) == 0.0
    assert params.integer("n", 3, 1, 3) == 3
    assert params.choice("c", "a", ("a", "b")) == "a"
    for call, message in (
        (lambda: params.point("p", [1, 2, 3]), "p: must be a point [x, y] (got [1.0, 2.0, 3.0])"),
        (lambda: params.numbers("xs", []), "xs: must be a non-empty list of numbers (got [])"),
        (lambda: params.finite("x", float("inf")), "x: must be a finite number (got inf)"),
        (lambda: params.finite("x", True), "x: must be a finite number (got True)"),
        (lambda: params.bounded("r", 0, 0.0, 1.0), "r: must be 0 < value <= 1 (got 0)"),
        (lambda: params.bounded("r", 1.5, 0.0, 1.0, True), "r: must be 0 <= value <= 1 (got 1.5)"),
        (lambda: params.integer("n", 2.0, 1, 3), "n: must be an integer 1..3 (got 2.0)"),
        (lambda: params.choice("c", "z", ("a", "b")), "c: must be one of a, b (got 'z')"),
    ):
        with pytest.raises(ReproError) as err:
            call()
        assert str(err.value) == message


def test_a_field_in_no_table_is_the_worlds_own_mistake():
    @dataclasses.dataclass(frozen=True)
    class P:
        a: float = 1.0
        b: int = 2

        def __post_init__(self):
            params.check_fields(self, ranges={"a": (0.0, 2.0)})

    with pytest.raises(TypeError, match=r"P\.b is in no validation table"):
        P()


def test_a_label_goes_at_its_shape_s_centre():
    assert Shape("rect", (1.0, 2.0), (2.0, 4.0), label="T").centre() == (2.0, 4.0)
    assert Shape("disc", (1.0, 2.0), (0.3, 0.3), label="O").centre() == (1.0, 2.0)
    assert Shape("line", (0.0, 0.0), (2.0, 4.0)).centre() == (1.0, 2.0)
