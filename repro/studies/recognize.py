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
                         value: str | None = None, answer: str | None = None) -> RecognitionSpec:
    """The recognition settings a models file was trained with (older files hold only beta, g0
    and threshold: the other keys take their defaults), with ``method``/``value``/``answer``
    replaced when given."""
    from repro.pipeline.protocol import RecognitionSpec

    data = {k: v for k, v in dict(stored).items() if k in RecognitionSpec.model_fields}
    data.update({k: v for k, v in (("method", method), ("value", value), ("answer", answer))
                 if v is not None})
    return RecognitionSpec.model_validate(data)


def name_demonstration(recognition, modules, world, frames) -> dict:
    """What recognition makes of one demonstration (a list of frames): per behavior its period
    rate and final reliability, the paper's set at every step (the behaviors with g above the
    threshold), and the named answer of the recognition's answer rule: ``answer`` lists the
    behaviors it names (one, several on a tie, none), ``recognized`` is the one name or
    ``None`` (nothing named, or a tie)."""
    names = [b.name for b in world.behaviors]
    cols = [names.index(m.name) for m in modules]
    x = np.array([world.state_vars(f) for f in frames])
    flags = np.array([world.goals(f) for f in frames], dtype=bool)[:, cols]
    g = recognition.trace(modules, x, flags).reliability
    answer = [modules[i].name for i in recognition.answer(g, flags)]
    return {
        "period_rate": {m.name: recognition.period_rate(row) for m, row in zip(modules, g)},
        "final_reliability": {m.name: float(row[-1]) for m, row in zip(modules, g)},
        "recognized": answer[0] if len(answer) == 1 else None,
        "answer": answer,
        "set": [[modules[i].name for i in step] for step in recognition.recognized_set(g)],
    }


def recognize(models_path: str | os.PathLike, demos_path: str | os.PathLike,
              method: str | None = None, value: str | None = None,
              answer: str | None = None) -> list[dict]:
    """Run the recognizer over every demonstration of a file. Returns one dict per
    demonstration: its label and what ``name_demonstration`` gives. ``method``, ``value`` and
    ``answer`` replace the recognizer, the value reading and the answer rule the models were
    trained with."""
    from repro.pipeline.components import build_recognition

    world, modules, rec = load_models(models_path)
    recognition = build_recognition(recognition_settings(rec, method, value, answer))
    demos = read_demos(demos_path, world=world.name, behaviors=[b.name for b in world.behaviors],
                       period=world.control_period)
    return [{"label": demo.label, **name_demonstration(recognition, modules, world, demo.frames)}
            for demo in demos]


def set_segments(steps: list[list[str]], dt: float) -> list[tuple[float, float, tuple[str, ...]]]:
    """The per-step set compressed into runs: (start s, end s, behaviors) for each stretch of
    steps with the same set (``dt`` seconds per step)."""
    out: list[tuple[float, float, tuple[str, ...]]] = []
    for t, names in enumerate(steps):
        key = tuple(names)
        if out and out[-1][2] == key:
            out[-1] = (out[-1][0], (t + 1) * dt, key)
        else:
            out.append((t * dt, (t + 1) * dt, key))
    return out


def named_right(results: list[dict]) -> dict[str, tuple[int, int]]:
    """Per shown label: (demonstrations whose answer is exactly that label, demonstrations)."""
    out: dict[str, list[int]] = {}
    for r in results:
        if r["label"] is None:
            continue
        k = out.setdefault(r["label"], [0, 0])
        k[0] += int(r["answer"] == [r["label"]])
        k[1] += 1
    return {label: (k[0], k[1]) for label, k in out.items()}
