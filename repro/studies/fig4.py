"""Fig. 4 of Takahashi, Tamura & Asada (section II-C) measured: recognition by the rise of
value against matching actions, on the grid world's optimal, detoured and random paths
(``repro fig4 RESULTS_DIR``).

The paper argues, with a grid world whose only reward is at the top centre, that a recognizer
matching the observed moves against a policy needs every optimal policy and fails on a
suboptimal path that still heads for the goal, while the value rises along any path that
approaches it. This study reads the trained modules of a ``repro run protocols/grid.yaml``
directory (``models/<condition>-seed<k>.npz``) and runs three recognizers — ``value_rise``,
``inverse_planning`` and ``action_matching`` — over the same demonstrations of every behavior
by the grid's scripted expert in each of its three kinds (``optimal``, ``detour``,
``random``; no execution noise, so a path is of its kind throughout). It writes

- ``fig4.csv``: per condition, recognizer and kind of path, the demonstrated behavior's
  recognition period rate over seeds x behaviors x demonstrations (mean, std, 95% bootstrap
  interval, n), and the per-seed means;
- ``fig4.md``: that table, and the verdict on the paper's claim: on detoured paths the
  value-rise period rate is above action matching's (paired by seed, the interval of the mean
  difference above 0) and stays above the threshold's share that action matching keeps;
- ``figures/fig4.png``: the value map of ``top`` (seed 0 of the condition) with one path of
  each kind from one start, and the reliability of ``top`` under each recognizer along them.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from repro.analysis.stats import paired_difference_ci, rng_for, summarize
from repro.errors import ReproError
from repro.pipeline.components import build_recognition
from repro.pipeline.models import load_models
from repro.studies.recognize import recognition_settings
from repro.worlds import make_world
from repro.worlds.expert import Demonstration, demonstrate
from repro.worlds.grid import EXPERTS, GridWorld
from repro.worlds.render import draw_world

METHODS = ("value_rise", "inverse_planning", "action_matching")
DEMOS = 20  # demonstrations per behavior and kind of path, for every trained learner


def path_demos(params: dict, behavior: int, kind: str, n: int, seed: int = 0
               ) -> list[Demonstration]:
    """``n`` demonstrations of ``behavior`` (index) by the grid expert of ``kind``, without
    execution noise, from random starts. Demonstration i's start and the expert's choices
    derive from (``seed``, behavior, i), the same for every learner and recognizer."""
    out = []
    for i in range(n):
        world = make_world("grid", {**params, "expert": kind,
                                    "expert_seed": int(seed) * 100003 + behavior * 1009 + i})
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
            (int(seed), behavior, i))))
        out.append(demonstrate(world, behavior, world.random_placement(rng, "other"), rng,
                               noise=0.0, actor="other"))
    return out


def _reliabilities(world, modules, recognition, demo: Demonstration) -> np.ndarray:
    """(M, T) the recognizer's reliabilities of ``modules`` along ``demo``."""
    x = np.array([world.state_vars(f) for f in demo.frames])
    flags = np.array([world.goals(f) for f in demo.frames], dtype=bool)
    names = [b.name for b in world.behaviors]
    cols = [names.index(m.name) for m in modules]
    return recognition.trace(modules, x, flags[:, cols]).reliability


def _models(results_dir: Path) -> dict[str, list[Path]]:
    files = sorted((results_dir / "models").glob("*-seed*.npz"),
                   key=lambda p: (p.stem.rsplit("-seed", 1)[0], int(p.stem.rsplit("seed", 1)[1])))
    if not files:
        raise ReproError("no models/<condition>-seed<k>.npz (run repro run protocols/grid.yaml "
                         "--out DIR first)", str(results_dir))
    out: dict[str, list[Path]] = {}
    for f in files:
        out.setdefault(f.stem.rsplit("-seed", 1)[0], []).append(f)
    return out


def period_rates(results_dir: Path, demos: int = DEMOS) -> list[dict]:
    """One row per (condition, seed, recognizer, kind of path, behavior, demonstration): the
    demonstrated behavior's period rate."""
    rows = []
    for condition, files in _models(results_dir).items():
        for f in files:
            world, modules, rec = load_models(f)
            if not isinstance(world, GridWorld):  # the study walks the grid's own paths
                raise ReproError(f"models of world {world.name!r}, not grid", str(f))
            seed = int(f.stem.rsplit("seed", 1)[1])
            params = _params_of(world)
            recognitions = {m: build_recognition(recognition_settings(rec, m)) for m in METHODS}
            for b, module in enumerate(modules):
                wb = [x.name for x in world.behaviors].index(module.name)
                for kind in EXPERTS:
                    for i, demo in enumerate(path_demos(params, wb, kind, demos)):
                        for method, recognition in recognitions.items():
                            g = _reliabilities(world, modules, recognition, demo)
                            rows.append({"condition": condition, "seed": seed,
                                         "method": method, "kind": kind,
                                         "behavior": module.name, "demo": i,
                                         "steps": len(demo.frames) - 1,
                                         "period_rate": recognition.period_rate(g[b])})
    return rows


def _params_of(world) -> dict:
    p = world.params
    return {"width": p.width, "height": p.height, "episode_steps": p.episode_steps,
            "goals": {name: [x, y] for name, x, y in p.goals}}


def summary_rows(rows: list[dict]) -> list[dict]:
    """Per (condition, method, kind): the period rate's mean, std, bootstrap interval and n
    over all its demonstrations, and the mean of the per-seed means (``seed_mean``)."""
    out = []
    keys = sorted({(r["condition"], r["method"], r["kind"]) for r in rows},
                  key=lambda k: (k[0], METHODS.index(k[1]), EXPERTS.index(k[2])))
    for c, m, k in keys:
        vals = [r["period_rate"] for r in rows if (r["condition"], r["method"], r["kind"]) ==
                (c, m, k)]
        s = summarize(vals, rng_for(f"fig4|{c}|{m}|{k}"))
        out.append({"condition": c, "method": m, "kind": k, **s,
                    "seed_mean": float(np.mean(list(_per_seed(rows, c, m, k).values())))})
    return out


def _per_seed(rows, condition, method, kind) -> dict[int, float]:
    by: dict[int, list[float]] = {}
    for r in rows:
        if (r["condition"], r["method"], r["kind"]) == (condition, method, kind):
            by.setdefault(r["seed"], []).append(r["period_rate"])
    return {s: float(np.mean(v)) for s, v in sorted(by.items())}


def verdicts(rows: list[dict]) -> list[dict]:
    """Per condition: the paired (by seed) interval of value rise minus action matching on
    each kind of path; the claim holds on a condition when on detoured paths it lies above 0."""
    out = []
    for c in sorted({r["condition"] for r in rows}):
        for kind in EXPERTS:
            a = _per_seed(rows, c, "value_rise", kind)
            b = _per_seed(rows, c, "action_matching", kind)
            seeds = sorted(set(a) & set(b))
            d = [a[s] - b[s] for s in seeds]
            lo, hi = paired_difference_ci([a[s] for s in seeds], [b[s] for s in seeds],
                                          rng_for(f"fig4|diff|{c}|{kind}"))
            out.append({"condition": c, "kind": kind, "difference": float(np.mean(d)),
                        "ci_low": lo, "ci_high": hi, "n": len(seeds)})
    return out


def _verdict_text(v: dict) -> str:
    if math.isnan(v["ci_low"]):
        return "inconclusive"
    if v["ci_low"] > 0:
        return "value rise higher"
    if v["ci_high"] < 0:
        return "action matching higher"
    return "no clear difference"


def markdown(summary: list[dict], diffs: list[dict], demos: int) -> str:
    """``fig4.md``: the table per recognizer and kind of path, and the verdicts."""
    lines = ["# Fig. 4: recognition by the rise of value, against matching actions", "",
             "Period rate of the demonstrated behavior (share of the demonstration's steps with "
             "its reliability above the threshold), per recognizer and kind of path: mean ± std "
             f"[95% bootstrap interval] (n = seeds x behaviors x {demos} demonstrations). "
             "Paths are the grid expert's without execution noise: `optimal` (uniform among "
             "the moves that shorten the way), `detour` (a move that does not, with "
             "probability `detour`), `random`. On `random` paths a high rate is a false "
             "recognition.", ""]
    for c in sorted({s["condition"] for s in summary}):
        lines += [f"## condition `{c}`", "", "| recognizer | optimal | detour | random |",
                  "|---|---|---|---|"]
        for m in METHODS:
            cells = []
            for k in EXPERTS:
                s = next((x for x in summary if (x["condition"], x["method"], x["kind"]) ==
                          (c, m, k)), None)
                cells.append("-" if s is None else f"{s['mean']:.3f} ± {s['std']:.3f} "
                             f"[{s['ci_low']:.3f}, {s['ci_high']:.3f}] (n={s['n']})")
            lines.append(f"| {m} | " + " | ".join(cells) + " |")
        lines += ["", "Value rise minus action matching, per-seed means paired by seed:", "",
                  "| path | difference | 95% interval | seeds | verdict |",
                  "|---|---:|---|---:|---|"]
        for v in (d for d in diffs if d["condition"] == c):
            lines.append(f"| {v['kind']} | {v['difference']:+.3f} | [{v['ci_low']:+.3f}, "
                         f"{v['ci_high']:+.3f}] | {v['n']} | {_verdict_text(v)} |")
        lines.append("")
    lines += ["## Verdict", ""]
    for c in sorted({d["condition"] for d in diffs}):
        v = next(d for d in diffs if (d["condition"], d["kind"]) == (c, "detour"))
        mean = {(s["method"], s["kind"]): s["mean"] for s in summary if s["condition"] == c}
        drop = {m: mean[(m, "optimal")] - mean[(m, "detour")] for m in
                ("value_rise", "action_matching")}
        higher = v["ci_low"] > 0
        lines.append(
            f"- `{c}`: on detoured paths value rise keeps a period rate of "
            f"{mean[('value_rise', 'detour')]:.3f} against action matching's "
            f"{mean[('action_matching', 'detour')]:.3f} (difference {v['difference']:+.3f}, "
            f"[{v['ci_low']:+.3f}, {v['ci_high']:+.3f}]); from optimal to detoured paths value "
            f"rise falls by {drop['value_rise']:.3f}, action matching by "
            f"{drop['action_matching']:.3f}. The claim that value rise stays higher where "
            f"action matching falls **{'holds' if higher else 'does not hold'}** here"
            + (" (value rise falls too, by less)." if higher and drop["value_rise"] > 0
               else "."))
    lines.append("")
    return "\n".join(lines)


def draw(results_dir: Path, path: Path, condition: str | None = None) -> None:
    """``figures/fig4.png``: the value map of ``top`` for seed 0 of ``condition`` (default: the
    first in name order) with one path of each kind from one start (of ``path_demos``' first
    ten starts, the farthest from the goal), and ``top``'s reliability along each path under
    each recognizer."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    models = _models(results_dir)
    condition = condition or sorted(models)[0]
    world, modules, rec = load_models(models[condition][0])
    names = [m.name for m in modules]
    b = names.index("top") if "top" in names else 0
    wb = [x.name for x in world.behaviors].index(names[b])
    params = _params_of(world)
    recognitions = {m: build_recognition(recognition_settings(rec, m)) for m in METHODS}
    # the value map: the value each cell reads, as the value-rise recognizer reads it
    cells = [(i, j) for j in range(world.height) for i in range(world.width)]
    xs = np.array([world.centre(c) for c in cells])
    goal = np.array([c == world.goal_cells[wb] for c in cells])
    vmap = recognitions["value_rise"].reading(modules[b], xs, goal).reshape(world.height,
                                                                            world.width)
    # one start for the three paths: of the first thirty, the one farthest from the goal
    optimal = path_demos(params, wb, "optimal", 30)
    pick = max(range(len(optimal)), key=lambda i: len(optimal[i].frames))
    demos = {k: path_demos(params, wb, k, pick + 1)[pick] for k in EXPERTS}
    fig = Figure(figsize=(11.0, 4.2), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.01, 0.08, 0.36, 0.82))
    draw_world(ax, world, {"agent": np.asarray(demos["optimal"].frames[0]["agent"])}, "other")
    # the value map over the floor, under the cell lines (draw_world stacks shapes by index)
    ax.imshow(np.asarray(vmap, float), origin="lower", extent=(0, world.width, 0, world.height),
              cmap="Greens", vmin=0.0, alpha=0.8, zorder=0.5)
    colours = {"optimal": "#1f77b4", "detour": "#ff7f0e", "random": "#d62728"}
    for k, d in demos.items():
        pts = np.array([f["agent"] for f in d.frames])
        off = {"optimal": -0.12, "detour": 0.0, "random": 0.12}[k]
        ax.plot(pts[:, 0] + off, pts[:, 1] + off, color=colours[k], linewidth=1.6, label=k)
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title(f"value of {names[b]!r} ({condition}, seed 0) and three paths", fontsize=9)
    for n, k in enumerate(EXPERTS):
        a = fig.add_axes((0.42 + n * 0.195, 0.14, 0.17, 0.72))
        for method, style in zip(METHODS, ("-", ":", "--"), strict=True):
            g = _reliabilities(world, modules, recognitions[method], demos[k])[b]
            t = np.asarray(demos[k].times)
            a.plot(t, g, style, linewidth=1.5, label=method)
        a.axhline(recognitions["value_rise"].threshold, color="grey", linewidth=0.8)
        a.set_ylim(-0.02, 1.02)
        a.set_title(f"{k} path", fontsize=9, color=colours[k])
        a.set_xlabel("t [s]", fontsize=8)
        a.tick_params(labelsize=7)
        if n == 0:
            a.set_ylabel(f"reliability of {names[b]!r}", fontsize=8)
            a.legend(fontsize=7, loc="lower right")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png")


def run(results_dir: str | Path, demos: int = DEMOS) -> dict:
    """Write ``fig4.csv``, ``fig4.md`` and ``figures/fig4.png`` into ``results_dir``; returns
    the summary rows and verdicts."""
    d = Path(results_dir)
    if not d.is_dir():
        raise ReproError("not a results directory", str(d))
    rows = period_rates(d, demos)
    summary = summary_rows(rows)
    diffs = verdicts(rows)
    with open(d / "fig4.csv", "w", newline="") as fh:
        cols = ["condition", "method", "kind", "mean", "std", "ci_low", "ci_high", "n",
                "seed_mean"]
        w = csv.DictWriter(fh, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        for s in summary:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in s.items()})
    (d / "fig4.md").write_text(markdown(summary, diffs, demos))
    draw(d, d / "figures" / "fig4.png")
    return {"summary": summary, "verdicts": diffs}
