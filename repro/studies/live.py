"""Recognition while a demonstration unfolds: every module's value and reliability per frame.

All recognition arithmetic of the live window (``repro play --models``) and of the animations
(``--gif`` of ``repro demonstrate`` / ``repro recognize``) is in ``recognition_trace``: the
value ``V'`` each module gives the demonstrator's state, and the reliability ``g`` that rises
and falls with it (Takahashi, Tamura & Asada, section II-C; Fig. 7 plots the same traces).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from repro.errors import ReproError
from repro.worlds.base import Frame, World
from repro.worlds.expert import Demonstration
from repro.worlds.render import RecognitionPanel, save_panel_gif, save_panel_png


@dataclass(frozen=True)
class RecognitionTrace:
    """Recognition along one sequence of ``T`` frames by ``M`` modules.

    ``values`` (M, T): ``V'`` of each module at each frame; ``reliabilities`` (M, T): ``g``;
    ``recognized`` (T,): per frame, the answer so far (see ``recognition_trace``);
    ``period_rates``: per module, the fraction of steps 1..T-1 with ``g`` above
    ``threshold``; ``answer``: the behaviors the answer rule names for the whole sequence (one,
    several on a tie, none), what ``repro recognize`` names."""

    names: tuple[str, ...]
    values: np.ndarray
    reliabilities: np.ndarray
    threshold: float
    recognized: tuple[str | None, ...]
    period_rates: dict[str, float]
    answer: tuple[str, ...]

    def panel(self) -> RecognitionPanel:
        """The arrays the renderer draws beside the field."""
        return RecognitionPanel(names=self.names, values=self.values,
                                reliabilities=self.reliabilities, threshold=self.threshold,
                                recognized=self.recognized)


def recognition_trace(modules: Sequence, world: World, frames: Sequence[Frame],
                      settings: dict, method: str | None = None,
                      value: str | None = None, answer: str | None = None
                      ) -> RecognitionTrace:
    """Run the recognizer over ``frames`` (the demonstrator's view, as recorded).

    The values and reliabilities are those of ``repro.learning.recognizers.Recognition``, the
    one recognition of the project, built from ``settings`` (the recognition settings saved in
    a models file) with ``method`` / ``value`` replacing its recognizer / value reading when
    given (``answer`` the answer rule). The behavior recognized at frame t is the answer of
    the rule on the frames up to t, so the live window's last word is ``repro recognize``'s;
    a tie shows its behaviors joined by " = ", and nothing named shows ``None``.
    """
    from repro.pipeline.components import build_recognition
    from repro.studies.recognize import recognition_settings

    recog = build_recognition(recognition_settings(settings, method, value, answer))
    names = [b.name for b in world.behaviors]
    x = np.array([world.state_vars(f) for f in frames], dtype=float)
    flags = np.array([world.goals(f) for f in frames], dtype=bool)
    cols = [names.index(m.name) for m in modules]
    tr = recog.trace(modules, x, flags[:, cols])
    values = np.asarray(tr.values, dtype=float).reshape(len(modules), len(frames))
    g = np.asarray(tr.reliability, dtype=float).reshape(values.shape)
    threshold = recog.threshold
    named = [modules[k].name for k in recog.answer(g, flags[:, cols])]
    recognized = []
    for t in range(len(frames)):
        now = [modules[k].name for k in recog.answer(g[:, : t + 1], flags[: t + 1, cols])]
        recognized.append(" = ".join(now) if now else None)
    rates = {m.name: recog.period_rate(g[i]) for i, m in enumerate(modules)}
    return RecognitionTrace(
        names=tuple(m.name for m in modules), values=values, reliabilities=g,
        threshold=threshold, recognized=tuple(recognized), period_rates=rates,
        answer=tuple(named),
    )


class LiveRecognizer:
    """Recognition of a demonstration as it is recorded: ``update(frame)`` after each control
    period gives the trace so far. The whole trace is recomputed by ``recognition_trace`` (a
    few hundred frames cost well under a millisecond per module), so live and after-the-fact
    recognition cannot differ."""

    def __init__(self, modules: Sequence, world: World, settings: dict):
        self.modules, self.world, self.settings = list(modules), world, dict(settings)
        self.frames: list[Frame] = []

    def reset(self) -> None:
        """Forget the frames: a new demonstration starts."""
        self.frames = []

    def update(self, frame: Frame) -> RecognitionTrace:
        """Add ``frame`` and return the trace of every frame so far."""
        self.frames.append(frame)
        return recognition_trace(self.modules, self.world, self.frames, self.settings)


def _models_trace(models_path, demo: Demonstration, method=None, value=None):
    from repro.pipeline.models import load_models

    world, modules, settings = load_models(models_path)
    if demo.world != world.name:
        raise ReproError(f"the models are of world {world.name!r}, the demonstration of "
                         f"{demo.world!r}", str(models_path))
    return world, recognition_trace(modules, world, demo.frames, settings, method, value)


def save_recognition_gif(models_path: str | os.PathLike, demo: Demonstration,
                         path: str | os.PathLike, method: str | None = None,
                         value: str | None = None) -> RecognitionTrace:
    """Animate ``demo`` (GIF at ``path``) with the recognition of the modules saved in
    ``models_path`` beside the field (``method``/``value`` as for ``recognition_trace``);
    returns the trace drawn."""
    world, trace = _models_trace(models_path, demo, method, value)
    save_panel_gif(world, demo, trace.panel(), path)
    return trace


def save_recognition_png(models_path: str | os.PathLike, demo: Demonstration, index: int,
                         path: str | os.PathLike) -> RecognitionTrace:
    """Picture ``index`` of ``save_recognition_gif``'s animation, as PNG at ``path``."""
    world, trace = _models_trace(models_path, demo)
    save_panel_png(world, demo, trace.panel(), index, path)
    return trace
