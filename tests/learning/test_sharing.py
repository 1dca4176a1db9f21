"""learner.shared_hold: what a module that did not choose the action records of a hold.

A corridor in state-vector form: the robot moves +1 m per control period along x; module
``coarse`` sees x in 2 bins of 2 m, module ``fine`` in 4 bins of 1 m. ``coarse`` acts: its
hold of ``right`` lasts until its own state changes. The transitions each reading records
are worked out by hand in each test.
"""

import numpy as np
import pytest

from repro.learning import BehaviorModule, Quantizer
from repro.learning.sharing import SHARED_HOLDS, ActingHold, OwnHold

RIGHT, LEFT = 0, 1


def modules():
    coarse = BehaviorModule("coarse", (0,), Quantizer([0], [4], [2]), 2)  # goal state 2
    fine = BehaviorModule("fine", (0,), Quantizer([0], [4], [4]), 2)  # goal state 4
    return [coarse, fine]


def counted(m):
    src, act, dst, cnt = m.forward_model()
    return sorted(zip(src.tolist(), act.tolist(), dst.tolist(), cnt.tolist()))


def drive(sharing, mods, holds, goals=None):
    """``holds``: per decision, (action, [x after each period]); coarse acts. ``goals``:
    {(decision, period): module index whose goal latched in that period}."""
    goals = goals or {}
    x = 0.5
    for k, (action, xs) in enumerate(holds):
        states = [m.project(np.array([x]), False) for m in mods]
        sharing.decide(mods, 0, states, action)
        latched_all = np.zeros(2, dtype=bool)
        for t, x in enumerate(xs):
            latched = np.zeros(2, dtype=bool)
            if (k, t) in goals:
                latched[goals[k, t]] = True
            latched_all |= latched
            sharing.period(mods, np.array([x]), latched)
        sharing.end_hold(mods, states, action, np.array([x]), latched_all)
    sharing.end_episode(mods)


def test_acting_records_the_acting_modules_hold_for_everyone():
    # coarse holds right from x=0.5 until it leaves bin 0: periods to 1.5, 2.5 -> one hold.
    mods = modules()
    drive(ActingHold(), mods, [(RIGHT, [1.5, 2.5])])
    assert counted(mods[0]) == [(0, RIGHT, 1, 1)]
    assert counted(mods[1]) == [(0, RIGHT, 2, 1)]  # fine jumps 0 -> 2 in one transition


def test_own_cuts_where_each_modules_own_state_changes():
    mods = modules()
    drive(OwnHold(max_hold=10), mods, [(RIGHT, [1.5, 2.5])])
    assert counted(mods[0]) == [(0, RIGHT, 1, 1)]  # the acting module: as under acting
    assert counted(mods[1]) == [(0, RIGHT, 1, 1), (1, RIGHT, 2, 1)]


def test_own_keeps_a_piece_open_across_decisions_of_the_same_action():
    # coarse holds to x=2.5 (bin 1), then again right to x=4.5 (out of range: stays bin 1
    # for 2 periods, max_hold 2 ends it); fine: 0->1, 1->2, 2->3, then 3 stays 1 period and
    # the episode ends: a stay of the piece that ran out of periods.
    mods = modules()
    drive(OwnHold(max_hold=2), mods, [(RIGHT, [1.5, 2.5]), (RIGHT, [3.5, 3.9])])
    assert counted(mods[0]) == [(0, RIGHT, 1, 1), (1, RIGHT, 1, 1)]
    assert counted(mods[1]) == [(0, RIGHT, 1, 1), (1, RIGHT, 2, 1), (2, RIGHT, 3, 1),
                                (3, RIGHT, 3, 1)]
    mods = modules()
    drive(ActingHold(), mods, [(RIGHT, [1.5, 2.5]), (RIGHT, [3.5, 3.9])])
    assert counted(mods[1]) == [(0, RIGHT, 2, 1), (2, RIGHT, 3, 1)]


def test_own_drops_a_piece_cut_by_another_action_and_ends_at_a_goal():
    # Here fine acts (listed first). Right from x=0.5 to 1.5 ends fine's hold (bin 0 -> 1)
    # while coarse stays in its bin 0: coarse's piece (0, right) is still open when fine turns
    # left, and is dropped, not counted as a stay. Then left to x=0.6 ends fine's hold again,
    # and coarse's goal latches in that period: (0, left) -> goal.
    fine, coarse = modules()[::-1]
    drive(OwnHold(max_hold=10), [fine, coarse], [(RIGHT, [1.5]), (LEFT, [0.6])],
          goals={(1, 0): 1})
    assert counted(coarse) == [(0, LEFT, coarse.goal, 1)]
    assert counted(fine) == [(0, RIGHT, 1, 1), (1, LEFT, 0, 1)]
    fine, coarse = modules()[::-1]
    drive(ActingHold(), [fine, coarse], [(RIGHT, [1.5]), (LEFT, [0.6])], goals={(1, 0): 1})
    assert counted(coarse) == [(0, RIGHT, 0, 1), (0, LEFT, coarse.goal, 1)]


def test_own_and_acting_agree_for_the_acting_module():
    holds = [(RIGHT, [1.5, 2.5]), (LEFT, [1.5, 0.5]), (RIGHT, [1.2, 1.8])]
    a, b = modules(), modules()
    drive(ActingHold(max_hold=10), a, holds)
    drive(OwnHold(max_hold=10), b, holds)
    assert counted(a[0]) == counted(b[0])


def test_the_registry_names_both_readings():
    assert SHARED_HOLDS.names() == ("acting", "own")
    with pytest.raises(ValueError):
        OwnHold(max_hold=0)
