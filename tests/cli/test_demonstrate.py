"""repro demonstrate: the same command writes the same bytes; the file reads back."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from repro.cli import main
from repro.worlds import demofile


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_same_command_same_bytes_and_a_readable_file(tmp_path):
    a, b, c = tmp_path / "a.jsonl", tmp_path / "b.jsonl", tmp_path / "c.jsonl"
    first = run("demonstrate", "tabletop", "blue_to_cyan", "--out", a, "--json")
    assert first.exit_code == 0, first.output
    assert run("demonstrate", "tabletop", "blue_to_cyan", "--out", b).exit_code == 0
    assert a.read_bytes() == b.read_bytes()
    assert run("demonstrate", "tabletop", "blue_to_cyan", "--out", c, "--seed", 1).exit_code == 0
    assert a.read_bytes() != c.read_bytes()  # the seed is the expert's execution noise
    out = json.loads(first.output)
    assert out["world"] == "tabletop" and out["n"] == 81 and out["success_rate"] >= 0.9
    demos = demofile.read(a, world="tabletop")
    assert len(demos) == 81 and all(d.label == "blue_to_cyan" for d in demos)


def test_unknown_behavior_is_one_line(tmp_path):
    result = run("demonstrate", "soccer", "dribble", "--out", tmp_path / "x.jsonl")
    assert result.exit_code == 2
    assert "unknown behavior 'dribble'" in result.output and "pass" in result.output
    assert not (tmp_path / "x.jsonl").exists()


@pytest.mark.slow
def test_gif_of_the_first_demonstration(tmp_path):
    gif = tmp_path / "d.gif"
    result = run("demonstrate", "soccer", "approach_goal", "--out", tmp_path / "d.jsonl",
                 "--gif", gif)
    assert result.exit_code == 0, result.output
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
