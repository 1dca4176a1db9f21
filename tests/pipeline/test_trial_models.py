"""A saved learner is the learner that was evaluated: its values are the fixed point of planning
with the observed values it was saved with (no attribution after the last plan)."""

from __future__ import annotations

import numpy as np
import yaml
from support.tinyprotocols import tiny_soccer

from repro.learning import BehaviorModule
from repro.pipeline.protocol import protocol_from_data
from repro.pipeline.trial import run_trial


def test_saved_values_are_planned_with_the_saved_observed_values():
    proto = protocol_from_data(yaml.safe_load(tiny_soccer(episodes=9, seeds=1)))
    result = run_trial(proto, "observation", 0)
    names = proto.behavior_names()
    seen_positive = False
    for name in names:
        state = {k.split("/", 1)[1]: v for k, v in result.models.items()
                 if k.startswith(f"{name}/")}
        module = BehaviorModule.from_state_dict(state)
        seen_positive |= bool(np.any(module.observed_value > 0))
        before = module.V.copy()
        module.plan()
        # planning again moves no value by more than the planner's tolerance: V is planned
        # with exactly this V^o
        assert np.max(np.abs(module.V - before)) <= 10 * module.tol
    assert seen_positive  # the test means something only if observation left a trace
