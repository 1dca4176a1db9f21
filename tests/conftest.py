"""Shared by every test directory: the registered test worlds.

``tests/`` is on ``sys.path`` (pytest's rootdir-style import of this conftest), so the helpers
in ``tests/support/`` import as ``support.*``. Importing ``support.gridworld_world`` registers
the ``testgrid`` world and ``support.corridor_world`` the ``corridor``, so any test may run a
trial on them by name.
"""

from __future__ import annotations

from support import corridor_world, gridworld_world  # noqa: F401  (register the test worlds)
