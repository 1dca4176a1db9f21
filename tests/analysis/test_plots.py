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
