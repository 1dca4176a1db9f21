"""What a new user meets first: `repro` alone, a mistyped command, where `repro run` writes,
what every writing command prints."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from repro.cli import main

ROOT = Path(__file__).resolve().parents[2]


def repro(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "repro.cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_repro_alone_prints_the_help_and_one_hint():
    r = repro()
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Usage: ")
    assert "Commands:" in r.stdout and "validate" in r.stdout
    assert r.stderr.strip().count("\n") == 0
    assert "repro run protocols/soccer-quick.yaml" in r.stderr
    assert "error" not in r.stderr


def test_a_mistyped_command_has_one_prefix_and_a_suggestion():
    r = repro("runn")
    assert r.returncode == 2
    assert r.stderr.strip() == ("repro: error: No such command 'runn'. Did you mean 'run'? "
                                "(see repro --help)")


def test_a_subcommand_error_names_the_command_once():
    result = CliRunner().invoke(main, ["run", "--bogus"])
    assert result.exit_code == 2
    line = result.output.strip()
    assert line.startswith("repro: error: run: ") and line.count("repro") == 2, line


BAD = """\
name: t
world: {name: soccer}
episods: 3
seeds: 1
learner: {gamma: high, kind: model_base}
recognition: {method: value_rice}
"""


def test_validate_lists_every_fault_top_to_bottom_with_the_closest_name(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(BAD)
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 2
    assert result.output.splitlines() == [
        f"repro: error: {path}:3: episods: unknown key; did you mean 'episodes'?",
        f"repro: error: {path}:5: learner.kind: unknown value 'model_base' (known: "
        "model_based, q_learning, dyna_q); did you mean 'model_based'?",
        f"repro: error: {path}:5: learner.gamma: Input should be a valid number (got 'high')",
        f"repro: error: {path}:6: recognition.method: unknown value 'value_rice' (known: "
        "value_rise, action_matching, inverse_planning); did you mean 'value_rise'?",
    ]


def test_a_misspelt_world_parameter_gets_the_closest_one(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: t\nworld: {name: soccer, params: {ball_acions: position}}\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 2
    assert result.output.strip().endswith("did you mean 'ball_actions' for 'ball_acions'?")


def test_far_from_every_name_no_guess_is_made(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: t\nworld: {name: soccer}\nzzzzqq: 1\n")
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.output.strip() == f"repro: error: {path}:3: zzzzqq: unknown key"


def tiny(tmp_path, **kw):
    from support.tinyprotocols import tiny_soccer

    path = tmp_path / "tiny.yaml"
    path.write_text(tiny_soccer(episodes=3, seeds=1, **kw))
    return path


def test_run_writes_into_runs_by_default_and_names_what_changed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tiny(tmp_path)
    result = CliRunner().invoke(main, ["run", str(path), "--quiet", "--no-plots", "--jobs", "1"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "runs" / "tiny" / "metrics.csv").is_file()
    assert not (tmp_path / "results").exists()
    assert "results in runs/tiny/" in result.output
    result = CliRunner().invoke(main, ["run", str(path), "--quiet", "--no-plots",
                                       "--set", "learner.eta=0.8"])
    assert result.exit_code == 2
    assert "different protocol (differs in learner.eta: 0.9 -> 0.8)" in result.output, \
        result.output
    # identity.json lost: the trial files still say which protocol they belong to
    (tmp_path / "runs" / "tiny" / "identity.json").write_text("{not json")
    result = CliRunner().invoke(main, ["run", str(path), "--quiet", "--no-plots"])
    assert result.exit_code == 0 and "nothing to run" in result.output, result.output


def test_the_manifest_keeps_an_interrupted_run(tmp_path, monkeypatch):
    from repro.pipeline import executors

    real = executors.run_local

    def one_then_interrupt(protocol, todo, jobs, on_result, progress):
        real(protocol, todo[:1], jobs, on_result, progress)
        raise KeyboardInterrupt

    path, out = tiny(tmp_path), tmp_path / "out"
    monkeypatch.setattr(executors, "run_local", one_then_interrupt)
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet",
                                       "--no-plots", "--jobs", "1"])
    assert result.exit_code == 130, result.output
    monkeypatch.setattr(executors, "run_local", real)
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet",
                                       "--no-plots", "--jobs", "1"])
    assert result.exit_code == 0, result.output
    runs = json.loads((out / "manifest.json").read_text())["runs"]
    assert [(r["trials_run"], r.get("stopped")) for r in runs] == [(1, "interrupted"),
                                                                    (1, None)]


@pytest.mark.slow
def test_a_finished_rerun_says_so_and_redraws_no_figure(tmp_path):
    path, out = tiny(tmp_path), tmp_path / "out"
    assert CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet",
                                     "--jobs", "1"]).exit_code == 0
    figures = sorted((out / "figures").glob("*.png"))
    assert figures
    before = {p: p.stat().st_mtime_ns for p in figures}
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
    assert result.exit_code == 0
    assert result.output.startswith("nothing to run: all 2 trials of tiny are finished")
    assert {p: p.stat().st_mtime_ns for p in figures} == before
    (out / "figures" / figures[0].name).unlink()  # a missing figure is drawn again
    assert CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"]
                              ).exit_code == 0
    assert (out / "figures" / figures[0].name).is_file()


def test_report_writes_its_file_and_says_so(tmp_path):
    out = tmp_path / "claims.md"
    result = CliRunner().invoke(main, ["report", str(ROOT / "results/tabletop-quick"), "--out",
                                       str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_text() in result.output and result.output.endswith(f"wrote {out}\n")


def test_every_command_in_the_list_has_a_whole_summary():
    result = CliRunner().invoke(main, ["--help"])
    rows = result.output.split("Commands:")[1].strip().splitlines()
    assert len(rows) >= 12  # one line a command
    for row in rows:
        name, summary = row.split(maxsplit=1)
        assert summary.endswith(("...", ".")) and not summary.endswith(" Fig."), row
