"""Figures drawn from the results tables alone (``repro plot RESULTS_DIR``).

The drawing functions take tables that already exist (summary rows, trace rows), an optional
``ax``, and return the axes; they make a figure only when given no axes. Nothing here uses
``pyplot``: figures are ``matplotlib.figure.Figure`` objects rendered by Agg, so plotting works
headless and leaves no global state. :func:`plot_all` fixes the style and the file metadata, so a
rerun on the same CSVs writes the same bytes wherever matplotlib allows.

Figures follow the paper (Takahashi, Tamura & Asada): learning curves per behavior with both
conditions (its Figs. 8-10 for soccer, 14-16 for the tabletop) and the value / reliability traces
of one demonstration (its Fig. 7).
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from pathlib import Path

import matplotlib
import matplotlib.style
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from repro.analysis.tables import (
    METRIC_LABELS,
    behaviors_of,
    conditions_of,
    ordered_unique,
    read_metrics,
    read_traces,
    recognition_threshold,
    summary_rows,
    world_name,
)
from repro.errors import ReproError
from repro.fileio import atomic_write_bytes
from repro.palette import CONDITION_COLORS, colors_for
from repro.schema import ANSWER_ACCURACY, RECOGNITION_THRESHOLD

#: rcParams on top of matplotlib's defaults for every figure :func:`plot_all` writes.
STYLE = {
    "font.family": "DejaVu Sans",
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "savefig.dpi": 120,
    "svg.hashsalt": "repro",
}
PNG_METADATA = {"Software": None}
PDF_METADATA = {"Software": None, "CreationDate": None}

X_LABELS = {
    "episode": "episodes (observation + learning)",
    "own_episodes": "own learning episodes",
}
#: Line styles by position among the sorted conditions, so coinciding curves stay visible.
CONDITION_STYLES = ("-", "--", ":", "-.")
#: What the band around each learning curve is: the interval the tables and the text quote.
BAND = "mean and 95% bootstrap interval over seeds"


def _panel_grid(n: int) -> tuple[int, int]:
    ncols = 1 if n == 1 else 2 if n in (2, 4) else 3
    return math.ceil(n / ncols), ncols


def _new_axes(n: int, panel=(3.2, 2.5)) -> list:
    if n == 0:
        return []
    rows, cols = _panel_grid(n)
    fig = Figure(figsize=(panel[0] * cols, panel[1] * rows + 0.5), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False).ravel().tolist()
    for extra in axes[n:]:
        extra.set_visible(False)
    return axes[:n]


def plot_metric(rows: Sequence[dict], metric: str, x: str = "episode", ax=None,
                world: str | None = None, behaviors: Sequence[str] | None = None) -> list:
    """Learning curves of one measure: a panel per behavior, a line per condition.

    rows: summary rows (:func:`repro.analysis.tables.summary_rows`; metric rows are accepted and
    handed to it). x: ``"episode"`` (observation and learning episodes) or ``"own_episodes"``.
    Each line is the mean over seeds; the shaded band is its 95% percentile-bootstrap interval
    over seeds (``ci_low``, ``ci_high`` of summary.csv: the interval the text quotes). ax: None
    (a new figure) or a sequence of axes, one per behavior (a single Axes when there is one
    behavior). Returns the list of axes.
    """
    if x not in X_LABELS:
        raise ValueError(f"x must be one of {sorted(X_LABELS)}, got {x!r}")
    summary = [r for r in summary_rows(rows) if r["metric"] == metric]
    behaviors = list(behaviors) if behaviors is not None else behaviors_of(summary)
    conditions = conditions_of(summary)
    colors = colors_for(conditions, CONDITION_COLORS)
    if ax is None:
        axes = _new_axes(len(behaviors))
    else:
        axes = [ax] if not isinstance(ax, (list, tuple, np.ndarray)) else list(np.ravel(ax))
        if len(axes) < len(behaviors):
            raise ValueError(f"{len(behaviors)} behaviors need as many axes, got {len(axes)}")
    label = METRIC_LABELS.get(metric, metric)
    for panel, behavior in zip(axes, behaviors, strict=False):
        for k, condition in enumerate(conditions):
            curve = sorted((r for r in summary
                            if r["behavior"] == behavior and r["condition"] == condition),
                           key=lambda r: r["episode"])
            if not curve:
                continue
            xs = np.array([r[x] for r in curve], dtype=float)
            mean = np.array([r["mean"] for r in curve], dtype=float)
            low = np.array([r["ci_low"] for r in curve], dtype=float)
            high = np.array([r["ci_high"] for r in curve], dtype=float)
            n = max(int(r["n"]) for r in curve)
            panel.plot(xs, mean, color=colors[condition], lw=1.5, marker="o", ms=2.5,
                       ls=CONDITION_STYLES[k % len(CONDITION_STYLES)],
                       label=f"{condition} (n={n})")
            panel.fill_between(xs, low, high, color=colors[condition],
                               alpha=0.2, lw=0)
        panel.set_title(behavior)
        panel.set_xlabel(X_LABELS[x])
        panel.set_ylabel(label)
        if metric in ("success_rate", "recognition_period_rate", ANSWER_ACCURACY):
            panel.set_ylim(-0.05, 1.05)
    if axes and behaviors:
        handles, labels = axes[0].get_legend_handles_labels()
        if ax is None:  # below the panels, where it covers no curve
            axes[0].figure.legend(handles, labels, loc="outside lower center",
                                  ncols=len(labels), title=BAND)
        else:
            axes[0].legend(handles, labels, loc="best", title=BAND)
        if ax is None:
            against = "" if x == "episode" else " against own learning episodes"
            prefix = f"{world}: " if world else ""
            axes[0].figure.suptitle(f"{prefix}{label}{against}")
    return axes


def plot_traces(trace_rows: Sequence[dict], demo_behavior: str, ax=None,
                condition: str | None = None, seed: int | None = None,
                threshold: float = RECOGNITION_THRESHOLD, world: str | None = None) -> list:
    """Value V' and reliability g of every module during one demonstration (paper Fig. 7).

    trace_rows: rows of ``traces.csv``. One demonstration is drawn: of ``demo_behavior``, in
    ``condition`` (default: ``observation`` if present, else the first by name), ``seed``
    (default: the smallest) and the latest episode recorded. ax: None (a new figure) or a pair
    of axes (top: V', bottom: g, with the recognition ``threshold`` as a dashed line). Returns
    the two axes.
    """
    rows = [r for r in trace_rows if r["demo_behavior"] == demo_behavior]
    if not rows:
        raise ValueError(f"no trace of a {demo_behavior!r} demonstration")
    if condition is None:
        names = sorted({r["condition"] for r in rows})
        condition = "observation" if "observation" in names else names[0]
    rows = [r for r in rows if r["condition"] == condition]
    if seed is None:
        seed = min(r["seed"] for r in rows) if rows else None
    rows = [r for r in rows if r["seed"] == seed]
    if not rows:
        raise ValueError(f"no trace of {demo_behavior!r} in condition {condition!r}, seed {seed}")
    episode = max(r["episode"] for r in rows)
    rows = [r for r in rows if r["episode"] == episode]
    modules = list(dict.fromkeys(r["module"] for r in rows))
    colors = colors_for(modules)
    if ax is None:
        fig = Figure(figsize=(7.6, 5.0), layout="constrained")
        FigureCanvasAgg(fig)
        top, bottom = fig.subplots(2, 1, sharex=True)
        prefix = f"{world}: " if world else ""
        fig.suptitle(f"{prefix}demonstration of {demo_behavior} "
                     f"({condition}, seed {seed}, after {episode} episodes)")
    else:
        top, bottom = ax
    for module in modules:
        trace = sorted((r for r in rows if r["module"] == module), key=lambda r: r["step"])
        t = [r["t"] for r in trace]
        lw = 2.2 if module == demo_behavior else 1.2
        top.plot(t, [r["value"] for r in trace], color=colors[module], lw=lw, label=module)
        bottom.plot(t, [r["reliability"] for r in trace], color=colors[module], lw=lw,
                    label=module)
    bottom.axhline(threshold, color="black", ls="--", lw=0.8,
                   label=f"recognition threshold {threshold:g}")
    top.set_ylabel("value V'")
    top.set_title("(a) estimated value of the demonstrator's state")
    bottom.set_ylabel("reliability g")
    bottom.set_xlabel("time [s]")
    bottom.set_ylim(-0.05, 1.05)
    bottom.set_title("(b) recognition reliability")
    # one legend of the modules and the threshold, to the right of both panels
    handles, labels = top.get_legend_handles_labels()
    extra = bottom.get_legend_handles_labels()
    handles, labels = handles + extra[0][-1:], labels + extra[1][-1:]
    if ax is None:
        top.figure.legend(handles, labels, loc="outside right center", title="module")
    else:
        top.legend(handles, labels, loc="best", ncols=2)
    return [top, bottom]


def save_png_pdf(fig: Figure, stem: Path) -> list[Path]:
    """``stem``.png and ``stem``.pdf of ``fig``, with fixed metadata so the bytes are stable."""
    paths = []
    for fmt, metadata in (("png", PNG_METADATA), ("pdf", PDF_METADATA)):
        buffer = io.BytesIO()
        fig.savefig(buffer, format=fmt, metadata=metadata)
        paths.append(atomic_write_bytes(stem.with_suffix(f".{fmt}"), buffer.getvalue()))
    return paths


def draw_all(figures: str | os.PathLike, metric_rows: Sequence[dict],
             trace_rows: Sequence[dict] = (), world: str | None = None,
             threshold: float = RECOGNITION_THRESHOLD) -> list[Path]:
    """Every figure of one run's rows into the folder ``figures``, each as PNG and PDF:
    ``<metric>`` and ``<metric>_own`` (against own learning episodes) for every measure the
    rows hold (the paper's three and, from runs that wrote it, the named answer's accuracy),
    and ``trace_<behavior>`` for every demonstrated behavior in ``trace_rows``. Returns the
    paths written; ``ReproError`` naming the folder when it cannot be made or written."""
    out = Path(figures)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReproError(f"cannot create the figures folder ({exc.strerror})",
                         where=str(out)) from None
    summary = summary_rows(metric_rows)
    paths: list[Path] = []
    with matplotlib.style.context(["default", STYLE]):
        for metric in ordered_unique(r["metric"] for r in summary):
            for x, suffix in (("episode", ""), ("own_episodes", "_own")):
                axes = plot_metric(summary, metric, x=x, world=world)
                if axes:
                    paths += save_png_pdf(axes[0].figure, out / f"{metric}{suffix}")
        for behavior in dict.fromkeys(r["demo_behavior"] for r in trace_rows):
            axes = plot_traces(trace_rows, behavior, threshold=threshold, world=world)
            paths += save_png_pdf(axes[0].figure, out / f"trace_{behavior}")
    return paths


def plot_all(results_dir: str | os.PathLike) -> list[Path]:
    """Redraw every figure of a results directory from its CSVs into ``results_dir/figures/``
    (see :func:`draw_all`), as tables alone: ``metrics.csv`` required, ``traces.csv`` and
    ``protocol.yaml`` (world and threshold) used when present. ``repro plot`` checks the
    directory against its protocol first (``repro.pipeline.integrity.read_results``).
    Raises ``ReproError`` for a missing or malformed ``metrics.csv``."""
    results_dir = Path(results_dir)
    metrics_path = results_dir / "metrics.csv"
    if not metrics_path.is_file():
        raise ReproError("no metrics.csv in the results directory", where=str(results_dir))
    traces_path = results_dir / "traces.csv"
    traces = read_traces(traces_path) if traces_path.is_file() else []
    return draw_all(results_dir / "figures", read_metrics(metrics_path), traces,
                    world=world_name(results_dir), threshold=recognition_threshold(results_dir))


def plot_baselines(out: str | os.PathLike, variants: Sequence[str], methods: Sequence[str],
                   reference: str) -> list[Path]:
    """Figures of a baselines directory (``repro baselines``) into ``out/figures/``:
    ``rules_success_rate`` (and ``_own``), the learning curves of every rule's observation
    condition beside learning alone; ``recognizers_period_rate``, each recognizer's period
    rate against episodes in both conditions of the ``reference`` variant."""
    out = Path(out)
    curves = []
    for v in variants:
        for r in read_metrics(out / v / "metrics.csv"):
            if r["condition"] == "observation":
                curves.append({**r, "condition": v})
            elif r["condition"] == "self" and v == reference:
                curves.append(r)
    rec = [{**r, "condition": f"{r['condition']} ({m})",
            "recognition_period_rate": float(r[f"{m}_period_rate"])}
           for r in read_metrics(out / reference / "metrics.csv") for m in methods
           if f"{m}_period_rate" in r]
    world = world_name(out / reference)
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    with matplotlib.style.context(["default", STYLE]):
        for x, suffix in (("episode", ""), ("own_episodes", "_own")):
            axes = plot_metric(curves, "success_rate", x=x, world=world)
            if axes:
                paths += save_png_pdf(axes[0].figure, figures / f"rules_success_rate{suffix}")
        if rec:
            axes = plot_metric(rec, "recognition_period_rate", world=world)
            paths += save_png_pdf(axes[0].figure, figures / "recognizers_period_rate")
    return paths
