"""Pictures: a PNG of one frame and a GIF of a demonstration."""

from __future__ import annotations

import numpy as np
from PIL import Image

from repro.worlds import make_world, render
from repro.worlds.expert import demonstrate


def test_png_of_a_frame(tmp_path):
    world = make_world("soccer")
    ep = world.new_episode(world.evaluation_placements()[10])
    path = tmp_path / "frame.png"
    render.save_png(world, ep.frame(), path, actor="learner", title="start")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000
    with Image.open(path) as im:
        assert im.size[0] > 200 and im.size[1] > 100


def test_gif_of_a_demonstration(tmp_path):
    world = make_world("soccer")
    demo = demonstrate(world, 1, world.evaluation_placements("other")[0],
                       np.random.default_rng(0), steps=6)
    path = tmp_path / "demo.gif"
    render.save_gif(world, demo, path, fps=10)
    data = path.read_bytes()
    assert data[:6] in (b"GIF89a", b"GIF87a") and len(data) > 2000
    with Image.open(path) as im:
        assert im.n_frames == len(demo.frames)
