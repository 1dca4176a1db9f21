"""Every member of every registry passes the same contract, through the trial loop itself."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from support.tinyprotocols import tiny_soccer

from repro.cli import main
from repro.experiment.protocol import protocol_from_data
from repro.experiment.trial import run_trial
from repro.learning.learners import LEARNER_KINDS, module_from_state
from repro.learning.observation import OBSERVATION_RULES
from repro.learning.recognizers import RECOGNIZERS, VALUE_READINGS


def tiny(**learner):
    data = yaml.safe_load(tiny_soccer(episodes=6, seeds=1))
    data["learner"] = {**data.get("learner", {}), **learner}
    return data


@pytest.mark.parametrize("kind", LEARNER_KINDS.names())
def test_every_learner_kind_runs_saves_and_reloads(kind):
    proto = protocol_from_data(tiny(kind=kind))
    result = run_trial(proto, "observation", 0)
    assert {r["behavior"] for r in result.metrics} == set(proto.behavior_names())
    assert all(0.0 <= r["success_rate"] <= 1.0 for r in result.metrics)
    decisions = result.diagnostics["decisions"]
    assert decisions > 0
    for name in proto.behavior_names():
        state = {k.split("/", 1)[1]: v for k, v in result.models.items()
                 if k.startswith(f"{name}/")}
        module = module_from_state(state)
        again = module_from_state(module.state_dict())
        for s in range(0, module.n_states, max(1, module.n_states // 50)):
            assert np.array_equal(module.q_values(s), again.q_values(s))
        # shared experience: every module saw transitions of the episodes it did not practise
        assert module.stats()["transitions"] > 0


@pytest.mark.parametrize("kind", LEARNER_KINDS.names())
def test_same_inputs_same_bits_for_every_kind(kind):
    proto = protocol_from_data(tiny(kind=kind))
    a, b = run_trial(proto, "observation", 0), run_trial(proto, "observation", 0)
    assert a.metrics == b.metrics and a.traces == b.traces
    assert all(np.array_equal(a.models[k], b.models[k]) for k in a.models)


@pytest.mark.parametrize("rule", OBSERVATION_RULES.names())
def test_every_observation_rule_runs(rule):
    result = run_trial(protocol_from_data(tiny(observation_rule=rule)), "observation", 0)
    assert result.diagnostics["modules"]


@pytest.mark.parametrize("method", RECOGNIZERS.names())
@pytest.mark.parametrize("value", VALUE_READINGS.names())
def test_every_recognizer_and_reading_gives_rates_in_range(method, value):
    data = tiny()
    data["recognition"] = {"method": method, "value": value}
    data["evaluation"] = {**data["evaluation"], "recognizers": list(RECOGNIZERS.names())}
    result = run_trial(protocol_from_data(data), "observation", 0)
    for row in result.metrics:
        assert 0.0 <= row["recognition_period_rate"] <= 1.0
        for m in RECOGNIZERS.names():
            assert 0.0 <= row[f"{m}_accuracy"] <= 1.0
            assert 0.0 <= row[f"{m}_period_rate"] <= 1.0
            assert row[f"{m}_latency"] >= 0.0


def test_the_protocol_refuses_names_no_registry_holds(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(tiny_soccer())
    for key, known in (("learner.kind", LEARNER_KINDS), ("learner.observation_rule",
                       OBSERVATION_RULES), ("recognition.method", RECOGNIZERS),
                       ("recognition.value", VALUE_READINGS)):
        result = CliRunner().invoke(main, ["validate", str(path), "--set", f"{key}=nonsense"])
        assert result.exit_code == 2
        assert key in result.output and ", ".join(known.names()) in result.output


def test_a_model_free_run_writes_the_same_tables(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(tiny_soccer(episodes=6, seeds=1))
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--jobs", "1",
                                       "--quiet", "--no-plots", "--set",
                                       "learner.kind=q_learning"])
    assert result.exit_code == 0, result.output
    header = (out / "metrics.csv").read_text().splitlines()[0]
    assert header.startswith("condition,seed,episode,own_episodes,behavior,success_rate")
    assert (out / "models" / "observation-seed0.npz").is_file()
