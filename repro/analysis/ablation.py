"""Readings of the paper side by side: learning-speed advantage of observation per behavior
under each variant, with the mechanism measurements that explain it."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from repro.analysis.claims import auc_interval_name, seed_aucs
from repro.analysis.stats import rng_for, seed_difference_ci
from repro.analysis.tables import behaviors_of, read_metrics, world_name
from repro.fileio import atomic_write_text, csv_text
from repro.palette import colors_for

TREATMENT, CONTROL = "observation", "self"


def advantage(rows: Sequence[dict], behavior: str, axis: str, metric: str = "success_rate",
              treatment: str = TREATMENT, control: str = CONTROL,
              world: str | None = None) -> tuple[float, float, float]:
    """AUC of ``metric`` for ``behavior``, treatment minus control, on ``axis``: (mean
    difference, 95% bootstrap low, high) over seeds, paired by seed (``seed_difference_ci``).
    For observation - self in a world with claims the interval is the claims table's own."""
    a = seed_aucs(rows, metric, behavior, treatment, axis, control)
    b = seed_aucs(rows, metric, behavior, control, axis, control)
    if not a or not b:
        return math.nan, math.nan, math.nan
    name = (auc_interval_name(world or "", metric, behavior, axis)
            if (treatment, control) == (TREATMENT, CONTROL) else None)
    lo, hi = seed_difference_ci(
        a, b, rng_for(name or f"ablation|{behavior}|{axis}|{metric}|{treatment}|{control}"))
    return float(np.mean(list(a.values())) - np.mean(list(b.values()))), float(lo), float(hi)


def episode0_success(rows: Sequence[dict], behavior: str) -> float:
    """Mean success at episode 0 (the untrained greedy policy, whose ties are broken by a
    fixed random preference: a random state-to-action policy), the task's difficulty."""
    vals = [r["success_rate"] for r in rows if r["behavior"] == behavior and r["episode"] == 0]
    return float(np.mean(vals)) if vals else math.nan


def diagnostics_summary(results_dir: Path) -> dict[str, dict[str, float]]:
    """Per condition: mean share of learning decisions taken by untried actions, of own
    transitions that loop a module's state onto itself, and the share of observed
    demonstrations attributed to their own behavior's module."""
    path = Path(results_dir) / "diagnostics.json"
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    out: dict[str, dict[str, list]] = {}
    for stem, d in data.items():
        cond = stem.rsplit("-seed", 1)[0]
        acc = out.setdefault(cond, {"untried_share": [], "self_loop_share": [],
                                    "attribution_recall": [], "attribution_precision": []})
        acc["untried_share"].append(d["untried_share"])
        mods = d["modules"].values()
        acc["self_loop_share"].append(float(np.mean([m["self_loop_share"] for m in mods])))
        seen = sum(m["observed_of_this_behavior"] for m in mods)
        hits = sum(m["attributed_correctly"] for m in mods)
        attributed = sum(m["attributed"] for m in mods)
        if seen:
            acc["attribution_recall"].append(hits / seen)
        if attributed:
            acc["attribution_precision"].append(hits / attributed)
    return {c: {k: (float(np.mean(v)) if v else math.nan) for k, v in acc.items()}
            for c, acc in out.items()}


def _fmt(x: float, digits: int = 3) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def ablation_rows(out: Path, variants: Mapping[str, Sequence[str]]) -> list[dict]:
    """One row per (variant, behavior, axis): the advantage with its interval, and the
    difficulty and final success rates for reading it."""
    rows_out = []
    for name, overrides in variants.items():
        rows = read_metrics(out / name / "metrics.csv")
        world = world_name(out / name)
        last = max(r["episode"] for r in rows)
        for behavior in behaviors_of(rows):
            final = {c: float(np.mean([r["success_rate"] for r in rows
                                       if r["behavior"] == behavior and r["episode"] == last
                                       and r["condition"] == c])) for c in (TREATMENT, CONTROL)}
            for axis in ("episode", "own_episodes"):
                value, lo, hi = advantage(rows, behavior, axis, world=world)
                rows_out.append({
                    "variant": name, "overrides": " ".join(overrides) or "(protocol as is)",
                    "behavior": behavior, "axis": axis, "advantage": value, "ci_low": lo,
                    "ci_high": hi, "episode0_success": episode0_success(rows, behavior),
                    "final_observation": final[TREATMENT], "final_self": final[CONTROL],
                })
    return rows_out


def ablation_markdown(out: Path, variants: Mapping[str, Sequence[str]], rows: list[dict]) -> str:
    """The side-by-side table: a row per variant, a column per behavior (advantage on the
    all-episodes axis [CI]; own-episodes axis below), then the mechanism measurements."""
    world = world_name(out / next(iter(variants))) or ""
    behaviors = list(dict.fromkeys(r["behavior"] for r in rows))
    lines = [f"# Ablation ({world}): observation's learning-speed advantage under each reading",
             "",
             "Each cell: AUC of the success-rate curve, observation minus self, mean over seeds "
             "with its 95% bootstrap interval; first on the all-episodes axis (the paper's), "
             "then (own) against the learner's own episodes. Bold: the interval excludes 0.",
             "", "| variant | overrides | " + " | ".join(behaviors) + " |",
             "|---|---|" + "---|" * len(behaviors)]

    def cell(r):
        text = f"{_fmt(r['advantage'], 2)} [{_fmt(r['ci_low'], 2)}, {_fmt(r['ci_high'], 2)}]"
        excl = not math.isnan(r["ci_low"]) and (r["ci_low"] > 0 or r["ci_high"] < 0)
        return f"**{text}**" if excl else text

    index = {(r["variant"], r["behavior"], r["axis"]): r for r in rows}
    for name in variants:
        for axis, tag in (("episode", ""), ("own_episodes", " (own)")):
            cells = [cell(index[(name, b, axis)]) if (name, b, axis) in index else "—"
                     for b in behaviors]
            label = f"`{name}`{tag}"
            over = index.get((name, behaviors[0], axis), {}).get("overrides", "") if axis == \
                "episode" else ""
            lines.append(f"| {label} | {over} | " + " | ".join(cells) + " |")
    lines += ["", "Mechanism measurements (means over the trials of each variant): share of "
              "learning decisions taken by never-tried actions, share of own transitions that "
              "loop a module's state onto itself, and the share of observed demonstrations "
              "attributed to their own behavior (recall) / of attributions that were right "
              "(precision). Last line: success at episode 0, where the untrained learner's "
              "greedy policy is a fixed random choice per state.", "",
              "| variant | condition | untried share | self-loop share | attribution recall "
              "| attribution precision |", "|---|---|---:|---:|---:|---:|"]
    for name in variants:
        for cond, d in diagnostics_summary(out / name).items():
            lines.append(f"| `{name}` | {cond} | {_fmt(d['untried_share'])} | "
                         f"{_fmt(d['self_loop_share'])} | {_fmt(d['attribution_recall'])} | "
                         f"{_fmt(d['attribution_precision'])} |")
    first = next(iter(variants))
    lines += ["", f"Success at episode 0 (`{first}`): " + ", ".join(
        f"{b} {_fmt(index[(first, b, 'episode')]['episode0_success'])}" for b in behaviors
        if (first, b, "episode") in index), ""]
    return "\n".join(lines)


def versus_rows(out: Path, variants: Sequence[str], reference: str) -> list[dict]:
    """Each variant's conditions against the ``reference`` variant's learning alone: AUC of
    the success-rate curve, (variant, condition) minus (reference, self), on both axes, paired
    by seed (the variants of an ablation share seeds, placements and test demonstrations)."""
    ref_rows = read_metrics(out / reference / "metrics.csv")
    out_rows = []
    for name in variants:
        rows = read_metrics(out / name / "metrics.csv")
        for cond in dict.fromkeys(r["condition"] for r in rows):
            for behavior in behaviors_of(rows):
                for axis in ("episode", "own_episodes"):
                    a = seed_aucs(rows, "success_rate", behavior, cond, axis, CONTROL)
                    b = seed_aucs(ref_rows, "success_rate", behavior, CONTROL, axis, CONTROL)
                    if not a or not b:
                        continue
                    lo, hi = seed_difference_ci(a, b, rng_for(
                        f"versus|{name}|{cond}|{behavior}|{axis}|{reference}"))
                    out_rows.append({
                        "variant": name, "condition": cond, "behavior": behavior, "axis": axis,
                        "difference": float(np.mean(list(a.values())) - np.mean(list(
                            b.values()))), "ci_low": float(lo), "ci_high": float(hi)})
    return out_rows


def _condition_table(rows: list[dict], title: str, caption: str, cell) -> str:
    """A Markdown table with a row per (variant, condition, axis) of ``rows`` and a column per
    behavior; ``cell(row)`` writes one cell ("—" where a row is missing)."""
    behaviors = list(dict.fromkeys(r["behavior"] for r in rows))
    lines = ["", f"## {title}", "", caption, "",
             "| variant | condition | " + " | ".join(behaviors) + " |",
             "|---|---|" + "---|" * len(behaviors)]
    index = {(r["variant"], r["condition"], r["axis"], r["behavior"]): r for r in rows}
    for (name, cond, axis) in dict.fromkeys((r["variant"], r["condition"], r["axis"])
                                            for r in rows):
        cells = [cell(index[name, cond, axis, b]) if (name, cond, axis, b) in index else "—"
                 for b in behaviors]
        tag = " (own)" if axis == "own_episodes" else ""
        lines.append(f"| `{name}` | {cond}{tag} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def versus_markdown(rows: list[dict], reference: str) -> str:
    """The table of ``versus_rows``: a row per (variant, condition, axis), a column per
    behavior."""

    def cell(r: dict) -> str:
        text = f"{_fmt(r['difference'], 2)} [{_fmt(r['ci_low'], 2)}, {_fmt(r['ci_high'], 2)}]"
        return f"**{text}**" if r["ci_low"] > 0 or r["ci_high"] < 0 else text

    return _condition_table(
        rows, f"Against `{reference}` learning alone",
        f"Each cell: AUC of the success-rate curve, the variant's condition minus `{reference}`'s "
        "self, mean over seeds with its 95% bootstrap interval (paired by seed); (own): against "
        "own learning episodes. Bold: the interval excludes 0.", cell)

REACH_LEVEL = 0.8


def reach_rows(out: Path, variants: Sequence[str], level: float = REACH_LEVEL) -> list[dict]:
    """Per variant, condition, behavior and axis: the first evaluation point (episodes of
    both kinds, or own episodes) at which the success rate averaged over seeds is at least
    ``level``; ``None`` when the curve never gets there. How many episodes one learner saves
    against another is the difference of two such points."""
    out_rows = []
    for name in variants:
        rows = read_metrics(out / name / "metrics.csv")
        for cond in dict.fromkeys(r["condition"] for r in rows):
            for behavior in behaviors_of(rows):
                mine = [r for r in rows if r["condition"] == cond and r["behavior"] == behavior]
                for axis in ("episode", "own_episodes"):
                    curve: dict[int, list[float]] = {}
                    for r in mine:
                        curve.setdefault(int(r[axis]), []).append(float(r["success_rate"]))
                    first = next((x for x in sorted(curve) if np.mean(curve[x]) >= level), None)
                    out_rows.append({"variant": name, "condition": cond, "behavior": behavior,
                                     "axis": axis, "level": level, "first": first})
    return out_rows


def reach_markdown(rows: list[dict]) -> str:
    """The table of ``reach_rows``."""
    level = rows[0]["level"] if rows else REACH_LEVEL
    return _condition_table(
        rows, f"Episodes to {level:.0%} success",
        f"Each cell: the first evaluation point at which the success rate, averaged over seeds, "
        f"is at least {level:g}: episodes of both kinds, and (own) the learner's own episodes; "
        "— where the curve never gets there.",
        lambda r: "—" if r["first"] is None else str(r["first"]))

def write_ablation(out: Path, variants: Mapping[str, Sequence[str]],
                   x_values: Mapping[str, float] | None = None, x_label: str | None = None,
                   compare_to: str | None = None) -> None:
    """``out/ablation.md``, ``out/ablation.csv`` and ``out/ablation[_own].png/.pdf`` from the
    variants' results directories; with ``x_values`` the figure is a sensitivity curve."""
    import matplotlib.style

    from repro.analysis.plots import STYLE
    rows = ablation_rows(out, variants)
    cols = ["variant", "overrides", "behavior", "axis", "advantage", "ci_low", "ci_high",
            "episode0_success", "final_observation", "final_self"]
    atomic_write_text(out / "ablation.csv", csv_text(cols, rows))
    text = ablation_markdown(out, variants, rows)
    if compare_to is not None and compare_to in variants:
        versus = versus_rows(out, list(variants), compare_to)
        atomic_write_text(out / "versus.csv", csv_text(
            ["variant", "condition", "behavior", "axis", "difference", "ci_low", "ci_high"],
            versus))
        text += versus_markdown(versus, compare_to)
        reach = reach_rows(out, list(variants))
        atomic_write_text(out / "reach.csv", csv_text(
            ["variant", "condition", "behavior", "axis", "level", "first"],
            [{**r, "first": "" if r["first"] is None else r["first"]} for r in reach]))
        text += reach_markdown(reach)
    atomic_write_text(out / "ablation.md", text)
    with matplotlib.style.context(["default", STYLE]):
        for axis, suffix in (("episode", ""), ("own_episodes", "_own")):
            save_figure(plot_advantages(rows, axis, x_values, x_label), out / f"ablation{suffix}")


# ---------------------------------------------------------------------------------------------
# Figures


def plot_advantages(rows: Sequence[dict], axis: str = "episode", x_values=None, x_label=None,
                    ax=None):
    """Observation's AUC advantage per behavior under each variant, with 95% intervals.

    rows: ``ablation_rows`` output. With ``x_values`` ({variant: number}) the variants are
    points on a numeric axis (a sensitivity curve per behavior); otherwise one group of bars
    per variant. Returns the axes."""
    from matplotlib.figure import Figure

    own_figure = ax is None
    if ax is None:
        ax = Figure(figsize=(7.0, 3.6), layout="constrained").add_subplot()
    mine = [r for r in rows if r["axis"] == axis]
    variants = list(dict.fromkeys(r["variant"] for r in mine))
    behaviors = list(dict.fromkeys(r["behavior"] for r in mine))
    colors = colors_for(behaviors)
    index = {(r["variant"], r["behavior"]): r for r in mine}
    width = 0.8 / max(1, len(behaviors))
    for j, b in enumerate(behaviors):
        pts = [(v, index[(v, b)]) for v in variants if (v, b) in index]
        if x_values:
            pts = sorted((p for p in pts if p[0] in x_values), key=lambda p: x_values[p[0]])
            span = max(x_values.values()) - min(x_values.values()) or 1.0
            # a small sideways dodge per behavior, so overlapping intervals stay readable
            dodge = (j - (len(behaviors) - 1) / 2) * 0.012 * span
            xs = np.array([x_values[v] for v, _ in pts], dtype=float) + dodge
        else:
            xs = np.array([variants.index(v) for v, _ in pts]) - 0.4 + width * (j + 0.5)
        ys = np.array([r["advantage"] for _, r in pts])
        err = np.array([[r["advantage"] - r["ci_low"] for _, r in pts],
                        [r["ci_high"] - r["advantage"] for _, r in pts]])
        color = colors[b]
        if x_values:
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=b, color=color)
        else:
            ax.bar(xs, ys, width=width, yerr=err, capsize=2, label=b, color=color, alpha=0.85)
    ax.axhline(0, color="black", lw=0.8)
    if not x_values:
        ax.set_xticks(range(len(variants)), variants, rotation=20, ha="right")
    else:
        ax.set_xlabel(x_label or "")
    ax.set_ylabel("AUC advantage of success rate\n(observation − self)")
    ax.set_title("observation's learning-speed advantage, mean and 95% interval over seeds"
                 + (" (x: own episodes)" if axis == "own_episodes" else ""))
    if own_figure:  # below the axes, where it covers no bar
        ax.figure.legend(*ax.get_legend_handles_labels(), loc="outside lower center",
                         ncols=min(len(behaviors), 5))
    else:
        ax.legend(ncols=min(len(behaviors), 5), loc="best")
    return ax


def plot_advantage_vs_difficulty(points: Sequence[dict], ax=None):
    """The paper's explanation of where observation helps: advantage against how often random
    exploration already succeeds. ``points``: dicts with world, study, behavior,
    random_success, advantage, ci_low, ci_high (``difficulty_points``). A colour per behavior;
    a marker per world, or per study when one world has several (a difficulty sweep); both
    keys in a legend beside the axes, so no label sits on a point. Returns the axes."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    own_figure = ax is None
    if ax is None:
        ax = Figure(figsize=(8.0, 3.8), layout="constrained").add_subplot()
    worlds = list(dict.fromkeys(p["world"] for p in points))
    studies = list(dict.fromkeys(p.get("study") for p in points))
    sweep = len(studies) > len(worlds)  # several studies of one world: markers name studies
    kinds = studies if sweep else worlds
    shapes = dict(zip(kinds, "osD^vP*X<>ph", strict=False))
    colors = colors_for(list(dict.fromkeys(p["behavior"] for p in points)))
    for p in points:
        kind = p.get("study") if sweep else p["world"]
        ax.errorbar([p["random_success"]], [p["advantage"]],
                    yerr=[[p["advantage"] - p["ci_low"]], [p["ci_high"] - p["advantage"]]],
                    marker=shapes.get(kind, "o"), color=colors[p["behavior"]], capsize=3,
                    ls="none", ms=6, mec="black", mew=0.5)
    ax.axhline(0, color="black", lw=0.8)
    ax.set_xlabel("success of random exploration (held random actions, one learning episode)")
    ax.set_ylabel("AUC advantage of success rate\n(observation − self)")
    ax.set_title("observation's advantage against task difficulty\n"
                 "(mean and 95% bootstrap interval over seeds)")
    handles = [Line2D([], [], color=c, marker="o", ls="none", label=b) for b, c in colors.items()]
    handles += [Line2D([], [], color="gray", marker=shapes[k], ls="none", mec="black",
                       label=str(k)) for k in kinds]
    if own_figure:
        ax.figure.legend(handles=handles, loc="outside right upper", fontsize=7,
                         title="behavior; " + ("study" if sweep else "world"))
    else:
        ax.legend(handles=handles, fontsize=7)
    return ax


def difficulty_points(results_dirs: Sequence[Path], difficulty: Sequence[Mapping[str, float]],
                      axis: str = "episode", behaviors: Sequence[str] | None = None) -> list[dict]:
    """For every behavior (or those of ``behaviors``) of every results directory: world, study
    (the directory's name), difficulty (``difficulty[i]`` maps behavior -> random-exploration
    success for ``results_dirs[i]``) and advantage."""
    points = []
    for d, diff in zip(results_dirs, difficulty):
        rows = read_metrics(Path(d) / "metrics.csv")
        world = world_name(d) or Path(d).name
        for b in behaviors_of(rows):
            if behaviors is not None and b not in behaviors:
                continue
            value, lo, hi = advantage(rows, b, axis, world=world)
            points.append({"world": world, "study": Path(d).name, "behavior": b, "axis": axis,
                           "advantage": value,
                           "ci_low": lo, "ci_high": hi, "random_success": diff[b]})
    return points


def save_figure(ax, stem: Path) -> list[Path]:
    """PNG and PDF of the figure holding ``ax``, in the results' fixed style and metadata."""
    from repro.analysis.plots import save_png_pdf

    return save_png_pdf(ax.figure, Path(stem))
