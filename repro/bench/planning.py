"""Planning cost of a full-size behavior module: sparse warm and cold planning against the dense
reference, and the cost of one sweep as the model grows.

The module is the size of the soccer shoot/pass modules: 3 variables x 11 bins (1331 states +
goal) and 4 actions, filled by seeded random walks whose steps are local (each action drifts one
bin along an axis, with a little noise on every axis), ending in a corner goal region.
"""

from __future__ import annotations

import time

import numpy as np

from repro.learning import BehaviorModule, Quantizer, value_iteration

BINS = 11
DRIFTS = np.array([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, 0, 1)])


class _Walker:
    """Seeded local random walks feeding one module (restart at a random cell after the goal)."""

    def __init__(self, module: BehaviorModule, seed: int):
        self.m, self.rng = module, np.random.default_rng(seed)
        self.cell = self.rng.integers(0, BINS, 3)

    def steps(self, n: int) -> None:
        m, rng = self.m, self.rng
        for _ in range(n):
            a = int(rng.integers(4))
            noise = rng.choice([-1, 0, 1], size=3, p=[0.15, 0.7, 0.15])
            nxt = np.clip(self.cell + DRIFTS[a] + noise, 0, BINS - 1)
            s = int(np.ravel_multi_index(tuple(self.cell), (BINS,) * 3))
            if np.all(nxt >= BINS - 2):
                m.record(s, a, m.goal)
                self.cell = rng.integers(0, BINS, 3)
            else:
                m.record(s, a, int(np.ravel_multi_index(tuple(nxt), (BINS,) * 3)))
                self.cell = nxt

    def fill(self, distinct: int) -> None:
        """Walk until the module holds ``distinct`` different transitions (s, a, s')."""
        while self.m.stats()["successors"] < distinct:
            self.steps(200)


def _module() -> BehaviorModule:
    return BehaviorModule("bench", (0, 1, 2), Quantizer([0] * 3, [1] * 3, [BINS] * 3), 4)


def _ms(f) -> tuple[float, object]:
    t0 = time.perf_counter()
    out = f()
    return (time.perf_counter() - t0) * 1e3, out


def planning_benchmark(repeats: int = 5, transitions: int = 10_000, seed: int = 0) -> dict:
    """Time sparse and dense planning of one full-size module.

    Returns a dict of medians over ``repeats`` (milliseconds unless named otherwise):
    ``warm_plan_ms`` (plan() after 5 more own transitions), ``cold_plan_ms`` (from V = 0),
    ``dense_vi_ms`` (``value_iteration`` on the same model as dense (A, S, S) arrays, at most 3
    repeats), their sweeps, ``dense_over_warm`` / ``dense_over_cold`` ratios,
    ``max_abs_diff`` between the sparse and dense values, and ``sweep_us`` {distinct
    transitions: microseconds per sweep of a cold plan, best of ``repeats``} for 1/4, 1/2 and
    all of ``transitions``.
    """
    m = _module()
    walker = _Walker(m, seed)
    walker.fill(transitions)
    cold_ms, cold_sweeps = [], 0
    for _ in range(repeats):
        t, cold_sweeps = _ms(lambda: m.plan(warm_start=False))
        cold_ms.append(t)
    warm_ms, warm_sweeps = [], []
    for _ in range(repeats):
        walker.steps(5)
        t, n = _ms(m.plan)
        warm_ms.append(t)
        warm_sweeps.append(n)
    P, R = m.dense_model()
    dense_ms = []
    for _ in range(min(repeats, 3)):
        t, (V, _) = _ms(lambda: value_iteration(P, R, m.gamma, tol=m.tol))
        dense_ms.append(t)
    m.plan(warm_start=False)
    stats = m.stats()

    sweep_us = {}
    for k in (transitions // 4, transitions // 2, transitions):
        mk = _module()
        _Walker(mk, seed).fill(k)
        per = []
        for _ in range(repeats):
            t, n = _ms(lambda mk=mk: mk.plan(warm_start=False))
            per.append(t * 1e3 / n)
        # the fastest run is the one least disturbed by other processes on a shared machine
        sweep_us[mk.stats()["successors"]] = round(float(np.min(per)), 1)

    warm, cold, dense = (float(np.median(x)) for x in (warm_ms, cold_ms, dense_ms))
    return {
        "states": m.n_states,
        "actions": m.n_actions,
        "distinct_transitions": stats["successors"],
        "own_transitions": stats["transitions"],
        "visited_pairs": stats["pairs"],
        "warm_plan_ms": round(warm, 3),
        "warm_sweeps": int(np.median(warm_sweeps)),
        "cold_plan_ms": round(cold, 3),
        "cold_sweeps": int(cold_sweeps),
        "dense_vi_ms": round(dense, 3),
        "dense_over_warm": round(dense / warm, 1),
        "dense_over_cold": round(dense / cold, 1),
        "max_abs_diff": float(np.max(np.abs(V - m.V))),
        "sweep_us": sweep_us,
    }
