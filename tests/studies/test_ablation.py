"""Ablations: variants run as ordinary results directories, compared in one table."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

from repro.cli import main

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

BASE = """\
name: tiny
world: {name: tabletop}
behaviors: [blue_to_cyan, red_to_cyan]
conditions:
  self: [{learn: 2}]
  observation: [{observe: 1}, {learn: 1}]
evaluation: {placements: 4, demonstrations: 1, steps: 20}
learner: {episode_steps: 20}
episodes: 4
seeds: 2
"""
ABLATION = """\
base: tiny.yaml
overrides: [seeds=2]
variants:
  default: []
  zero: [learner.untried=zero]
"""


def test_ablation_runs_each_variant_and_tabulates_them(tmp_path):
    (tmp_path / "tiny.yaml").write_text(BASE)
    (tmp_path / "abl.yaml").write_text(ABLATION)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["ablate", str(tmp_path / "abl.yaml"), "--out", str(out),
                                       "--jobs", "1", "--quiet"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    for variant in ("default", "zero"):
        assert (out / variant / "metrics.csv").is_file()
    assert "untried: zero" in (out / "zero" / "protocol.yaml").read_text()
    with open(out / "ablation.csv") as fh:
        rows = list(csv.DictReader(fh))
    # 2 variants x 2 behaviors x 2 axes
    assert len(rows) == 8
    assert {r["variant"] for r in rows} == {"default", "zero"}
    text = (out / "ablation.md").read_text()
    assert "`default`" in text and "`zero`" in text and "learner.untried=zero" in text


def test_a_bad_variant_is_reported_before_anything_runs(tmp_path):
    (tmp_path / "tiny.yaml").write_text(BASE)
    (tmp_path / "abl.yaml").write_text(ABLATION.replace("untried=zero", "untried=never"))
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["ablate", str(tmp_path / "abl.yaml"), "--out", str(out)])
    assert result.exit_code == 2
    assert "learner.untried" in result.output and not out.exists()


def test_mechanisms_of_saved_learners(tmp_path):
    from repro.pipeline.models import load_models
    from repro.studies.mechanisms import observed_q_table

    (tmp_path / "tiny.yaml").write_text(BASE.replace("episodes: 4", "episodes: 8"))
    out = tmp_path / "run"
    runner = CliRunner()
    assert runner.invoke(main, ["run", str(tmp_path / "tiny.yaml"), "--out", str(out),
                                "--jobs", "1", "--quiet", "--no-plots"]).exit_code == 0
    result = runner.invoke(main, ["mechanisms", str(out), "--placements", "9"],
                           catch_exceptions=False)
    assert result.exit_code == 0, result.output
    with open(out / "mechanisms.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * 2  # 2 seeds x 2 behaviors of the observation condition
    for r in rows:
        for k in ("observed_coverage", "observed_policy_success", "final_success"):
            assert 0 <= float(r[k]) <= 1
    # Q^o by hand for one tried pair: mean over its successors of R + gamma V^o
    _, modules, _ = load_models(out / "models/observation-seed0.npz")
    m = modules[0]
    src, act, dst, cnt = m.forward_model()
    s, a = int(src[0]), int(act[0])
    sel = (src == s) & (act == a)
    expect = np.sum(cnt[sel] * (m.reward_model[dst[sel]] + m.gamma * m.observed_value[dst[sel]]))
    assert np.isclose(observed_q_table(m)[s, a], expect / cnt[sel].sum())


def test_random_exploration_success_at_the_extremes():
    from repro.pipeline.protocol import protocol_from_data
    from repro.studies.difficulty import random_exploration_success

    def rate(goal_radius, steps):
        proto = protocol_from_data({
            "name": "d", "world": {"name": "soccer", "params": {"goal_radius": goal_radius}},
            "behaviors": ["approach_goal"], "evaluation": {"placements": 6},
            "learner": {"episode_steps": steps}})
        return random_exploration_success(proto)["approach_goal"]

    # (a goal radius that holds at the start is refused by the world's own cross-checks)
    assert rate(1e-4, 10) == 0.0  # nobody lands on the goal point itself in 10 periods
    # the nearest starts are 1 m from the goal point: 10 periods of random actions never get
    # within 0.99 m, 1500 periods do from some starts
    assert rate(0.99, 10) == 0.0 < rate(0.99, 1500)


def test_difficulty_command_writes_figure_and_table(tmp_path):
    (tmp_path / "tiny.yaml").write_text(BASE)
    out = tmp_path / "run"
    runner = CliRunner()
    assert runner.invoke(main, ["run", str(tmp_path / "tiny.yaml"), "--out", str(out),
                                "--jobs", "1", "--quiet", "--no-plots"]).exit_code == 0
    result = runner.invoke(main, ["difficulty", str(out), "--out", str(tmp_path / "d")],
                           catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"
    with open(tmp_path / "d.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["behavior"] for r in rows] == ["blue_to_cyan", "red_to_cyan"]
    assert all(0 <= float(r["random_success"]) <= 1 for r in rows)
    assert {r["study"] for r in rows} == {"run"}
    bad = runner.invoke(main, ["difficulty", str(tmp_path)])
    assert bad.exit_code == 2 and "not a results directory" in bad.output
    # --behaviors keeps only the named ones; an unknown name is one line, exit 2
    one = runner.invoke(main, ["difficulty", str(out), "--out", str(tmp_path / "e"),
                               "--behaviors", "red_to_cyan"], catch_exceptions=False)
    assert one.exit_code == 0, one.output
    with open(tmp_path / "e.csv") as fh:
        assert [r["behavior"] for r in csv.DictReader(fh)] == ["red_to_cyan"]
    typo = runner.invoke(main, ["difficulty", str(out), "--behaviors", "red_to_cyna"])
    assert typo.exit_code == 2 and "red_to_cyna" in typo.output
    assert len(typo.output.strip().splitlines()) == 1


def test_a_variant_equal_to_a_full_study_reuses_its_trials(tmp_path):
    import json

    results = tmp_path / "results"
    (tmp_path / "tiny.yaml").write_text(BASE)
    (tmp_path / "abl.yaml").write_text(ABLATION.replace("seeds=2", "seeds=1"))
    runner = CliRunner()
    assert runner.invoke(main, ["run", str(tmp_path / "tiny.yaml"), "--out",
                                str(results / "tiny"), "--jobs", "1", "--quiet",
                                "--no-plots"]).exit_code == 0
    out = results / "ablations" / "abl"  # as `repro ablate` lays it out by default
    result = runner.invoke(main, ["ablate", str(tmp_path / "abl.yaml"), "--out", str(out),
                                  "--jobs", "1", "--quiet"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    # `default` is the full study's protocol: its one seed is copied, not run; seed 1 is not
    # copied because this study does not run it. `zero` differs and is computed.
    assert sorted(p.name for p in (out / "default" / "trials").iterdir()) == [
        "observation-seed0.json", "self-seed0.json"]
    for name in ("observation-seed0.json", "self-seed0.json"):
        assert ((out / "default" / "trials" / name).read_bytes()
                == (results / "tiny" / "trials" / name).read_bytes())
    assert json.loads((out / "default" / "manifest.json").read_text())["trials_run"] == 0
    assert json.loads((out / "zero" / "manifest.json").read_text())["trials_run"] == 2
    # and the copied seed's rows are the full study's seed-0 rows
    with open(results / "tiny" / "metrics.csv") as fh:
        full = [r for r in csv.DictReader(fh) if r["seed"] == "0"]
    with open(out / "default" / "metrics.csv") as fh:
        assert list(csv.DictReader(fh)) == full
    # Another folder's ablation with the `zero` variant starts from this one's trials.
    other = results / "model-free" / "tiny"
    result = runner.invoke(main, ["ablate", str(tmp_path / "abl.yaml"), "--out", str(other),
                                  "--jobs", "1", "--quiet", "--variant", "zero"],
                           catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert json.loads((other / "zero" / "manifest.json").read_text())["trials_run"] == 0
    assert ((other / "zero" / "metrics.csv").read_bytes()
            == (out / "zero" / "metrics.csv").read_bytes())


def test_tables_only_remakes_a_committed_study_from_its_metrics_alone(tmp_path):
    """A committed ablation keeps its variants' tables but not their trial files: --tables-only
    runs nothing and gives the committed side-by-side table back, byte for byte."""
    import shutil
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    committed = root / "results" / "ablations" / "tabletop-share"
    out = tmp_path / "tabletop-share"
    shutil.copytree(committed, out)
    for name in ("ablation.md", "ablation.csv"):
        (out / name).unlink()
    result = CliRunner().invoke(main, ["ablate", str(root / "protocols" / "ablations" /
                                                     "tabletop-share.yaml"),
                                       "--out", str(out), "--tables-only", "--quiet"])
    assert result.exit_code == 0, result.output
    assert not any(out.glob("*/trials")), "nothing may run"
    for name in ("ablation.md", "ablation.csv"):
        assert (out / name).read_bytes() == (committed / name).read_bytes(), name
