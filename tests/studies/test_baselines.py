"""`repro baselines`: the learning rules and recognizers tabulated from a finished study."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

from repro.cli import main

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

BASE = """\
name: tinyb
world: {name: tabletop}
behaviors: [blue_to_cyan, red_to_cyan]
conditions:
  self: [{learn: 2}]
  observation: [{observe: 2}, {learn: 2}]
evaluation:
  {placements: 4, demonstrations: 2, steps: 20, recognizers: [value_rise, inverse_planning]}
learner: {episode_steps: 20}
episodes: 4
seeds: 1
"""
ABLATION = """\
base: tiny.yaml
variants:
  paper: [learner.observation_rule=paper]
  labelled: [learner.observation_rule=labelled]
"""


def _rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def test_baselines_tables_and_what_inverse_planning_sees(tmp_path):
    (tmp_path / "tiny.yaml").write_text(BASE)
    (tmp_path / "b.yaml").write_text(ABLATION)
    out = tmp_path / "b"
    runner = CliRunner()
    early = runner.invoke(main, ["baselines", str(tmp_path / "b.yaml"), "--out", str(out)])
    assert early.exit_code == 2 and "repro ablate" in early.output
    assert len(early.output.strip().splitlines()) == 1
    ran = runner.invoke(main, ["ablate", str(tmp_path / "b.yaml"), "--out", str(out), "--jobs",
                               "1", "--quiet"], catch_exceptions=False)
    assert ran.exit_code == 0, ran.output
    result = runner.invoke(main, ["baselines", str(tmp_path / "b.yaml"), "--out", str(out),
                                  "--no-plots"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    text = (out / "baselines.md").read_text()
    assert "`paper`" in text and "`labelled`" in text and "What inverse planning sees" in text
    metrics = _rows(out / "paper" / "metrics.csv")
    last = max(int(r["episode"]) for r in metrics)
    table = _rows(out / "baselines.csv")
    seen = _rows(out / "inverse_planning.csv")
    assert [r["behavior"] for r in seen] == ["blue_to_cyan", "red_to_cyan"]
    for r in seen:
        # Recomputed from the saved learners, the configured recognizer gives the rate the
        # trials measured themselves at their last evaluation point.
        mine = [m for m in metrics if m["behavior"] == r["behavior"]
                and m["condition"] == "observation" and int(m["episode"]) == last]
        want = np.mean([float(m["inverse_planning_period_rate"]) for m in mine])
        assert float(r["period_rate (as configured)"]) == pytest.approx(want, abs=1e-12)
        for k in ("repeat_share", "shown_goal_most_likely"):
            assert 0.0 <= float(r[k]) <= 1.0
        # and the table's last-point row of inverse planning says the same
        row = next(t for t in table if t["recognizer"] == "inverse_planning"
                   and t["behavior"] == r["behavior"] and t["point"] == "last"
                   and t["condition"] == "observation" and float(t["noise"]) == 1.0)
        assert float(row["period_rate"]) == pytest.approx(want, abs=1e-12)
    assert {float(t["noise"]) for t in table} == {1.0, 2.0, 4.0}
    readings = _rows(out / "readings.csv")
    assert {(r["value"], float(r["noise"])) for r in readings} == {
        (v, f) for v in ("binned", "interpolated") for f in (1.0, 2.0, 4.0)}
    assert all(0.0 <= float(r["period_rate"]) <= 1.0 for r in readings)
    assert "The value recognition reads" in text
