"""Figures from a tiny results directory: the expected files, real images, stable bytes."""

import csv

import pytest

from repro.analysis.plots import plot_all, plot_metric, plot_traces
from repro.analysis.tables import METRICS, summary_rows, world_name
from repro.errors import ReproError

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_results(path, traces=True, protocol="world:\n  name: soccer\n"):
    path.mkdir(exist_ok=True)
    with open(path / "metrics.csv", "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(["condition", "seed", "episode", "own_episodes", "behavior", *METRICS])
        for condition in ("observation", "self"):
            for seed in (0, 1):
                for i in range(3):
                    for b in ("approach_ball", "pass"):
                        x = 0.3 * i + 0.05 * seed + (0.1 if condition == "observation" else 0)
                        own = (10 if condition == "observation" else 15) * i
                        out.writerow([condition, seed, 15 * i, own, b, x, 5 * x, x])
    if traces:
        with open(path / "traces.csv", "w", newline="") as handle:
            out = csv.writer(handle)
            out.writerow(["condition", "seed", "episode", "demo_behavior", "module", "step", "t",
                          "value", "reliability"])
            for module in ("approach_ball", "pass"):
                for step in range(5):
                    out.writerow(["observation", 0, 30, "pass", module, step, 0.2 * step,
                                  0.1 * step, min(1.0, 0.5 + 0.1 * step)])
    if protocol is not None:
        (path / "protocol.yaml").write_text(protocol)
    return path


@pytest.mark.slow
def test_plot_all_writes_every_figure(tmp_path):
    results = make_results(tmp_path / "run")
    paths = plot_all(results)
    stems = [f"{m}{s}" for m in METRICS for s in ("", "_own")] + ["trace_pass"]
    expected = {results / "figures" / f"{stem}.{ext}" for stem in stems for ext in ("png", "pdf")}
    assert set(paths) == expected and len(paths) == len(expected)
    assert sorted(p.name for p in (results / "figures").iterdir()) == sorted(
        p.name for p in expected)  # no temporary files left behind
    for path in paths:
        data = path.read_bytes()
        assert len(data) > 5000
        assert data.startswith(PNG_MAGIC if path.suffix == ".png" else b"%PDF")
    first = {p: p.read_bytes() for p in paths}
    plot_all(results)
    assert all(p.read_bytes() == first[p] for p in paths)  # PNG and PDF: no dates, no versions


@pytest.mark.slow
def test_plot_all_without_traces_or_protocol(tmp_path):
    results = make_results(tmp_path / "run", traces=False, protocol=None)
    paths = plot_all(results)
    assert len(paths) == 12 and not any("trace" in p.name for p in paths)
    assert world_name(results) is None


def test_plot_all_needs_metrics(tmp_path):
    with pytest.raises(ReproError, match="no metrics.csv"):
        plot_all(tmp_path)


def test_world_name_through_the_protocol_loader(tmp_path):
    (tmp_path / "protocol.yaml").write_text("world: {name: tabletop}\n")
    assert world_name(tmp_path) == "tabletop"
    (tmp_path / "protocol.yaml").write_text("world: tabletop\n")  # not a protocol's form
    with pytest.raises(ReproError, match="protocol.yaml:1: world"):
        world_name(tmp_path)
    (tmp_path / "protocol.yaml").write_text("world: [unclosed\n")
    with pytest.raises(ReproError) as error:
        world_name(tmp_path)
    assert "protocol.yaml" in str(error.value)


def test_plot_functions_draw_into_given_axes(tmp_path):
    from matplotlib.figure import Figure

    from repro.analysis.tables import read_metrics, read_traces

    results = make_results(tmp_path / "run")
    summary = summary_rows(read_metrics(results / "metrics.csv"))
    fig = Figure()
    axes = fig.subplots(1, 2)
    drawn = plot_metric(summary, "success_rate", x="own_episodes", ax=axes)
    assert list(drawn) == list(axes)
    # two conditions per panel: a mean line each; observation's last own episode is 20
    assert len(drawn[1].lines) == 2
    assert list(drawn[1].lines[0].get_xdata()) == [0.0, 10.0, 20.0]
    assert drawn[0].get_xlabel() == "own learning episodes"
    top, bottom = plot_traces(read_traces(results / "traces.csv"), "pass",
                              ax=Figure().subplots(2, 1))
    assert len(top.lines) == 2 and len(bottom.lines) == 3  # two modules + threshold
    assert bottom.lines[-1].get_ydata()[0] == 0.7
    with pytest.raises(ValueError):
        plot_traces([], "pass")


def _summary(behavior="pass"):
    # two conditions, three points; std and the interval differ, so a band of the wrong one
    # shows
    rows = []
    for cond, base in (("observation", 0.5), ("self", 0.2)):
        for episode in (0, 10, 20):
            rows.append({"condition": cond, "behavior": behavior, "episode": episode,
                         "own_episodes": episode, "metric": "success_rate", "mean": base,
                         "std": 0.4, "ci_low": base - 0.1, "ci_high": base + 0.05, "n": 5})
    return rows


def test_the_band_is_the_quoted_interval_and_the_legend_sits_outside_the_panels():
    import numpy as np

    from repro.palette import CONDITION_COLORS

    (ax,) = plot_metric(_summary(), "success_rate")
    bands = [c for c in ax.collections if c.get_paths()]
    ys = sorted((float(np.min(b.get_paths()[0].vertices[:, 1])),
                 float(np.max(b.get_paths()[0].vertices[:, 1]))) for b in bands)
    assert ys == [pytest.approx((0.1, 0.25)), pytest.approx((0.4, 0.55))]
    assert ax.get_legend() is None  # not on the data
    (legend,) = ax.figure.legends
    assert "95% bootstrap interval" in legend.get_title().get_text()
    colours = {line.get_label().split()[0]: line.get_color() for line in ax.get_lines()}
    assert colours == {"observation": CONDITION_COLORS["observation"],
                       "self": CONDITION_COLORS["self"]}


def test_a_behavior_has_one_colour_in_the_figures_the_gif_panel_and_the_window():
    import numpy as np
    from matplotlib.colors import to_hex

    from repro.analysis.ablation import plot_advantage_vs_difficulty
    from repro.palette import BEHAVIOR_COLORS, rgb255
    from repro.play.draw import module_colours
    from repro.worlds import make_world
    from repro.worlds.render import PanelFigure, RecognitionPanel

    names = ("approach_ball", "shoot", "pass")
    traces = [{"condition": "observation", "seed": 0, "episode": 5, "demo_behavior": "pass",
               "module": m, "step": s, "t": 0.2 * s, "value": 0.1 * s, "reliability": 0.5}
              for m in names for s in range(3)]
    top, _ = plot_traces(traces, "pass")
    assert {ln.get_label(): to_hex(ln.get_color()) for ln in top.get_lines()} == {
        m: BEHAVIOR_COLORS[m] for m in names}
    points = [{"world": "soccer", "study": "s", "behavior": m, "random_success": 0.1,
               "advantage": 0.0, "ci_low": -0.1, "ci_high": 0.1} for m in names]
    ax = plot_advantage_vs_difficulty(points)
    drawn = [to_hex(ln.get_color()) for ln in ax.get_lines() if ln.get_marker() == "o"]
    assert drawn[:3] == [BEHAVIOR_COLORS[m] for m in names]
    panel = RecognitionPanel(names, np.zeros((3, 2)), np.zeros((3, 2)), 0.7, (None, None))
    pf = PanelFigure(make_world("soccer"), names)
    pf.draw({"demonstrator": np.zeros(2), "teammate": np.ones(2), "ball": np.ones(2) * 2},
            panel=panel, index=1, times=[0.0, 0.2])
    assert [to_hex(b.get_facecolor()) for b in pf.bars.patches] == [
        BEHAVIOR_COLORS[m] for m in names]
    assert module_colours(names) == [rgb255(BEHAVIOR_COLORS[m]) for m in names]
