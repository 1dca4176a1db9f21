"""Every member of every registry passes the same contract, through the trial loop itself."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from support.tinyprotocols import tiny_soccer

from repro.cli import main
from repro.learning.learners import LEARNER_KINDS, module_from_state
from repro.learning.observation import OBSERVATION_RULES
from repro.learning.quantizer import Quantizer
from repro.learning.recognizers import RECOGNIZERS, VALUE_READINGS
from repro.pipeline.protocol import protocol_from_data
from repro.pipeline.trial import run_trial
from repro.registry import Registry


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


# ---- the one mechanism ----------------------------------------------------------------------

def test_the_registry_mechanism_by_hand():
    reg = Registry("widget")

    @reg.register("plain", help="the plain one")
    class Plain:
        def __init__(self, n=1):
            self.n = n

    @reg.register("fancy")
    def fancy(n=2):
        """A fancy widget.

        More text that is not the help."""
        return Plain(n * 10)

    reg.register("later", "collections:OrderedDict")  # imported when first asked for
    assert reg.names() == ("plain", "fancy", "later")
    assert reg.get("plain") is Plain and reg.make("fancy", 3).n == 30
    assert reg.help_text().splitlines()[:2] == ["plain: the plain one", "fancy: A fancy widget."]
    assert reg.name_of(Plain(5)) == "plain" and reg.name_of(Plain) == "plain"
    from collections import OrderedDict

    assert reg.get("later") is OrderedDict and reg.name_of(OrderedDict()) == "later"
    with pytest.raises(ValueError, match=r"unknown widget 'x' \(known: plain, fancy, later\)"):
        reg.get("x")
    with pytest.raises(ValueError, match="not a registered widget"):
        reg.name_of(3)
    with pytest.raises(ValueError, match="entry point"):
        reg.register("bad", "no_colon_here")


def test_every_family_is_one_registry_and_saved_names_come_from_it():
    from repro.learning.backups import BACKUPS, ImplicitImitationBackup, PaperBackup
    from repro.learning.model_free import DynaQModule, QLearningModule
    from repro.learning.module import BehaviorModule
    from repro.learning.sharing import SHARED_HOLDS
    from repro.pipeline.sources import SOURCES
    from repro.worlds import WORLDS

    for family in (WORLDS, LEARNER_KINDS, BACKUPS, OBSERVATION_RULES, RECOGNIZERS,
                   VALUE_READINGS, SOURCES, SHARED_HOLDS):
        assert isinstance(family, Registry) and family.names()
        assert len(family.help_text().splitlines()) == len(family.names())
    assert LEARNER_KINDS.names() == ("model_based", "q_learning", "dyna_q")
    assert [LEARNER_KINDS.get(k) for k in LEARNER_KINDS.names()] == [
        BehaviorModule, QLearningModule, DynaQModule]
    assert BACKUPS.name_of(PaperBackup()) == "paper"
    assert BACKUPS.name_of(ImplicitImitationBackup()) == "implicit_imitation"


def test_from_options_gives_each_kind_only_what_its_constructor_names():
    q = Quantizer([0.0], [4.0], [4])
    options = {"gamma": 0.8, "alpha": 0.3, "eta": 0.5, "planning_steps": 2, "untried": "zero",
               "rng": np.random.default_rng(1), "tol": 1e-6}
    mb = LEARNER_KINDS.get("model_based").from_options("b", (0,), q, 3, **options)
    assert (mb.gamma, mb.eta, mb.untried, mb.tol) == (0.8, 0.5, "zero", 1e-6)
    dq = LEARNER_KINDS.get("dyna_q").from_options("b", (0,), q, 3, **options)
    assert (dq.gamma, dq.alpha, dq.planning_steps, dq.tol) == (0.8, 0.3, 2, 1e-6)
    ql = LEARNER_KINDS.get("q_learning").from_options("b", (0,), q, 3, **options)
    assert (ql.gamma, ql.alpha) == (0.8, 0.3) and not hasattr(ql, "planning_steps")


@pytest.mark.parametrize("command, metavar, registry", [
    ("recognize", "METHOD", RECOGNIZERS), ("recognize", "READING", VALUE_READINGS),
    ("demonstrate", "WORLD", None), ("play", "WORLD", None)])
def test_the_cli_help_lists_every_member_from_the_registry(command, metavar, registry):
    from repro.worlds import WORLDS

    registry = registry or WORLDS
    registry.register("zz_probe", "collections:OrderedDict", help="registered by the test")
    try:
        text = " ".join(CliRunner().invoke(main, [command, "--help"]).output.split())
        assert f"{metavar} is one of:" in text
        for line in registry.help_text().splitlines():  # every member, with its help line
            name, help_ = line.split(": ", 1)
            assert f"{name} {help_}" in text, line
        assert "zz_probe registered by the test" in text
    finally:
        registry._members.pop("zz_probe")
