"""How often the named answer is right (``repro answers``): every seed's final modules of a
results directory name the scripted expert's demonstrations of every behavior from every
evaluation placement, under every answer rule side by side (``repro.learning.answers``).

The demonstrations are ``repro demonstrate``'s (``demonstrate_all``, noise seed 0), made once
per behavior and named by every models file; each rule reads the same reliabilities and goal
flags, so the rules differ only in how they name.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from repro.analysis.stats import bootstrap_ci
from repro.errors import ReproError
from repro.learning.answers import ANSWERS
from repro.pipeline.models import load_models
from repro.studies.recognize import recognition_settings

MODEL_FILE = re.compile(r"^(?P<condition>[A-Za-z0-9_.-]+)-seed(?P<seed>\d+)\.npz$")
COLUMNS = ("condition", "seed", "rule", "shown", "named", "count")


def _named(indices: tuple[int, ...], names: list[str]) -> str:
    if not indices:
        return "none"
    return names[indices[0]] if len(indices) == 1 else "tie"


def _share(x: float) -> str:
    """A share for the confusion tables: ``-`` for none at all, ``<0.01`` for a few."""
    if x == 0:
        return "-"
    return "<0.01" if x < 0.005 else f"{x:.2f}"


def answer_rows(results_dir: str | Path, rules: tuple[str, ...] | None = None,
                placements: int | None = None, progress=None) -> list[dict]:
    """Rows of (condition, seed, rule, shown, named, count): how many demonstrations of
    ``shown`` each rule named ``named`` (a behavior, ``none`` or ``tie``) with the models of
    (condition, seed). ``placements``: use every k-th evaluation placement, for a quick look
    (default: all)."""
    from repro.pipeline.components import build_recognition
    from repro.worlds.expert import demonstrate_all

    rules = tuple(rules or ANSWERS.names())
    models_dir = Path(results_dir) / "models"
    files = sorted((p for p in models_dir.glob("*.npz") if MODEL_FILE.match(p.name)),
                   key=lambda p: (MODEL_FILE.match(p.name)["condition"],
                                  int(MODEL_FILE.match(p.name)["seed"])))
    if not files:
        raise ReproError("no models/<condition>-seed<k>.npz here (is it a finished repro run?)",
                         str(models_dir))
    world, _, _ = load_models(files[0])
    names = [b.name for b in world.behaviors]
    demos = {}
    for j, name in enumerate(names):
        shown = demonstrate_all(world, j, seed=0)
        demos[name] = shown[:: placements or 1]
    rows = []
    for path in files:
        match = MODEL_FILE.match(path.name)
        w, modules, stored = load_models(path)
        if w.name != world.name:
            raise ReproError(f"models of world {w.name!r} beside models of {world.name!r}",
                             str(path))
        recognition = build_recognition(recognition_settings(stored))
        cols = [names.index(m.name) for m in modules]
        mod_names = [m.name for m in modules]
        counts: dict[tuple[str, str, str], int] = {}
        for shown, shown_demos in demos.items():
            for demo in shown_demos:
                x = np.array([w.state_vars(f) for f in demo.frames])
                flags = np.array([w.goals(f) for f in demo.frames], dtype=bool)[:, cols]
                g = recognition.trace(modules, x, flags).reliability
                for rule in rules:
                    named = _named(ANSWERS.member(rule).factory(g, flags, recognition.threshold),
                                   mod_names)
                    key = (rule, shown, named)
                    counts[key] = counts.get(key, 0) + 1
        order = {n: k for k, n in enumerate([*names, "tie", "none"])}
        for (rule, shown, named), n in sorted(
                counts.items(), key=lambda kv: (rules.index(kv[0][0]), order[kv[0][1]],
                                                order[kv[0][2]])):
            rows.append({"condition": match["condition"], "seed": int(match["seed"]),
                         "rule": rule, "shown": shown, "named": named, "count": n})
        if progress:
            progress(path.name)
    return rows


def accuracy_by_seed(rows: list[dict], condition: str, rule: str, shown: str) -> list[float]:
    """Per seed, the share of ``shown``'s demonstrations that ``rule`` named ``shown``."""
    total: dict[int, int] = {}
    right: dict[int, int] = {}
    for r in rows:
        if (r["condition"], r["rule"], r["shown"]) == (condition, rule, shown):
            total[r["seed"]] = total.get(r["seed"], 0) + r["count"]
            if r["named"] == shown:
                right[r["seed"]] = right.get(r["seed"], 0) + r["count"]
    return [right.get(s, 0) / n for s, n in sorted(total.items())]


def answers_markdown(rows: list[dict], world: str, rng_seed: int = 0) -> str:
    """The tables: per condition, the share named right per shown behavior and rule (mean over
    seeds, with its 95% bootstrap interval), then per condition and rule the confusion matrix
    shown x named pooled over seeds."""
    conditions = sorted({r["condition"] for r in rows})
    rules = [r for r in ANSWERS.names() if any(x["rule"] == r for x in rows)]
    shown_all = list(dict.fromkeys(r["shown"] for r in rows))
    seeds = sorted({r["seed"] for r in rows})
    lines = [f"# Named answers: {world}", "",
             f"The scripted expert's demonstrations of every behavior from every evaluation "
             f"placement (`repro demonstrate`, noise seed 0), named by the final modules of "
             f"{len(seeds)} seed(s) per condition. Named right: the answer is exactly the shown "
             "behavior (a tie or none is wrong). Mean over seeds [95% bootstrap interval].", ""]
    for condition in conditions:
        lines += [f"## {condition}: named right", "",
                  "| shown | " + " | ".join(rules) + " |",
                  "|---|" + "---|" * len(rules)]
        for shown in shown_all:
            cells = []
            for k, rule in enumerate(rules):
                acc = accuracy_by_seed(rows, condition, rule, shown)
                rng = np.random.default_rng([rng_seed, k, shown_all.index(shown)])
                lo, hi = bootstrap_ci(np.array(acc), rng=rng)
                cells.append(f"{np.mean(acc):.2f} [{lo:.2f}, {hi:.2f}]")
            lines.append(f"| {shown} | " + " | ".join(cells) + " |")
        lines.append("")
    for condition in conditions:
        for rule in rules:
            named_all = shown_all + ["tie", "none"]
            lines += [f"## {condition}, rule `{rule}`: shown x named (share of demonstrations)",
                      "", "| shown \\ named | " + " | ".join(named_all) + " |",
                      "|---|" + "---|" * len(named_all)]
            for shown in shown_all:
                sel = [r for r in rows if (r["condition"], r["rule"], r["shown"]) ==
                       (condition, rule, shown)]
                total = sum(r["count"] for r in sel) or 1
                share = {n: sum(r["count"] for r in sel if r["named"] == n) / total
                         for n in named_all}
                lines.append(f"| {shown} | " + " | ".join(_share(share[n]) for n in named_all)
                             + " |")
            lines.append("")
    return "\n".join(lines)
