"""The demonstration sources on the grid world, checked against the frames they were given."""

from __future__ import annotations

import numpy as np
import pytest
from support import gridworld_world as gw

from repro.pipeline.sources import RecordedSource
from repro.worlds.expert import Demonstration


def demo(label: str, cells) -> Demonstration:
    frames = tuple({"agent": np.array([x + 0.5, y + 0.5])} for x, y in cells)
    return Demonstration("grid", label, tuple(0.2 * i for i in range(len(cells))), frames, True)


def test_a_recorded_source_shows_each_file_demonstration_once_per_shuffled_cycle():
    world = gw.GridWorld()
    demos = [demo("west", [(1, 0), (0, 0)]), demo("east", [(1, 0), (2, 0), (3, 0)]),
             demo("north", [(2, 0), (2, 1)])]
    source = RecordedSource(world, demos)
    rng = np.random.default_rng(3)
    seen = [source.next(rng) for _ in range(6)]
    labels = [s.label for s in seen]
    assert sorted(labels[:3]) == sorted(labels[3:]) == ["east", "north", "west"]
    # What the observer saw is the demonstration's frames (noise 0), with the world's goals.
    by_label = {s.label: s for s in seen[:3]}
    np.testing.assert_array_equal(by_label["north"].state_vars, [[2.5, 0.5], [2.5, 1.5]])
    np.testing.assert_array_equal(by_label["north"].goals,
                                  [[False, False, False], [False, False, True]])
    assert by_label["east"].dt == world.control_period
    with pytest.raises(ValueError):
        RecordedSource(world, [])
