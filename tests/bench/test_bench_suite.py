"""repro bench: its pieces measure what they say and the report prints every figure."""

from __future__ import annotations

from repro.bench.suite import evaluation_benchmark, format_report


def test_evaluation_benchmark_reuses_every_unchanged_rollout():
    r = evaluation_benchmark("tabletop", repeats=1, placements=9)
    assert r["rollouts"] == 4 * 9  # every behavior from every placement, simulated once
    assert r["reused_s"] < r["fresh_s"]  # the second pass only checks greedy choices


def test_report_names_every_measurement():
    world = {"macro_step_us": 18.0, "physics_us": 6.0, "ratio": 3.0, "rollouts_per_s": 500,
             "evaluation_step_us": 13.5, "evaluation_ratio": 2.25}
    res = {
        "worlds": {"soccer": world, "tabletop": world},
        "evaluation": {"soccer": {"rollouts": 2520, "fresh_s": 7.0, "reused_s": 0.04,
                                  "fresh_over_reused": 175.0}},
        "planning": {"states": 1332, "actions": 4, "distinct_transitions": 10000,
                     "warm_plan_ms": 1.2, "cold_plan_ms": 4.0, "dense_vi_ms": 50.0,
                     "dense_over_warm": 41.7},
        "workers": {"trials": 6, "one_worker_s": 60.0, "2_workers_s": 32.0, "speedup": 1.88},
    }
    text = format_report(res)
    for words in ("ratio 3.00", "rollouts/s 500", "13.5 us  ratio 2.25", "2520 rollouts",
                  "dense/warm x41.7", "speed-up x1.88"):
        assert words in text, words
