"""The world benchmark and the expert-success measure run, and report what they promise."""

from __future__ import annotations

from repro.bench.worlds import expert_success, world_benchmark


def test_world_benchmark_reports_its_keys():
    row = world_benchmark("soccer", repeats=1, placements=2, steps=10)
    for key in ("macro_step_us", "physics_us", "ratio", "rollouts_per_s"):
        assert row[key] > 0
    assert row["substeps"] == 6
    assert row["ratio"] >= 1.0  # a macro-step contains its physics


def test_expert_success_on_a_thin_sample():
    rates = expert_success("soccer", behaviors=["approach_goal", "pass"], every=50)
    assert set(rates) == {"approach_goal", "pass"}
    assert all(0.9 <= r <= 1.0 for r in rates.values())
