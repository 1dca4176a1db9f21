"""The colours of every picture: one per behavior, condition and robot, the same in the result
figures (``repro.analysis``), the GIF panels (``repro.worlds.render``) and the ``repro play``
window. Plain data: the worlds, the analysis and the window all read it; it imports nothing.

Behavior colours follow the module colours of the paper's Fig. 7 where the behavior exists;
a behavior without one (a world added later) takes the spare colours in the order given.
"""

from __future__ import annotations

from collections.abc import Sequence

#: Behavior -> colour (hex RGB).
BEHAVIOR_COLORS = {
    "approach_ball": "#ff0000",  # red
    "approach_goal": "#008000",  # green
    "approach_teammate": "#0000ff",  # blue
    "shoot": "#ff00ff",  # magenta
    "pass": "#00bfff",  # deep sky blue
    "red_to_magenta": "#b22222",  # firebrick
    "red_to_cyan": "#ff8c00",  # dark orange
    "blue_to_magenta": "#6a3d9a",  # purple: apart from approach_teammate in a figure of both
    "blue_to_cyan": "#008080",  # teal
}
#: Colours for behaviors not named above, in order.
SPARE_COLORS = ("#8c564b", "#bcbd22", "#7f7f7f", "#9467bd", "#393b79", "#637939", "#843c39")

#: Condition -> colour; other condition names take the spare colours.
CONDITION_COLORS = {"observation": "#d62728", "self": "#1f77b4"}

#: The two soccer robots (the world's sketch draws them so); the letter on each robot or palm
#: is keyed by ROBOT_KEY.
ROBOT_COLORS = {"learner": "#1f77b4", "other": "#d62ad6"}
ROBOT_KEY = "L: the learner   O: the other (the demonstrator)"


def colors_for(names: Sequence[str], fixed: dict[str, str] = BEHAVIOR_COLORS) -> dict[str, str]:
    """A colour for each of ``names``: its own where ``fixed`` has one, else the next spare
    (black once the spares run out)."""
    spare = iter(c for c in SPARE_COLORS if c not in fixed.values())
    return {n: fixed[n] if n in fixed else next(spare, "#000000") for n in names}


def rgb255(color: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` as a (red, green, blue) tuple of 0..255 (pygame's colours)."""
    text = color.lstrip("#")
    return int(text[0:2], 16), int(text[2:4], 16), int(text[4:6], 16)
