"""``repro play`` headless: SDL's dummy video driver and scripted events posted into pygame's real
event queue; the live recognition and the recognition animations."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402 - the optional extra play, which `make` installs

from repro.pipeline.models import load_models  # noqa: E402
from repro.play import play  # noqa: E402
from repro.studies.live import recognition_trace  # noqa: E402
from repro.studies.recognize import recognize  # noqa: E402
from repro.worlds import Command, demofile, make_world  # noqa: E402
from repro.worlds.expert import demonstrate  # noqa: E402
from repro.worlds.render import RecognitionPanel, save_panel_gif, save_panel_png  # noqa: E402

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

ROOT = Path(__file__).resolve().parents[2]
SOCCER_MODELS = ROOT / "results" / "soccer" / "models" / "observation-seed0.npz"


@pytest.fixture(autouse=True)
def headless(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")


def post(key, down=True):
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN if down else pygame.KEYUP, key=key))


class Timeline:
    """Posts the events scheduled for each period: {period: [(key, down), ...]}."""

    def __init__(self, plan):
        self.plan = plan

    def __call__(self, period, session):
        for key, down in self.plan.get(period, ()):
            post(key, down)


class Steer:
    """A scripted player with the arrow keys: toward each target in turn (8 directions),
    a target reached when ``reached(world, frame)`` holds; then Enter and Escape."""

    def __init__(self, legs, acting):
        self.legs, self.acting = list(legs), acting
        self.held: set[int] = set()
        self.switches: list[int] = []  # frame index at which each leg was reached

    def keys(self, ex, ey):
        d = math.hypot(ex, ey)
        out = set()
        if ex > 0.38 * d:
            out.add(pygame.K_RIGHT)
        if ex < -0.38 * d:
            out.add(pygame.K_LEFT)
        if ey > 0.38 * d:
            out.add(pygame.K_UP)
        if ey < -0.38 * d:
            out.add(pygame.K_DOWN)
        return out

    def __call__(self, period, session):
        if not self.legs:
            return
        w, f = session.world, session.frame
        target, reached, on_reach = self.legs[0]
        if reached(w, f):
            self.switches.append(len(session.frames) - 1)
            self.legs.pop(0)
            for k in self.held:
                post(k, down=False)
            self.held = set()
            if on_reach:
                on_reach()
            if not self.legs:
                post(pygame.K_RETURN)
                post(pygame.K_ESCAPE)
            return
        here = np.asarray(f[self.acting], float)
        want = self.keys(*(np.asarray(target(w, f), float) - here))
        for k in self.held - want:
            post(k, down=False)
        for k in want - self.held:
            post(k)
        self.held = want


def test_keys_drive_at_top_speed_and_the_file_is_the_physics(tmp_path):
    out = tmp_path / "mine.jsonl"
    w = make_world("soccer")
    expert = demonstrate(w, 1, w.evaluation_placements("other")[0], np.random.default_rng(0))
    demofile.write(out, [expert])  # the file is appended to, not replaced
    k = pygame
    plan = {0: [(k.K_RIGHT, True)], 5: [(k.K_UP, True)],
            10: [(k.K_RIGHT, False), (k.K_UP, False)], 12: [(k.K_RETURN, True),
                                                          (k.K_ESCAPE, True)]}
    kept = play("soccer", out=out, seed=1, realtime=False, script=Timeline(plan),
                log=lambda s: None)
    demos = demofile.read(out, world="soccer")
    assert len(kept) == 1 and len(demos) == 2 and demos[0].label == "approach_goal"
    mine = demos[1]
    assert mine.label is None and len(mine.frames) == 13
    assert np.allclose(mine.times, np.arange(13) * 0.2, atol=1e-9)
    # the same Commands in a rollout from the seeded placement give the same frames exactly
    placement = w.random_placement(np.random.default_rng(1), actor="other")
    ep = w.new_episode(placement, actor="other")
    s = 1 / math.hypot(1, 1)
    frames = [ep.frame()]
    for c in [Command(1.0, 0.0)] * 5 + [Command(s, s)] * 5 + [None] * 2:
        ep.step(c)
        frames.append(ep.frame())
    for a, b in zip(mine.frames, frames, strict=True):
        for key in w.frame_keys:
            assert a[key].tolist() == b[key].tolist()
    # by hand: 1 m/s for 0.2 s is 0.2 m a period once up to speed, along x, then
    # diagonally at the same speed
    p = np.array([f["demonstrator"] for f in mine.frames])
    step = np.diff(p, axis=0)
    assert np.allclose(step[1:5], [0.2, 0.0], atol=1e-6)
    assert np.allclose(step[6:10], [0.2 * s, 0.2 * s], atol=1e-6)
    assert 0.1 < step[0][0] < 0.2 and abs(step[0][1]) < 1e-9  # accelerating from rest
    assert np.all(np.abs(step[11]) < 0.01)  # standing: braked within the first period
    for f in mine.frames:  # the other robot stands as in the world
        assert f["teammate"].tolist() == mine.frames[0]["teammate"].tolist()


def test_drive_to_the_ball_then_to_the_goal_is_recognized(tmp_path):
    out = tmp_path / "ball-goal.jsonl"
    world, modules, settings = load_models(SOCCER_MODELS)
    names = [b.name for b in world.behaviors]
    goal = np.array(world.params.goal_point)
    player = Steer([
        (lambda w, f: f["ball"], lambda w, f: w.goals(f)[names.index("approach_ball")], None),
        (lambda w, f: goal, lambda w, f: w.goals(f)[names.index("approach_goal")], None),
    ], "demonstrator")
    kept = play("soccer", models=SOCCER_MODELS, out=out, seed=2, realtime=False,
                script=player, log=lambda s: None)
    assert len(kept) == 1
    demo = demofile.read(out, world="soccer")[0]
    trace = recognition_trace(modules, world, demo.frames, settings)
    at_ball, at_goal = player.switches
    assert 5 < at_ball < at_goal == len(demo.frames) - 1
    g = trace.reliabilities
    th = settings["threshold"]
    for t, performed in ((at_ball, "approach_ball"), (at_goal, "approach_goal")):
        i = trace.names.index(performed)
        # Above the threshold and at the top; not always alone there: driving to the ball is
        # also the first part of a shot, and shoot's value rises with it.
        assert g[i, t] > th and g[i, t] >= g[:, t].max(), (t, performed, g[:, t])
        tied = {trace.names[k] for k in np.flatnonzero(g[:, t] == g[:, t].max())}
        assert trace.recognized[t] in tied
    # what the window recognized live is what `repro recognize` reads off the file
    assert recognize(SOCCER_MODELS, out)[0]["period_rate"] == trace.period_rates


def test_tabletop_grasp_key_carries_the_box_to_the_goal(tmp_path):
    out = tmp_path / "table.jsonl"
    def grasp():
        post(pygame.K_SPACE)

    w0 = make_world("tabletop")
    cyan = np.array(w0.params.cyan_area)
    player = Steer([
        (lambda w, f: f["red_box"], lambda w, f: w.touching(f, "red_box"), grasp),
        # steer by the box: the palm carries it toward the area's centre
        (lambda w, f: f["palm"] + cyan - f["red_box"], lambda w, f: False, None),
    ], "palm")
    kept = play("tabletop", out=out, seed=1, behavior="red_to_cyan", realtime=False,
                script=lambda n, s: player(n, s) if n < 150 else post(pygame.K_ESCAPE),
                log=lambda s: None)
    demo = demofile.read(out, world="tabletop", behaviors=[b.name for b in w0.behaviors])[0]
    assert kept[0].success and demo.label == "red_to_cyan"
    assert w0.goals(demo.frames[-1])[1]  # the red box's centre is in the cyan area
    grasped = player.switches[0] + 2  # Space seen next period, the grasp taken at its start
    palm = np.array([f["palm"] for f in demo.frames[grasped:]])
    box = np.array([f["red_box"] for f in demo.frames[grasped:]])
    assert np.allclose(box - palm, (box - palm)[0], atol=0.01)  # held: they move as one
    assert np.linalg.norm(box[-1] - box[0]) > 0.1


def test_no_display_is_one_line_and_exit_2(tmp_path):
    env = {k: v for k, v in os.environ.items()
           if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")}
    env["PYTHONPATH"] = str(ROOT)
    r = subprocess.run([sys.executable, "-m", "repro.cli", "play", "soccer", "--out",
                        str(tmp_path / "x.jsonl")], env=env, capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "SDL_VIDEODRIVER" in lines[0] and "display" in lines[0]
    assert not (tmp_path / "x.jsonl").exists()


def test_without_pygame_one_line_says_what_to_install(tmp_path):
    code = ("import sys; sys.modules['pygame'] = None\n"
            "from repro.cli import main; main(['play', 'soccer'])")
    r = subprocess.run([sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(ROOT)},
                       capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip() == "repro: error: repro play needs pygame-ce: pip install 'repro[play]'"


def _panel(g):
    g = np.asarray(g, float)
    names = ("a", "b", "c")
    v = np.cumsum(np.ones_like(g), axis=1) / 10
    return RecognitionPanel(names=names, values=v, reliabilities=g, threshold=0.7,
                            recognized=tuple("a" if x > 0.7 else None for x in g[0]))


def test_panel_gif_has_a_picture_per_frame_and_bars_follow_reliability(tmp_path):
    from PIL import Image

    w = make_world("soccer")
    demo = demonstrate(w, 0, w.evaluation_placements("other")[0], np.random.default_rng(0),
                       steps=3, tail=0)
    assert len(demo.frames) == 4
    low = _panel([[0.5, 0.6, 0.7, 0.8], [0.5, 0.4, 0.3, 0.2], [0.5] * 4])
    save_panel_gif(w, demo, low, tmp_path / "a.gif")
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == 4
        assert im.size[0] > 600  # field (6 in at 80 dpi = 480 px) and panel beside it
    high = _panel([[0.5, 0.6, 0.7, 0.8], [0.5, 0.4, 0.3, 1.0], [0.5] * 4])
    for name, panel in (("low", low), ("high", high)):
        save_panel_png(w, demo, panel, 3, tmp_path / f"{name}.png")
    a = np.asarray(Image.open(tmp_path / "low.png").convert("RGB")).astype(int)
    b = np.asarray(Image.open(tmp_path / "high.png").convert("RGB")).astype(int)
    diff = np.argwhere(np.any(a != b, axis=2))
    assert len(diff) > 100  # module b's bar grew from 0.2 to 1.0
    assert diff[:, 1].min() > 480  # only the panel changed, never the field
    with pytest.raises(ValueError):
        save_panel_gif(w, demo, _panel([[0.5] * 3] * 3), tmp_path / "bad.gif")


def test_recognize_and_demonstrate_draw_the_recognition(tmp_path):
    from PIL import Image

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    models = ROOT / "results" / "tabletop" / "models" / "observation-seed0.npz"
    demos = tmp_path / "d.jsonl"
    r = subprocess.run([sys.executable, "-m", "repro.cli", "demonstrate", "tabletop",
                        "blue_to_cyan", "--out", str(demos), "--gif", str(tmp_path / "d.gif"),
                        "--models", str(models)],
                       env=env, capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    first = demofile.read(demos)[0]
    short = type(first)(world=first.world, label=first.label, times=first.times[:3],
                        frames=first.frames[:3], success=False)
    demofile.write(tmp_path / "short.jsonl", [short])
    r = subprocess.run([sys.executable, "-m", "repro.cli", "recognize", str(models),
                        str(tmp_path / "short.jsonl"), "--gif", str(tmp_path / "r.gif")],
                       env=env, capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    for gif, n in (("d.gif", len(first.frames)), ("r.gif", 3)):
        with Image.open(tmp_path / gif) as im:
            assert im.n_frames == n and im.size[0] > 600


class _Values:
    """A module whose value of frame t is given: the rule is checked against numbers by hand."""

    def __init__(self, name, values):
        self.name, self.values = name, np.asarray(values, float)

    def project(self, x, flags):
        return x[:, 0].astype(int)  # the frame index, put in the state variable below

    def combined_value(self, states):
        return self.values[states]


class _Frames:
    behaviors = tuple(type("B", (), {"name": n})() for n in ("a", "b", "c"))

    def __init__(self, paid=None):
        self.paid = dict(paid or {})  # frame index -> the behavior whose goal holds there

    def state_vars(self, frame):
        return np.array([frame["t"]])

    def goals(self, frame):
        out = np.zeros(3, dtype=bool)
        if frame["t"] in self.paid:
            out["abc".index(self.paid[frame["t"]])] = True
        return out


def test_recognition_trace_by_hand():
    mods = [_Values("a", [0, 1, 2, 3]), _Values("b", [0, 1, 1, 2]), _Values("c", [3, 2, 1, 0])]
    frames = [{"t": t} for t in range(4)]
    # the binned reading: each fake module's value is read of its state as it is
    tr = recognition_trace(mods, _Frames(), frames, {"beta": 0.1, "g0": 0.5, "threshold": 0.55,
                                                     "value": "binned"})
    assert np.allclose(tr.reliabilities, [[0.5, 0.6, 0.7, 0.8], [0.5, 0.6, 0.6, 0.7],
                                          [0.5, 0.4, 0.3, 0.2]])
    assert np.allclose(tr.values, [m.values for m in mods])
    # From t=1 on, a and b are above the threshold at every step: equal period rates, a tie
    # reported as a tie (never broken by the modules' order)
    assert tr.recognized == (None, "a = b", "a = b", "a = b")
    assert tr.period_rates == {"a": 1.0, "b": 1.0, "c": 0.0} and tr.answer == ("a", "b")
    # b's goal seen reached at t=2: from then on b is the answer (the default rule, rewarded);
    # c's goal at t=1 names nothing, c never being recognized
    tr = recognition_trace(mods, _Frames({1: "c", 2: "b"}), frames,
                           {"beta": 0.1, "g0": 0.5, "threshold": 0.55, "value": "binned"})
    assert tr.recognized == (None, "a = b", "b", "b") and tr.answer == ("b",)
    tr = recognition_trace(mods, _Frames({1: "c", 2: "b"}), frames,
                           {"beta": 0.1, "g0": 0.5, "threshold": 0.55, "value": "binned"},
                           answer="period_rate")
    assert tr.answer == ("a", "b")
    tr = recognition_trace(mods, _Frames(), frames, {"beta": 0.1, "g0": 0.5, "threshold": 0.7,
                                                     "value": "binned"})
    assert tr.recognized == (None, None, None, "a")  # strictly above the threshold


def test_tabletop_palm_follows_the_held_mouse_button(tmp_path):
    from repro.play.draw import View

    w = make_world("tabletop")
    target = (0.3, 0.6)
    pos = View(w).px(*target)

    def script(n, session):
        if n == 0:
            pygame.event.post(pygame.event.Event(pygame.MOUSEBUTTONDOWN, button=1, pos=pos))
        if n == 25:
            pygame.event.post(pygame.event.Event(pygame.MOUSEBUTTONUP, button=1, pos=pos))
            post(pygame.K_RETURN)
            post(pygame.K_ESCAPE)

    kept = play("tabletop", out=tmp_path / "m.jsonl", seed=3, realtime=False, script=script,
                log=lambda s: None)
    palm = np.array([f["palm"] for f in kept[0].frames])
    start = w.random_placement(np.random.default_rng(3), actor="other").points[0]
    assert np.allclose(palm[0], start)
    # 0.15 m to go from (0.15, 0.56), at most 0.3 m/s: there within the 25 periods (5 s)
    assert np.linalg.norm(palm[-1] - target) < 0.01
    speeds = np.linalg.norm(np.diff(palm, axis=0), axis=1) / w.control_period
    assert speeds.max() <= w.params.palm_speed + 1e-6


def test_a_bad_out_file_is_refused_before_the_window_opens(tmp_path):
    from repro.errors import ReproError

    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"world": "soccer", "frames": []}\n')
    with pytest.raises(ReproError, match=r"bad\.jsonl:1: frames: must be a non-empty list"):
        play("soccer", out=bad, realtime=False, script=lambda n, s: pytest.fail("opened"))
    assert bad.read_text() == '{"world": "soccer", "frames": []}\n'
    with pytest.raises(ReproError, match="no such folder"):
        play("soccer", out=tmp_path / "nope" / "x.jsonl", realtime=False)
    with pytest.raises(ReproError, match="unknown behavior 'dance'"):
        play("soccer", behavior="dance", realtime=False)


def test_the_screenshot_is_the_window_in_the_palette_colours(tmp_path):
    from repro.palette import ROBOT_COLORS, colors_for, rgb255
    from repro.play import draw

    shot = tmp_path / "shot.png"
    lines = []
    plan = {2: [(pygame.K_F12, True)], 4: [(pygame.K_ESCAPE, True)]}
    play("soccer", models=SOCCER_MODELS, seed=1, realtime=False, script=Timeline(plan),
         log=lines.append, screenshot=shot)
    assert lines == [f"screenshot in {shot}"] * 2  # on F12 and on closing
    image = pygame.image.load(str(shot))
    assert image.get_width() == draw.FIELD_PX + draw.PANEL_PX
    seen = {tuple(image.get_at((x, y)))[:3] for x in range(0, image.get_width(), 2)
            for y in range(0, image.get_height(), 2)}
    assert rgb255(ROBOT_COLORS["learner"]) in seen and rgb255(ROBOT_COLORS["other"]) in seen
    modules = [b.name for b in load_models(SOCCER_MODELS)[0].behaviors]
    for name, colour in colors_for(modules).items():  # bars and value lines: the figures' own
        assert rgb255(colour) in seen, name

