"""How often the named answer is right (``repro answers``): every seed's final modules of a
results directory name the scripted expert's demonstrations of every behavior from every
evaluation placement, under every answer rule side by side (``repro.learning.answers``).

The demonstrations are ``repro demonstrate``'s (``demonstrate_all``, noise seed 0), made once
per behavior and named by every models file, either as recorded (``view="true"``) or seen
through the world's noisy observer (``view="observed"``, the view a trial's observer has, noise
seeded per demonstration). Each rule reads the same reliabilities and goal flags, so the rules
differ only in how they name.

Beside the answers, ``budget`` rows say where the shown behavior's own period rate goes (the
paper's C3 measure): the steps before its reliability first rises above the threshold (from
``g_0`` it takes a few rises) and the steps below the threshold after that.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from repro.analysis.stats import bootstrap_ci
from repro.errors import ReproError
from repro.learning.answers import ANSWERS, DEFAULT_ANSWER, answer_label
from repro.pipeline.models import load_models
from repro.studies.recognize import recognition_settings

MODEL_FILE = re.compile(r"^(?P<condition>[A-Za-z0-9_.-]+)-seed(?P<seed>\d+)\.npz$")
COLUMNS = ("view", "condition", "seed", "rule", "shown", "named", "count")
WHY_COLUMNS = ("view", "condition", "seed", "shown", "reason", "count")
TAIL = 3  # the watched tail of demonstrate_all's demonstrations (observation.tail's default)

# Why the default rule did not name the shown behavior, in the order they are tested.
REASONS = {
    "never_above": "the shown behavior's reliability never above the threshold",
    "nothing_above": "no behavior above the threshold (nothing named)",
    "tie_same_step": "a tie: another goal first seen at the same step as the shown one's",
    "other_goal_in_tail": "another goal first seen in the watched tail, after the shown one's",
    "other": "another answer",
}


def why_wrong(g: np.ndarray, flags: np.ndarray, shown: int, threshold: float) -> str:
    """Why ``rewarded`` did not name module ``shown`` on one demonstration (a key of
    ``REASONS``). ``g`` (M, T), ``flags`` (T, M) as for the answer rules."""
    if not (g[:, 1:] > threshold).any():
        return "nothing_above"
    if not (g[shown, 1:] > threshold).any():
        return "never_above"
    paid = {i: int(np.argmax(flags[:, i])) for i in range(g.shape[0])
            if flags[:, i].any() and (g[i, 1:] > threshold).any()}
    if shown in paid:
        mine = paid[shown]
        if any(t == mine for i, t in paid.items() if i != shown):
            return "tie_same_step"
        if any(t > mine and t >= g.shape[1] - TAIL for i, t in paid.items() if i != shown):
            return "other_goal_in_tail"
    return "other"


BUDGET_COLUMNS = ("view", "condition", "seed", "shown", "demonstrations", "steps",
                  "above", "lost_before_first_rise", "lost_after")


def _share(x: float) -> str:
    """A share for the confusion tables: ``-`` for none at all, ``<0.01`` for a few."""
    if x == 0:
        return "-"
    return "<0.01" if x < 0.005 else f"{x:.2f}"


def _views(world, demo, view: str, index: int):
    """(state vars (T, n), goal flags (T, n_behaviors)) of one demonstration in ``view``."""
    from repro.pipeline.sources import seen

    rng = None
    if view == "observed":
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(1, spawn_key=(index,))))
    o = seen(world, demo.frames, rng, demo.label)
    return o.state_vars, o.goals


def answer_rows(results_dir: str | Path, rules: tuple[str, ...] | None = None,
                placements: int | None = None, view: str = "true",
                progress=None) -> tuple[list[dict], list[dict], list[dict]]:
    """(answer rows, budget rows, why rows). Answer rows: (view, condition, seed, rule, shown,
    named, count), how many demonstrations of ``shown`` each rule named ``named`` (a behavior,
    ``none`` or ``tie``) with the models of (condition, seed). Budget rows: per (condition,
    seed, shown) the steps 1..T-1 of the shown behavior's demonstrations in all, above the
    threshold, below it before its first rise above, and below it after. Why rows: per
    (condition, seed, shown) how many demonstrations the default rule did not name right, for
    each reason of ``REASONS``. ``placements``: use
    every k-th evaluation placement, for a quick look (default: all)."""
    from repro.pipeline.components import build_recognition
    from repro.worlds.expert import demonstrate_all

    if view not in ("true", "observed"):
        raise ReproError(f"unknown view {view!r} (known: true, observed)")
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
    seen_by_shown = {}
    for j, name in enumerate(names):
        shown = demonstrate_all(world, j, seed=0)[:: placements or 1]
        seen_by_shown[name] = [_views(world, d, view, k) for k, d in enumerate(shown)]
    rows, budget, why = [], [], []
    order = {n: k for k, n in enumerate([*names, "tie", "none"])}
    for path in files:
        match = MODEL_FILE.match(path.name)
        condition, seed = match["condition"], int(match["seed"])
        w, modules, stored = load_models(path)
        if w.name != world.name:
            raise ReproError(f"models of world {w.name!r} beside models of {world.name!r}",
                             str(path))
        recognition = build_recognition(recognition_settings(stored))
        thr = recognition.threshold
        cols = [names.index(m.name) for m in modules]
        mod_names = [m.name for m in modules]
        counts: dict[tuple[str, str, str], int] = {}
        reasons: dict[tuple[str, str], int] = {}
        for shown, views in seen_by_shown.items():
            own = mod_names.index(shown) if shown in mod_names else None
            tally = {"demonstrations": 0, "steps": 0, "above": 0, "lost_before_first_rise": 0,
                     "lost_after": 0}
            for x, all_flags in views:
                flags = all_flags[:, cols]
                g = recognition.trace(modules, x, flags).reliability
                for rule in rules:
                    named = answer_label(ANSWERS.member(rule).factory(g, flags, thr), mod_names)
                    counts[(rule, shown, named)] = counts.get((rule, shown, named), 0) + 1
                    if rule == DEFAULT_ANSWER and named != shown and own is not None:
                        key = (shown, why_wrong(g, flags, own, thr))
                        reasons[key] = reasons.get(key, 0) + 1
                if own is not None:
                    above = g[own, 1:] > thr
                    first = int(np.argmax(above)) if above.any() else len(above)
                    tally["demonstrations"] += 1
                    tally["steps"] += len(above)
                    tally["above"] += int(above.sum())
                    tally["lost_before_first_rise"] += first
                    tally["lost_after"] += int((~above[first:]).sum())
            if own is not None:
                budget.append({"view": view, "condition": condition, "seed": seed,
                               "shown": shown, **tally})
        for (rule, shown, named), n in sorted(
                counts.items(), key=lambda kv: (rules.index(kv[0][0]), order[kv[0][1]],
                                                order[kv[0][2]])):
            rows.append({"view": view, "condition": condition, "seed": seed, "rule": rule,
                         "shown": shown, "named": named, "count": n})
        for (shown, reason), n in sorted(reasons.items(),
                                         key=lambda kv: (order[kv[0][0]], list(REASONS).index(
                                             kv[0][1]))):
            why.append({"view": view, "condition": condition, "seed": seed, "shown": shown,
                        "reason": reason, "count": n})
        if progress:
            progress(path.name)
    return rows, budget, why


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


def answers_markdown(rows: list[dict], budget: list[dict], why: list[dict], world: str,
                     rng_seed: int = 0) -> str:
    """The tables: per condition, the share named right per shown behavior and rule (mean over
    seeds, with its 95% bootstrap interval); where the shown behavior's period rate goes; then
    per condition and rule the confusion matrix shown x named pooled over seeds."""
    conditions = sorted({r["condition"] for r in rows})
    rules = [r for r in ANSWERS.names() if any(x["rule"] == r for x in rows)]
    shown_all = list(dict.fromkeys(r["shown"] for r in rows))
    seeds = sorted({r["seed"] for r in rows})
    view = rows[0]["view"] if rows else "true"
    seen_as = ("as recorded (true positions)" if view == "true" else
               "through the world's noisy observer")
    per = sum(r["count"] for r in rows if (r["condition"], r["seed"], r["rule"]) ==
              (rows[0]["condition"], rows[0]["seed"], rows[0]["rule"])) if rows else 0
    lines = [f"# Named answers: {world}", "",
             f"The scripted expert's demonstrations of every behavior ({per} in all, from the "
             f"evaluation placements; `repro demonstrate`, noise seed 0), seen {seen_as}, named "
             f"by the final modules of {len(seeds)} seed(s) per condition. Named right: the "
             "answer is exactly the shown behavior (a tie or none is wrong). Mean over seeds "
             "[95% bootstrap interval].", ""]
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
    lines += ["## Where the shown behavior's period rate goes", "",
              "Steps 1..T-1 of its demonstrations, pooled over seeds: above the threshold (the "
              "period rate), below it before its reliability first rises above it, below it "
              "after that.", "",
              "| condition | shown | period rate | lost before the first rise | lost after |",
              "|---|---|---|---|---|"]
    for condition in conditions:
        for shown in shown_all:
            sel = [b for b in budget if (b["condition"], b["shown"]) == (condition, shown)]
            steps = sum(b["steps"] for b in sel) or 1
            lines.append(
                f"| {condition} | {shown} | {sum(b['above'] for b in sel) / steps:.2f} | "
                f"{sum(b['lost_before_first_rise'] for b in sel) / steps:.2f} | "
                f"{sum(b['lost_after'] for b in sel) / steps:.2f} |")
    lines.append("")
    lines += [f"## Why `{DEFAULT_ANSWER}` did not name the shown behavior", "",
              "Share of the shown behavior's demonstrations, pooled over seeds.", "",
              "| condition | shown | " + " | ".join(REASONS.values()) + " |",
              "|---|---|" + "---|" * len(REASONS)]
    for condition in conditions:
        for shown in shown_all:
            total = sum(r["count"] for r in rows if (r["condition"], r["shown"], r["rule"]) ==
                        (condition, shown, rules[0])) or 1
            sel = [w for w in why if (w["condition"], w["shown"]) == (condition, shown)]
            cells = [_share(sum(w["count"] for w in sel if w["reason"] == k) / total)
                     for k in REASONS]
            lines.append(f"| {condition} | {shown} | " + " | ".join(cells) + " |")
    lines.append("")
    for condition in conditions:
        for rule in rules:
            lines += [f"## {condition}, rule `{rule}`: shown x named (share of demonstrations)",
                      "", *confusion_lines(rows, condition, rule, shown_all), ""]
    return "\n".join(lines)


def confusion_lines(rows: list[dict], condition: str, rule: str, shown_all: list[str]
                    ) -> list[str]:
    """The Markdown table shown x named of answer rows (``COLUMNS``) of one condition and rule,
    pooled over seeds: per shown behavior, the share of its demonstrations named each behavior,
    ``tie`` or ``none``, and how many demonstrations that is."""
    named_all = shown_all + ["tie", "none"]
    lines = ["| shown \\ named | " + " | ".join(named_all) + " | demonstrations |",
             "|---|" + "---|" * len(named_all) + "---:|"]
    for shown in shown_all:
        sel = [r for r in rows if (r["condition"], r["rule"], r["shown"]) ==
               (condition, rule, shown)]
        total = sum(r["count"] for r in sel)
        share = {n: sum(r["count"] for r in sel if r["named"] == n) / (total or 1)
                 for n in named_all}
        lines.append(f"| {shown} | " + " | ".join(_share(share[n]) for n in named_all)
                     + f" | {total} |")
    return lines


# ---------------------------------------------------------------------------------------------
# The trials' own test sets (``repro report``)

TEST_VIEW = "test"  # the view of rows from a trial's fixed recognition test set


def test_set_rows(results) -> list[dict]:
    """Answer rows (``COLUMNS``, view ``test``, the protocol's ``recognition.answer``) of the
    trials' own recognition test sets at the last evaluation point: per (condition, seed), the
    final modules ``models/<condition>-seed<k>.npz`` name each of that seed's fixed test
    demonstrations (``EvaluationSetup.test_demonstrations``, the ones whose named answers the
    ``recognition_answer_accuracy`` column of ``metrics.csv`` counts), through the evaluator's
    own reading (``Evaluator.answers``). ``results``: an ``integrity.Results`` read from a
    directory (``integrity.read_results``).

    Returns ``[]`` when the directory has no ``models/`` folder at all (its tables were copied
    without the models); ``ReproError`` naming the file when one trial's models file is
    missing, damaged or of another protocol."""
    from repro.pipeline.components import build_recognition
    from repro.pipeline.evaluation import EvaluationSetup, Evaluator
    from repro.pipeline.integrity import Damaged, check_model

    protocol = results.protocol
    models_dir = Path(results.path) / "models"
    if not models_dir.is_dir():
        return []
    rule = protocol.recognition.answer
    recognition = build_recognition(protocol.recognition)
    names = list(protocol.behavior_names())
    order = {n: k for k, n in enumerate([*names, "tie", "none"])}
    rows = []
    for seed in range(protocol.seeds):
        evaluator = None  # the seed's test set, made once for its conditions
        for condition in sorted(protocol.conditions):
            path = models_dir / f"{condition}-seed{seed}.npz"
            try:
                check_model(path, protocol)
            except Damaged as exc:
                raise ReproError(f"{exc}: the confusion of the named answer is computed from "
                                 "every trial's final modules; rerun `repro run` into this "
                                 "directory", str(path)) from None
            _, modules, _ = load_models(path)
            if evaluator is None:
                evaluator = Evaluator(EvaluationSetup(protocol, seed), recognition)
            counts: dict[tuple[str, str], int] = {}
            for j, answer in evaluator.answers(modules):
                key = (names[j], answer_label(answer, names))
                counts[key] = counts.get(key, 0) + 1
            rows += [{"view": TEST_VIEW, "condition": condition, "seed": seed, "rule": rule,
                      "shown": shown, "named": named, "count": n}
                     for (shown, named), n in sorted(counts.items(), key=lambda kv: (
                         order[kv[0][0]], order[kv[0][1]]))]
    return rows


def test_set_markdown(rows: list[dict], results) -> str:
    """The ``repro report`` section of ``test_set_rows``: per condition, the confusion shown x
    named pooled over seeds (every seed has as many test demonstrations of each behavior, so
    a diagonal share is the mean over seeds of ``recognition_answer_accuracy`` at the last
    evaluation point)."""
    protocol = results.protocol
    rule = protocol.recognition.answer
    last = {c: max(r["episode"] for r in results.metrics if r["condition"] == c)
            for c in protocol.conditions}
    lines = [f"## The named answer at the last evaluation point ({results.world})", ""]
    if not rows:
        return "\n".join(lines + [
            "No `models/` here: the confusion of the named answer is computed from every "
            "trial's final modules (`models/<condition>-seed<k>.npz`), which this copy of the "
            "results lacks.", ""])
    seeds = len({r["seed"] for r in rows})
    lines += [f"Each trial's final modules name its own fixed recognition test set "
              f"(`evaluation.demonstrations` = {protocol.evaluation.demonstrations} expert "
              f"demonstration(s) of every behavior, seen through the noisy observer) under "
              f"`recognition.answer: {rule}`; shares pooled over {seeds} seed(s). The diagonal "
              f"is the mean of `recognition_answer_accuracy` at the last evaluation point; a "
              "tie or none is wrong.", ""]
    for condition in sorted(protocol.conditions):
        lines += [f"### {condition} (episode {last[condition]}): shown x named", "",
                  *confusion_lines(rows, condition, rule, list(protocol.behavior_names())), ""]
    return "\n".join(lines)


def report(results) -> str:
    """``repro report``: the claims of the paper measured on a directory's rows
    (``runner.report``), then the confusion of the named answer (``test_set_markdown``).
    ``results``: an ``integrity.Results`` read from the directory."""
    from repro.pipeline.runner import report as claims_report

    return (claims_report(results) + "\n"
            + test_set_markdown(test_set_rows(results), results))
