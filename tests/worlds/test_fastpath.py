"""The pymunk fast paths change speed only: a trial run with them on and off (REPRO_FAST, in
fresh processes) gives the same bytes; a failing probe warns once and falls back."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pymunk
import pytest
from support.tinyprotocols import tiny_soccer

from repro.worlds import fastpath, make_world

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

ROOT = Path(__file__).resolve().parents[2]

TINY_TABLETOP = """\
name: tiny-tabletop
world: {name: tabletop}
behaviors: [red_to_magenta, blue_to_cyan]
conditions:
  self: [{learn: 3}]
  observation: [{observe: 1}, {learn: 2}]
evaluation: {placements: 6, demonstrations: 1, steps: 30}
learner: {episode_steps: 30}
episodes: 6
seeds: 1
"""

# Runs one trial and prints whether the fast paths were in use, then a digest of every byte
# the trial returned (metrics and traces as their repr, model arrays as raw bytes).
TRIAL = textwrap.dedent("""\
    import hashlib, sys
    from repro.pipeline.protocol import load_protocol
    from repro.pipeline.trial import run_trial
    from repro.worlds import fastpath, make_world
    proto = load_protocol(sys.argv[1])
    world = make_world(proto.world.name)
    ep = world.new_episode(world.evaluation_placements()[0])
    print(fastpath.is_fast(ep._views[0]), ep._stepper != ep.space.step)
    res = run_trial(proto, "observation", 0)
    h = hashlib.sha256()
    h.update(repr((res.metrics, res.traces, res.diagnostics)).encode())
    for k in sorted(res.models):
        h.update(k.encode()); h.update(res.models[k].tobytes())
    print(h.hexdigest(), len(res.metrics))
""")


def _run(protocol: Path, fast: str) -> list[str]:
    env = dict(os.environ, REPRO_FAST=fast, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", TRIAL, str(protocol)], env=env, cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "probe failed" not in out.stderr
    return out.stdout.split("\n")


@pytest.mark.parametrize("text", [tiny_soccer(episodes=6, seeds=1), TINY_TABLETOP],
                         ids=["soccer", "tabletop"])
def test_trial_same_bytes_with_fast_paths_on_and_off(tmp_path, text):
    path = tmp_path / "tiny.yaml"
    path.write_text(text)
    on, off = _run(path, "1"), _run(path, "0")
    assert on[0] == "True True"  # this pymunk passes both probes: the fast paths really ran
    assert off[0] == "False False"  # and the switch really turned them off
    digest_on, rows = on[1].split()
    assert int(rows) > 0
    assert digest_on == off[1].split()[0]


def test_set_enabled_switches_new_rollouts(monkeypatch):
    monkeypatch.setattr(fastpath, "_enabled", True)
    world = make_world("soccer")
    placement = world.evaluation_placements()[7]
    fast = world.new_episode(placement)
    fastpath.set_enabled(False)
    slow = world.new_episode(placement)
    assert not fastpath.enabled()
    assert slow._stepper == slow.space.step and not fastpath.is_fast(slow._views[0])
    assert fastpath.is_fast(fast._views[0])
    for action in (2, 2, 0, 3, 1, 1):
        assert (fast.step(action, stop_on=0) == slow.step(action, stop_on=0)).all()
        a, b = fast.frame(), slow.frame()
        for key in a:
            assert a[key].tobytes() == b[key].tobytes()
            assert a[key].dtype == np.float64 and a[key].shape == (2,)


def test_failing_probe_warns_once_and_falls_back(monkeypatch):
    monkeypatch.setattr(fastpath, "_enabled", True)
    monkeypatch.setattr(fastpath, "_probes", {})
    monkeypatch.setattr(fastpath, "_POSITION_OFFSET", 72)  # the velocity, not the position
    body = pymunk.Body(1.0, 1.0)
    body.position = (0.5, -2.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        views = [fastpath.position_view(body) for _ in range(3)]
        world = make_world("soccer")
        world.new_episode(world.evaluation_placements()[0])
    messages = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    assert len(messages) == 1 and "position view" in messages[0]
    assert not any(fastpath.is_fast(v) for v in views)
    assert tuple(views[0]) == (0.5, -2.0)
    space = pymunk.Space()
    assert fastpath.stepper(space) != space.step  # the other fast path still runs


def test_position_offset_reads_the_struct():
    # Independent of the probe: the view reads what Chipmunk's own getter returns.
    space = pymunk.Space()
    body = pymunk.Body(2.0, 3.0)
    body.position, body.velocity = (0.25, 4.5), (1.0, -1.0)
    space.add(body)
    view = fastpath._view(body, fastpath._POSITION_OFFSET, 2)
    for _ in range(5):
        space.step(0.05)
        assert tuple(view) == tuple(body.position)
    assert tuple(view) == pytest.approx((0.25 + 0.25, 4.5 - 0.25), abs=1e-12)


def test_angle_view_reads_the_struct_and_falls_back_when_its_probe_fails(monkeypatch):
    space = pymunk.Space()
    body = pymunk.Body(2.0, 3.0)
    body.angle, body.angular_velocity = 0.75, -1.5
    space.add(body)
    view = fastpath._view(body, fastpath._ANGLE_OFFSET, 1)
    for _ in range(4):
        space.step(0.05)
        assert view[0] == body.angle  # what Chipmunk's own getter returns
    assert view[0] == pytest.approx(0.75 - 4 * 0.05 * 1.5, abs=1e-12)
    monkeypatch.setattr(fastpath, "_enabled", True)
    monkeypatch.setattr(fastpath, "_probes", {})
    monkeypatch.setattr(fastpath, "_ANGLE_OFFSET", fastpath._ANGLE_OFFSET + 8)  # the spin
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reading = fastpath.angle_view(body)
    assert any("angle view" in str(w.message) for w in caught)
    assert not isinstance(reading, memoryview) and reading[0] == body.angle


def test_walls_made_in_c_are_in_use_and_free_safely_in_either_order():
    # make test runs the fast path; spaces and their raw walls die in both orders (a wrong
    # order would crash the process: freeing a shape still in a freed space)
    import gc
    import random

    from repro.worlds import geometry

    rng = random.Random(3)
    kept = []
    for _ in range(60):
        space = pymunk.Space()
        walls = fastpath.static_shapes(space, [[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]],
                                       [((2.0, 0.0), (2.0, 1.0), 0.1)], 0.5, 0.5)
        assert walls is not None and len(walls) == 2
        kept.append([space, walls])
    for pair in kept:
        if rng.random() < 0.5:
            pair.reverse()  # the walls' list first: dropped before the space
    while kept:
        pair = kept.pop(rng.randrange(len(kept)))
        del pair[0]
        gc.collect()
        del pair[0]
    gc.collect()
    # and a world built with them steps as one built through pymunk (the episode tests
    # compare whole rollouts; this is the plain scene)
    a, b = pymunk.Space(), pymunk.Space()
    keep = geometry.static_walls(a, boxes=[((1.0, -1.0), (1.5, 1.0))], segments=[((-1.0, -2.0),
                                 (-1.0, 2.0), 0.05)], elasticity=0.5, friction=0.3)
    fastpath.set_enabled(False)
    try:
        plain = geometry.static_walls(b, boxes=[((1.0, -1.0), (1.5, 1.0))],
                                      segments=[((-1.0, -2.0), (-1.0, 2.0), 0.05)],
                                      elasticity=0.5, friction=0.3)
    finally:
        fastpath.set_enabled(True)
    assert all(isinstance(s, pymunk.Shape) for s in plain) and len(b.shapes) == 2
    assert len(keep) == 2 and len(a.shapes) == 0  # pymunk does not list the raw ones
    bodies = []
    for space in (a, b):
        body = pymunk.Body(1.0, 0.5)
        body.position, body.velocity = (0.0, 0.3), (5.0, -0.4)
        disc = pymunk.Circle(body, 0.15)
        disc.elasticity = 0.9
        space.add(body, disc)
        bodies.append(body)
    for _ in range(300):
        a.step(0.005)
        b.step(0.005)
        assert tuple(bodies[0].position) == tuple(bodies[1].position)
    assert bodies[0].velocity.x != 5.0
