"""A phase that runs once (``{observe: 10, once: true}``): watch first, then learn alone (the
paper's section III-D), and the committed watch-first soccer protocol."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from repro.errors import ReproError
from repro.pipeline.components import build_learner
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.protocol import load_protocol, protocol_from_data
from repro.pipeline.trial import evaluation_points, run_phases

ROOT = Path(__file__).resolve().parents[2]


def _grid(conditions, episodes):
    return protocol_from_data({
        "name": "once", "world": {"name": "grid", "params": {"width": 5, "height": 4}},
        "learner": {"episode_steps": 12}, "evaluation": {"demonstrations": 1},
        "conditions": conditions, "episodes": episodes, "seeds": 1})


def test_evaluation_points_of_a_once_phase_by_hand():
    p = _grid({"w": [{"observe": 10, "once": True}, {"learn": 15}]}, 55)
    # pass 1: 10 watched + 15 own; then 15 own per pass; the last pass cut at 55
    assert evaluation_points(p, "w") == [(0, 0), (25, 15), (40, 30), (55, 45)]


class _CountingSource:
    """A demonstration source that counts what it is asked for (the expert's real frames)."""

    def __init__(self, inner):
        self.inner, self.calls = inner, 0

    def next(self, rng):
        self.calls += 1
        return self.inner.next(rng)


def test_the_once_phase_runs_in_the_first_pass_only_in_the_real_loop():
    from repro.pipeline.components import build_source

    p = _grid({"w": [{"observe": 3, "once": True}, {"learn": 2}]}, 11)
    setup = EvaluationSetup(p, 0)
    learner = build_learner(p, setup)
    source = _CountingSource(build_source(p, setup))
    journal: list = []
    points = list(run_phases(p, "w", 0, setup, learner, source, journal))
    assert source.calls == 3
    assert len(journal) == 8  # 11 episodes - 3 watched
    assert points == [(5, 2), (7, 4), (9, 6), (11, 8)]
    assert len(learner.history) == 3  # every watched demonstration kept


def test_without_once_the_resolved_protocol_and_its_identity_are_unchanged():
    proto = load_protocol(ROOT / "protocols" / "soccer.yaml")
    assert "once" not in json.dumps(proto.to_data()["conditions"])
    committed = json.loads((ROOT / "results" / "soccer" / "identity.json").read_text())
    assert proto.identity() == committed["identity"]


def test_once_is_written_back_and_changes_the_identity():
    a = _grid({"w": [{"observe": 3, "once": True}, {"learn": 2}]}, 11)
    b = _grid({"w": [{"observe": 3}, {"learn": 2}]}, 11)
    assert a.to_data()["conditions"]["w"] == [{"observe": 3, "once": True}, {"learn": 2}]
    assert protocol_from_data(yaml.safe_load(a.to_yaml())).identity() == a.identity()
    assert a.identity() != b.identity()


@pytest.mark.parametrize("phases, key, words", [
    ([{"observe": 3, "once": "sometimes"}, {"learn": 2}], "conditions.w.0.once", "bool"),
    ([{"observe": 3, "once": True}], "conditions.w", "repeats"),
    ([{"observe": 3, "learn": 2}], "conditions.w.0", "one key"),
    ([{"observe": 0, "once": True}, {"learn": 2}], "conditions.w.0.observe", "greater"),
])
def test_bad_once_phases_are_refused_naming_the_key(phases, key, words, tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump({"name": "bad", "world": {"name": "grid"},
                                    "conditions": {"w": phases}}))
    with pytest.raises(ReproError) as info:
        load_protocol(path)
    text = str(info.value)
    assert text.startswith(f"{path}:") and key in text and words in text, text


def test_the_committed_watch_first_protocol():
    proto = load_protocol(ROOT / "protocols" / "soccer-watch-first.yaml")
    demos = proto.recorded_demonstrations()
    assert sorted(d.label for d in demos) == ["pass"] * 5 + ["shoot"] * 5
    phases = proto.conditions["observation"]
    assert [(ph.kind, ph.episodes, ph.once) for ph in phases] == [("observe", 10, True),
                                                                  ("learn", 15, False)]
    assert [(ph.kind, ph.episodes, ph.once) for ph in proto.conditions["self"]] == [
        ("learn", 15, False)]
