"""The world benchmark and the expert-success measure run, and report what they promise."""

from __future__ import annotations

import pytest

from repro.bench.worlds import expert_record, world_benchmark


def test_world_benchmark_reports_its_keys():
    row = world_benchmark("soccer", repeats=1, placements=2, steps=10)
    for key in ("macro_step_us", "physics_us", "ratio", "rollouts_per_s", "evaluation_step_us",
                "evaluation_ratio"):
        assert row[key] > 0
    assert row["substeps"] == 6
    # one repeat: the ratio is the two times' quotient (a timing inequality would be flaky on
    # a shared machine, where a macro-step can come out cheaper than its physics)
    assert row["ratio"] == pytest.approx(row["macro_step_us"] / row["physics_us"])
    assert row["evaluation_ratio"] == pytest.approx(row["evaluation_step_us"] / row["physics_us"])
    # the floor: the same bare periods with their substeps called from C
    assert row["physics_c_us"] > 0
    assert row["ratio_c"] == pytest.approx(row["macro_step_us"] / row["physics_c_us"])
    assert row["evaluation_ratio_c"] == pytest.approx(
        row["evaluation_step_us"] / row["physics_c_us"])


def test_the_c_stepper_steps_as_the_space_does():
    # n substeps from C move a scene exactly as n calls of Space.step do
    import pymunk

    from repro.worlds import fastpath

    def scene():
        space = pymunk.Space()
        body = pymunk.Body(1.0, 1.0)
        body.position, body.velocity = (0.0, 0.0), (3.0, 0.5)
        space.add(body, pymunk.Circle(body, 0.2),
                  pymunk.Segment(space.static_body, (1.0, -5.0), (1.0, 5.0), 0.1))
        space.step(0.01)
        return space, body

    (s1, b1), (s2, b2) = scene(), scene()
    for _ in range(50):
        s1.step(0.01)
    fastpath.c_stepper(s2)(0.01, 50)
    assert b2.position == b1.position and b2.velocity == b1.velocity
    assert b1.position.x < 1.0 and b1.velocity.x < 0  # it bounced off the wall


def test_world_benchmark_times_the_evaluation_step_through_the_fallback(monkeypatch):
    # an episode without advance and state of its own: the benchmark goes through step
    from repro.worlds.tabletop import TabletopEpisode

    monkeypatch.delattr(TabletopEpisode, "advance")
    monkeypatch.delattr(TabletopEpisode, "state")
    row = world_benchmark("tabletop", repeats=1, placements=2, steps=8)
    assert row["evaluation_step_us"] > 0 and row["physics_us"] > 0


def test_expert_success_on_a_thin_sample():
    record = expert_record("soccer", behaviors=["approach_goal", "pass"], every=50)
    rates = {b: rate for b, (rate, _) in record.items()}
    assert set(rates) == {"approach_goal", "pass"}
    assert all(0.9 <= r <= 1.0 for r in rates.values())
    # a pass (reach the ball, then push it 2-4 m) takes longer than walking to the goal
    assert 1 <= record["approach_goal"][1] < record["pass"][1] <= 100
