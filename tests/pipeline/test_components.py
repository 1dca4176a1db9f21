"""The trial's parts built from the protocol by name (repro.pipeline.components): each setting
of the protocol reaches the part it is meant for."""

from __future__ import annotations

import numpy as np
import pytest

from repro.learning.answers import by_final, by_reward
from repro.pipeline.components import build_learner, build_recognition, build_source
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.protocol import load_protocol, protocol_from_data
from repro.pipeline.sources import ExpertSource, RecordedSource
from repro.worlds import demofile, make_world
from repro.worlds.expert import demonstrate_all


def tabletop(**sections: dict) -> dict:
    """A two-behavior tabletop protocol of a few short episodes; ``sections`` update its
    blocks (``learner={...}``, ...)."""
    data = {"name": "c", "world": {"name": "tabletop"}, "episodes": 2, "seeds": 1,
            "behaviors": ["red_to_cyan", "blue_to_cyan"],
            "evaluation": {"placements": 3, "demonstrations": 1, "steps": 4},
            "learner": {"episode_steps": 3}}
    for key, value in sections.items():
        data[key] = {**data.get(key, {}), **value}
    return data


def test_the_answer_rule_reaches_the_recognition():
    proto = protocol_from_data(tabletop(recognition={"answer": "final"}))
    assert build_recognition(proto.recognition).answer_rule is by_final
    assert build_recognition(protocol_from_data(tabletop()).recognition).answer_rule is by_reward


def test_the_learner_gets_the_rule_s_options_the_repeat_collapse_and_one_generator_a_module():
    proto = protocol_from_data(tabletop(
        learner={"kind": "dyna_q"},
        observation={"collapse_repeats": True}))
    setup = EvaluationSetup(proto, 0)
    learner = build_learner(proto, setup, np.random.default_rng(5))
    assert learner.collapse_repeats is True
    draws = [m.rng.random() for m in learner.modules]
    assert draws[0] != draws[1]  # each module its own stream
    # the streams derive from the generator given, and without one from a fixed seed
    again = build_learner(proto, setup, np.random.default_rng(5))
    assert [m.rng.random() for m in again.modules] == draws
    other = build_learner(proto, setup, np.random.default_rng(6))
    assert [m.rng.random() for m in other.modules] != draws
    fixed = [[m.rng.random() for m in build_learner(proto, setup).modules] for _ in range(2)]
    assert fixed[0] == fixed[1]
    # by hand: without a generator the streams are those of seed 0, module k's seed the k-th
    # draw below 2**63
    seeds = np.random.default_rng(0).integers(2**63, size=2)
    assert fixed[0] == [np.random.default_rng(int(k)).random() for k in seeds]
    imitation = protocol_from_data(tabletop(
        learner={"observation_rule": "implicit_imitation", "implicit_imitation": {"c": 2.5}}))
    assert build_learner(imitation, EvaluationSetup(imitation, 0)).rule.c == 2.5


def test_the_expert_source_demonstrates_for_a_learning_episode_s_length():
    proto = protocol_from_data(tabletop())
    setup = EvaluationSetup(proto, 0)
    source = build_source(proto, setup)
    assert isinstance(source, ExpertSource) and source.steps == setup.learn_steps == 3
    seen = source.next(np.random.default_rng(1))
    assert len(seen.state_vars) <= 3 + 1 + proto.observation.tail


def test_a_recorded_file_is_the_source_when_the_protocol_names_one(tmp_path):
    world = make_world("tabletop")
    demos = demonstrate_all(world, 1, seed=0)[:2]
    demofile.write(tmp_path / "two.jsonl", demos)
    path = tmp_path / "p.yaml"
    path.write_text("name: c\nworld: {name: tabletop}\nbehaviors: [red_to_cyan, blue_to_cyan]\n"
                    "episodes: 2\nseeds: 1\nobservation: {demonstrations: two.jsonl}\n"
                    "evaluation: {placements: 3, demonstrations: 1, steps: 4}\n"
                    "learner: {episode_steps: 3}\n")
    proto = load_protocol(path)
    source = build_source(proto, EvaluationSetup(proto, 0))
    assert isinstance(source, RecordedSource)
    assert [len(d.frames) for d in source.demos] == [len(d.frames) for d in demos]
    seen = source.next(np.random.default_rng(0))
    assert seen.label == "red_to_cyan"


@pytest.mark.parametrize("kind", ["model_based", "q_learning", "dyna_q"])
def test_every_kind_is_built_with_one_module_per_behavior_and_the_protocol_s_settings(kind):
    proto = protocol_from_data(tabletop(learner={"kind": kind, "gamma": 0.5, "tol": 1e-5}))
    setup = EvaluationSetup(proto, 0)
    learner = build_learner(proto, setup)
    assert [m.name for m in learner.modules] == ["red_to_cyan", "blue_to_cyan"]
    assert all((m.gamma, m.tol) == (0.5, 1e-5) for m in learner.modules)
