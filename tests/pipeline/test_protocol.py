"""The protocol loader: valid files load into typed objects; every fault is one located line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pydantic import ValidationError

from repro.errors import ReproError
from repro.pipeline.protocol import load_protocol, protocol_from_data

GOOD = """\
# a small soccer protocol
name: tiny
world:
  name: soccer
behaviors: [approach_goal, shoot]
learner:
  eta: 0.8
conditions:
  self: [{learn: 3}]
  observation:
    - observe: 1
    - learn: 2
episodes: 6
seeds: 2
"""


def write(tmp_path, text, name="p.yaml"):
    path = tmp_path / name
    path.write_text(text) if isinstance(text, str) else path.write_bytes(text)
    return path


def error_of(path, overrides=()):
    with pytest.raises(ReproError) as info:
        load_protocol(path, overrides)
    return str(info.value)


def test_good_protocol_loads_with_defaults_filled(tmp_path):
    p = load_protocol(write(tmp_path, GOOD))
    assert p.name == "tiny" and p.world.name == "soccer"
    assert p.behavior_names() == ("approach_goal", "shoot")
    assert p.learner.eta == 0.8 and p.learner.gamma == 0.9
    assert [(ph.kind, ph.episodes) for ph in p.conditions["observation"]] == [
        ("observe", 1), ("learn", 2)]
    with pytest.raises(ValidationError):
        p.learner.eta = 0.5  # frozen


def test_resolved_yaml_round_trips_to_the_same_protocol(tmp_path):
    p = load_protocol(write(tmp_path, GOOD))
    again = load_protocol(write(tmp_path, p.to_yaml(), "resolved.yaml"))
    assert again == p and again.identity() == p.identity()


def test_identity_ignores_seed_count_but_not_settings(tmp_path):
    path = write(tmp_path, GOOD)
    base = load_protocol(path)
    assert load_protocol(path, ["seeds=7"]).identity() == base.identity()
    assert load_protocol(path, ["learner.eta=0.7"]).identity() != base.identity()


@pytest.mark.parametrize(
    "text, line, key, words",
    [
        (GOOD.replace("  eta: 0.8", "  eta: 0.8\n  etta: 1"), 8, "learner.etta", "unknown key"),
        (GOOD.replace("eta: 0.8", "eta: fast"), 7, "learner.eta", "number"),
        (GOOD.replace("eta: 0.8", "eta: 1.5"), 7, "learner.eta", "less than or equal"),
        (GOOD.replace("name: soccer", "name: tennis"), 4, "world.name", "soccer"),
        (GOOD.replace("[approach_goal, shoot]", "[approach_goal, dribble]"), 5, "behaviors.1",
         "unknown behavior 'dribble'"),
        (GOOD.replace("seeds: 2", "seeds: 0"), 14, "seeds", "greater than or equal"),
        (GOOD.replace("{learn: 3}", "{sleep: 3}"), 9, "conditions.self.0", "learn: N"),
    ],
)
def test_bad_protocol_names_file_line_and_key(tmp_path, text, line, key, words):
    path = write(tmp_path, text)
    msg = error_of(path)
    assert msg.startswith(f"{path}:{line}: {key}: "), msg
    assert words in msg and "\n" not in msg


@pytest.mark.parametrize(
    "text, words",
    [
        ("", "empty"),
        ("- a\n- b\n", "mapping"),
        ("name: x\nworld:\n\tname: soccer\n", "YAML"),
        ("name: x\nname: y\nworld: {name: soccer}\n", "duplicate key 'name'"),
        ("name: x\nworld: !!python/object/apply:os.system ['touch HACKED']\n", "not allowed"),
        ("a: &x [1, 2]\nb: *x\n", "aliases"),
        ("world: {name: soccer\n", "YAML"),
        (b"\xff\xfe\x00binary", "binary"),
        (b"name: caf\xe9\n", "UTF-8"),
        ("x: " + "[" * 40 + "]" * 40 + "\n", "nested"),
    ],
)
def test_malformed_files_are_one_line_errors(tmp_path, text, words):
    path = write(tmp_path, text)
    msg = error_of(path)
    assert str(path) in msg and words in msg and "\n" not in msg, msg


def test_python_tag_does_not_run(tmp_path):
    flag = tmp_path / "HACKED"
    path = write(tmp_path, f"name: x\nworld: !!python/object/apply:os.system ['touch {flag}']\n")
    error_of(path)
    assert not flag.exists()


def test_huge_file_refused(tmp_path):
    path = write(tmp_path, "# " + "x" * (2 << 20) + "\n")
    assert "larger than" in error_of(path)


def test_overrides_are_validated_like_the_file(tmp_path):
    path = write(tmp_path, GOOD)
    assert load_protocol(path, ["learner.untried=zero"]).learner.untried == "zero"
    assert load_protocol(path, ["evaluation.placements=10"]).evaluation.placements == 10
    msg = error_of(path, ["learner.gamma=2"])
    assert msg.startswith("--set learner.gamma=2: learner.gamma:"), msg
    assert "--set nonsense: expected key.path=value" in error_of(path, ["nonsense"])
    assert "unknown key" in error_of(path, ["learner.nope=1"])


def test_world_parameters_are_checked(tmp_path):
    path = write(tmp_path, GOOD.replace("  name: soccer", "  name: soccer\n  params: {nope: 1}"))
    msg = error_of(path)
    assert "world.params" in msg and "nope" in msg


def test_protocol_from_data_for_the_python_api():
    p = protocol_from_data({"name": "t", "world": {"name": "soccer"}, "episodes": 3})
    assert p.episodes == 3 and set(p.conditions) == {"self", "observation"}


@pytest.mark.parametrize("world, first", [("soccer", "approach_ball"),
                                          ("tabletop", "red_to_magenta")])
def test_behaviors_default_to_all_of_the_world(world, first):
    p = protocol_from_data({"name": "t", "world": {"name": world}})
    assert p.behavior_names()[0] == first and len(p.behavior_names()) in (4, 5)
    assert p.shown_behaviors() == p.behavior_names()


def test_shared_hold_enters_the_identity_only_when_not_acting(tmp_path):
    path = write(tmp_path, GOOD)
    base = load_protocol(path)
    assert base.learner.shared_hold == "own"
    assert load_protocol(path, ["learner.shared_hold=acting"]).identity() != base.identity()
    # the committed studies' protocols still resolve to the identity their results recorded
    root = Path(__file__).resolve().parents[2]
    for study in ("soccer-watch-first", "soccer"):
        recorded = json.loads((root / "results" / study / "identity.json").read_text())
        assert load_protocol(root / "protocols" / f"{study}.yaml").identity() \
            == recorded["identity"]
    soccer = load_protocol(root / "protocols" / "soccer.yaml")
    assert soccer.learner.shared_hold == "own"
    with pytest.raises(ReproError, match="learner.shared_hold.*unknown value 'mine'"):
        load_protocol(path, ["learner.shared_hold=mine"])

