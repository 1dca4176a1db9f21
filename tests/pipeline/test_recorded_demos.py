"""Learning from a recorded demonstration file (``observation.demonstrations``): the file is
validated before anything runs, its content identifies the protocol, and watching it teaches
the far red-box behaviors as watching the scripted expert does."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

from repro.cli import main
from repro.pipeline.protocol import load_protocol
from repro.worlds import demofile, make_world
from repro.worlds.expert import demonstrate_all

PROTOCOL = """\
name: recorded
world: {name: tabletop}
behaviors: [red_to_magenta, red_to_cyan]
conditions:
  self: [{learn: 15}]
  observation: [{observe: 5}, {learn: 10}]
evaluation: {placements: 27, demonstrations: 1}
episodes: 120
seeds: 2
"""


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    """40 demonstrations written by `repro demonstrate`: 20 of each red-box behavior."""
    folder = tmp_path_factory.mktemp("demos")
    parts = []
    for behavior in ("red_to_magenta", "red_to_cyan"):
        out = folder / f"{behavior}.jsonl"
        result = invoke("demonstrate", "tabletop", behavior, "--out", out)
        assert result.exit_code == 0, result.output
        parts.append(out.read_text().splitlines()[:20])
    path = folder / "demos.jsonl"
    path.write_text("".join(line + "\n" for pair in zip(*parts) for line in pair))
    (folder / "protocol.yaml").write_text(PROTOCOL + "observation: {demonstrations: demos.jsonl}\n")
    return path


def final_success(run_dir, condition, behavior):
    with open(run_dir / "metrics.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh)
                if r["condition"] == condition and r["behavior"] == behavior]
    last = max(int(r["episode"]) for r in rows)
    return float(np.mean([float(r["success_rate"]) for r in rows if int(r["episode"]) == last]))


def test_the_file_is_read_relative_to_the_protocol_and_hashed(demo_file):
    proto = load_protocol(demo_file.parent / "protocol.yaml")
    assert len(proto.recorded_demonstrations()) == 40
    labels = [d.label for d in proto.recorded_demonstrations()]
    assert labels.count("red_to_magenta") == labels.count("red_to_cyan") == 20
    import hashlib

    assert proto.observation.demonstrations_sha256 == hashlib.sha256(
        demo_file.read_bytes()).hexdigest()
    # a changed file is a different protocol
    before = proto.identity()
    demo_file.write_text(demo_file.read_text().replace("\n", "\n", 1))
    lines = demo_file.read_text().splitlines()
    demo_file.write_text("\n".join(lines[1:] + lines[:1]) + "\n")
    try:
        assert load_protocol(demo_file.parent / "protocol.yaml").identity() != before
    finally:
        demo_file.write_text("\n".join(lines) + "\n")


@pytest.mark.slow
def test_watching_a_recorded_file_teaches_the_far_behaviors(demo_file, tmp_path):
    out = tmp_path / "run"
    result = invoke("run", demo_file.parent / "protocol.yaml", "--out", out, "--jobs", 1,
                    "--quiet", "--no-plots")
    assert result.exit_code == 0, result.output
    # Alone the learner does not put the red box on magenta in 120 episodes (the committed
    # paper-scale run: never in 300); watching the file makes it learnable, as the expert does.
    alone = final_success(out, "self", "red_to_magenta")
    watched = final_success(out, "observation", "red_to_magenta")
    assert watched >= alone + 0.2, (alone, watched)


def test_a_file_with_one_bad_line_is_refused_before_anything_runs(demo_file, tmp_path):
    bad = tmp_path / "bad.jsonl"
    lines = demo_file.read_text().splitlines()
    lines[7] = lines[7].replace('"palm"', '"hand"', 1)
    bad.write_text("\n".join(lines) + "\n")
    (tmp_path / "p.yaml").write_text(PROTOCOL)
    out = tmp_path / "never"
    result = CliRunner().invoke(main, ["run", str(tmp_path / "p.yaml"), "--out", str(out),
                                       "--set", f"observation.demonstrations={bad}"])
    assert result.exit_code == 2
    message = result.output.strip()
    assert len(message.splitlines()) == 1
    assert f"{bad}:8" in message and "frames[0]" in message
    assert not out.exists()


def test_a_missing_file_names_the_protocol_line(tmp_path):
    (tmp_path / "p.yaml").write_text(PROTOCOL + "observation: {demonstrations: nowhere.jsonl}\n")
    result = CliRunner().invoke(main, ["validate", str(tmp_path / "p.yaml")])
    assert result.exit_code == 2
    assert f"{tmp_path / 'p.yaml'}:10: observation.demonstrations" in result.output
    assert "nowhere.jsonl" in result.output


def test_a_recorded_file_of_another_world_is_refused(tmp_path):
    soccer = make_world("soccer")
    path = tmp_path / "s.jsonl"
    demofile.write(path, demonstrate_all(soccer, 0)[:2])
    (tmp_path / "p.yaml").write_text(PROTOCOL + f"observation: {{demonstrations: {path}}}\n")
    result = CliRunner().invoke(main, ["validate", str(tmp_path / "p.yaml")])
    assert result.exit_code == 2
    assert f"{path}:1" in result.output and "soccer" in result.output


def test_a_path_given_with_set_is_relative_to_the_working_directory(demo_file, tmp_path,
                                                                   monkeypatch):
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "elsewhere" / "p.yaml").write_text(PROTOCOL)
    monkeypatch.chdir(demo_file.parent)
    proto = load_protocol(tmp_path / "elsewhere" / "p.yaml",
                          ["observation.demonstrations=demos.jsonl"])
    assert len(proto.recorded_demonstrations()) == 40
