"""Pictures of a world: one frame as PNG or as an RGB array, a demonstration as an animated GIF.

Headless: figures are made with matplotlib's Agg canvas directly (pyplot and its global backend
are never touched), GIFs are written by matplotlib's Pillow writer. Each world gives its picture
as primitives, ``world.sketch(frame, actor)``; ``draw_world`` puts them on matplotlib axes.

With a ``RecognitionPanel`` (plain arrays: this module knows nothing of learning) the picture
shows, beside the field, every module's reliability as a bar against the threshold and its
value over time, and names the behavior recognized: the paper's Fig. 7 as it happens.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from repro.palette import ROBOT_KEY, colors_for
from repro.worlds.base import Frame, World
from repro.worlds.expert import Demonstration


def _figure(width_in: float) -> tuple[Figure, object]:
    fig = Figure(figsize=(width_in, width_in * 0.7), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.add_axes(_field_rect(1.0))
    _robot_key(fig)
    return fig, ax


def _field_rect(share: float) -> tuple[float, float, float, float]:
    """The field's axes in a figure whose left ``share`` is the field: room on the left and
    below for the tabletop's tick labels (metres), above for the title and the robot key."""
    return (0.06 * share, 0.07, 0.92 * share, 0.80)


def _robot_key(fig: Figure) -> None:
    """What the letters on the robots (palms) mean, once, in the top left corner."""
    fig.text(0.01, 0.975, ROBOT_KEY, fontsize=7, color="#404040", va="top")


def _rgb(colour) -> tuple[float, float, float] | str:
    return "none" if colour is None else tuple(c / 255.0 for c in colour)


def draw_world(ax, world: World, frame: Frame, actor: str = "other"):
    """``world.sketch(frame, actor)`` on matplotlib axes ``ax``, back to front, over
    ``world.view()``, axes off. Returns ``ax``."""
    from matplotlib.patches import Circle, Rectangle

    for z, s in enumerate(world.sketch(frame, actor)):
        style = dict(facecolor=_rgb(s.fill), edgecolor=_rgb(s.edge), linewidth=s.width, zorder=z)
        if s.kind == "rect":
            ax.add_patch(Rectangle(s.xy, *s.size, **style))
        elif s.kind == "disc":
            ax.add_patch(Circle(s.xy, s.size[0], **style))
        else:
            ax.plot([s.xy[0], s.size[0]], [s.xy[1], s.size[1]], color=_rgb(s.edge),
                    lw=s.width, zorder=z)
        if s.label:
            ax.text(*s.centre(), s.label, ha="center", va="center", color=_rgb(s.ink), fontsize=8,
                    zorder=z)
    (x0, x1), (y0, y1) = world.view()
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_axis_off()
    return ax


def _draw(world: World, ax, frame: Frame, actor: str, title: str | None) -> None:
    ax.clear()
    draw_world(ax, world, frame, actor)
    if title:
        ax.set_title(title, fontsize=9)


def save_png(
    world: World,
    frame: Frame,
    path: str | os.PathLike,
    actor: str = "other",
    title: str | None = None,
    width_in: float = 6.0,
) -> None:
    """Draw ``frame`` of ``world`` (``actor`` is whose robot/palm the frame's acting point is)
    and write it to ``path`` as PNG."""
    fig, ax = _figure(width_in)
    _draw(world, ax, frame, actor, title)
    fig.savefig(os.fspath(path), format="png")


def rgb_array(
    world: World,
    frame: Frame,
    actor: str = "learner",
    title: str | None = None,
    width_in: float = 6.0,
) -> np.ndarray:
    """``frame`` of ``world`` drawn as ``save_png`` draws it, as an (H, W, 3) uint8 array
    (80 pixels per inch: 480 x 336 at the default width)."""
    fig, ax = _figure(width_in)
    _draw(world, ax, frame, actor, title)
    canvas = fig.canvas
    canvas.draw()
    return np.array(canvas.buffer_rgba(), dtype=np.uint8)[:, :, :3].copy()


def save_gif(
    world: World,
    demo: Demonstration,
    path: str | os.PathLike,
    fps: float = 5.0,
    actor: str = "other",
    width_in: float = 6.0,
) -> None:
    """Write ``demo`` as an animated GIF at ``fps`` frames per second (5 = real time for a
    0.2 s control period), one picture per frame, titled with label and time."""
    fig, ax = _figure(width_in)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, os.fspath(path), dpi=fig.dpi):
        for t, frame in zip(demo.times, demo.frames):
            _draw(world, ax, frame, actor, f"{demo.label or 'unlabelled'}  t = {t:.1f} s")
            writer.grab_frame()


@dataclass(frozen=True)
class RecognitionPanel:
    """What the recognition panel draws, for M modules over T frames: ``names`` (M,),
    ``values`` (M, T) the modules' ``V'``, ``reliabilities`` (M, T) their ``g`` in [0, 1],
    ``threshold`` (drawn on the bars), ``recognized`` (T,) the behavior named at each frame
    (``None``: none)."""

    names: tuple[str, ...]
    values: np.ndarray
    reliabilities: np.ndarray
    threshold: float
    recognized: tuple[str | None, ...]

    def __post_init__(self):
        m = len(self.names)
        v, g = np.asarray(self.values, float), np.asarray(self.reliabilities, float)
        if v.ndim != 2 or v.shape[0] != m or g.shape != v.shape:
            raise ValueError(f"values and reliabilities must be ({m}, T), got {v.shape}, "
                             f"{g.shape}")
        if len(self.recognized) != v.shape[1]:
            raise ValueError("recognized must name one behavior (or None) per frame")
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "reliabilities", g)


class PanelFigure:
    """A figure of the field and, for ``names`` of modules, the recognition panel to its
    right (reliability bars above, value traces below). ``draw`` redraws it for one frame;
    ``rgba()`` gives its pixels, for a window to show."""

    def __init__(self, world: World, names: Sequence[str] | None = None, threshold: float = 0.7,
                 actor: str = "other", width_in: float = 6.0, dpi: float = 80):
        self.world, self.actor = world, actor
        self.names = tuple(names or ())
        self.threshold = float(threshold)
        side = 4.2 if self.names else 0.0
        self.fig = Figure(figsize=(width_in + side, width_in * 0.7), dpi=dpi)
        FigureCanvasAgg(self.fig)
        share = width_in / (width_in + side)
        self.field = self.fig.add_axes(_field_rect(share))
        _robot_key(self.fig)
        self.bars = self.trace = self._artists = None
        if self.names:
            left = share + 0.16 * (1.0 - share) + 0.02
            w = 0.98 - left
            self.bars = self.fig.add_axes((left, 0.56, w, 0.34))
            self.trace = self.fig.add_axes((left, 0.1, w, 0.34))

    def draw(self, frame: Frame, title: str | None = None, panel: RecognitionPanel | None = None,
             index: int = 0, times: Sequence[float] | None = None,
             t_max: float | None = None) -> None:
        """Draw ``frame`` titled ``title``; with ``panel``, its column ``index`` as bars and
        columns 0..index as traces against ``times`` (seconds, (T,)) on an axis to ``t_max``
        (default the last time)."""
        _draw(self.world, self.field, frame, self.actor, title)
        if panel is None or self.bars is None:
            return
        if self._artists is None:
            self._artists = self._panel_artists(panel)
        bars, lines, heading = self._artists
        t = np.asarray(times if times is not None else np.arange(panel.values.shape[1]), float)
        named = panel.recognized[index]
        for i, bar in enumerate(bars):
            bar.set_width(float(panel.reliabilities[i, index]))
            bar.set_edgecolor("black" if panel.names[i] == named else "none")
        for i, line in enumerate(lines):
            line.set_data(t[: index + 1], panel.values[i, : index + 1])
        heading.set_text(f"reliability g (threshold {panel.threshold:g})   recognized: "
                         f"{named or '-'}")
        top = float(np.max(panel.values)) if panel.values.size else 1.0
        self.trace.set_ylim(0.0, max(top, 1e-9) * 1.05)
        end = t_max if t_max is not None else max(float(t[-1]), float(t[0]) + 1e-9)
        self.trace.set_xlim(float(t[0]), float(end))

    def _panel_artists(self, panel: RecognitionPanel):
        # made once and then only updated: redrawing axes and ticks costs far more
        colours = list(colors_for(panel.names).values())  # as in every figure of the results
        ax = self.bars
        rows = np.arange(len(panel.names))[::-1]  # first module on top
        bars = ax.barh(rows, np.zeros(len(rows)), color=colours, linewidth=1.5)
        ax.axvline(panel.threshold, color="black", linestyle="--", linewidth=1)
        ax.set_xlim(0.0, 1.0)
        ax.set_yticks(rows, panel.names, fontsize=7)
        ax.tick_params(axis="x", labelsize=7)
        heading = ax.set_title("", fontsize=8)
        ax = self.trace
        lines = [ax.plot([], [], color=c, linewidth=1.2)[0] for c in colours]
        ax.tick_params(labelsize=7)
        ax.set_title("value V'", fontsize=8)
        ax.set_xlabel("t [s]", fontsize=7)
        return list(bars), lines, heading

    def rgba(self) -> np.ndarray:
        """The drawn figure's pixels, (height, width, 4) uint8."""
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())


def _check_panel(demo: Demonstration, panel: RecognitionPanel) -> None:
    if panel.values.shape[1] != len(demo.frames):
        raise ValueError(f"panel has {panel.values.shape[1]} frames, the demonstration "
                         f"{len(demo.frames)}")


def save_panel_gif(
    world: World,
    demo: Demonstration,
    panel: RecognitionPanel,
    path: str | os.PathLike,
    fps: float = 5.0,
    actor: str = "other",
    width_in: float = 6.0,
) -> None:
    """Write ``demo`` as an animated GIF with ``panel`` beside the field, one picture per
    frame (as ``save_gif``)."""
    _check_panel(demo, panel)
    pf = PanelFigure(world, panel.names, panel.threshold, actor=actor, width_in=width_in)
    writer = PillowWriter(fps=fps)
    with writer.saving(pf.fig, os.fspath(path), dpi=pf.fig.dpi):
        for i, (t, frame) in enumerate(zip(demo.times, demo.frames)):
            pf.draw(frame, f"{demo.label or 'unlabelled'}  t = {t:.1f} s", panel, i, demo.times)
            writer.grab_frame()


def save_panel_png(
    world: World,
    demo: Demonstration,
    panel: RecognitionPanel,
    index: int,
    path: str | os.PathLike,
    actor: str = "other",
    width_in: float = 6.0,
) -> None:
    """Write picture ``index`` of ``save_panel_gif``'s animation as PNG."""
    _check_panel(demo, panel)
    pf = PanelFigure(world, panel.names, panel.threshold, actor=actor, width_in=width_in)
    t = demo.times[index]
    pf.draw(demo.frames[index], f"{demo.label or 'unlabelled'}  t = {t:.1f} s", panel, index,
            demo.times)
    pf.fig.savefig(os.fspath(path), format="png")
