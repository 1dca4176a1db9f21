"""One trial with two checkouts of repro side by side: each run in a fresh process with
that tree on PYTHONPATH, alternating, timed by the child's CPU seconds (``time.process_time``,
one core), each result reduced to a digest of everything the runner writes.

    # the paper-scale soccer trial (protocols/soccer.yaml: 300 episodes, all 504 placements),
    # this tree against another checkout (say a `git worktree` of the commit before)
    .venv/bin/python benchmarks/compiled_period.py --base /tmp/base --repeats 2
    .venv/bin/python benchmarks/compiled_period.py --base /tmp/base --episodes 45 \\
        --set evaluation.placements=126                      # a quick look
    .venv/bin/python benchmarks/compiled_period.py tabletop --base /tmp/base

Prints each run's CPU seconds and digest, the median ratio new / base, and whether every
digest is the same. ``--base`` may be this tree with ``REPRO_FAST=0`` in ``--base-env``
(the interpreted reference of the same code)."""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Run in the child: one trial, then its CPU seconds, its digest and whether its soccer
# episodes ran a compiled period.
CHILD = """
import hashlib, json, sys, time
import numpy as np
from repro.pipeline.protocol import load_protocol
from repro.pipeline.trial import run_trial
protocol, condition, seed, overrides = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
proto = load_protocol(protocol, overrides)
t0 = time.process_time()
result = run_trial(proto, condition, seed)
cpu = time.process_time() - t0
h = hashlib.sha256()
h.update(json.dumps(result.metrics, sort_keys=True).encode())
h.update(json.dumps(result.traces, sort_keys=True).encode())
for k in sorted(result.models):
    h.update(k.encode())
    h.update(np.ascontiguousarray(result.models[k]).tobytes())
h.update(json.dumps(result.diagnostics, sort_keys=True, default=str).encode())
print(json.dumps({"cpu": cpu, "digest": h.hexdigest()[:16]}))
"""


def run(tree: Path, protocol: Path, condition: str, seed: int, overrides: list[str],
        env_extra: dict[str, str]) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), **env_extra)
    out = subprocess.run([sys.executable, "-c", CHILD, str(protocol), condition, str(seed),
                          *overrides], env=env, cwd=tree, capture_output=True, text=True,
                         check=False)
    if out.returncode != 0:
        raise SystemExit(f"{tree}: the trial failed:\n{out.stderr}")
    if "probe failed" in out.stderr:
        print(f"{tree}: {out.stderr.strip()}", file=sys.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("world", nargs="?", default="soccer", choices=("soccer", "tabletop"))
    ap.add_argument("--base", type=Path, required=True, help="the other checkout's root")
    ap.add_argument("--base-env", action="append", default=[], metavar="NAME=VALUE",
                    help="an environment variable for the base runs (e.g. REPRO_FAST=0)")
    ap.add_argument("--episodes", type=int, default=None, help="default: the protocol's")
    ap.add_argument("--condition", default="observation")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE", help="a protocol override, as `repro run --set`")
    args = ap.parse_args()
    overrides = list(args.overrides)
    if args.episodes is not None:
        overrides.append(f"episodes={args.episodes}")
    protocol = Path("protocols") / f"{args.world}.yaml"
    base_env = dict(item.split("=", 1) for item in args.base_env)
    ratios, digests = [], set()
    for r in range(args.repeats):
        # alternate which goes first, so that neither always runs in the warmer minute
        order = (("new", ROOT, {}), ("base", args.base, base_env))
        runs = {}
        for name, tree, env in (order if r % 2 == 0 else order[::-1]):
            runs[name] = run(tree, tree / protocol, args.condition, args.seed, overrides, env)
        digests |= {runs["new"]["digest"], runs["base"]["digest"]}
        ratio = runs["new"]["cpu"] / runs["base"]["cpu"]
        ratios.append(ratio)
        print(f"repeat {r}: new {runs['new']['cpu']:7.1f} CPU-s ({runs['new']['digest']}), "
              f"base {runs['base']['cpu']:7.1f} CPU-s ({runs['base']['digest']}), "
              f"new / base {ratio:.3f}", flush=True)
    print(f"median new / base {statistics.median(ratios):.3f}; results "
          f"{'identical' if len(digests) == 1 else 'DIFFER'} ({', '.join(sorted(digests))})")


if __name__ == "__main__":
    main()
