"""The parts of a trial, built from the protocol by name through the registries: the learner
(``learner.kind``, ``learner.observation_rule``), its recognition (``recognition.method``,
``recognition.value``) and the source of demonstrations (the expert, or
``observation.demonstrations``)."""

from __future__ import annotations

import numpy as np

from repro.learning.answers import ANSWERS
from repro.learning.learners import LEARNER_KINDS, Learner
from repro.learning.observation import OBSERVATION_RULES
from repro.learning.recognizers import RECOGNIZERS, VALUE_READINGS, Recognition
from repro.learning.sharing import SHARED_HOLDS
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.protocol import Protocol, RecognitionSpec
from repro.pipeline.sources import SOURCES


def build_recognition(spec: RecognitionSpec, method: str | None = None) -> Recognition:
    """The recognition a protocol's ``recognition`` block describes (or with recognizer
    ``method`` instead of its own)."""
    r = spec
    name = method or r.method
    return Recognition(RECOGNIZERS.make(name, **r.options(name)),
                       VALUE_READINGS.member(r.value).factory, r.threshold,
                       ANSWERS.member(r.answer).factory)


def build_learner(protocol: Protocol, setup: EvaluationSetup,
                  rng: np.random.Generator | None = None) -> Learner:
    """Fresh modules of ``learner.kind``, one per behavior, under ``learner.observation_rule``.
    ``rng`` seeds the modules' own randomness (Dyna-Q's model sampling), one generator each."""
    spec = protocol.learner
    rule = OBSERVATION_RULES.make(spec.observation_rule, **spec.rule_options())
    options = {**spec.module_options(), **rule.module_options()}
    n_actions = len(setup.world.actions)
    rng = rng if rng is not None else np.random.default_rng(0)
    kind = LEARNER_KINDS.get(spec.kind)
    modules = [kind.from_options(lay.name, lay.var_index, lay.quantizer, n_actions,
                                 rng=np.random.default_rng(int(rng.integers(2**63))),
                                 **options) for lay in setup.layouts]
    return Learner(modules, rule, build_recognition(protocol.recognition),
                   cutoff=protocol.observation.attribution_cutoff, plan_every=spec.plan_every,
                   collapse_repeats=protocol.observation.collapse_repeats,
                   sharing=SHARED_HOLDS.make(spec.shared_hold, max_hold=setup.hold_limit))


def build_source(protocol: Protocol, setup: EvaluationSetup):
    """What the observation episodes watch: a recorded file when ``observation.demonstrations``
    is set, else the scripted expert showing ``observation.show``."""
    o = protocol.observation
    if o.demonstrations is not None:
        return SOURCES.make("file", setup.world, protocol.recorded_demonstrations())
    names = [b.name for b in setup.world.behaviors]
    shown = [names.index(b) for b in protocol.shown_behaviors()]
    return SOURCES.make("expert", setup.world, shown, setup.learn_steps, o.expert_noise, o.tail)
