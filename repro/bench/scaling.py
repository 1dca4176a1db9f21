"""``repro bench --scaling``: how the cost of a trial and of a study grows.

One soccer trial (condition ``observation``, seed 0) is timed while one size is varied and the
other two are held at a reduced base (``BASE``): episodes, evaluation placements, behaviors.
Each axis gets a fitted growth exponent ``k`` in ``time ~ size**k`` (least squares on the
logarithms). The study is timed against workers (1 and 2 on the local pool and on a Dask
``LocalCluster``). ``predict`` turns these into the wall time of a study of many seeds on a
larger cluster.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import numpy as np

from repro.pipeline.protocol import load_protocol
from repro.pipeline.trial import run_trial

PROTOCOLS = Path(__file__).resolve().parents[2] / "protocols"
ALL_BEHAVIORS = ("approach_goal", "approach_ball", "approach_teammate", "shoot", "pass")

# The reduced base: one behavior, 63 placements (every 8th), 150 episodes, one seed. Every
# axis is varied from here, one at a time, over the sizes the issue names.
BASE = {"episodes": 150, "placements": 63, "behaviors": 1}
AXES = {"episodes": (150, 300, 600), "placements": (63, 252, 504), "behaviors": (1, 3, 5)}


def _protocol(episodes: int, placements: int, behaviors: int, seeds: int = 1):
    names = "[" + ", ".join(ALL_BEHAVIORS[:behaviors]) + "]"
    return load_protocol(PROTOCOLS / "soccer.yaml", [
        f"episodes={episodes}", f"evaluation.placements={placements}",
        f"behaviors={names}", f"seeds={seeds}", "evaluation.demonstrations=1"])


def growth_exponent(sizes, seconds) -> float:
    """Slope of ``log(seconds)`` against ``log(sizes)`` (least squares): ``k`` in
    ``seconds ~ size**k``."""
    x, y = np.log(np.asarray(sizes, float)), np.log(np.asarray(seconds, float))
    return float(np.polyfit(x, y, 1)[0])


def trial_seconds(episodes: int, placements: int, behaviors: int) -> float:
    """Wall seconds of one soccer observation trial of the given sizes, in this process."""
    proto = _protocol(episodes, placements, behaviors)
    t0 = time.perf_counter()
    run_trial(proto, "observation", 0)
    return time.perf_counter() - t0


def paper_trial_seconds() -> float:
    """Wall seconds of one trial of ``protocols/soccer.yaml`` as it stands (observation, seed
    0: 300 episodes, 504 placements, 5 behaviors, 2 demonstrations), in this process."""
    proto = load_protocol(PROTOCOLS / "soccer.yaml")
    t0 = time.perf_counter()
    run_trial(proto, "observation", 0)
    return time.perf_counter() - t0


def study_seconds(jobs: int, executor: str, seeds: int = 2) -> float:
    """Wall seconds of the base study (both conditions, ``seeds`` seeds) on ``jobs`` workers of
    ``executor`` (``local`` or ``dask-local``), start-up of the workers included."""
    from repro.pipeline.runner import run_protocol

    proto = _protocol(BASE["episodes"], BASE["placements"], BASE["behaviors"], seeds)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_protocol(proto, Path(tmp) / "out", jobs=jobs, progress=False, plots=False,
                     executor=executor)
        return time.perf_counter() - t0


def scaling_benchmark(workers: tuple[int, ...] = (1, 2), log=None) -> dict:
    """Every measurement of the module: ``{"base", "axes": {axis: {"sizes", "seconds",
    "exponent"}}, "study": {executor: {jobs: seconds}}, "study_trials"}``. ``log(line)``, when
    given, receives each measurement as it is made (the whole run takes minutes)."""
    say = log if log is not None else (lambda line: None)
    out: dict = {"base": dict(BASE), "axes": {}, "study": {}}
    cache: dict[tuple, float] = {}
    for axis, sizes in AXES.items():
        secs = []
        for size in sizes:
            key = dict(BASE, **{axis: size})
            k = (key["episodes"], key["placements"], key["behaviors"])
            if k not in cache:
                cache[k] = trial_seconds(*k)
                say(f"trial episodes={k[0]} placements={k[1]} behaviors={k[2]}: "
                    f"{cache[k]:.2f} s")
            secs.append(cache[k])
        out["axes"][axis] = {"sizes": list(sizes), "seconds": [round(s, 2) for s in secs],
                             "exponent": round(growth_exponent(sizes, secs), 2)}
    out["paper_trial_s"] = round(paper_trial_seconds(), 2)
    say(f"paper-scale trial (protocols/soccer.yaml): {out['paper_trial_s']:.2f} s")
    for executor in ("local", "dask-local"):
        out["study"][executor] = {}
        for n in workers:
            out["study"][executor][n] = round(study_seconds(n, executor), 2)
            say(f"study {executor} {n} worker(s): {out['study'][executor][n]:.2f} s")
    out["study_trials"] = 4  # two conditions x two seeds
    return out


def predict(res: dict, episodes: int = 300, placements: int = 504, behaviors: int = 5,
            seeds: int = 100, conditions: int = 2, workers: int = 20) -> dict:
    """Wall time of a study on ``workers`` workers, from ``res`` of ``scaling_benchmark``:
    trials spread evenly over workers (waves of ``workers`` trials) at the measured 2-worker
    efficiency. The trial time is the measured paper-scale trial's where ``res`` has it and
    the sizes are the paper's (``"trial_from": "measured"``); else the base trial's time
    scaled along each axis by its exponent, the axes taken as independent factors
    (``"exponents"``), which they are not (see benchmarks/README.md)."""
    t0 = res["axes"]["episodes"]["seconds"][0]  # the base trial
    t = t0
    for axis, size in (("episodes", episodes), ("placements", placements),
                       ("behaviors", behaviors)):
        t *= (size / BASE[axis]) ** res["axes"][axis]["exponent"]
    from_exponents = t
    paper = (episodes, placements, behaviors) == (300, 504, 5)
    if paper and res.get("paper_trial_s"):
        t, source = res["paper_trial_s"], "measured"
    else:
        source = "exponents"
    trials = seeds * conditions
    local = {int(n): t for n, t in res["study"]["local"].items()}  # JSON keys are strings
    efficiency = local[1] / (2 * local[2]) if 2 in local else 1.0
    waves = math.ceil(trials / workers)
    return {"trial_s": round(t, 1), "trial_from": source,
            "trial_from_exponents_s": round(from_exponents, 1), "trials": trials,
            "workers": workers, "efficiency": round(efficiency, 2),
            "study_min": round(waves * t / efficiency / 60, 1)}


def format_scaling(res: dict) -> str:
    """Human-readable lines of ``scaling_benchmark``'s result and its prediction."""
    b = res["base"]
    lines = [f"one soccer observation trial; base {b['episodes']} episodes, {b['placements']} "
             f"placements, {b['behaviors']} behavior(s), one axis varied at a time:"]
    for axis, r in res["axes"].items():
        pts = ", ".join(f"{n}: {s:.1f} s" for n, s in zip(r["sizes"], r["seconds"]))
        lines.append(f"  {axis:10s} {pts}   exponent {r['exponent']:.2f}")
    lines.append(f"study of the base protocol ({res['study_trials']} trials):")
    for ex, r in res["study"].items():
        lines.append(f"  {ex:10s} " + ", ".join(f"{n} worker(s) {s:.1f} s" for n, s in r.items()))
    p = predict(res)
    if "paper_trial_s" in res:
        lines.append(f"paper-scale trial, measured: {res['paper_trial_s']:.1f} s (the "
                     f"exponents from the base predict {p['trial_from_exponents_s']} s)")
    lines.append(f"predicted: paper-scale trial {p['trial_s']} s ({p['trial_from']}); "
                 f"{p['trials']} trials (100 seeds) on {p['workers']} workers at efficiency "
                 f"{p['efficiency']}: {p['study_min']} min")
    return "\n".join(lines) + "\n"
