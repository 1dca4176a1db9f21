"""Variants of an ablation against a reference variant's learning alone (``compare_to``), on
curves small enough to work out by hand."""

from __future__ import annotations

import pytest

from repro.analysis.ablation import versus_rows
from repro.fileio import csv_text
from repro.schema import METRIC_COLUMNS


def write(folder, curves):
    """curves: {(condition, seed): [success at episodes 0, 15, 30]}."""
    folder.mkdir(parents=True)
    rows = [{"condition": c, "seed": s, "episode": e, "own_episodes": e, "behavior": "b",
             "success_rate": v, "recognition_performance": 0.0, "recognition_period_rate": 0.0}
            for (c, s), vs in curves.items() for e, v in zip((0, 15, 30), vs)]
    (folder / "metrics.csv").write_text(csv_text(METRIC_COLUMNS, rows))


def test_differences_are_the_mean_over_points_paired_by_seed(tmp_path):
    # AUC = mean over the three evaluation points. Reference self: seed 0 (0, .2, .4) -> .2,
    # seed 1 (0, .4, .8) -> .4. Model-free self: (0, .1, .2) -> .1 and (0, .1, .5) -> .2,
    # so its difference is (.1 - .2 + .2 - .4) / 2 = -.15, the same -.1 and -.2 per seed.
    write(tmp_path / "ref", {("self", 0): [0, .2, .4], ("self", 1): [0, .4, .8]})
    write(tmp_path / "mf", {("self", 0): [0, .1, .2], ("self", 1): [0, .1, .5]})
    rows = versus_rows(tmp_path, ["ref", "mf"], "ref")
    got = {(r["variant"], r["axis"]): r for r in rows if r["condition"] == "self"}
    assert got["ref", "episode"]["difference"] == pytest.approx(0.0)
    mf = got["mf", "episode"]
    assert mf["difference"] == pytest.approx(-0.15)
    # two paired differences, -0.1 and -0.2: every bootstrap mean lies between them
    assert -0.2 - 1e-12 <= mf["ci_low"] <= mf["ci_high"] <= -0.1 + 1e-12
    assert got["mf", "own_episodes"]["difference"] == pytest.approx(-0.15)


def test_first_point_of_the_mean_curve_at_the_level_by_hand(tmp_path):
    from repro.analysis.ablation import reach_markdown, reach_rows

    # ref self: means (0, .3, .6) never reach 0.8; mf self: (0, .85, .9) -> 15; mf
    # observation: (0, .7, .85) -> 30.
    write(tmp_path / "ref", {("self", 0): [0, .2, .4], ("self", 1): [0, .4, .8]})
    write(tmp_path / "mf", {("self", 0): [0, .7, .8], ("self", 1): [0, 1.0, 1.0],
                            ("observation", 0): [0, .6, .8], ("observation", 1): [0, .8, .9]})
    rows = reach_rows(tmp_path, ["ref", "mf"], level=0.8)
    got = {(r["variant"], r["condition"], r["axis"]): r["first"] for r in rows}
    assert got["ref", "self", "episode"] is None
    assert got["mf", "self", "episode"] == 15 and got["mf", "observation", "episode"] == 30
    assert got["mf", "self", "own_episodes"] == 15
    text = reach_markdown(rows)
    assert "| `ref` | self | — |" in text and "| `mf` | observation | 30 |" in text
