"""Ablations: variants run as ordinary results directories, compared in one table."""

from __future__ import annotations

import csv

from click.testing import CliRunner

from repro.cli import main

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
