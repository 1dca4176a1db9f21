"""Malformed protocols, overrides and demonstration files: exit 2, one line, the file, no
traceback, no result written; and a property test that the loader never fails any other way."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from repro.cli import main
from repro.errors import ReproError
from repro.pipeline.protocol import Protocol, load_protocol

BASE = "name: t\nworld: {name: soccer}\nepisodes: 3\nseeds: 1\n"

PROTOCOLS = {
    "empty": b"",
    "only_comment": b"# nothing\n",
    "binary": bytes(range(256)),
    "latin1": "name: caf\xe9\nworld: {name: soccer}\n".encode("latin-1"),
    "scalar": b"42\n",
    "list": b"- name: t\n",
    "syntax": b"name: [unclosed\n",
    "tab_indent": b"world:\n\tname: soccer\n",
    "duplicate": b"name: a\nname: b\nworld: {name: soccer}\n",
    "python_tag": b"name: !!python/name:os.system t\nworld: {name: soccer}\n",
    "apply_tag": b"world: !!python/object/apply:subprocess.call [[touch, /tmp/repro-pwned]]\n",
    "custom_tag": b"name: !mytag t\nworld: {name: soccer}\n",
    "alias_bomb": b"a: &a [x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a]\n"
                  b"c: &c [*b, *b, *b, *b, *b, *b]\nworld: {name: soccer}\n",
    "deep": b"name: t\nworld: {name: soccer}\nx: " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "huge": b"name: t\n#" + b"x" * (3 << 20) + b"\n",
    "wrong_type": (BASE + "learner: {gamma: high}\n").encode(),
    "bool_for_int": (BASE.replace("seeds: 1", "seeds: true")).encode(),
    "out_of_range": (BASE + "learner: {epsilon: -0.1}\n").encode(),
    "unknown_world": b"name: t\nworld: {name: chess}\n",
    "unknown_behavior": (BASE + "behaviors: [fly]\n").encode(),
    "unknown_key": (BASE + "colour: red\n").encode(),
    "bad_phase": (BASE + "conditions: {self: [{learn: 0}]}\n").encode(),
    "empty_condition": (BASE + "conditions: {self: []}\n").encode(),
    "escaping_name": b"name: ../../etc\nworld: {name: soccer}\n",
    "escaping_condition": (BASE + "conditions: {'../x': [{learn: 1}]}\n").encode(),
    "nan": (BASE + "learner: {eta: .nan}\n").encode(),
    "date": (BASE + "seed: 2024-01-01\n").encode(),
    "bad_world_param": b"name: t\nworld: {name: soccer, params: {gravity: 3}}\n",
    "bad_bins": (BASE + "learner: {bins: {d_b: 0}}\n").encode(),
    "bad_range": (BASE + "learner: {ranges: {d_b: [3, 1]}}\n").encode(),
}


def run_cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def assert_one_line_error(result, name):
    assert result.exit_code == 2, (result.exit_code, result.output)
    text = result.output.strip()
    assert "\n" not in text, text
    assert name in text, text
    assert "Traceback" not in result.output


@pytest.mark.parametrize("case", sorted(PROTOCOLS))
def test_malformed_protocol_exits_2_with_one_line(tmp_path, case):
    path = tmp_path / f"{case}.yaml"
    path.write_bytes(PROTOCOLS[case])
    assert_one_line_error(run_cli("validate", path), str(path))
    out = tmp_path / "out"
    assert_one_line_error(run_cli("run", path, "--out", out, "--quiet"), str(path))
    assert not out.exists()


def test_a_tag_that_would_run_a_command_does_not(tmp_path):
    flag = tmp_path / "pwned"
    path = tmp_path / "p.yaml"
    path.write_text(f"world: !!python/object/apply:os.system ['touch {flag}']\nname: t\n")
    run_cli("validate", path)
    assert not flag.exists()


@pytest.mark.parametrize("override, words", [
    ("learner.gamma", "expected key.path=value"),
    ("=3", "bad key path"),
    ("learner..eta=1", "bad key path"),
    ("learner.gamma=[1, 2", "YAML"),
    ("learner.gamma=!!python/name:os.system", "not allowed"),
    ("learner.gamma=2", "learner.gamma"),
    ("episodes=-1", "episodes"),
    ("world.name=chess", "world.name"),
    ("learner.eta.deeper=1", "learner.eta"),
])
def test_malformed_override_exits_2(tmp_path, override, words):
    path = tmp_path / "p.yaml"
    path.write_text(BASE)
    result = run_cli("validate", path, "--set", override)
    assert_one_line_error(result, f"--set {override}")
    assert words in result.output


FRAME = {"t": 0.0, "demonstrator": [1.0, 2.0], "ball": [2.0, 2.0], "teammate": [3.0, 1.0]}


def demo_line(**changes):
    demo = {"world": "soccer", "label": "pass", "frames": [FRAME, {**FRAME, "t": 0.2}]}
    demo.update(changes)
    return json.dumps(demo)


DEMOS = {
    "empty": "",
    "blank_lines": "\n\n",
    "bad_json": "{not json}\n",
    "not_object": "[1, 2]\n",
    "missing_frames": json.dumps({"world": "soccer", "label": None}) + "\n",
    "missing_world": json.dumps({"label": None, "frames": [FRAME]}) + "\n",
    "wrong_world": demo_line(world="tabletop") + "\n",
    "unknown_world": demo_line(world="mars") + "\n",
    "unknown_label": demo_line(label="juggle") + "\n",
    "no_frames": demo_line(frames=[]) + "\n",
    "nan": demo_line().replace("1.0", "NaN", 1) + "\n",
    "infinity": demo_line().replace("1.0", "Infinity", 1) + "\n",
    "short_point": demo_line(frames=[{**FRAME, "ball": [1.0]}]) + "\n",
    "long_point": demo_line(frames=[{**FRAME, "ball": [1.0, 2.0, 3.0]}]) + "\n",
    "string_coord": demo_line(frames=[{**FRAME, "ball": ["1", 2.0]}]) + "\n",
    "missing_point": demo_line(frames=[{"t": 0.0, "ball": [1, 1], "teammate": [2, 2]}]) + "\n",
    "time_backwards": demo_line(frames=[{**FRAME, "t": 1.0}, {**FRAME, "t": 0.5}]) + "\n",
    "good_then_bad": demo_line() + "\n" + "{oops\n",
    "not_utf8": "caf\xe9",
}


@pytest.mark.parametrize("case", sorted(DEMOS))
def test_malformed_demonstration_file_exits_2(tmp_path, models_file, case):
    path = tmp_path / f"{case}.jsonl"
    text = DEMOS[case]
    path.write_bytes(text.encode("latin-1") if case == "not_utf8" else text.encode())
    assert_one_line_error(run_cli("recognize", models_file, path, "--json"), str(path))


def test_a_good_demonstration_file_is_recognized(tmp_path, models_file):
    path = tmp_path / "good.jsonl"
    path.write_text(demo_line() + "\n")
    result = run_cli("recognize", models_file, path, "--json")
    assert result.exit_code == 0, result.output
    [out] = json.loads(result.output)
    assert out["label"] == "pass"
    # the behavior with the highest period rate, or none when no value rose at all
    best = max(out["period_rate"].values())
    expected = None if best == 0 else next(k for k, v in out["period_rate"].items() if v == best)
    assert out["recognized"] == expected


def test_a_damaged_models_file_exits_2(tmp_path):
    models = tmp_path / "m.npz"
    models.write_bytes(b"PK\x03\x04garbage")
    demos = tmp_path / "d.jsonl"
    demos.write_text(demo_line() + "\n")
    assert_one_line_error(run_cli("recognize", models, demos), str(models))


yaml_text = st.one_of(
    st.text(max_size=300),
    st.lists(st.sampled_from(["name: t\n", "world: {name: soccer}\n", "world:\n", "  name: x\n",
                              "learner: {eta: 2}\n", "- 1\n", "episodes: 3\n", "&a x\n", "*a\n",
                              "!!python/none\n", "seeds: [1]\n", "\t\n", "{", "}", ": :\n",
                              "conditions: {self: [{learn: 1}]}\n", "behaviors: [pass]\n"]),
             max_size=12).map("".join),
)


@settings(max_examples=1500, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@pytest.mark.slow
@given(text=yaml_text)
def test_loader_returns_a_protocol_or_raises_its_own_error(tmp_path, text):
    path = tmp_path / "fuzz.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass") if False else \
        path.write_bytes(text.encode("utf-8", errors="replace"))
    try:
        result = load_protocol(path)
    except ReproError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc)
    else:
        assert isinstance(result, Protocol)
