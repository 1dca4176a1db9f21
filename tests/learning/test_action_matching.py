"""Action matching (``recognition.method: action_matching``): the reliability rises where the
observed move is one of the module's greedy moves, falls where it is not, and holds where the
state stays. Checked on hand-built modules of a 7 x 7 grid (tests/gridworld.py), against the
value-rise reliability computed on the same path."""

from __future__ import annotations

import numpy as np
import pytest
from support.gridworld import RIGHT, UP, Grid

from repro.learning.action_matching import ActionMatching, matches
from repro.learning.recognition import ValueRise
from repro.learning.recognizers import RECOGNIZERS
from repro.pipeline.components import build_recognition
from repro.pipeline.protocol import RecognitionSpec


def _states(grid, module, cells):
    return np.array([grid.state(module, c) for c in cells])


def test_registered_and_built_from_the_protocol():
    assert "action_matching" in RECOGNIZERS.names()
    rec = build_recognition(RecognitionSpec(method="action_matching", beta=0.2, g0=0.4))
    assert isinstance(rec.recognizer, ActionMatching)
    assert rec.recognizer.params() == {"beta": 0.2, "g0": 0.4}


def test_fully_learned_module_matches_every_optimal_move_and_no_other():
    grid = Grid(7, 7)
    m = grid.module()
    grid.teach_everything(m)
    # (3, 0) -> up to (3, 1): shortens the way (goal (3, 6)); right to (4, 0) lengthens it
    s = grid.state(m, (3, 0))
    assert matches(m, s, grid.state(m, (3, 1))) == 1
    assert matches(m, s, grid.state(m, (4, 0))) == -1
    assert matches(m, s, s) == 0
    # from (0, 0) both up and right are optimal: the greedy set holds both
    s = grid.state(m, (0, 0))
    assert matches(m, s, grid.state(m, (0, 1))) == 1
    assert matches(m, s, grid.state(m, (1, 0))) == 1


def test_reliability_by_hand_along_a_path_with_a_detour_and_a_stay():
    grid = Grid(7, 7)
    m = grid.module()
    grid.teach_everything(m)
    # up, up, right (away from x = 3), stay, left, up: +, +, -, 0, +, +
    cells = [(3, 0), (3, 1), (3, 2), (4, 2), (4, 2), (3, 2), (3, 3)]
    g = ActionMatching(beta=0.1, g0=0.5).reliabilities([m], [_states(grid, m, cells)])[0]
    np.testing.assert_allclose(g, [0.5, 0.6, 0.7, 0.6, 0.6, 0.7, 0.8])


def test_a_move_the_module_never_tried_counts_against_it_while_the_value_still_rises():
    """The paper's Fig. 4 argument in one step: a module that only ever went up from (2, 5)
    has never tried right there; seeing the demonstrator go right, to (3, 5) (a cell whose
    value it knows: one step below the goal), action matching finds no greedy move that
    explains it and falls, the value of the new cell is higher and value rise climbs."""
    grid = Grid(7, 7)
    m = grid.module()
    for cell, a in (((2, 5), UP), ((2, 6), RIGHT), ((3, 5), UP)):
        nxt = grid.step(cell, a)
        m.record(grid.state(m, cell), a, grid.state(m, nxt))
    m.plan()
    path = [(2, 5), (3, 5)]
    states = _states(grid, m, path)
    am = ActionMatching().reliabilities([m], [states])[0]
    values = np.array([m.combined_value([s])[0] for s in states])
    vr = ValueRise().reliabilities([m], [states], [values])[0]
    assert values[1] > values[0]
    assert am[1] == pytest.approx(0.4)
    assert vr[1] == pytest.approx(0.6)


def test_clipped_to_the_unit_interval():
    grid = Grid(5, 5)
    m = grid.module()
    grid.teach_everything(m)
    up = [(2, 0), (2, 1), (2, 2), (2, 3), (2, 4)]
    g = ActionMatching(beta=0.3, g0=0.9).reliabilities([m], [_states(grid, m, up)])[0]
    assert g.max() == 1.0
    down = up[::-1][:-1]  # away from the goal every step (the goal cell itself left out)
    g = ActionMatching(beta=0.3, g0=0.2).reliabilities([m], [_states(grid, m, down)])[0]
    assert g.min() == 0.0 and g[-1] == 0.0


def test_beta_and_g0_are_the_recognizers_own_and_an_empty_demonstration_has_no_steps():
    grid = Grid(7, 7)
    m = grid.module()
    grid.teach_everything(m)
    # up (+), right away from x = 3 (-), left back (+), up (+): from g0 = 0.3 by 0.2
    cells = [(3, 0), (3, 1), (4, 1), (3, 1), (3, 2)]
    untaught = grid.module()  # explains no move: down by 0.2 at each one
    states = _states(grid, m, cells)
    g = ActionMatching(beta=0.2, g0=0.3).reliabilities([m, untaught], [states, states])
    np.testing.assert_allclose(g, [[0.3, 0.5, 0.3, 0.5, 0.7], [0.3, 0.1, 0.0, 0.0, 0.0]])
    assert ActionMatching().reliabilities([m], [np.array([], dtype=np.int64)]).shape == (1, 0)
    with pytest.raises(ValueError):  # one state sequence per module
        ActionMatching().reliabilities([m, m], [_states(grid, m, cells)])


class _Stub:
    """A module reduced to what matching reads: ``q_values`` and ``successor_probs``."""

    def __init__(self, q, p):
        self.q, self.p = np.array(q, dtype=float), np.array(p, dtype=float)

    def q_values(self, s):
        return self.q

    def successor_probs(self, s, s_next):
        return self.p


def test_greedy_and_most_likely_actions_take_ties_within_tie_tol():
    from repro.schema import TIE_TOL

    near = 1.0 - TIE_TOL  # exactly at the edge of the tie: still greedy, still a cause
    assert matches(_Stub([1.0, near], [0.0, 1.0]), 0, 1) == 1
    assert matches(_Stub([1.0, 0.5], [0.0, 1.0]), 0, 1) == -1
    assert matches(_Stub([0.5, 1.0], [0.5, 0.5 - TIE_TOL]), 0, 1) == 1
    assert matches(_Stub([0.5, 1.0], [0.5, 0.25]), 0, 1) == -1
    assert matches(_Stub([1.0, 1.0], [0.0, 0.0]), 0, 1) == -1  # nothing explains the move


@pytest.mark.slow
def test_fig4_study_on_a_small_grid_run(tmp_path):
    """``repro run protocols/grid.yaml`` at a small scale, then ``repro fig4``: one table row
    per condition x recognizer x kind of path, each over seeds x behaviors x demonstrations,
    and a verdict line per condition."""
    import csv
    from pathlib import Path

    from click.testing import CliRunner

    from repro.cli import main

    protocol = Path(__file__).resolve().parents[2] / "protocols" / "grid.yaml"
    out = tmp_path / "grid"
    run = CliRunner().invoke(main, ["run", str(protocol), "--out", str(out), "--seeds", "2",
                                    "--episodes", "15", "--quiet", "--no-plots"])
    assert run.exit_code == 0, run.output
    assert "action_matching_period_rate" in (out / "metrics.csv").read_text().split("\n")[0]
    result = CliRunner().invoke(main, ["fig4", str(out), "--demos", "2"])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(open(out / "fig4.csv")))
    assert len(rows) == 2 * 3 * 3
    assert {int(r["n"]) for r in rows} == {2 * 3 * 2}
    assert all(0.0 <= float(r["mean"]) <= 1.0 for r in rows)
    text = (out / "fig4.md").read_text()
    assert text.count("The claim that value rise stays higher") == 2
    assert (out / "figures" / "fig4.png").read_bytes()[:4] == b"\x89PNG"
