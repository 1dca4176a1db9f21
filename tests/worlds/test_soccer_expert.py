"""The soccer expert (with execution noise) and its demonstration files."""

from __future__ import annotations

import numpy as np
import pytest

from repro.worlds import demofile, make_world
from repro.worlds.expert import demonstrate


@pytest.fixture(scope="module")
def world():
    return make_world("soccer")


@pytest.mark.parametrize("actor", ["other", "learner"])
def test_expert_succeeds_on_a_sample_of_placements(world, actor):
    placements = world.evaluation_placements(actor)
    sample = range(3 if actor == "other" else 5, len(placements), 9)  # 56 placements
    for b, behavior in enumerate(world.behaviors):
        wins = [
            demonstrate(world, b, placements[i], np.random.default_rng([0, b, i]),
                        actor=actor).success
            for i in sample
        ]
        assert np.mean(wins) >= 0.9, (behavior.name, np.mean(wins))


def test_demonstration_ends_at_the_goal_then_idles(world):
    pl = world.evaluation_placements("other")[40]
    demo = demonstrate(world, 4, pl, np.random.default_rng(1), tail=3)
    assert demo.success and demo.label == "pass" and demo.world == "soccer"
    goals = [bool(world.goals(f)[4]) for f in demo.frames]
    assert not goals[0] and goals[-4]  # reached on the last expert step
    assert len(demo.frames) == len(demo.times)
    assert np.all(np.diff(demo.times) > 0)


def _demos(world, seed):
    rng = np.random.default_rng(seed)
    placements = world.evaluation_placements("other")
    return [demonstrate(world, b, placements[i], rng) for b in range(5) for i in (0, 250)]


def test_demonstration_file_is_byte_identical_and_reads_back(world, tmp_path):
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    demofile.write(a, _demos(world, 7))
    demofile.write(b, _demos(world, 7))
    assert a.read_bytes() == b.read_bytes()
    back = demofile.read(a, world="soccer", behaviors=[x.name for x in world.behaviors])
    original = _demos(world, 7)
    assert len(back) == len(original) == 10
    for got, want in zip(back, original):
        assert got.label == want.label and got.world == "soccer"
        assert got.times == pytest.approx(want.times, abs=1e-9)
        for fg, fw in zip(got.frames, want.frames, strict=True):
            for k in world.frame_keys:
                assert np.array_equal(fg[k], fw[k])  # floats round-trip exactly
