"""The tabletop world: physics, actions, state variables, goals, starts, observer, expert."""

import ast
import dataclasses
import inspect
import math

import numpy as np
import pytest

from repro.errors import ReproError
from repro.worlds import Placement, demofile, make_world
from repro.worlds.expert import demonstrate
from repro.worlds.tabletop import (
    PULL_TO_CYAN,
    PULL_TO_MAGENTA,
    REACH_BLUE,
    REACH_RED,
    TabletopParams,
    TabletopWorld,
)

RED, BLUE = "red_box", "blue_box"
NOMINAL_RED, NOMINAL_BLUE = (1.05, 0.65), (0.5, 0.3)


@pytest.fixture(scope="module")
def world():
    return make_world("tabletop", {})


def gap(world, frame, box):
    """Palm-box gap by hand: nearest point of the square, minus the palm radius."""
    (px, py), (bx, by) = frame["palm"], frame[box]
    qx = min(max(px, bx - 0.04), bx + 0.04)
    qy = min(max(py, by - 0.04), by + 0.04)
    return math.hypot(px - qx, py - qy) - 0.04


def rollout(world, placement, actions, actor="learner"):
    ep = world.new_episode(placement, actor)
    frames, flags = [ep.frame()], []
    for a in actions:
        flags.append(ep.step(a))
        frames.append(ep.frame())
    return ep, frames, flags


# ---- interface and parameters ------------------------------------------------------------


def test_interface_names_and_orders(world):
    assert world.name == "tabletop"
    assert world.frame_keys == ("palm", "red_box", "blue_box")
    assert [v.name for v in world.variables] == ["d_red", "d_blue", "d_magenta", "d_cyan"]
    assert all((v.low, v.high, v.bins) == (0.0, 1.45, 30) for v in world.variables)
    assert [(b.name, b.variables) for b in world.behaviors] == [
        ("red_to_magenta", ("d_red", "d_magenta")),
        ("red_to_cyan", ("d_red", "d_cyan")),
        ("blue_to_magenta", ("d_blue", "d_magenta")),
        ("blue_to_cyan", ("d_blue", "d_cyan")),
    ]
    assert world.actions == ("reach_red", "reach_blue", "pull_to_magenta", "pull_to_cyan")
    assert (world.control_period, world.episode_steps) == (0.2, 60)
    assert world.params.control_period / world.params.substeps <= 1 / 30


def test_every_param_has_a_one_line_doc():
    tree = ast.parse(inspect.getsource(TabletopParams))
    body = tree.body[0].body
    documented = {
        a.target.id
        for a, b in zip(body[:-1], body[1:], strict=True)
        if isinstance(a, ast.AnnAssign) and isinstance(b, ast.Expr)
    }
    assert documented == {f.name for f in dataclasses.fields(TabletopParams)}


def test_overrides_and_bad_params():
    w = make_world("tabletop", {"palm_speed": 0.2, "red_box": [1.0, 0.6]})
    assert w.params.palm_speed == 0.2 and w.params.red_box == (1.0, 0.6)
    with pytest.raises(ReproError):
        make_world("tabletop", {"no_such_field": 1})
    with pytest.raises(ReproError, match="substeps"):
        TabletopWorld(TabletopParams(substeps=5))  # 0.04 s > 1/30 s
    with pytest.raises(ReproError, match="palm_radius"):
        TabletopParams(palm_radius=0)


# ---- state variables and goals against hand geometry -------------------------------------


def test_state_vars_by_hand(world):
    f = {"palm": np.array([0.2, 0.06]), RED: np.array(NOMINAL_RED), BLUE: np.array(NOMINAL_BLUE)}
    expected = [
        math.hypot(1.01 - 0.2, 0.61 - 0.06),  # red's lower-left corner
        math.hypot(0.46 - 0.2, 0.26 - 0.06),  # blue's lower-left corner
        math.hypot(0.15 - 0.2, 0.65 - 0.06),
        math.hypot(0.75 - 0.2, 0.45 - 0.06),
    ]
    np.testing.assert_allclose(world.state_vars(f), expected, rtol=0, atol=1e-12)
    # Facing a side: distance to the face; inside the box: 0.
    f = {"palm": np.array([0.5, 0.2]), RED: np.array([0.5, 0.2]), BLUE: np.array(NOMINAL_BLUE)}
    d = world.state_vars(f)
    assert d[0] == 0.0 and d[1] == pytest.approx(0.06, abs=1e-12)
    assert d.shape == (4,) and d.dtype == float


def test_goals_by_hand(world):
    def g(red, blue):
        return world.goals({"palm": np.zeros(2), RED: np.array(red), BLUE: np.array(blue)})

    assert g(NOMINAL_RED, NOMINAL_BLUE).tolist() == [False] * 4
    assert g((0.15, 0.65), (0.75, 0.45)).tolist() == [True, False, False, True]
    assert g((0.75, 0.45), (0.15, 0.65)).tolist() == [False, True, True, False]
    assert g((0.25, 0.55), NOMINAL_BLUE).tolist() == [True, False, False, False]  # corner in
    assert g((0.2501, 0.65), NOMINAL_BLUE).tolist() == [False] * 4  # just out
    assert g(NOMINAL_RED, NOMINAL_BLUE).dtype == bool


# ---- physics -----------------------------------------------------------------------------


def test_pushed_box_slides_to_a_stop(world):
    ep = world.new_episode(Placement(((0.2, 0.06), NOMINAL_RED, NOMINAL_BLUE)))
    blue = ep._boxes[1]
    v0 = 0.3
    blue.velocity = (v0, 0.0)  # a push
    x0 = blue.position.x
    for _ in range(5):
        ep.step(None)
    assert abs(blue.velocity.x) < 1e-9 and abs(blue.velocity.y) < 1e-9
    slid = blue.position.x - x0
    p = world.params
    # Braked at mu g: pymunk moves a body with the velocity of the step before, so the slide
    # is the sum of v0 - k mu g dt over steps k (0.0169 m here; the continuous v0^2 / 2 mu g
    # is 0.0115 m).
    dt, a = p.control_period / p.substeps, p.floor_mu * 9.81
    expected = sum(max(v0 - k * a * dt, 0.0) * dt for k in range(100))
    assert slid == pytest.approx(expected, rel=0.01)
    assert abs(blue.position.y - 0.3) < 1e-9
    after = ep.frame()[BLUE]
    for _ in range(5):
        ep.step(None)
    np.testing.assert_array_equal(ep.frame()[BLUE], after)  # and stays put


def test_palm_push_moves_box_and_it_stops(world):
    # The palm heads for cyan straight through the blue box (not touching at the start: no
    # grasp), pushes it, then stands still: the box stops within a few millimetres.
    ep = world.new_episode(Placement(((0.39, 0.45), NOMINAL_RED, (0.5, 0.45))))
    ep.step(PULL_TO_CYAN)
    assert ep.grasped is None
    pushed = ep.frame()[BLUE][0]
    assert pushed > 0.5 + 0.01
    ep.step(None)
    ep.step(None)
    stopped = ep.frame()[BLUE][0]
    assert 0 <= stopped - pushed < 0.02
    ep.step(None)
    assert ep.frame()[BLUE][0] == stopped


def test_grasped_box_follows_palm_until_released(world):
    ep = world.new_episode(Placement(((0.5, 0.218), NOMINAL_RED, NOMINAL_BLUE)))
    f = ep.frame()
    assert gap(world, f, BLUE) <= world.params.touch_tol
    offset = f["palm"] - f[BLUE]
    ep.step(PULL_TO_MAGENTA)
    assert ep.grasped == BLUE
    assert not ep._grasp[1].collide_bodies  # a joint through which they do not collide
    for a in (PULL_TO_MAGENTA, PULL_TO_MAGENTA, PULL_TO_CYAN, None, PULL_TO_CYAN, None):
        ep.step(a)
        f = ep.frame()
        np.testing.assert_allclose(f["palm"] - f[BLUE], offset, atol=2e-3)
        assert ep.grasped == BLUE
    moved_to = f[BLUE].copy()
    assert np.hypot(*(moved_to - NOMINAL_BLUE)) > 0.05
    ep.step(REACH_RED)  # releases
    assert ep.grasped is None
    for _ in range(3):
        ep.step(REACH_RED)
    f = ep.frame()
    assert np.hypot(*(f["palm"] - moved_to)) > 0.15  # the palm left ...
    np.testing.assert_allclose(f[BLUE], moved_to, atol=5e-3)  # ... the box stayed


def test_nothing_leaves_the_table_under_random_actions(world):
    p = world.params
    rng = np.random.default_rng(7)
    for k in range(6):
        actor = ("learner", "other")[k % 2]
        ep = world.new_episode(world.random_placement(rng, actor), actor)
        bodies = [(ep._palm, p.palm_radius), (ep._idle, p.palm_radius)]
        bodies += [(b, p.box_size / 2) for b in ep._boxes]
        for _ in range(40):
            ep.step(int(rng.integers(4)))
            for body, half in bodies:
                x, y = body.position
                slack = 0.005
                assert half - slack <= x <= p.table_width - half + slack
                assert half - slack <= y <= p.table_depth - half + slack


def test_deterministic_bit_for_bit(world):
    rng = np.random.default_rng(3)
    placement = world.random_placement(rng, "learner")
    actions = [int(a) for a in rng.integers(4, size=30)] + [None, 2, 3]
    _, fa, ga = rollout(world, placement, actions)
    _, fb, gb = rollout(world, placement, actions)
    for a, b in zip(fa, fb, strict=True):
        for k in world.frame_keys:
            assert a[k].tobytes() == b[k].tobytes()
    assert np.array_equal(np.array(ga), np.array(gb))


def test_goal_check_skipping_changes_nothing(world):
    # A bound so large that every box is watched at every physics step gives the same flags,
    # the same early stops and the same frames as the default.
    always = make_world("tabletop", {"box_speed_bound": 100.0})
    rng = np.random.default_rng(21)
    for k in range(8):
        actor = ("learner", "other")[k % 2]
        placement = world.random_placement(rng, actor)
        actions = [int(a) for a in rng.integers(4, size=40)]
        stop = k % 4
        a, b = world.new_episode(placement, actor), always.new_episode(placement, actor)
        for act in actions:
            assert np.array_equal(a.step(act, stop_on=stop), b.step(act, stop_on=stop))
            assert a.time == b.time
            fa, fb = a.frame(), b.frame()
            assert all(np.array_equal(fa[key], fb[key]) for key in world.frame_keys)
    for b in range(4):  # and where goals are reached
        for q in world.evaluation_placements("learner")[::20]:
            da = demonstrate(world, b, q, np.random.default_rng(b), actor="learner")
            db = demonstrate(always, b, q, np.random.default_rng(b), actor="learner")
            assert da.success and (da.success, da.times) == (db.success, db.times)
            for fa, fb in zip(da.frames, db.frames, strict=True):
                assert all(np.array_equal(fa[key], fb[key]) for key in world.frame_keys)


def test_frame_reads_the_space_even_when_stepped_outside(world):
    # benchmarks/bench_world.py steps an episode's space between macro-steps.
    ep = world.new_episode(Placement(((0.5, 0.218), NOMINAL_RED, NOMINAL_BLUE)))
    ep.step(PULL_TO_CYAN)
    for _ in range(6):
        ep.space.step(ep.dt)
    assert tuple(ep.frame()[BLUE]) == tuple(ep._boxes[1].position)
    ep.step(PULL_TO_CYAN)  # and the next period starts from there


# ---- actions -----------------------------------------------------------------------------


@pytest.mark.parametrize("actor", ["learner", "other"])
def test_reach_red_goes_around_blue_to_contact(world, actor):
    y = 0.06 if actor == "learner" else 0.74
    start = (0.2, y) if actor == "learner" else (0.3, 0.2)
    if actor == "other":  # from below-left of blue too, to show the detour is general
        start = (0.35, 0.12)
    ep = world.new_episode(Placement((start, NOMINAL_RED, NOMINAL_BLUE)), actor)
    d = [world.state_vars(ep.frame())[0]]
    for _ in range(25):
        ep.step(REACH_RED)
        d.append(world.state_vars(ep.frame())[0])
    f = ep.frame()
    assert gap(world, f, RED) <= world.params.touch_tol  # contact
    assert gap(world, f, RED) >= -0.003  # not pressed into it
    assert all(b <= a + 1e-6 for a, b in zip(d[:-1], d[1:], strict=True))  # never farther
    np.testing.assert_array_equal(f[BLUE], NOMINAL_BLUE)  # went around, blue untouched
    np.testing.assert_allclose(f[RED], NOMINAL_RED, atol=1e-3)  # stopped on contact


def test_straight_line_would_have_hit_blue(world):
    # Makes the detour test above meaningful: the segment from (0.2, 0.06) to the red box's
    # contact point crosses the blue box grown by the palm radius.
    from repro.worlds.tabletop_geometry import hits

    assert hits(0.2, 0.06, 1.01 - 0.028, 0.61 - 0.028, 0.5, 0.3, 0.08)


def test_reach_blue_stops_on_contact(world):
    ep = world.new_episode(Placement(((1.0, 0.13), NOMINAL_RED, NOMINAL_BLUE)))
    for _ in range(15):
        ep.step(REACH_BLUE)
    f = ep.frame()
    assert -0.003 <= gap(world, f, BLUE) <= world.params.touch_tol
    np.testing.assert_allclose(f[BLUE], NOMINAL_BLUE, atol=1e-3)


def test_pull_to_cyan_brings_grasped_box_into_cyan(world):
    ep = world.new_episode(Placement(((0.45, 0.218), NOMINAL_RED, NOMINAL_BLUE)))
    hit = False
    for _ in range(15):
        hit = ep.step(PULL_TO_CYAN)[3]
        if hit:
            break
    assert hit and ep.grasped == BLUE
    assert world.goals(ep.frame()).tolist() == [False, False, False, True]


def test_pull_to_magenta_brings_red_there_and_stop_on_ends_early(world):
    ep = world.new_episode(Placement(((1.05, 0.735), NOMINAL_RED, NOMINAL_BLUE)), "other")
    for _ in range(30):
        flags = ep.step(PULL_TO_MAGENTA, stop_on=0)
        if flags[0]:
            break
    assert flags[0] and ep.grasped == RED
    assert world.goals(ep.frame())[0]  # stopped at the step where the goal held
    periods = ep.time / world.control_period
    assert abs(periods - round(periods)) > 1e-6  # inside a period


def test_pull_with_nothing_touched_moves_palm_toward_area(world):
    ep = world.new_episode(Placement(((1.0, 0.13), NOMINAL_RED, NOMINAL_BLUE)))
    d0 = world.state_vars(ep.frame())[2]
    for _ in range(3):
        ep.step(PULL_TO_MAGENTA)
    f = ep.frame()
    assert ep.grasped is None
    assert world.state_vars(f)[2] < d0 - 0.15  # 0.6 s at 0.3 m/s
    np.testing.assert_array_equal(f[RED], NOMINAL_RED)
    np.testing.assert_array_equal(f[BLUE], NOMINAL_BLUE)


def test_none_stands_still_and_keeps_grasp(world):
    ep = world.new_episode(Placement(((0.5, 0.218), NOMINAL_RED, NOMINAL_BLUE)))
    ep.step(PULL_TO_CYAN)
    ep.step(None)
    before = ep.frame()
    ep.step(None)
    after = ep.frame()
    assert ep.grasped == BLUE
    np.testing.assert_allclose(after["palm"], before["palm"], atol=1e-3)


# ---- starts ------------------------------------------------------------------------------


@pytest.mark.parametrize("actor", ["learner", "other"])
def test_evaluation_placements(world, actor):
    pl = world.evaluation_placements(actor)
    assert len(pl) == 81
    assert pl == world.evaluation_placements(actor)  # fixed order
    p = world.params
    for q in pl:
        palm, red, blue = q.points
        frame = {"palm": np.array(palm), RED: np.array(red), BLUE: np.array(blue)}
        assert not world.goals(frame).any()  # no box starts in an area
        assert gap(world, frame, RED) >= p.start_clearance - 1e-9
        assert gap(world, frame, BLUE) >= p.start_clearance - 1e-9
        half = p.table_depth / 2
        assert (palm[1] < half) == (actor == "learner")
    boxes = {(q.points[1], q.points[2]) for q in pl}
    assert len(boxes) == 9
    palms = sorted({q.points[0] for q in pl})
    if actor == "learner":
        assert palms == sorted((x, y) for x in (0.2, 0.6, 1.0) for y in (0.06, 0.13, 0.2))
    else:  # mirrored, except near the red box where palms are moved clear of it
        assert (0.2, 0.8 - 0.06) in palms and (0.6, 0.8 - 0.2) in palms


@pytest.mark.parametrize("actor", ["learner", "other"])
def test_random_placements(world, actor):
    p = world.params
    a = [world.random_placement(np.random.default_rng(11), actor) for _ in range(2)]
    assert a[0] == a[1]
    rng = np.random.default_rng(12)
    for _ in range(200):
        palm, red, blue = world.random_placement(rng, actor).points
        assert max(abs(red[0] - 1.05), abs(red[1] - 0.65)) <= p.start_jitter
        assert max(abs(blue[0] - 0.5), abs(blue[1] - 0.3)) <= p.start_jitter
        frame = {"palm": np.array(palm), RED: np.array(red), BLUE: np.array(blue)}
        assert min(gap(world, frame, RED), gap(world, frame, BLUE)) >= p.start_clearance
        assert (palm[1] <= p.table_depth / 2) == (actor == "learner")
        assert p.palm_radius <= palm[0] <= p.table_width - p.palm_radius


def test_idle_palm_rests_at_its_edge(world):
    for actor, rest in (("learner", (0.6, 0.76)), ("other", (0.6, 0.04))):
        ep = world.new_episode(world.evaluation_placements(actor)[0], actor)
        for _ in range(3):
            ep.step(REACH_BLUE)
        np.testing.assert_allclose(tuple(ep._idle.position), rest, atol=1e-6)


# ---- observer ----------------------------------------------------------------------------


def test_observe_adds_gaussian_noise_on_every_point(world):
    frame = {"palm": np.array([0.6, 0.7]), RED: np.array(NOMINAL_RED), BLUE: np.array([0.5, 0.3])}
    a = world.observe(frame, np.random.default_rng(5))
    b = world.observe(frame, np.random.default_rng(5))
    assert all(np.array_equal(a[k], b[k]) for k in world.frame_keys)
    rng = np.random.default_rng(6)
    err = np.array(
        [[world.observe(frame, rng)[k] - frame[k] for k in world.frame_keys] for _ in range(2000)]
    )
    assert np.all(np.abs(err.mean(axis=0)) < 0.001)
    np.testing.assert_allclose(err.std(axis=0), world.params.observe_sigma, rtol=0.1)
    np.testing.assert_array_equal(frame["palm"], [0.6, 0.7])  # input untouched


# ---- expert and demonstrations -----------------------------------------------------------


@pytest.fixture(scope="module")
def expert_runs(world):
    """Every behavior from all 81 placements, both seats, execution noise 0.1."""
    out = {}
    for actor in ("learner", "other"):
        for b in range(4):
            rng = np.random.default_rng(100 + b)
            out[actor, b] = [
                demonstrate(world, b, q, rng, actor=actor, tail=0)
                for q in world.evaluation_placements(actor)
            ]
    return out


@pytest.mark.parametrize("actor", ["learner", "other"])
@pytest.mark.parametrize("b", range(4))
def test_expert_succeeds_from_90_percent(world, expert_runs, actor, b):
    demos = expert_runs[actor, b]
    rate = np.mean([d.success for d in demos])
    assert rate >= 0.9, f"{world.behaviors[b].name} from {actor}: {rate:.2f}"
    assert all(len(d.frames) - 1 <= world.episode_steps for d in demos)


def test_red_behaviors_take_the_learner_clearly_longer(expert_runs):
    def mean_steps(b):
        return np.mean([len(d.frames) - 1 for d in expert_runs["learner", b] if d.success])

    red = [mean_steps(0), mean_steps(1)]
    blue = [mean_steps(2), mean_steps(3)]
    assert min(red) > max(blue)
    assert np.mean(red) > 1.5 * np.mean(blue)


def test_expert_phase_follows_contact(world):
    f = {"palm": np.array([0.5, 0.218]), RED: np.array(NOMINAL_RED), BLUE: np.array(NOMINAL_BLUE)}
    assert world.expert_action(3, f, 0) == (PULL_TO_CYAN, 1)
    assert world.expert_action(2, f, 0) == (PULL_TO_MAGENTA, 1)
    assert world.expert_action(0, f, 0) == (REACH_RED, 0)
    f["palm"] = np.array([0.5, 0.1])
    assert world.expert_action(3, f, 1) == (REACH_BLUE, 0)  # lost contact: reach again


def test_demofile_round_trip_byte_identical(world, tmp_path):
    rng = np.random.default_rng(9)
    placement = world.evaluation_placements("other")[13]
    demos = [demonstrate(world, b, placement, rng) for b in range(4)]
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    demofile.write(a, demos)
    demofile.write(b, demos)
    assert a.read_bytes() == b.read_bytes()
    back = demofile.read(a, world="tabletop", behaviors=[x.name for x in world.behaviors])
    assert len(back) == 4
    for d, r in zip(demos, back, strict=True):
        assert (r.world, r.label) == ("tabletop", d.label)
        assert r.times == pytest.approx(d.times, abs=1e-9)
        for fd, fr in zip(d.frames, r.frames, strict=True):
            for k in world.frame_keys:
                np.testing.assert_array_equal(fd[k], fr[k])


def test_draw_smoke(world, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ep = world.new_episode(world.evaluation_placements()[0])
    from repro.worlds.render import draw_world

    assert draw_world(ax, world, ep.frame(), actor="learner") is ax
    assert len(ax.patches) == 7  # table, 2 areas, 2 boxes, 2 palms (the idle one at rest)
    fig.savefig(tmp_path / "t.png")
    plt.close(fig)
