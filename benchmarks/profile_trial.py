"""Profile one trial under cProfile and print where its time goes, by part of the study.

    .venv/bin/python benchmarks/profile_trial.py                    # soccer, 30 episodes
    .venv/bin/python benchmarks/profile_trial.py tabletop --episodes 15 --out /tmp/t.prof
    .venv/bin/python benchmarks/profile_trial.py soccer --episodes 60 --condition self \
        --set world.params.ball_actions=push --set evaluation.placements=63

cProfile adds a fixed cost to every Python call: Python shares come out somewhat too high
against the C physics. The last line gives the substeps the trial simulated and Chipmunk's own
time for them: the bare physics, which no change around it can remove. Shares are of the
whole profiled time; the rows overlap nowhere but do not cover everything (numpy and builtins
called from the trial loop are left in "other"). A world's compiled period is one row: its
controller, substeps and state are C that cProfile does not see into (``--python`` profiles
the Python reference instead).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
from pathlib import Path

from repro.pipeline.protocol import load_protocol
from repro.pipeline.trial import run_trial
from repro.worlds import fastpath

ROOT = Path(__file__).resolve().parents[1]


def _own(st, pred) -> float:
    return sum(v[2] for k, v in st.stats.items() if pred(k))


def _cum(st, pred) -> float:
    return sum(v[3] for k, v in st.stats.items() if pred(k))


def _in(file: str, *names: str):
    return lambda k: file in k[0] and (not names or k[2] in names)


def breakdown(st: pstats.Stats) -> list[tuple[str, float]]:
    """(part, seconds) rows of a profile of ``run_trial``; the rows do not overlap."""
    world = ("worlds/soccer.py", "worlds/tabletop.py")

    def in_worlds(*names):
        return lambda k: any(w in k[0] for w in world) and k[2] in names

    rows = [
        # its state() is in the state row, with the Python call around it
        ("compiled period (C: controller, substeps, goal checks)",
         _own(st, lambda k: "soccer_control.SoccerPeriod" in k[2] and "'state'" not in k[2])),
        ("physics (Chipmunk's step and its wrapper)",
         _own(st, lambda k: "cpSpaceStep" in k[2]) + _own(st, _in("fastpath.py", "step"))
         + _own(st, _in("pymunk/space.py", "step"))),
        ("controllers", _cum(st, _in("worlds/soccer_control.py", "command"))
         + _cum(st, _in("worlds/soccer.py", "expert_action"))
         + _cum(st, _in("worlds/tabletop.py", "_target"))),
        ("macro-step rest (substep loop, goal checks, command)",
         _own(st, in_worlds("step", "advance", "_command"))
         + _cum(st, _in("geometry.py", "command"))),
        ("state variables (state, frame, state_vars, projection)",
         _cum(st, in_worlds("state", "state_vars", "frame"))
         + _cum(st, _in("module.py", "project", "project_one"))
         + _cum(st, _in("model_free.py", "project", "project_one"))),
        ("goal flags of frames (world.goals)", _cum(st, in_worlds("goals"))),
        ("building episodes", _cum(st, in_worlds("new_episode"))),
        ("learning updates (Learner.update, act, states)",
         _own(st, _in("learning/learners.py", "update", "act", "states"))
         + _cum(st, _in("learning/module.py", "record", "observe_reward"))),
        ("planning", _cum(st, _in("learning/learners.py", "plan"))),
        ("recognition and observation",
         _own(st, _in("recognition.py")) + _own(st, _in("recognizers.py"))
         + _own(st, _in("observation.py")) + _cum(st, _in("pipeline/sources.py", "next"))),
        ("evaluation and trial bookkeeping (own time)",
         _own(st, _in("pipeline/evaluation.py")) + _own(st, _in("pipeline/trial.py"))),
    ]
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("world", nargs="?", default="soccer")
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--condition", default="observation")
    ap.add_argument("--out", help="also save the raw profile here")
    ap.add_argument("--load", metavar="FILE",
                    help="print the breakdown of a profile saved with --out; run nothing")
    ap.add_argument("--python", action="store_true",
                    help="profile the worlds' Python periods instead of their C builds (the "
                         "same results), to see their parts and count the substeps")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE", help="a protocol override, as `repro run --set`")
    args = ap.parse_args()
    if args.load:
        report(pstats.Stats(args.load))
        return
    proto = load_protocol(ROOT / "protocols" / f"{args.world}.yaml",
                          [f"episodes={args.episodes}", *args.overrides])
    # A settled stepper is a functools.partial of the C function, which cProfile cannot see
    # (its time would land in the substep loop): profile with the checked stepper instead,
    # the same C call behind a closure that cProfile times as "physics".
    fastpath.settled_stepper = fastpath.stepper
    if args.python:
        from repro.worlds import soccer

        soccer.rules_module = soccer.reference_module  # soccer_control interpreted
    prof = cProfile.Profile()
    prof.enable()
    run_trial(proto, args.condition, 0)
    prof.disable()
    if args.out:
        prof.dump_stats(args.out)
    report(pstats.Stats(prof))


def report(st: pstats.Stats) -> None:
    """Print the rows of ``breakdown`` and the substep count of profile ``st``."""
    total = st.total_tt
    print(f"{'total (profiled)':50s} {total:8.2f} s")
    for name, sec in breakdown(st):
        print(f"{name:50s} {sec:8.2f} s {100 * sec / total:5.1f} %")
    # The floor under any speed-up around the physics: Chipmunk's own time for the substeps
    # this trial simulated (cProfile times the C function itself, with little overhead).
    # Substeps a compiled period runs are inside its row, not counted here: pass --python
    # for the count.
    steps = [(v[0], v[2]) for k, v in st.stats.items() if "cpSpaceStep" in k[2]]
    calls, seconds = sum(c for c, _ in steps), sum(t for _, t in steps)
    compiled = sum(v[2] for k, v in st.stats.items() if "soccer_control.SoccerPeriod" in k[2])
    if calls:
        print(f"Chipmunk substeps: {calls} in {seconds:.2f} s of C, "
              f"{1e6 * seconds / calls:.2f} us each "
              + ("(only those stepped from Python: a compiled period's are in its row; "
                 "--python counts them all)" if compiled else "(the trial's bare physics)"))


if __name__ == "__main__":
    main()
