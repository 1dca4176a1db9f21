"""The planning benchmark runs and its sparse and dense answers agree (no timing asserted)."""

import pytest

from repro.bench.planning import planning_benchmark


@pytest.mark.slow
def test_planning_benchmark_smoke():
    out = planning_benchmark(repeats=1, transitions=2000)
    assert out["states"] == 1332 and out["actions"] == 4
    assert out["distinct_transitions"] >= 2000
    assert out["max_abs_diff"] < 1e-6
    assert len(out["sweep_us"]) == 3 and out["warm_sweeps"] <= out["cold_sweeps"]
