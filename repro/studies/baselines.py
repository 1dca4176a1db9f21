"""The closest prior methods side by side (``repro baselines``): learning rules and recognizers
on the same worlds, seeds, demonstrations and evaluation sets.

A baselines directory is an ablation directory (``repro ablate protocols/baselines/<world>.yaml``)
whose variants differ in ``learner.observation_rule`` and whose protocols measure every
recognizer at each evaluation point (``evaluation.recognizers``). This module reads it and
writes ``baselines.md``, ``baselines.csv`` and figures: observation's AUC advantage per rule,
and per recognizer its period rate, accuracy and latency at an early, a middle and the last
evaluation point, and on test demonstrations seen with twice and four times the observer's
noise (recomputed from the saved learners).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from repro.analysis.ablation import ablation_rows
from repro.analysis.tables import read_metrics
from repro.errors import ReproError
from repro.pipeline.components import build_recognition
from repro.pipeline.evaluation import EvaluationSetup, Evaluator
from repro.pipeline.models import load_models
from repro.pipeline.protocol import load_protocol
from repro.studies.ablation import load_ablation

NOISE_FACTORS = (1.0, 2.0, 4.0)
NOISY_DEMOS = 6  # test demonstrations per behavior for the noise columns


def _points(rows: list[dict]) -> dict[str, int]:
    """The early, middle and last evaluation points (episodes) of a run."""
    episodes = sorted({r["episode"] for r in rows})
    later = [e for e in episodes if e > 0] or episodes
    return {"early": later[0], "middle": later[len(later) // 2], "last": later[-1]}


def recognizer_rows(run_dir: Path, methods: tuple[str, ...]) -> list[dict]:
    """Per recognizer, condition, behavior and point (early/middle/last): mean over seeds of
    the period rate, accuracy and latency from metrics.csv's per-recognizer columns."""
    rows = read_metrics(run_dir / "metrics.csv")
    out = []
    for point, episode in _points(rows).items():
        for method in methods:
            for cond in dict.fromkeys(r["condition"] for r in rows):
                for b in dict.fromkeys(r["behavior"] for r in rows):
                    mine = [r for r in rows if r["episode"] == episode and r["behavior"] == b
                            and r["condition"] == cond]
                    if not mine or f"{method}_period_rate" not in mine[0]:
                        continue
                    out.append({"recognizer": method, "condition": cond, "behavior": b,
                                "point": point, "episode": episode, "noise": 1.0, **{
                                    k: float(np.mean([float(r[f"{method}_{k}"]) for r in mine]))
                                    for k in ("period_rate", "accuracy", "latency")}})
    return out


def noisy_rows(run_dir: Path, methods: tuple[str, ...], condition: str = "observation",
               factors=NOISE_FACTORS[1:], value: str | None = None) -> list[dict]:
    """The same measures on fresh test demonstrations seen with the observer's noise times
    each factor, by the final learners of ``condition`` (models/<condition>-seed<k>.npz);
    ``value`` reads another value (``recognition.value``) than the run's."""
    models = sorted((run_dir / "models").glob(f"{condition}-seed*.npz"))
    if not models:
        return []
    params = load_models(models[0])[0].params
    # The observer's position noise (m) is named by each world's own parameters.
    key = next(k for k in ("observation_sigma", "observe_sigma") if hasattr(params, k))
    sigma = getattr(params, key)
    out = []
    for factor in factors:
        noisy = load_protocol(run_dir / "protocol.yaml", [
            f"world.params.{key}={sigma * factor!r}",
            f"evaluation.demonstrations={NOISY_DEMOS}",
            *([f"recognition.value={value}"] if value else [])])
        acc: dict[tuple, list] = {}
        for path in models:
            seed = int(path.stem.rsplit("seed", 1)[1])
            _, modules, _ = load_models(path)
            setup = EvaluationSetup(noisy, seed)
            evaluator = Evaluator(setup, build_recognition(noisy.recognition))
            for method in methods:
                measures = evaluator.recognizer_measures(
                    build_recognition(noisy.recognition, method), modules)
                for m, values in zip(modules, measures):
                    acc.setdefault((method, m.name), []).append(values)
        for (method, b), values in acc.items():
            out.append({"recognizer": method, "condition": condition, "behavior": b,
                        "point": "last", "episode": -1, "noise": factor, **{
                            k: float(np.mean([v[k] for v in values]))
                            for k in ("period_rate", "accuracy", "latency")}})
    return out


def reading_rows(run_dir: Path, condition: str = "observation") -> list[dict]:
    """The paper's recognizer under every value reading (``recognition.value``), by the same
    final learners, on fresh test demonstrations at the observer's noise and twice and four
    times it: isolates what the reading does to recognition from what it did to learning."""
    from repro.learning.recognizers import VALUE_READINGS

    out = []
    for value in VALUE_READINGS.names():
        for r in noisy_rows(run_dir, ("value_rise",), condition, NOISE_FACTORS, value):
            out.append({"value": value, **r})
    return out


def readings_markdown(rows: list[dict]) -> str:
    """The table of ``reading_rows``: period rate / accuracy / latency per behavior."""
    behaviors = list(dict.fromkeys(r["behavior"] for r in rows))
    lines = ["", "## The value recognition reads", "",
             f"The paper's recognizer (`value_rise`) by the final observation learners of the "
             f"`paper` rule, reading each value of `recognition.value`, on {NOISY_DEMOS} fresh "
             "test demonstrations per behavior seen with the observer's noise times 1, 2 and 4; "
             "means over seeds and demonstrations. Cells: period rate / accuracy / latency.", "",
             "| value | noise | " + " | ".join(behaviors) + " |",
             "|---|---|" + "---|" * len(behaviors)]
    keyed: dict[tuple, dict] = {}
    for r in rows:
        keyed.setdefault((r["value"], r["noise"]), {})[r["behavior"]] = r
    for (value, noise), per in keyed.items():
        cells = [f"{_fmt(per[b]['period_rate'])} / {_fmt(per[b]['accuracy'])} / "
                 f"{_fmt(per[b]['latency'], 1)} s" if b in per else "—" for b in behaviors]
        lines.append(f"| `{value}` | x{noise:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


IP_VARIANTS = {"as configured": {}, "beta x5": {"beta": 5.0}, "beta x25": {"beta": 25.0},
               "repeats skipped": {"repeats": "skip"}}


def inverse_planning_rows(run_dir: Path, condition: str = "observation") -> list[dict]:
    """What inverse planning makes of the test demonstrations, by the final learners of
    ``condition``: per shown behavior, the share of steps that stay in the shown module's
    state, the share of steps on which the shown goal alone has the highest likelihood (with
    M goals, 1/M is chance), and the final period rate of inverse planning as configured, with
    ``beta`` five and twenty-five times larger, and with the repeats skipped
    (``InversePlanning(repeats="skip")``). The first period rate equals the run's own."""
    from repro.learning.inverse_planning import InversePlanning
    from repro.learning.recognizers import VALUE_READINGS, Recognition

    proto = load_protocol(run_dir / "protocol.yaml")
    spec = proto.recognition
    base = spec.options("inverse_planning")
    reading = VALUE_READINGS.member(spec.value).factory

    def recognition(change: dict) -> Recognition:
        opts = {**base, **change}
        if "beta" in change:
            opts["beta"] = base["beta"] * change["beta"]
        return Recognition(InversePlanning(**opts), reading, spec.threshold)

    variants = {k: recognition(v) for k, v in IP_VARIANTS.items()}
    ip = variants["as configured"].recognizer
    acc: dict[tuple, list] = {}
    for path in sorted((run_dir / "models").glob(f"{condition}-seed*.npz")):
        seed = int(path.stem.rsplit("seed", 1)[1])
        _, modules, _ = load_models(path)
        setup = EvaluationSetup(proto, seed)
        evaluator = Evaluator(setup, variants["as configured"])
        for k, r in variants.items():
            for m, values in zip(modules, evaluator.recognizer_measures(r, modules)):
                acc.setdefault((m.name, k), []).append(values["period_rate"])
        for j, demo in evaluator.demos:
            # each module's own projection of the demonstration, as recognition reads it
            states = variants["as configured"].trace(
                modules, demo.state_vars, demo.goals[:, setup.goal_col]).states
            for t in range(1, len(states[j])):
                lik = np.array([ip.likelihood(m, states[i][t - 1], states[i][t])
                                for i, m in enumerate(modules)])
                acc.setdefault((modules[j].name, "stay"), []).append(
                    states[j][t - 1] == states[j][t])
                acc.setdefault((modules[j].name, "top"), []).append(
                    lik[j] > np.delete(lik, j).max())
    out = []
    for name in dict.fromkeys(b for b, _ in acc):
        out.append({"behavior": name, "repeat_share": float(np.mean(acc[name, "stay"])),
                    "shown_goal_most_likely": float(np.mean(acc[name, "top"])),
                    **{f"period_rate ({k})": float(np.mean(acc[name, k])) for k in IP_VARIANTS}})
    return out


def inverse_planning_markdown(rows: list[dict], n_goals: int) -> str:
    """The table of ``inverse_planning_rows``."""
    lines = ["", "## What inverse planning sees", "",
             "By the final observation learners of the `paper` rule on the run's test "
             "demonstrations, means over seeds and steps: the share of control periods in "
             "which the shown behavior's module state does not change; the share in which the "
             f"shown goal alone explains the step best (chance: 1/{n_goals}); and inverse "
             "planning's final period rate as configured, with a five and a twenty-five times "
             "larger beta, and with the steps that stay skipped.", "",
             "| behavior shown | steps that stay | shown goal most likely | "
             + " | ".join(f"period rate, {k}" for k in IP_VARIANTS) + " |",
             "|---|---:|---:|" + "---:|" * len(IP_VARIANTS)]
    for r in rows:
        lines.append(f"| {r['behavior']} | {_fmt(r['repeat_share'])} | "
                     f"{_fmt(r['shown_goal_most_likely'])} | "
                     + " | ".join(_fmt(r[f"period_rate ({k})"]) for k in IP_VARIANTS) + " |")
    return "\n".join(lines) + "\n"


def _fmt(x: float, digits: int = 2) -> str:
    return "—" if x is None or math.isnan(x) else f"{x:.{digits}f}"


def baselines_markdown(world: str, advantage: list[dict], recog: list[dict]) -> str:
    """The two tables: learning rules (AUC advantage over self) and recognizers."""
    behaviors = list(dict.fromkeys(r["behavior"] for r in advantage))
    lines = [f"# Baselines ({world}): learning rules and recognizers side by side", "",
             "## Learning by observation: AUC advantage over learning alone",
             "", "Each cell: AUC of the success-rate curve, observation minus self, mean over "
             "seeds with its 95% bootstrap interval (paired by seed); first against all "
             "episodes (the paper's axis), then (own) against the learner's own episodes. "
             "Bold: the interval excludes 0.", "",
             "| rule | " + " | ".join(behaviors) + " |", "|---|" + "---|" * len(behaviors)]
    index = {(r["variant"], r["behavior"], r["axis"]): r for r in advantage}
    for rule in dict.fromkeys(r["variant"] for r in advantage):
        for axis, tag in (("episode", ""), ("own_episodes", " (own)")):
            cells = []
            for b in behaviors:
                r = index.get((rule, b, axis))
                if r is None:
                    cells.append("—")
                    continue
                text = f"{_fmt(r['advantage'])} [{_fmt(r['ci_low'])}, {_fmt(r['ci_high'])}]"
                excl = not math.isnan(r["ci_low"]) and (r["ci_low"] > 0 or r["ci_high"] < 0)
                cells.append(f"**{text}**" if excl else text)
            lines.append(f"| `{rule}`{tag} | " + " | ".join(cells) + " |")
    lines += ["", "## Recognition of the test demonstrations", "",
              "Per recognizer (learner of the `paper` rule): the period rate of the shown "
              "behavior, the share of demonstrations recognized as the shown behavior (highest "
              "period rate), and the seconds to the first correct recognition (the "
              "demonstration's length when never), means over seeds and demonstrations; "
              "noise x2 and x4: fresh demonstrations seen with that much more observer noise "
              "by the final observation learners.", "",
              "| recognizer | condition | point | noise | " + " | ".join(behaviors) + " |",
              "|---|---|---|---|" + "---|" * len(behaviors)]
    keyed = {}
    for r in recog:
        keyed.setdefault((r["recognizer"], r["condition"], r["point"], r["noise"]), {})[
            r["behavior"]] = r
    for (method, cond, point, noise), per in keyed.items():
        cells = [f"{_fmt(per[b]['period_rate'])} / {_fmt(per[b]['accuracy'])} / "
                 f"{_fmt(per[b]['latency'], 1)} s" if b in per else "—" for b in behaviors]
        lines.append(f"| `{method}` | {cond} | {point} | x{noise:g} | " + " | ".join(cells)
                     + " |")
    lines += ["", "Cells of the recognition table: period rate / accuracy / latency."]
    return "\n".join(lines) + "\n"


def run_baselines_report(ablation_file: str, out: Path, plots: bool = True,
                         figures_only: bool = False) -> Path:
    """Write baselines.md and baselines.csv (and figures) for a finished baselines ablation.
    With ``figures_only`` only the figures are drawn, from the variants' metrics.csv (the
    tables' noisy-demonstration rows need the trained models, which a committed study does
    not keep)."""
    from repro.fileio import atomic_write_text, csv_text

    spec, protocols = load_ablation(ablation_file)
    missing = [v for v in spec.variants if not (out / v / "metrics.csv").is_file()]
    if missing:
        raise ReproError(f"variants not run yet: {', '.join(missing)}; run `repro ablate "
                         f"{ablation_file}` first", str(out))
    first = next(iter(protocols.values()))
    methods = tuple(first.evaluation.recognizers) or (first.recognition.method,)
    paper = "paper" if "paper" in spec.variants else next(iter(spec.variants))
    if figures_only:
        from repro.analysis.plots import plot_baselines

        plot_baselines(out, list(spec.variants), methods, paper)
        return out / "baselines.md"
    advantage = ablation_rows(out, spec.variants)
    recog = recognizer_rows(out / paper, methods) + noisy_rows(out / paper, methods)
    text = baselines_markdown(first.world.name, advantage, recog)
    readings = reading_rows(out / paper)
    if readings:
        text += readings_markdown(readings)
        atomic_write_text(out / "readings.csv", csv_text(list(readings[0]), readings))
    seen = inverse_planning_rows(out / paper) if "inverse_planning" in methods else []
    if seen:
        text += inverse_planning_markdown(seen, len(seen))
        atomic_write_text(out / "inverse_planning.csv", csv_text(list(seen[0]), seen))
    atomic_write_text(out / "baselines.md", text)
    atomic_write_text(out / "baselines.csv", csv_text(
        ["recognizer", "condition", "behavior", "point", "episode", "noise", "period_rate",
         "accuracy", "latency"], recog))
    if plots:
        from repro.analysis.plots import plot_baselines

        plot_baselines(out, list(spec.variants), methods, paper)
    return out / "baselines.md"
