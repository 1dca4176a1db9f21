"""What the CLI tests share: a models file of a tiny soccer run, for the commands that read
one (recognize, demonstrate --models)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def models_file(tmp_path_factory):
    from repro.pipeline.protocol import protocol_from_data
    from repro.pipeline.runner import run_protocol

    out = tmp_path_factory.mktemp("m") / "run"
    proto = protocol_from_data({
        "name": "m", "world": {"name": "soccer"}, "episodes": 2, "seeds": 1,
        "conditions": {"self": [{"learn": 2}]},
        "evaluation": {"placements": 2, "demonstrations": 1, "steps": 5},
        "learner": {"episode_steps": 5},
    })
    run_protocol(proto, out, jobs=1, progress=False, plots=False)
    return out / "models" / "self-seed0.npz"
