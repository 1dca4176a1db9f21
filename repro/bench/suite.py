"""``repro bench``: what the study costs, as ratios measured side by side in one process.

Timings on a shared machine are noisy; each figure is a median of several repetitions, and the
figures to quote are the ratios (macro-step over bare physics, dense over sparse planning,
one worker over two), not the absolute times."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from repro.bench.planning import planning_benchmark
from repro.bench.worlds import world_benchmark
from repro.pipeline.components import build_learner
from repro.pipeline.evaluation import EvaluationSetup, Evaluator
from repro.pipeline.protocol import load_protocol

PROTOCOLS = Path(__file__).resolve().parents[2] / "protocols"


def evaluation_benchmark(world: str, repeats: int = 3, placements: int | str = "all") -> dict:
    """Seconds for one evaluation point of the paper-scale protocol of ``world`` (every
    placement and behavior, recognition of the fixed demonstrations), with untrained modules:
    ``fresh_s`` simulates every rollout; ``reused_s`` is the same point again with unchanged
    values, where each rollout's greedy choices are checked and its outcome reused."""
    proto = load_protocol(PROTOCOLS / f"{world}.yaml", [f"evaluation.placements={placements}"])
    fresh, reused, rollouts = [], [], 0
    for _ in range(repeats):
        setup = EvaluationSetup(proto, 0)
        learner = build_learner(proto, setup)
        evaluator = Evaluator(setup, learner.recognition)
        t0 = time.perf_counter()
        evaluator.evaluate(learner.modules, 0, 0, "self", 0, traces=False)
        fresh.append(time.perf_counter() - t0)
        rollouts = evaluator.simulated
        t0 = time.perf_counter()
        evaluator.evaluate(learner.modules, 0, 0, "self", 0, traces=False)
        reused.append(time.perf_counter() - t0)
    f, r = statistics.median(fresh), statistics.median(reused)
    return {"world": world, "rollouts": rollouts, "fresh_s": round(f, 3),
            "reused_s": round(r, 4), "fresh_over_reused": round(f / r, 1)}


def workers_benchmark(jobs: int = 2, episodes: int | None = None,
                      seeds: int | None = None) -> dict:
    """Wall seconds of the soccer quick protocol (as it is, or cut to ``episodes`` and
    ``seeds``) on one worker and on ``jobs`` workers, and the speed-up; the pool's start-up
    is included."""
    from repro.pipeline.runner import run_protocol

    cut = [f"episodes={episodes}"] * (episodes is not None) + [f"seeds={seeds}"] * (
        seeds is not None)
    proto = load_protocol(PROTOCOLS / "soccer-quick.yaml", cut)
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (1, jobs):
            t0 = time.perf_counter()
            run_protocol(proto, Path(tmp) / f"jobs{n}", jobs=n, progress=False, plots=False)
            times[n] = time.perf_counter() - t0
    return {"trials": len(proto.conditions) * proto.seeds, "one_worker_s": round(times[1], 2),
            f"{jobs}_workers_s": round(times[jobs], 2),
            "speedup": round(times[1] / times[jobs], 2)}


def run_all(quick: bool = False) -> dict:
    """Every benchmark; ``quick`` uses fewer repetitions and a smaller workload."""
    repeats = 2 if quick else 5
    out = {"worlds": {}, "evaluation": {}}
    for world in ("soccer", "tabletop"):
        out["worlds"][world] = world_benchmark(world, repeats=repeats)
        out["evaluation"][world] = evaluation_benchmark(
            world, repeats=1 if quick else 3, placements=63 if quick and world == "soccer"
            else "all")
    out["planning"] = planning_benchmark(repeats=repeats)
    out["workers"] = workers_benchmark(episodes=15, seeds=2) if quick else workers_benchmark()
    return out


def format_report(res: dict) -> str:
    """Human-readable lines of ``run_all``'s result."""
    lines = ["world macro-step against the bare physics substeps it contains (one process):"]
    for w, r in res["worlds"].items():
        lines.append(f"  {w:9s} macro-step {r['macro_step_us']:7.1f} us  physics "
                     f"{r['physics_us']:7.1f} us  ratio {r['ratio']:.2f}  "
                     f"rollouts/s {r['rollouts_per_s']:.0f}")
        lines.append(f"  {'':9s} evaluation macro-step (advance + state) "
                     f"{r['evaluation_step_us']:7.1f} us  ratio {r['evaluation_ratio']:.2f}")
        if r.get("physics_c_us") is not None:
            lines.append(f"  {'':9s} against the substeps stepped from C "
                         f"{r['physics_c_us']:7.1f} us: macro-step ratio {r['ratio_c']:.2f}, "
                         f"evaluation ratio {r['evaluation_ratio_c']:.2f}")
    lines.append("one evaluation point (every placement and behavior, untrained modules):")
    for w, r in res["evaluation"].items():
        lines.append(f"  {w:9s} {r['rollouts']} rollouts: fresh {r['fresh_s']:.2f} s, reused "
                     f"{r['reused_s']:.3f} s (x{r['fresh_over_reused']})")
    p = res["planning"]
    lines.append(f"planning one module ({p['states']} states x {p['actions']} actions, "
                 f"{p['distinct_transitions']} transitions): warm {p['warm_plan_ms']:.2f} ms, "
                 f"cold {p['cold_plan_ms']:.2f} ms, dense reference {p['dense_vi_ms']:.1f} ms "
                 f"(dense/warm x{p['dense_over_warm']})")
    k = res["workers"]
    lines.append(f"workers: {k['trials']} quick soccer trials, 1 worker {k['one_worker_s']} s, "
                 f"2 workers {k['2_workers_s']} s, speed-up x{k['speedup']}")
    return "\n".join(lines) + "\n"

