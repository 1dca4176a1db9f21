"""benchmarks/where_periods_go.py counts what it says, on rollouts made up by hand."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _script():
    spec = importlib.util.spec_from_file_location(
        "where_periods_go", ROOT / "benchmarks" / "where_periods_go.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _rollout(placement, col, periods, ok, decisions):
    return {"placement": placement, "col": col, "ok": ok, "decisions": tuple(decisions),
            "periods": [(a, s, False) for a, s in periods]}


def test_cycle_end_needs_two_whole_cycles():
    w = _script()
    assert w.cycle_end((0, 1, 2, 1, 2))           # period 2, twice
    assert w.cycle_end((3, 3))                     # period 1
    assert not w.cycle_end((0, 1, 2, 1))           # only one and a half cycles
    assert not w.cycle_end((0, 1, 2, 3, 4, 5, 6, 0, 1, 2, 3, 4, 5, 6))  # period 7 > 6
    assert not w.cycle_end(())


def test_analyse_counts_by_hand():
    w = _script()
    p = ((0, 0),)
    recs = [
        # fails; comes back to (action 1, state b) at its fourth period: periods 4 and 5 count
        _rollout(p, 0, [(0, "a"), (1, "b"), (0, "c"), (1, "b"), (1, "b")], False, [0, 1, 0, 1]),
        # same placement, same module: its first two periods were simulated by the first
        _rollout(p, 0, [(0, "a"), (1, "b"), (2, "d")], True, [0, 1, 2]),
        # another module from the same placement: its first period was simulated already
        _rollout(p, 1, [(0, "a"), (3, "e")], True, [0, 3]),
    ]
    out = w.analyse(recs)
    assert out["periods"] == 10
    assert out["succeeding"] == {"rollouts": 2, "periods": 5}
    assert out["failing"] == {"rollouts": 1, "periods": 5}
    assert out["failing_in_a_cycle"] == {"rollouts": 1, "periods": 5}  # (0, 1, 0, 1)
    assert out["at_rest"] == 1            # the fifth period repeats the fourth
    assert out["after_a_repeat"] == 2
    assert out["already_simulated_same_module"] == 2
    assert out["already_simulated_any_module"] == 3
    assert out["either"] == 2 + 2 + 1     # no period is both in these rollouts
