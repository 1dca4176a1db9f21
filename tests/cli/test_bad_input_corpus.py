"""Bad inputs: protocols that parse but would crash, hang or mean
nothing; output paths that cannot be written; demonstration, models and results files that
would mislead. Every one: exit 2, one line ``repro: error: ...``, no traceback, nothing
written."""

from __future__ import annotations

import json
import os

import pytest
from click.testing import CliRunner

from repro.cli import main

BASE = "name: t\nworld: {name: soccer}\nepisodes: 3\nseeds: 1\n"
TABLE = "name: t\nworld: {name: tabletop}\nepisodes: 3\nseeds: 1\n"


def soccer(params: str) -> str:
    return f"name: t\nworld:\n  name: soccer\n  params: {{{params}}}\nepisodes: 3\nseeds: 1\n"


def tabletop(params: str) -> str:
    return f"name: t\nworld:\n  name: tabletop\n  params: {{{params}}}\nepisodes: 3\nseeds: 1\n"


# case -> (protocol text, the key path the error must name, the line it must name)
PROTOCOLS = {
    "no_behaviors": (BASE + "behaviors: []\n", "behaviors", 5),
    "nothing_shown": (BASE + "observation: {show: []}\n", "observation.show", 5),
    "zero_placements": (BASE + "evaluation: {placements: 0}\n", "evaluation.placements", 5),
    "negative_placements": (BASE + "evaluation: {placements: -3}\n", "evaluation.placements", 5),
    "too_many_placements": (BASE + "evaluation: {placements: 100000}\n",
                            "evaluation.placements", 5),
    "tiny_physics_dt": (soccer("physics_dt: 1e-9"), "world.params.physics_dt", 4),
    "cells_outside_field": (soccer("cell_x: [100, 200]"), "world.params.cell_x.0", 4),
    "huge_robot": (soccer("robot_radius: 10"), "world.params.robot_radius", 4),
    "huge_field": (soccer("field_length: 1e9"), "world.params.field_length", 4),
    "robots_overlap_in_cells": (soccer("robot_radius: 0.62, jitter: 0"), "world.params.cell_x",
                                4),
    "duplicate_cells": (soccer("cell_x: [1.0, 1.0, 3.0]"), "world.params.cell_x", 4),
    "ball_wider_than_goal": (soccer("goal_low: 1.9, goal_high: 2.0"),
                             "world.params.ball_radius", 4),
    "bouncier_than_1": (soccer("elasticity: 1.5"), "world.params.elasticity", 4),
    "goal_point_off_field": (soccer("goal_point: [60, 2]"), "world.params.goal_point", 4),
    "start_at_goal": (soccer("goal_radius: 1.5"), "world.params.goal_radius", 4),
    "distance_range_clips": (soccer("distance_max: 1.0"), "world.params.distance_max", 4),
    "period_shorter_than_step": (soccer("control_period: 0.01, physics_dt: 0.02"),
                                 "world.params.physics_dt", 4),
    "slop_as_big_as_ball": (soccer("collision_slop: 0.1"), "world.params.collision_slop", 4),
    "zero_bins_world": (soccer("bins: 0"), "world.params.bins", 4),
    "too_many_substeps": (tabletop("substeps: 1000"), "world.params.substeps", 4),
    "box_off_table": (tabletop("red_box: [5, 5]"), "world.params.red_box", 4),
    "palm_on_far_half": (tabletop("eval_palm_y: [0.6]"), "world.params.eval_palm_y.0", 4),
    "box_outruns_bound": (tabletop("box_speed_bound: 0.1"), "world.params.box_speed_bound", 4),
    "box_starts_on_area": (tabletop("blue_box: [0.75, 0.45]"), "world.params.blue_box", 4),
    "boxes_overlap": (tabletop("blue_box: [1.05, 0.6]"), "world.params.blue_box", 4),
    "huge_palm": (tabletop("palm_radius: 0.5"), "world.params.palm_radius", 4),
    "tiny_distance_range": (tabletop("distance_range: 0.1"), "world.params.distance_range", 4),
    "gamma_one": (BASE + "learner: {gamma: 1}\n", "learner.gamma", 5),
    "infinite_range": (BASE + "learner: {ranges: {d_b: [0, .inf]}}\n", "learner.ranges.d_b", 5),
    "no_demonstrations": (BASE + "evaluation: {demonstrations: 0}\n",
                          "evaluation.demonstrations", 5),
    "tabletop_zero_placements": (TABLE + "evaluation: {placements: 0}\n",
                                 "evaluation.placements", 5),
}


def run_cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def assert_one_line_error(result, *words):
    assert result.exit_code == 2, (result.exit_code, result.output)
    text = result.output.strip()
    assert "\n" not in text, text
    assert text.startswith("repro: error: "), text
    assert "Traceback" not in result.output
    for w in words:
        assert w in text, (w, text)


@pytest.mark.parametrize("case", sorted(PROTOCOLS))
def test_a_meaningless_protocol_is_refused_by_validate_and_run_alike(tmp_path, case):
    text, key, line = PROTOCOLS[case]
    path = tmp_path / "p.yaml"
    path.write_text(text)
    where = f"{path}:{line}: {key}:"
    assert_one_line_error(run_cli("validate", path), where)
    out = tmp_path / "out"
    assert_one_line_error(run_cli("run", path, "--out", out, "--quiet"), where)
    assert not out.exists()


def test_yaml_1e_minus_9_is_a_number_not_text(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(soccer("physics_dt: 1e-9"))
    result = run_cli("validate", path)
    assert "physics steps per period" in result.output and "'1e-9'" not in result.output


def test_an_override_of_a_phase_is_blamed_on_the_override_and_its_key(tmp_path):
    path = tmp_path / "base.yaml"
    path.write_text(BASE + "conditions:\n  self: [{learn: 3}]\n")
    result = run_cli("validate", path, "--set", "conditions.self.0.learn=0")
    assert_one_line_error(result, "--set conditions.self.0.learn=0: conditions.self.0.learn:")
    assert "base.yaml" not in result.output


def test_episodes_and_seeds_options_are_blamed_as_typed(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(BASE)
    result = run_cli("run", path, "--episodes", 2000000, "--out", tmp_path / "o", "--quiet")
    assert_one_line_error(result, "--episodes 2000000: episodes:")
    assert "--set" not in result.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("args, words", [
    (["run", "p.yaml", "--bogus"], ["repro: error: run:", "--bogus", "repro run --help"]),
    (["run", "p.yaml", "--episodes", "0"], ["repro: error: run:", "--episodes"]),
    (["validate", "p.yaml", "--episodes", "3"], ["validate:", "--episodes"]),
    (["nope"], ["repro: error: No such command 'nope'", "see repro --help"]),
    (["run"], ["run:", "PROTOCOL"]),
    (["demonstrate", "chess", "pass"], ["demonstrate:", "chess"]),
])
def test_click_usage_errors_are_one_line_like_every_other(tmp_path, args, words):
    os.chdir(tmp_path)
    (tmp_path / "p.yaml").write_text(BASE)
    assert_one_line_error(run_cli(*args), *words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.yaml"]


@pytest.mark.parametrize("option", ["--out", "--gif"])
def test_demonstrate_checks_every_output_path_before_writing(tmp_path, option):
    good = tmp_path / "d.jsonl"
    args = ["--out", tmp_path / "nodir" / "x.jsonl"] if option == "--out" else [
        "--out", good, "--gif", tmp_path / "nodir" / "x.gif"]
    result = run_cli("demonstrate", "soccer", "pass", *args)
    assert_one_line_error(result, option, "no such directory")
    assert list(tmp_path.iterdir()) == []


def test_difficulty_by_default_does_not_touch_the_committed_figure():
    opt = next(p for p in main.commands["difficulty"].params if p.name == "out")
    assert not str(opt.default).startswith("results")


# ---- demonstration and models files ---------------------------------------------------------

FRAME = {"t": 0.0, "demonstrator": [1.0, 2.0], "ball": [2.0, 2.0], "teammate": [3.0, 1.0]}


def frames(*times, **point):
    return [{**FRAME, **point, "t": t} for t in times]


DEMOS = {
    "overflowing_point": (frames(0.0, 0.2, ball=[1e300, 1e300]), "frames[0].ball"),
    "far_point": (frames(0.0, 0.2, teammate=[5000.0, 1.0]), "frames[0].teammate"),
    "frames_one_second_apart": (frames(0.0, 1.0, 2.0), "frames[1].t"),
    "negative_start": (frames(-5.0, -4.8), "frames[0].t"),
}


@pytest.mark.parametrize("case", sorted(DEMOS))
def test_a_demonstration_that_means_nothing_is_refused(tmp_path, models_file, case):
    fr, place = DEMOS[case]
    path = tmp_path / "d.jsonl"
    path.write_text(json.dumps({"world": "soccer", "label": "pass", "frames": fr}) + "\n")
    assert_one_line_error(run_cli("recognize", models_file, path), f"{path}:1: {place}")


@pytest.mark.parametrize("content", [None, b"just some text\n", b"\x93NUMPY garbage"])
def test_a_missing_or_foreign_models_file_is_one_line_without_numpy_advice(tmp_path, content):
    models = tmp_path / "m.npz"
    if content is not None:
        models.write_bytes(content)
    demos = tmp_path / "d.jsonl"
    demos.write_text(json.dumps({"world": "soccer", "label": None, "frames": frames(0.0)}) + "\n")
    result = run_cli("recognize", models, demos)
    assert_one_line_error(result, str(models))
    assert "pickle" not in result.output


def test_recognize_says_none_when_no_value_rises_and_ends_with_a_summary(tmp_path):
    """A learner with all-zero values (no episode reached a goal) recognizes nothing."""
    from repro.pipeline.protocol import protocol_from_data
    from repro.pipeline.runner import run_protocol

    out = tmp_path / "run"
    proto = protocol_from_data({
        "name": "z", "world": {"name": "soccer"}, "episodes": 1, "seeds": 1,
        "behaviors": ["approach_goal"], "conditions": {"self": [{"learn": 1}]},
        "evaluation": {"placements": 1, "demonstrations": 1, "steps": 1},
        "learner": {"episode_steps": 1},
    })
    run_protocol(proto, out, jobs=1, progress=False, plots=False)
    demos = tmp_path / "d.jsonl"
    far = {"demonstrator": [1.0, 1.0]}  # 5.1 m from the goal, standing still: no rise
    lines = [json.dumps({"world": "soccer", "label": lab, "frames": frames(0.0, 0.2, **far)})
             for lab in ("approach_goal", "pass", None)]
    demos.write_text("\n".join(lines) + "\n")
    result = run_cli("recognize", out / "models" / "self-seed0.npz", demos)
    assert result.exit_code == 0, result.output
    rows = result.output.strip().splitlines()
    assert len(rows) == 3 * 3 + 3, rows  # answer, set, period rates per demonstration
    assert [r.split(" answer=")[1] for r in rows[0:9:3]] == ["none"] * 3, rows
    assert all(r == "   set: empty (no g above the threshold)" for r in rows[1:9:3]), rows
    assert rows[9:] == ["approach_goal: 0 of 1 named right", "pass: 0 of 1 named right",
                        "1 demonstration(s) without a label"]
    js = json.loads(run_cli("recognize", out / "models" / "self-seed0.npz", demos,
                            "--json").output)
    assert [r["recognized"] for r in js] == [None, None, None]
    assert [r["answer"] for r in js] == [[], [], []]
    assert all(step == [] for r in js for step in r["set"])


# ---- results directories ---------------------------------------------------------------------

HEADER = ("condition,seed,episode,own_episodes,behavior,success_rate,recognition_performance,"
          "recognition_period_rate\n")


@pytest.mark.parametrize("command", ["plot", "report"])
def test_a_header_only_metrics_file_is_refused(tmp_path, command):
    (tmp_path / "metrics.csv").write_text(HEADER)
    assert_one_line_error(run_cli(command, tmp_path), f"{tmp_path / 'metrics.csv'}:1")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.csv"]


def test_report_on_one_seed_is_inconclusive_everywhere(tmp_path):
    rows = [HEADER]
    for cond, rate in (("self", 0.1), ("observation", 0.9)):
        for ep, frac in ((0, 0.0), (10, 0.5), (20, 1.0)):
            for b in ("approach_ball", "pass"):
                rows.append(f"{cond},0,{ep},{ep},{b},{rate * frac},{rate * frac},"
                            f"{rate * frac}\n")
    (tmp_path / "metrics.csv").write_text("".join(rows))
    # The protocol these rows are of: two behaviors, one seed, evaluations at 0, 10 and 20.
    (tmp_path / "protocol.yaml").write_text(
        "name: t\nworld: {name: soccer}\nbehaviors: [approach_ball, pass]\nseeds: 1\n"
        "episodes: 20\nconditions: {self: [{learn: 10}], observation: [{learn: 10}]}\n")
    (tmp_path / "traces.csv").write_text(
        "condition,seed,episode,demo_behavior,module,step,t,value,reliability\n"
        "self,0,20,pass,pass,0,0.0,0.1,0.5\nobservation,0,20,pass,pass,0,0.0,0.2,0.5\n")
    result = run_cli("report", tmp_path)
    assert result.exit_code == 0, result.output
    verdict_rows = [r for r in result.output.splitlines() if r.startswith("| ") and
                    ("holds" in r or "inconclusive" in r)]
    assert verdict_rows, result.output
    assert all("inconclusive" in r and "| holds |" not in r for r in verdict_rows), result.output
    assert "only 1 seed(s)" in result.output
