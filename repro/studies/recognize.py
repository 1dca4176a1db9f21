"""Recognition of recorded demonstrations by trained modules (``repro recognize``)."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from repro.pipeline.models import load_models
from repro.worlds.demofile import read as read_demos

if TYPE_CHECKING:
    from repro.pipeline.protocol import RecognitionSpec

def recognition_settings(stored: dict, method: str | None = None,
                         value: str | None = None) -> RecognitionSpec:
    """The recognition settings a models file was trained with (older files hold only beta, g0
    and threshold: the other keys take their defaults), with ``method``/``value`` replaced
    when given."""
    from repro.pipeline.protocol import RecognitionSpec

    data = {k: v for k, v in dict(stored).items() if k in RecognitionSpec.model_fields}
    data.update({k: v for k, v in (("method", method), ("value", value)) if v is not None})
    return RecognitionSpec.model_validate(data)


def recognize(models_path: str | os.PathLike, demos_path: str | os.PathLike,
              method: str | None = None, value: str | None = None) -> list[dict]:
    """Run the recognizer over every demonstration of a file. Returns one dict per
    demonstration: label, period_rate and final_reliability per behavior, and recognized (the
    behavior with the highest period rate, the first such in module order on a tie; ``None``
    when no behavior is ever above the threshold).
    ``method`` and ``value`` replace the recognizer and the value reading the models were
    trained with."""
    from repro.pipeline.components import build_recognition

    world, modules, rec = load_models(models_path)
    recognition = build_recognition(recognition_settings(rec, method, value))
    demos = read_demos(demos_path, world=world.name, behaviors=[b.name for b in world.behaviors],
                       period=world.control_period)
    names = [b.name for b in world.behaviors]
    cols = [names.index(m.name) for m in modules]
    out = []
    for demo in demos:
        x = np.array([world.state_vars(f) for f in demo.frames])
        flags = np.array([world.goals(f) for f in demo.frames], dtype=bool)
        g = recognition.trace(modules, x, flags[:, cols]).reliability
        rates = {m.name: recognition.period_rate(row) for m, row in zip(modules, g)}
        finals = {m.name: float(row[-1]) for m, row in zip(modules, g)}
        best = recognition.recognized(g)
        out.append({
            "label": demo.label,
            "period_rate": rates,
            "final_reliability": finals,
            "recognized": None if best is None else modules[best].name,
        })
    return out
