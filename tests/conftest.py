"""Shared by every test directory: the registered test worlds.

``tests/`` is on ``sys.path`` (pytest's rootdir-style import of this conftest), so the helpers
in ``tests/support/`` import as ``support.*``. Importing ``support.gridworld_world`` registers
the ``grid`` world, so any test may run a trial on it by name.
"""

from __future__ import annotations

from support import gridworld_world  # noqa: F401  (registers the ``grid`` world)
