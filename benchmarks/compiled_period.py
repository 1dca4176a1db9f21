"""What a world's period in C buys a trial: the same trial with the C period and with its
Python reference (the same results: checked here), alternating in one process.

    .venv/bin/python benchmarks/compiled_period.py            # soccer: 45 episodes, 126 places
    .venv/bin/python benchmarks/compiled_period.py tabletop --episodes 60
    .venv/bin/python benchmarks/compiled_period.py --episodes 300 --placements 504 --repeats 1

Prints the CPU seconds of each run, the median ratio Python / C, and whether every run's
metrics, traces, models and diagnostics are equal.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import time
from pathlib import Path

import numpy as np

from repro.pipeline.protocol import load_protocol
from repro.pipeline.trial import run_trial
from repro.worlds import soccer, tabletop

ROOT = Path(__file__).resolve().parents[1]


def digest(result) -> str:
    """A hash of everything a trial returns that the runner writes."""
    h = hashlib.sha256()
    h.update(json.dumps(result.metrics, sort_keys=True).encode())
    h.update(json.dumps(result.traces, sort_keys=True).encode())
    for k in sorted(result.models):
        h.update(k.encode())
        h.update(np.ascontiguousarray(result.models[k]).tobytes())
    h.update(json.dumps(result.diagnostics, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]


def timed(proto, condition: str, compiled: bool) -> tuple[float, str]:
    """(CPU seconds, digest) of trial ``condition``, seed 0, with or without the C periods
    (episodes look ``compiled_period`` up in their world's module when they are built)."""
    built = soccer.compiled_period, tabletop.compiled_period
    if not compiled:
        soccer.compiled_period = tabletop.compiled_period = lambda *a, **k: None
    try:
        t0 = time.process_time()
        result = run_trial(proto, condition, 0)
        return time.process_time() - t0, digest(result)
    finally:
        soccer.compiled_period, tabletop.compiled_period = built


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("world", nargs="?", default="soccer", choices=("soccer", "tabletop"))
    ap.add_argument("--episodes", type=int, default=45)
    ap.add_argument("--placements", type=int, default=None,
                    help="evaluation placements (default: soccer 126, tabletop all 81)")
    ap.add_argument("--condition", default="observation")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE", help="a protocol override, as `repro run --set`")
    args = ap.parse_args()
    places = {"soccer": 126, "tabletop": None}[args.world] if args.placements is None \
        else args.placements
    sizes = [f"episodes={args.episodes}"]
    if places is not None:
        sizes.append(f"evaluation.placements={places}")
    proto = load_protocol(ROOT / "protocols" / f"{args.world}.yaml", [*sizes, *args.overrides])
    ratios, digests = [], set()
    for r in range(args.repeats):
        c_s, c_d = timed(proto, args.condition, True)
        py_s, py_d = timed(proto, args.condition, False)
        digests |= {c_d, py_d}
        ratios.append(py_s / c_s)
        print(f"repeat {r}: C period {c_s:7.1f} CPU-s, Python period {py_s:7.1f} CPU-s, "
              f"Python / C {py_s / c_s:.2f}", flush=True)
    print(f"median Python / C {statistics.median(ratios):.2f}; "
          f"results {'identical' if len(digests) == 1 else 'DIFFER'} ({', '.join(digests)})")


if __name__ == "__main__":
    main()
