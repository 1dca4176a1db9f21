"""End to end through the CLI: the files of the contract, byte-identical reruns, resume."""

from __future__ import annotations

import csv
import filecmp
import json
import shutil

import numpy as np
import pytest
from click.testing import CliRunner
from support.tinyprotocols import tiny_soccer

from repro.cli import main

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

TINY = tiny_soccer(episodes=6, seeds=2)

METRIC_COLUMNS = ["condition", "seed", "episode", "own_episodes", "behavior", "success_rate",
                  "recognition_performance", "recognition_period_rate"]
SUMMARY_COLUMNS = ["condition", "behavior", "episode", "metric", "mean", "std", "ci_low",
                   "ci_high", "n"]


def invoke(*args):
    result = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    return result


@pytest.fixture(scope="module")
def protocol_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("proto") / "tiny.yaml"
    path.write_text(TINY)
    return path


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, protocol_file):
    out = tmp_path_factory.mktemp("runs") / "jobs1"
    result = invoke("run", protocol_file, "--out", out, "--jobs", 1, "--quiet")
    assert result.exit_code == 0, result.output
    return out


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_every_file_of_the_contract_exists(run_dir):
    for name in ("protocol.yaml", "manifest.json", "metrics.csv", "summary.csv", "summary.md",
                 "traces.csv", "models/self-seed0.npz", "models/observation-seed1.npz",
                 "figures/success_rate.png", "figures/success_rate.pdf",
                 "figures/recognition_performance.png", "figures/recognition_period_rate.png",
                 "figures/recognition_answer_accuracy.png"):
        assert (run_dir / name).is_file(), name
    manifest = json.loads((run_dir / "manifest.json").read_text())
    assert {"versions", "git", "command", "seeds", "seconds", "host"} <= set(manifest)
    assert manifest["versions"]["pymunk"].startswith("7.")


def test_metrics_have_the_contract_columns_and_values_in_range(run_dir):
    with open(run_dir / "metrics.csv") as fh:
        # the contract's columns first; the named answer's accuracy follows them
        assert fh.readline().strip().split(",") == [*METRIC_COLUMNS,
                                                    "recognition_answer_accuracy"]
    rows = read_csv(run_dir / "metrics.csv")
    # 2 conditions x 2 seeds x 3 evaluation points (0, 3, 6) x 2 behaviors
    assert len(rows) == 24
    assert {r["condition"] for r in rows} == {"self", "observation"}
    for r in rows:
        assert 0 <= float(r["success_rate"]) <= 1
        assert 0 <= float(r["recognition_period_rate"]) <= 1
        # one test demonstration per behavior (tiny_soccer): named right or not
        assert r["recognition_answer_accuracy"] in ("0.0", "1.0")
        assert 0 <= float(r["recognition_performance"]) <= 40 * 0.2 + 1
        assert int(r["own_episodes"]) <= int(r["episode"])
    obs = [r for r in rows if r["condition"] == "observation" and r["episode"] == "6"]
    assert {r["own_episodes"] for r in obs} == {"4"}  # two loops of [observe 1, learn 2]
    with open(run_dir / "summary.csv") as fh:
        assert fh.readline().strip().split(",") == SUMMARY_COLUMNS


def test_models_reload_and_recognize(run_dir, tmp_path):
    demos = tmp_path / "goal.jsonl"
    result = invoke("demonstrate", "soccer", "approach_goal", "--out", demos, "--json")
    assert result.exit_code == 0, result.output
    result = invoke("recognize", run_dir / "models/self-seed0.npz", demos, "--json")
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert len(out) == 504
    assert set(out[0]["period_rate"]) == {"approach_goal", "shoot"}
    for r in out:
        assert all(0 <= v <= 1 for v in r["final_reliability"].values())


def test_plot_redraws_from_the_csvs_alone(run_dir, tmp_path):
    """The tables and the resolved protocol they are checked against; no trial, no model."""
    copy = tmp_path / "copy"
    copy.mkdir()
    for name in ("metrics.csv", "traces.csv", "protocol.yaml"):
        shutil.copy(run_dir / name, copy / name)
    result = invoke("plot", copy)
    assert result.exit_code == 0, result.output
    png = (copy / "figures/success_rate.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


def test_two_workers_give_the_same_bytes(run_dir, protocol_file, tmp_path):
    out = tmp_path / "jobs2"
    result = invoke("run", protocol_file, "--out", out, "--jobs", 2, "--quiet", "--no-plots")
    assert result.exit_code == 0, result.output
    for name in ("metrics.csv", "summary.csv", "traces.csv", "models/observation-seed1.npz"):
        assert filecmp.cmp(run_dir / name, out / name, shallow=False), name


def test_seed_zero_is_the_same_whatever_the_seed_count(run_dir, protocol_file, tmp_path):
    out = tmp_path / "seeds1"
    assert invoke("run", protocol_file, "--out", out, "--seeds", 1, "--quiet", "--jobs", 1,
                  "--no-plots").exit_code == 0
    one = [r for r in read_csv(out / "metrics.csv")]
    two = [r for r in read_csv(run_dir / "metrics.csv") if r["seed"] == "0"]
    assert one == two


def test_resume_completes_to_the_same_bytes(run_dir, protocol_file, tmp_path):
    out = tmp_path / "resumed"
    shutil.copytree(run_dir, out)
    for name in ("trials/self-seed1.json", "trials/observation-seed0.json", "metrics.csv",
                 "summary.csv"):
        (out / name).unlink()
    before = (out / "trials/self-seed0.json").stat().st_mtime_ns
    result = invoke("run", protocol_file, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert result.exit_code == 0, result.output
    assert (out / "trials/self-seed0.json").stat().st_mtime_ns == before  # kept, not rerun
    for name in ("metrics.csv", "summary.csv", "traces.csv"):
        assert filecmp.cmp(run_dir / name, out / name, shallow=False), name


def test_a_different_protocol_is_refused_unless_forced(run_dir, protocol_file, tmp_path):
    out = tmp_path / "other"
    shutil.copytree(run_dir, out)
    result = invoke("run", protocol_file, "--out", out, "--set", "learner.eta=0.5", "--quiet")
    assert result.exit_code == 2
    assert "different protocol" in result.output and "--force" in result.output


@pytest.mark.parametrize("text, words", [
    (TINY.replace("seeds: 2", "seeds: 2\nsede: 1"), "sede: unknown key"),
    (TINY.replace("episodes: 6", "episodes: many"), "episodes: Input should be a valid integer"),
    (TINY.replace("{name: soccer}", "{name: chess}"), "world.name"),
    (TINY.replace("[approach_goal, shoot]", "[approach_goal, juggle]"), "unknown behavior"),
])
def test_bad_protocols_exit_2_with_file_line_and_key(tmp_path, text, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    for cmd in (["validate", path], ["run", path, "--out", tmp_path / "out", "--quiet"]):
        result = invoke(*cmd)
        assert result.exit_code == 2, result.output
        line = result.output.strip()
        assert "\n" not in line and f"{path}:" in line and words in line, line
        assert "Traceback" not in result.output
    assert not (tmp_path / "out" / "metrics.csv").exists()


def test_observation_traces_move_as_the_rule_says(run_dir):
    rows = read_csv(run_dir / "traces.csv")
    assert rows, "traces.csv is empty"
    by = {}
    for r in rows:
        by.setdefault((r["condition"], r["seed"], r["demo_behavior"], r["module"]), []).append(r)
    for series in by.values():
        v = np.array([float(r["value"]) for r in series])
        g = np.array([float(r["reliability"]) for r in series])
        assert g[0] == 0.5
        for t in range(1, len(v)):
            dv, dg = v[t] - v[t - 1], round(g[t] - g[t - 1], 9)
            if dv > 1e-12:
                assert dg == 0.1 or g[t - 1] >= 1.0
            elif dv < -1e-12:
                assert dg == -0.1 or g[t - 1] <= 0.0
            else:
                assert dg == 0


def test_manifest_keeps_the_record_of_every_run(run_dir, protocol_file, tmp_path):
    out = tmp_path / "again"
    shutil.copytree(run_dir, out)
    first = json.loads((out / "manifest.json").read_text())
    assert len(first["runs"]) == 1 and first["runs"][0]["trials_run"] == 4
    result = invoke("run", protocol_file, "--out", out, "--quiet", "--no-plots")
    assert result.exit_code == 0 and "nothing to run" in result.output, result.output
    second = json.loads((out / "manifest.json").read_text())
    assert second == first  # a rerun that computed nothing adds no run


def test_a_lone_trial_on_two_workers_gives_the_same_bytes(protocol_file, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    for out, jobs in ((one, 1), (two, 2)):
        result = invoke("run", protocol_file, "--out", out, "--seeds", 1, "--jobs", jobs,
                        "--quiet", "--no-plots", "--set", "conditions={self: [{learn: 3}]}")
        assert result.exit_code == 0, result.output
    for name in ("metrics.csv", "traces.csv", "diagnostics.json", "models/self-seed0.npz"):
        assert filecmp.cmp(one / name, two / name, shallow=False), name
