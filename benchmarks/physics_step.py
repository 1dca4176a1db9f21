"""Is the physics step converged? Per world and physics step (1/15, 1/30 = today's default,
1/60 s): the scripted expert's success, random exploration's success and the quick study's
claim table, each computed by the project's own functions; and, as the yardstick, today's step
on other seeds (protocol ``seed`` 1 and 2), the spread a step's effect has to exceed.

    # compute (one process, ~12 min on the shared 2-core VM), one JSON per world and case in
    # DIR, the runs in DIR/runs; resumable: a case whose JSON exists is kept
    PYTHONPATH=. .venv/bin/python benchmarks/physics_step.py run --out /tmp/physics-step
    PYTHONPATH=. .venv/bin/python benchmarks/physics_step.py run --out DIR --worlds tabletop \\
        --steps 30 60 --control-seeds
    # the markdown section (in benchmarks/README.md) from those JSONs
    PYTHONPATH=. .venv/bin/python benchmarks/physics_step.py markdown --out /tmp/physics-step

The step is ``world.params.physics_dt = 1/N`` for soccer (a period is whole substeps:
N = 15, 30, 60 give 3, 6, 12 substeps of the 0.2 s period) and ``world.params.substeps =
control_period * N`` for tabletop (3, 6, 12). Both worlds refuse a step above 1/30 s
(soccer's range of ``physics_dt``, tabletop's check in ``TabletopParams``). For 1/15 this
script, and only this script, lifts those two checks inside its own process
(``_benchmark_only_longer_step``, announced on stderr and recorded as ``limit_lifted``); the
product keeps refusing it, and nothing else about the worlds changes.

What each number is:
- ``expert``: what ``repro demonstrate WORLD BEHAVIOR --set STEP --seed S`` reports
  (``demonstrate_all``: the other player's seat, every evaluation placement).
- ``random``: ``repro.studies.difficulty.random_exploration_success`` on the quick protocol
  with the step set, for seed indices 0..seeds-1 (mean, min, max).
- ``claims``: ``repro run protocols/<world>-quick.yaml --set STEP [--set seed=S] --jobs 1``
  into DIR/runs, then ``claims_table`` of its rows (what ``repro report`` prints).
At 1/30 s and seed 0 the run is the committed ``results/<world>-quick/`` (same bytes).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STEPS = (15, 30, 60)  # 1/N s
WORLDS = ("soccer", "tabletop")
TODAY = 30  # the default step, 1/30 s


def step_override(world: str, n: int) -> str:
    """The ``--set`` that makes ``world``'s physics step 1/n s (control_period 0.2 s)."""
    if world == "soccer":
        return f"world.params.physics_dt={1.0 / n!r}"
    from repro.worlds.tabletop_params import TabletopParams

    substeps = TabletopParams.control_period * n
    if abs(substeps - round(substeps)) > 1e-9:
        raise SystemExit(f"tabletop: 1/{n} s is not a whole number of substeps of a period")
    return f"world.params.substeps={round(substeps)}"


@contextlib.contextmanager
def _benchmark_only_longer_step(longest: float):
    """BENCHMARK ONLY, this process only: let both worlds take a physics step up to
    ``longest`` seconds (they refuse more than 1/30 s). Soccer: the upper end of
    ``physics_dt``'s range; tabletop: ``TabletopParams``' own check, passed by validating the
    parameters with the finest substeps it accepts and then storing the substeps asked for.
    Every other check runs as always; both are restored on exit."""
    from repro.worlds import soccer_params
    from repro.worlds.tabletop_params import TabletopParams

    old_range = soccer_params._RANGES["physics_dt"]
    checked = TabletopParams.__post_init__

    def relaxed(self):
        asked = self.substeps
        if (not isinstance(asked, int) or asked < 1
                or self.control_period / asked > longest + 1e-12):
            return checked(self)  # the product's own checks, refusal included
        finest = max(asked, math.ceil(self.control_period * 30 - 1e-9))  # passes <= 1/30
        object.__setattr__(self, "substeps", finest)
        try:
            checked(self)
        finally:
            object.__setattr__(self, "substeps", asked)

    print(f"physics_step.py: BENCHMARK ONLY: physics steps up to {longest:.4g} s allowed in "
          "this process (the product refuses more than 1/30 s)", file=sys.stderr)
    soccer_params._RANGES["physics_dt"] = (old_range[0], longest)
    TabletopParams.__post_init__ = relaxed
    try:
        yield
    finally:
        soccer_params._RANGES["physics_dt"] = old_range
        TabletopParams.__post_init__ = checked


def expert_success(world_name: str, override: str, seed: int = 0) -> dict[str, float]:
    """Per behavior, what ``repro demonstrate WORLD BEHAVIOR --set override --seed seed``
    reports."""
    from repro.pipeline.protocol import world_from_overrides
    from repro.worlds.expert import demonstrate_all

    world = world_from_overrides(world_name, [override.removeprefix("world.params.")])
    out = {}
    for b, behavior in enumerate(world.behaviors):
        demos = demonstrate_all(world, b, seed=seed)
        out[behavior.name] = sum(d.success for d in demos) / len(demos)
    return out


def random_success(protocol, seeds: int) -> dict[str, dict]:
    """Per behavior, random exploration's success for seed indices 0..seeds-1."""
    from repro.studies.difficulty import random_exploration_success

    per_seed = [random_exploration_success(protocol, k) for k in range(seeds)]
    return {b: {"mean": sum(r[b] for r in per_seed) / seeds,
                "min": min(r[b] for r in per_seed), "max": max(r[b] for r in per_seed),
                "per_seed": [r[b] for r in per_seed]} for b in per_seed[0]}


def quick_study(world_name: str, overrides: list[str], out: Path) -> tuple[list[dict], float]:
    """Run the world's quick protocol with the step set (one process) and return the claims
    table ``repro report`` prints, and the run's seconds."""
    from repro.analysis.claims import claims_table
    from repro.pipeline import integrity
    from repro.pipeline.protocol import load_protocol
    from repro.pipeline.runner import run_protocol

    path = ROOT / "protocols" / f"{world_name}-quick.yaml"
    protocol = load_protocol(path, overrides)
    t0 = time.perf_counter()
    sets = [a for o in overrides for a in ("--set", o)]
    run_protocol(protocol, out, jobs=1, progress=False, plots=False,
                 command=["repro", "run", str(path), *sets, "--out", str(out), "--jobs", "1",
                          "--no-plots"])
    seconds = time.perf_counter() - t0
    results = integrity.read_results(out)
    table = claims_table(results.metrics, results.world, results.traces or None,
                         threshold=results.threshold)
    return [{k: c[k] for k in ("claim", "behavior", "axis", "quantity", "value", "ci_low",
                               "ci_high", "verdict", "detail")} for c in table], seconds


def measure(world_name: str, n: int, out: Path, seeds: int, seed: int = 0,
            extra: tuple[str, ...] = ()) -> dict:
    """Everything for one world and step 1/n s; ``seed`` is the protocol's ``seed`` (and the
    expert's noise seed): 0 as committed, another for the same step on other seeds;
    ``extra``: further protocol overrides (``--set``) of the quick study and random
    exploration."""
    from repro.pipeline.protocol import load_protocol

    overrides = ([step_override(world_name, n)] + ([f"seed={seed}"] if seed else [])
                 + list(extra))
    lifted = n < TODAY
    with _benchmark_only_longer_step(1.0 / n) if lifted else contextlib.nullcontext():
        t0 = time.perf_counter()
        expert = expert_success(world_name, overrides[0], seed)
        t_expert = time.perf_counter() - t0
        protocol = load_protocol(ROOT / "protocols" / f"{world_name}-quick.yaml", overrides)
        t0 = time.perf_counter()
        random = random_success(protocol, seeds)
        t_random = time.perf_counter() - t0
        claims, t_study = quick_study(world_name, overrides,
                                      out / "runs" / f"{world_name}-{_label(n, seed)}")
    return {"world": world_name, "step": f"1/{n}", "n": n, "seed": seed,
            "overrides": overrides, "limit_lifted": lifted, "expert": expert,
            "random": random, "claims": claims,
            "seconds": {"expert": round(t_expert, 1), "random": round(t_random, 1),
                        "study": round(t_study, 1)}}


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                              capture_output=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _label(n: int, seed: int) -> str:
    return f"{n}" + (f"-seed{seed}" if seed else "")


def _cases(args) -> list[tuple[int, int]]:
    """(step N, seed): every step on seed 0, then today's step on each ``--control-seed``."""
    return [(n, 0) for n in args.steps] + [(TODAY, s) for s in args.control_seeds]


def run(args) -> None:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for world in args.worlds:
        for n, seed in _cases(args):
            target = out / f"{world}-{_label(n, seed)}.json"
            if target.exists():
                print(f"{target}: done before, kept", file=sys.stderr)
                continue
            t0 = time.perf_counter()
            row = measure(world, n, out, args.seeds, seed, tuple(args.overrides))
            row["commit"] = _commit()
            target.write_text(json.dumps(row, indent=1) + "\n")
            print(f"{world} {_label(n, seed)}: {time.perf_counter() - t0:.0f} s -> {target}",
                  file=sys.stderr)


# ---- markdown ------------------------------------------------------------------------------

def _g(x: float) -> str:
    return "nan" if math.isnan(x) else f"{x:.3g}"


def _ci(c: dict) -> str:
    return "—" if math.isnan(c["ci_low"]) else f"[{_g(c['ci_low'])}, {_g(c['ci_high'])}]"


def _inside(x: float, c: dict) -> bool:
    return not math.isnan(c["ci_low"]) and c["ci_low"] - 1e-12 <= x <= c["ci_high"] + 1e-12


def _head(case: tuple[int, int], row: dict) -> str:
    n, seed = case
    return f"1/{n} s" + (f", seed {seed}" if seed else "") + (" ‡" if row["limit_lifted"] else "")


def world_markdown(rows: dict[tuple[int, int], dict]) -> list[str]:
    """The section of one world. rows: (step N, protocol seed) -> one JSON of ``run``."""
    from repro.analysis.claims import FAILS, HOLDS, UNSURE

    cases = sorted(rows, key=lambda c: (c[1], c[0]))  # seed 0 by step, then the controls
    any_row = rows[cases[0]]
    world = any_row["world"]
    head = "| behavior | " + " | ".join(_head(c, rows[c]) for c in cases) + " |"
    sep = "|---|" + "---:|" * len(cases)
    lines = [f"### {world}", "", "Scripted expert's success (`repro demonstrate WORLD BEHAVIOR "
             "--set STEP [--seed S]`: every evaluation placement of the other player's seat):",
             "", head, sep]
    for b in any_row["expert"]:
        lines.append(f"| {b} | " + " | ".join(f"{rows[c]['expert'][b]:.3f}" for c in cases)
                     + " |")
    k = len(any_row["random"][next(iter(any_row["random"]))]["per_seed"])
    lines += ["", f"Random exploration's success (`random_exploration_success` on the quick "
              f"protocol's placements, mean [min, max] over seed indices 0..{k - 1}):", "",
              head, sep]
    for b in any_row["random"]:
        cells = [rows[c]["random"][b] for c in cases]
        lines.append(f"| {b} | " + " | ".join(
            f"{x['mean']:.3f} [{x['min']:.3f}, {x['max']:.3f}]" for x in cells) + " |")
    lines += ["", f"Quick study's claims (`repro run protocols/{world}-quick.yaml --set STEP "
              "[--set seed=S] --jobs 1`, 3 seeds; `claims_table`, as `repro report` prints "
              "it). Verdicts per claim:", "",
              "| claim | " + " | ".join(_head(c, rows[c]) for c in cases) + " |",
              "|---|" + "---|" * len(cases)]
    for claim in dict.fromkeys(c["claim"] for c in any_row["claims"]):
        cells = []
        for case in cases:
            vs = [c["verdict"] for c in rows[case]["claims"] if c["claim"] == claim]
            cells.append(", ".join(f"{vs.count(v)} {v}" for v in (HOLDS, FAILS, UNSURE)
                                   if v in vs))
        lines.append(f"| {claim} | " + " | ".join(cells) + " |")
    keyed = {case: {(c["claim"], c["behavior"], c["axis"], c["quantity"]): c
                    for c in rows[case]["claims"]} for case in cases}
    keys = list(keyed[cases[0]])
    today = (TODAY, 0)
    if today in keyed:
        lines += ["", "Each case against today's 1/30 s (seed 0), over the rows measurable in "
                  "both: rows whose verdict differs, and rows where each value lies outside "
                  "the other's 95% CI. The `seed` cases are the same step on other seeds: the "
                  "spread a step's effect must exceed to count.", "",
                  "| case | verdict differs | outside both CIs | rows |",
                  "|---|---:|---:|---:|"]
        base = keyed[today]
        for case in cases:
            if case == today:
                continue
            mine = keyed[case]
            both = [q for q in keys if q in mine and q in base
                    and not math.isnan(mine[q]["value"]) and not math.isnan(base[q]["value"])]
            differs = sum(mine[q]["verdict"] != base[q]["verdict"] for q in both)
            outside = sum(not _inside(mine[q]["value"], base[q])
                          and not _inside(base[q]["value"], mine[q]) for q in both)
            lines.append(f"| {_head(case, rows[case])} | {differs} | {outside} | {len(both)} |")
    lines += ["", "<details><summary>every claim row (value [95% CI] verdict)</summary>", "",
              "| claim | behavior | axis | quantity | " + " | ".join(
                  _head(c, rows[c]) for c in cases) + " |",
              "|---|---|---|---|" + "---|" * len(cases)]
    for q in keys:
        cells = []
        for case in cases:
            c = keyed[case].get(q)
            cells.append("—" if c is None else f"{_g(c['value'])} {_ci(c)} {c['verdict']}")
        lines.append(f"| {q[0]} | {q[1]} | {q[2]} | {q[3]} | " + " | ".join(cells) + " |")
    lines += ["", "</details>", "", "Seconds (expert, random, quick study at `--jobs 1`, on "
              "the shared machine): " + "; ".join(
                  f"{_head(c, rows[c]).removesuffix(' ‡')}: {rows[c]['seconds']['expert']:.0f}, "
                  f"{rows[c]['seconds']['random']:.0f}, {rows[c]['seconds']['study']:.0f}"
                  for c in cases), ""]
    return lines


def markdown(args) -> None:
    out = Path(args.out)
    lines, commits = [], set()
    for world in args.worlds:
        rows = {}
        for n, seed in _cases(args):
            path = out / f"{world}-{_label(n, seed)}.json"
            if path.exists():
                rows[n, seed] = json.loads(path.read_text())
                commits.add(rows[n, seed]["commit"])
        if rows:
            lines += world_markdown(rows)
    lines += ["‡ a step longer than the product allows, measured through this script's "
              f"benchmark-only lift. Commit measured: {', '.join(sorted(commits))}.", ""]
    print("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, help_ in (("run", "compute the JSONs"), ("markdown", "print the tables")):
        p = sub.add_parser(name, help=help_)
        p.add_argument("--out", required=True, help="directory of the JSONs (and runs/)")
        p.add_argument("--worlds", nargs="+", default=list(WORLDS), choices=WORLDS)
        p.add_argument("--steps", nargs="+", type=int, default=list(STEPS),
                       help="physics steps as N of 1/N s")
        p.add_argument("--control-seeds", nargs="*", type=int, default=[1, 2],
                       help="protocol seeds of the control: today's step on other seeds, the "
                       "spread a step's effect is compared with")
        if name == "run":
            p.add_argument("--seeds", type=int, default=3,
                           help="seed indices of random exploration")
            p.add_argument("--set", dest="overrides", action="append", default=[],
                           metavar="KEY=VALUE", help="a further protocol override of every "
                           "case, as `repro run --set` (e.g. learner.shared_hold=acting)")
    args = parser.parse_args()
    (run if args.command == "run" else markdown)(args)


if __name__ == "__main__":
    main()
