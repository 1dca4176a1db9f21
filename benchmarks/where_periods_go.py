"""Where a trial's evaluation periods go: which simulated control periods a saving could skip.

    .venv/bin/python benchmarks/where_periods_go.py soccer            # paper scale, seed 0
    .venv/bin/python benchmarks/where_periods_go.py tabletop --condition self --seed 1

Runs one trial of ``protocols/WORLD.yaml`` as ``repro run`` would, recording every greedy
evaluation rollout it simulates (the ones the evaluator's whole-rollout cache does not reuse):
the action of every control period and the world's state after it. Then, over all evaluation
points, it counts the periods

- in rollouts that reach their goal and in rollouts that fail;
- in failing rollouts whose decisions end in a cycle (the last decisions repeat with a period
  of six or less);
- simulated after the same action was held on a state bitwise equal to the one before it (the
  world at rest);
- simulated after the rollout came back to an (action, positions) pair it had been in before:
  a necessary condition for the rest to be a repeat (sufficient only if the velocities and
  everything Chipmunk carries between steps repeat too), so an upper bound of a cycle cut;
- that an earlier simulated rollout from the same placement already simulated: the same
  actions period for period from the start (the physics is deterministic, so the world after
  them is the same bits), counted within one module's rollouts (its rollout at an earlier
  evaluation point) and across all modules; a rollout can skip them only if the world at the
  point where it departs from the earlier one can be restored exactly (``space_copy.py``);
- in either of the last two: the most that prefix reuse and a cycle cut together could skip.

Prints one table; ``--json`` the numbers.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from repro.pipeline import rollouts
from repro.pipeline.protocol import load_protocol
from repro.pipeline.trial import run_trial

ROOT = Path(__file__).resolve().parents[1]


class Recorder:
    """Wraps ``repro.worlds.advancer`` so every period of a greedy rollout is recorded:
    (action, state after it) per period, one list per rollout, with the rollout's placement
    and goal column."""

    def __init__(self):
        self.rollouts: list[dict] = []
        self._advancer = rollouts.advancer
        self._rollout = rollouts.greedy_rollout

    def install(self) -> None:
        rec = self

        def advancer(episode):
            advance = rec._advancer(episode)
            periods = rec.current["periods"]

            def recorded(action, col):
                hit = advance(action, col)
                periods.append((action, tuple(episode.state()), hit))
                return hit

            return recorded

        def greedy_rollout(world, module, col, policy, placement, steps, limit):
            rec.current = {"placement": placement.points, "col": col, "periods": []}
            out = rec._rollout(world, module, col, policy, placement, steps, limit)
            rec.current["ok"] = out[2]
            rec.current["decisions"] = out[1]
            rec.rollouts.append(rec.current)
            return out

        rollouts.advancer = advancer
        # the evaluator imported the name: patch it where it is looked up
        from repro.pipeline import evaluation
        evaluation.greedy_rollout = greedy_rollout


def cycle_end(decisions: tuple, max_period: int = 6) -> bool:
    """Whether the decisions end in a repeating cycle of period <= ``max_period`` (the last
    two whole cycles equal)."""
    n = len(decisions)
    for p in range(1, max_period + 1):
        if n >= 2 * p and decisions[n - p:] == decisions[n - 2 * p:n - p]:
            return True
    return False


def analyse(recs: list[dict]) -> dict:
    total = ok_periods = fail_periods = cycle_periods = rest_periods = 0
    n_ok = n_fail = n_cycle = 0
    own_trie: dict = {}   # (placement, col) -> set of action prefixes seen
    any_trie: dict = {}   # placement -> set of action prefixes seen
    shared_own = shared_any = after_repeat = either = 0
    for r in recs:
        acts = [a for a, _, _ in r["periods"]]
        n = len(acts)
        total += n
        if r["ok"]:
            ok_periods += n
            n_ok += 1
        else:
            fail_periods += n
            n_fail += 1
            if cycle_end(r["decisions"]):
                cycle_periods += n
                n_cycle += 1
        prev_state = None
        prev_action = None
        for a, state, _ in r["periods"]:
            if prev_state is not None and a == prev_action and state == prev_state:
                rest_periods += 1
            prev_state, prev_action = state, a
        been, repeated = set(), [False] * n
        for t, (a, state, _) in enumerate(r["periods"]):
            repeated[t] = (a, state) in been or (t > 0 and repeated[t - 1])
            been.add((a, state))
        after_repeat += sum(repeated)
        for trie, key in ((own_trie, (r["placement"], r["col"])), (any_trie, r["placement"])):
            seen = trie.setdefault(key, set())
            prefix = ()
            hits = [False] * n
            for t, a in enumerate(acts):
                prefix = prefix + (a,)
                hits[t] = prefix in seen
                seen.add(prefix)
            if trie is own_trie:
                shared_own += sum(hits)
            else:
                shared_any += sum(hits)
                either += sum(h or c for h, c in zip(hits, repeated))
    return {
        "rollouts": len(recs), "periods": total,
        "succeeding": {"rollouts": n_ok, "periods": ok_periods},
        "failing": {"rollouts": n_fail, "periods": fail_periods},
        "failing_in_a_cycle": {"rollouts": n_cycle, "periods": cycle_periods},
        "at_rest": rest_periods,
        "already_simulated_same_module": shared_own,
        "already_simulated_any_module": shared_any,
        "after_a_repeat": after_repeat,
        "either": either,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("world", nargs="?", default="soccer")
    ap.add_argument("--condition", default="observation")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    proto = load_protocol(ROOT / "protocols" / f"{args.world}.yaml", args.overrides)
    rec = Recorder()
    rec.install()
    t0 = time.process_time()
    run_trial(proto, args.condition, args.seed)
    cpu = time.process_time() - t0
    out = {"world": args.world, "condition": args.condition, "seed": args.seed,
           "trial_cpu_s": round(cpu, 1), **analyse(rec.rollouts)}
    if args.json:
        print(json.dumps(out, indent=1))
        return
    p = out["periods"]

    def row(name, n, rollouts_=None):
        extra = f" ({rollouts_} rollouts)" if rollouts_ is not None else ""
        print(f"| {name}{extra} | {n:,} | {100 * n / max(1, p):.1f}% |")

    print(f"{args.world}, {args.condition}, seed {args.seed}: {out['rollouts']:,} simulated "
          f"rollouts, {p:,} periods, trial {cpu:.0f} CPU s (recording included)")
    print("| periods | count | share |\n|---|---:|---:|")
    row("in succeeding rollouts", out["succeeding"]["periods"], out["succeeding"]["rollouts"])
    row("in failing rollouts", out["failing"]["periods"], out["failing"]["rollouts"])
    row("in failing rollouts ending in a cycle", out["failing_in_a_cycle"]["periods"],
        out["failing_in_a_cycle"]["rollouts"])
    row("after the same action on an unchanged state", out["at_rest"])
    row("already simulated by the same module's earlier rollout",
        out["already_simulated_same_module"])
    row("already simulated by any earlier rollout", out["already_simulated_any_module"])
    row("after a return to an earlier (action, positions)", out["after_a_repeat"])
    row("either of the last two", out["either"])


if __name__ == "__main__":
    main()
