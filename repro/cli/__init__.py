"""The command line: parses, then delegates. Every user mistake is one line and exit 2.

``repro.cli.base`` holds the group and what every command shares; the commands live in
``run`` (run, validate, plot, report), ``studies`` (ablate, baselines, difficulty, mechanisms,
answers, fig4, bench) and ``worlds`` (demonstrate, recognize, play). Importing them registers them
on ``main``.
"""

from repro.cli import run, studies, worlds  # noqa: F401  (registers the commands)
from repro.cli.base import main

__all__ = ["main"]
