"""Readings of the paper side by side: learning-speed advantage of observation per behavior
under each variant, with the mechanism measurements that explain it."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from repro.analysis.claims import seed_aucs
from repro.analysis.stats import bootstrap_difference_ci, rng_for
from repro.analysis.tables import behaviors_of, read_metrics, world_name
from repro.fileio import atomic_write_text, csv_text

TREATMENT, CONTROL = "observation", "self"


def advantage(rows: Sequence[dict], behavior: str, axis: str, metric: str = "success_rate",
              treatment: str = TREATMENT, control: str = CONTROL) -> tuple[float, float, float]:
    """AUC of ``metric`` for ``behavior``, treatment minus control, on ``axis``: (mean
    difference, 95% bootstrap low, high) over seeds (independent resampling per condition)."""
    a = np.array(list(seed_aucs(rows, metric, behavior, treatment, axis, control).values()))
    b = np.array(list(seed_aucs(rows, metric, behavior, control, axis, control).values()))
    if a.size == 0 or b.size == 0:
        return math.nan, math.nan, math.nan
    lo, hi = bootstrap_difference_ci(
        a, b, lambda x: x.mean(axis=-1),
        rng_for(f"ablation|{behavior}|{axis}|{metric}|{treatment}|{control}"))
    return float(a.mean() - b.mean()), float(lo), float(hi)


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
        last = max(r["episode"] for r in rows)
        for behavior in behaviors_of(rows):
            final = {c: float(np.mean([r["success_rate"] for r in rows
                                       if r["behavior"] == behavior and r["episode"] == last
                                       and r["condition"] == c])) for c in (TREATMENT, CONTROL)}
            for axis in ("episode", "own_episodes"):
                value, lo, hi = advantage(rows, behavior, axis)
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
              "(precision); success at episode 0 (task difficulty for a random policy).", "",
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


def write_ablation(out: Path, variants: Mapping[str, Sequence[str]]) -> None:
    """``out/ablation.md`` and ``out/ablation.csv`` from the variants' results directories."""
    rows = ablation_rows(out, variants)
    cols = ["variant", "overrides", "behavior", "axis", "advantage", "ci_low", "ci_high",
            "episode0_success", "final_observation", "final_self"]
    atomic_write_text(out / "ablation.csv", csv_text(cols, rows))
    atomic_write_text(out / "ablation.md", ablation_markdown(out, variants, rows))
