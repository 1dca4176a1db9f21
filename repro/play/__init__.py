"""``repro play``: a person drives the demonstrator in a window (the optional extra ``play``,
pygame-ce, imported only when a window opens). The worlds never import this package."""

from __future__ import annotations

import os
from collections.abc import Callable

from repro.errors import ReproError


def play(world_name: str, models: str | os.PathLike | None = None,
         out: str | os.PathLike | None = None, seed: int = 0, behavior: str | None = None,
         realtime: bool = True, script: Callable | None = None,
         log: Callable[[str], None] = print, screenshot: str | os.PathLike | None = None) -> list:
    """Open the window for world ``world_name`` and record the person's demonstrations
    (appended to ``out`` when given); with ``models`` (a ``models/<condition>-seed<k>.npz``)
    the live recognition panel is shown and the world is the one the models were trained in.
    Returns the kept demonstrations. ``screenshot`` (a PNG file), ``script`` and
    ``realtime``: see ``repro.play.window.run_window``."""
    from repro.play.window import import_pygame, run_window

    import_pygame()  # say what to install before anything else is read
    from repro.play.session import PlaySession
    from repro.worlds import make_world

    recognizer = None
    if models is not None:
        from repro.pipeline.models import load_models
        from repro.studies.live import LiveRecognizer

        world, modules, settings = load_models(models)
        if world.name != world_name:
            raise ReproError(f"the models are of world {world.name!r}, not {world_name!r}",
                             str(models))
        recognizer = LiveRecognizer(modules, world, settings)
    else:
        world = make_world(world_name)
    session = PlaySession(world, seed=seed, behavior=behavior, out=out)
    return run_window(session, recognizer, realtime=realtime, script=script, log=log,
                      screenshot=None if screenshot is None else os.fspath(screenshot))
