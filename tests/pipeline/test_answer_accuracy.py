"""metrics.csv's ``recognition_answer_accuracy`` and ``repro report``'s confusion of the named
answer.

By hand: on a 6 x 2 ``testgrid`` (tests/support/gridworld_world.py) with every start at cell
(1, 0) and a noiseless expert, the test set of every behavior is fixed: west is one move left,
east four moves right then the goal, north one move up (each watched 3 periods more). Modules
whose values are set by hand read them (``binned``):

- west ``V(x) = 0.9^x``, east ``V(x, y) = 0.9^(5 - x)``, north ``V(x, 0) = 0.9^(6 - x)``, and
  ``R(goal) = 1`` for each.
- East's demonstration raises east's and north's values at each of its four moves (east's
  last to its goal): both reliabilities go 0.5, 0.6, 0.7, 0.8, 0.9 and stay, above 0.7 from
  step 3. ``rewarded`` names east (the only goal seen reached among the two); ``period_rate``
  and ``final`` see a tie (east = north), which is wrong.
- West's and north's demonstrations are one move: the shown behavior's reliability rises once,
  to 0.6, never above 0.7; every other value falls or stays. Nothing is named, wrong under
  every rule.

So the accuracy is (west, east, north) = (0, 1, 0) under ``rewarded``, (0, 0, 0) under the
others. The end-to-end test runs real trials on the grid and checks that the report's
confusion, recomputed from the saved final modules, has the column's values on its diagonal.
"""

from __future__ import annotations

import numpy as np
import pytest

from repro.learning import BehaviorModule
from repro.pipeline.components import build_recognition
from repro.pipeline.evaluation import EvaluationSetup, Evaluator
from repro.pipeline.protocol import protocol_from_data
from repro.schema import ANSWER_ACCURACY, RUN_COLUMNS

GRID = {
    "name": "answers", "world": {"name": "testgrid", "params": {"width": 6, "start_columns": 1}},
    "observation": {"expert_noise": 0.0}, "evaluation": {"demonstrations": 2},
    "recognition": {"value": "binned"},
    "conditions": {"self": [{"learn": 1}]}, "episodes": 1, "seeds": 1,
}
HAND_VALUES = {
    "west": lambda x, y: 0.9 ** x,
    "east": lambda x, y: 0.9 ** (5 - x),
    "north": lambda x, y: 0.9 ** (6 - x) if y == 0 else 1.0,
}


class HandModule(BehaviorModule):
    """A module whose recognition value is set by hand per cell, ``R(goal) = 1``."""

    def __init__(self, layout, n_actions: int, width: int, height: int):
        super().__init__(layout.name, layout.var_index, layout.quantizer, n_actions)
        self.hand = np.zeros(self.n_states)
        for x in range(width):
            for y in range(height):
                self.hand[self.project(np.array([x + 0.5, y + 0.5]), False)] = \
                    HAND_VALUES[layout.name](x, y)
        self.hand[self.goal] = 1.0

    def combined_value(self, states):
        return self.hand[np.asarray(states, dtype=np.int64)]


def hand_evaluation(rule: str):
    protocol = protocol_from_data({**GRID, "recognition": {"value": "binned", "answer": rule}})
    setup = EvaluationSetup(protocol, 0)
    modules = [HandModule(lay, len(setup.world.actions), 6, 2) for lay in setup.layouts]
    return Evaluator(setup, build_recognition(protocol.recognition)), modules


@pytest.mark.parametrize("rule, expected", [
    ("rewarded", {"west": 0.0, "east": 1.0, "north": 0.0}),
    ("period_rate", {"west": 0.0, "east": 0.0, "north": 0.0}),
    ("final", {"west": 0.0, "east": 0.0, "north": 0.0}),
])
def test_the_column_is_the_share_named_exactly_right(rule, expected):
    evaluator, modules = hand_evaluation(rule)
    rows, _ = evaluator.evaluate(modules, 0, 0, "self", 0, traces=False)
    assert list(rows[0]) == list(RUN_COLUMNS)  # the new column right after the contract's
    assert {r["behavior"]: r[ANSWER_ACCURACY] for r in rows} == expected
    # east's period rate: above 0.7 on steps 3..7 of the rated 1..7; one-move demos never
    assert {r["behavior"]: r["recognition_period_rate"] for r in rows} == pytest.approx(
        {"west": 0.0, "east": 5 / 7, "north": 0.0})


def test_the_answers_behind_the_column():
    evaluator, modules = hand_evaluation("rewarded")
    # (shown, named) per test demonstration, two of each: east named, the others nothing
    assert evaluator.answers(modules) == [(0, ()), (0, ()), (1, (1,)), (1, (1,)), (2, ()),
                                          (2, ())]
    evaluator, modules = hand_evaluation("period_rate")
    assert [a for j, a in evaluator.answers(modules) if j == 1] == [(1, 2), (1, 2)]  # a tie


# ---------------------------------------------------------------------------------------------
# Real trials on the grid, and repro report's confusion from their saved modules

RUN = {
    "name": "grid-answers", "world": {"name": "testgrid"},
    "conditions": {"self": [{"learn": 6}], "observation": [{"observe": 3}, {"learn": 3}]},
    "evaluation": {"demonstrations": 2},
    "episodes": 30, "seeds": 2,
}


@pytest.fixture(scope="module")
def grid_run(tmp_path_factory):
    from repro.pipeline.integrity import read_results
    from repro.pipeline.runner import run_protocol

    out = tmp_path_factory.mktemp("grid") / "run"
    run_protocol(protocol_from_data(RUN), out, jobs=1, progress=False, plots=False,
                 log=lambda line: None)
    return read_results(out)


def test_untrained_modules_name_nothing(grid_run):
    # At episode 0 every value is 0 (and R(goal) too): no reliability rises, nothing is named.
    first = [r for r in grid_run.metrics if r["episode"] == 0]
    assert first and all(r[ANSWER_ACCURACY] == 0.0 for r in first)


def test_the_report_confusion_has_the_column_on_its_diagonal(grid_run):
    from repro.studies.answers import report, test_set_rows

    rows = test_set_rows(grid_run)
    protocol = grid_run.protocol
    names = protocol.behavior_names()
    for condition in protocol.conditions:
        last = max(r["episode"] for r in grid_run.metrics if r["condition"] == condition)
        for k in range(protocol.seeds):
            mine = [r for r in rows if (r["condition"], r["seed"]) == (condition, k)]
            for b in names:
                shown = [r for r in mine if r["shown"] == b]
                assert sum(r["count"] for r in shown) == 2  # every test demonstration once
                right = sum(r["count"] for r in shown if r["named"] == b) / 2
                column = next(r[ANSWER_ACCURACY] for r in grid_run.metrics if (
                    r["condition"], r["seed"], r["episode"], r["behavior"]) ==
                    (condition, k, last, b))
                assert right == column, (condition, k, b)
    text = report(grid_run)
    assert "## The named answer at the last evaluation point (testgrid)" in text
    for condition in protocol.conditions:
        assert f"### {condition} (episode 30): shown x named" in text
    # Starts lie in columns 1..2 of the bottom row: west's demonstrations are one or two moves,
    # north's one, so the shown reliability rises at most twice, to 0.7, never above it: never
    # named right, however well learned. East, far from every start, is learned by watching.
    assert all(r["named"] != r["shown"] for r in rows if r["shown"] in ("west", "north"))
    east = {c: sum(r["count"] for r in rows if (r["condition"], r["shown"], r["named"]) ==
                   (c, "east", "east")) for c in protocol.conditions}
    assert east["observation"] > east["self"]


def test_the_report_names_a_missing_or_foreign_models_file(grid_run, tmp_path):
    import shutil

    from repro.errors import ReproError
    from repro.pipeline.integrity import read_results
    from repro.studies.answers import test_set_rows

    copy = tmp_path / "copy"
    shutil.copytree(grid_run.path, copy)
    (copy / "models" / "self-seed1.npz").unlink()
    with pytest.raises(ReproError, match="self-seed1.npz"):
        test_set_rows(read_results(copy))
    shutil.copy(copy / "models" / "self-seed0.npz", copy / "models" / "self-seed1.npz")
    (copy / "models" / "self-seed1.npz").write_bytes(b"not an archive")
    with pytest.raises(ReproError, match="self-seed1.npz"):
        test_set_rows(read_results(copy))
    shutil.rmtree(copy / "models")
    assert test_set_rows(read_results(copy)) == []


def test_a_trial_file_written_before_the_column_is_recomputed_not_trusted(grid_run, tmp_path):
    import json

    from repro.pipeline.integrity import Damaged, load_trial

    data = json.loads((grid_run.path / "trials" / "self-seed0.json").read_text())
    for row in data["metrics"]:
        del row[ANSWER_ACCURACY]
    path = tmp_path / "self-seed0.json"
    path.write_text(json.dumps(data))
    with pytest.raises(Damaged, match="lacks recognition_answer_accuracy"):
        load_trial(path, grid_run.protocol, "self", 0)
