"""The paper's claims (C1-C6 of results/README.md; paper §III-B, III-C, III-E) as measured
quantities with intervals and verdicts.

Takahashi, Tamura & Asada report their results as figures; here each claim becomes a number per
behavior, computed over seeds, with a 95% percentile bootstrap interval and a verdict:

- ``holds``: the interval lies on the side the claim states (e.g. observation minus self > 0);
- ``does not hold``: it lies on the other side;
- ``inconclusive``: it spans zero (or the threshold), or the data to decide are missing.

Learning speed is the area under a learning curve, taken as its mean over evaluation points.
Two axes: ``episode`` (episodes of both kinds, the paper's x axis) and ``own_episodes`` (the
learner's own trials only). On either axis every seed's curve is interpolated (``np.interp``)
onto one grid: the x values of the control condition (``self``), cut to the range every curve of
the behavior covers, so no curve is extrapolated. Seeds of two conditions are independent
samples; intervals of a difference resample each condition's seeds on their own.

Each claim row: ``claim, statement, behavior, axis, quantity, value, ci_low, ci_high, verdict,
detail`` (``behavior`` is ``"all"`` for a claim over every behavior, ``axis`` is ``"-"`` where
no learning curve is involved).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from repro.analysis.stats import (
    auc,
    bootstrap_difference_ci,
    interpolate_curve,
    rng_for,
    seed_difference_ci,
    summarize,
)
from repro.analysis.tables import METRIC_LABELS, behaviors_of
from repro.schema import RECOGNITION_THRESHOLD

HOLDS, FAILS, UNSURE = "holds", "does not hold", "inconclusive"
AXES = ("episode", "own_episodes")
RECOGNITION = ("recognition_period_rate", "recognition_performance")
RED_BEHAVIORS = ("red_to_magenta", "red_to_cyan")
BLUE_BEHAVIORS = ("blue_to_magenta", "blue_to_cyan")

#: The paper's claims, paraphrased.
STATEMENTS = {
    "C1": "Soccer: a learner that also watches a demonstrator gets every behavior right sooner "
          "than one learning alone, and its early runs scatter less.",
    "C2": "Soccer: both recognition measures gain from observation the way the success rate does.",
    "C3": "Soccer: once learning is over, a passing demonstration is recognized as passing for "
          "most of its length (the paper reads about 85%).",
    "C4": "Soccer: while passing is shown, the approach-ball value climbs first, the "
          "approach-teammate value later, the passing value all along, and the passing "
          "reliability tops out at 1.0 part-way through.",
    "C5": "Tabletop: observation speeds up learning a lot for the behaviors moving the far red "
          "box and little for those moving the near blue box.",
    "C6": "Tabletop: recognition of the red-box behaviors profits from observation more than "
          "recognition of the blue-box ones.",
}


def sign_verdict(low: float, high: float, sign: int = 1) -> str:
    """Verdict on a claimed sign from an interval: ``holds`` if it lies strictly on the side of
    ``sign`` (+1: above zero, -1: below), ``does not hold`` if strictly on the other side,
    ``inconclusive`` if it touches or spans zero or is nan."""
    if math.isnan(low) or math.isnan(high):
        return UNSURE
    if sign * low > 0 and sign * high > 0:
        return HOLDS
    if sign * low < 0 and sign * high < 0:
        return FAILS
    return UNSURE


def _all_verdict(verdicts: Sequence[str]) -> str:
    if verdicts and all(v == HOLDS for v in verdicts):
        return HOLDS
    if any(v == FAILS for v in verdicts):
        return FAILS
    return UNSURE


def seed_curves(rows: Sequence[dict], metric: str, behavior: str, condition: str,
                x: str = "episode") -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Each seed's learning curve of ``metric``: seed -> (x values (k,), metric values (k,)),
    ordered by episode."""
    by_seed: dict[int, list[dict]] = {}
    for r in rows:
        if r["behavior"] == behavior and r["condition"] == condition:
            by_seed.setdefault(r["seed"], []).append(r)
    out = {}
    for seed in sorted(by_seed):
        curve = sorted(by_seed[seed], key=lambda r: r["episode"])
        out[seed] = (np.array([r[x] for r in curve], dtype=float),
                     np.array([r[metric] for r in curve], dtype=float))
    return out


def common_grid(rows: Sequence[dict], behavior: str, x: str = "episode",
                control: str = "self") -> np.ndarray:
    """The x grid on which the curves of ``behavior`` are compared, shape (g,).

    The distinct x values of the ``control`` condition's curves, cut to the range that every
    curve of the behavior (all conditions, all seeds) covers. Empty when nothing overlaps.
    """
    curves = [r for r in rows if r["behavior"] == behavior]
    if not curves:
        return np.zeros(0)
    spans = {}
    for r in curves:
        lo, hi = spans.get((r["condition"], r["seed"]), (math.inf, -math.inf))
        spans[(r["condition"], r["seed"])] = (min(lo, r[x]), max(hi, r[x]))
    lo = max(s[0] for s in spans.values())
    hi = min(s[1] for s in spans.values())
    grid = np.unique([float(r[x]) for r in curves if r["condition"] == control])
    return grid[(grid >= lo) & (grid <= hi)]


def seed_aucs(rows: Sequence[dict], metric: str, behavior: str, condition: str,
              x: str = "episode", control: str = "self") -> dict[int, float]:
    """AUC of each seed's curve after interpolation onto :func:`common_grid`: seed -> AUC."""
    grid = common_grid(rows, behavior, x, control)
    if grid.size == 0:
        return {}
    return {seed: auc(grid, interpolate_curve(xs, ys, grid))
            for seed, (xs, ys) in seed_curves(rows, metric, behavior, condition, x).items()}


def _early_curves(rows, metric, behavior, condition, x, control) -> np.ndarray:
    """(n_seeds, k_early): the curves on the grid's first third of points (at least one)."""
    grid = common_grid(rows, behavior, x, control)
    k = math.ceil(grid.size / 3)
    curves = seed_curves(rows, metric, behavior, condition, x)
    if k == 0 or not curves:
        return np.zeros((0, 0))
    return np.array([interpolate_curve(xs, ys, grid[:k]) for xs, ys in curves.values()])


def _early_spread(curves: np.ndarray) -> np.ndarray:
    """(B, n, k) -> (B,): mean over points of the across-seed std (ddof=1; nan for n < 2)."""
    if curves.shape[1] < 2:
        return np.full(curves.shape[0], np.nan)
    return curves.std(axis=1, ddof=1).mean(axis=1)


def _fmt(x: float) -> str:
    return "nan" if math.isnan(x) else f"{x:.3g}"


def _row(claim, behavior, axis, quantity, value, low, high, verdict, detail) -> dict:
    return {"claim": claim, "statement": STATEMENTS[claim], "behavior": behavior, "axis": axis,
            "quantity": quantity, "value": float(value), "ci_low": float(low),
            "ci_high": float(high), "verdict": verdict, "detail": detail}


def _auc_difference(rows, claim, metric, behavior, axis, treatment, control, per_seed):
    """Per-seed AUCs of both conditions (also filed into ``per_seed[condition][seed]``), the
    mean difference and its interval paired by seed: (a, b, value, low, high)."""
    a = seed_aucs(rows, metric, behavior, treatment, axis, control)
    b = seed_aucs(rows, metric, behavior, control, axis, control)
    for cond, aucs in ((treatment, a), (control, b)):
        for seed, v in aucs.items():
            per_seed[cond].setdefault(seed, {})[behavior] = v
    value = float(np.mean(list(a.values())) - np.mean(list(b.values()))) if a and b else math.nan
    low, high = seed_difference_ci(a, b, rng_for(f"{claim}|auc|{metric}|{behavior}|{axis}"))
    return a, b, value, low, high


# The claim each world's AUC advantages belong to, per metric: it names the interval's seed.
_AUC_CLAIMS = {"soccer": ("C1", "C2"), "tabletop": ("C5", "C6")}


def auc_interval_name(world: str, metric: str, behavior: str, axis: str) -> str | None:
    """The name that seeds the bootstrap of one AUC advantage (observation - self) of
    ``world``: the claims table, the ablation tables and the difficulty figure draw the same
    interval for the same quantity. None for a world without claims."""
    claims = _AUC_CLAIMS.get(world)
    if claims is None:
        return None
    return f"{claims[0] if metric == 'success_rate' else claims[1]}|auc|{metric}|{behavior}|{axis}"


def _speed_rows(claim, rows, metric, behaviors, treatment, control) -> list[dict]:
    """Per behavior and axis: AUC difference treatment - control; then an every-behavior row;
    then the early spread difference per behavior and axis."""
    label = METRIC_LABELS.get(metric, metric)
    out = []
    for axis in AXES:
        verdicts, per_seed = [], {treatment: {}, control: {}}
        for behavior in behaviors:
            a, b, value, low, high = _auc_difference(rows, claim, metric, behavior, axis,
                                                     treatment, control, per_seed)
            av, bv = np.array(list(a.values())), np.array(list(b.values()))
            verdict = sign_verdict(low, high, +1)
            verdicts.append(verdict)
            detail = (f"AUC {treatment} {_fmt(av.mean() if av.size else math.nan)} (n={av.size}), "
                      f"{control} {_fmt(bv.mean() if bv.size else math.nan)} (n={bv.size})")
            out.append(_row(claim, behavior, axis, f"AUC of {label}, {treatment} − {control}",
                            value, low, high, verdict, detail))
        # every behavior: the per-seed mean AUC over behaviors, verdict from each behavior's
        full = {c: {seed: float(np.mean([v[b] for b in behaviors]))
                    for seed, v in per_seed[c].items() if all(b in v for b in behaviors)}
                for c in per_seed}
        a, b = full[treatment], full[control]
        value = np.mean(list(a.values())) - np.mean(list(b.values())) if a and b else math.nan
        low, high = seed_difference_ci(a, b, rng_for(f"{claim}|auc|{metric}|all|{axis}"))
        held = sum(v == HOLDS for v in verdicts)
        out.append(_row(claim, "all", axis,
                        f"AUC of {label} averaged over behaviors, {treatment} − {control}",
                        value, low, high, _all_verdict(verdicts),
                        f"holds for {held} of {len(behaviors)} behaviors"))
    for axis in AXES:
        for behavior in behaviors:
            a = _early_curves(rows, metric, behavior, treatment, axis, control)
            b = _early_curves(rows, metric, behavior, control, axis, control)
            sa = _early_spread(a[None])[0] if a.size else math.nan
            sb = _early_spread(b[None])[0] if b.size else math.nan
            if a.size and b.size and a.shape[0] > 1 and b.shape[0] > 1:
                low, high = bootstrap_difference_ci(
                    a, b, _early_spread, rng_for(f"{claim}|spread|{metric}|{behavior}|{axis}"))
            else:
                low = high = math.nan
            out.append(_row(
                claim, behavior, axis,
                f"early across-seed std of {label} (first third of points), "
                f"{treatment} − {control}",
                sa - sb, low, high, sign_verdict(low, high, -1),
                f"std {treatment} {_fmt(sa)}, {control} {_fmt(sb)}"))
    return out


def _final_rate_row(rows, behavior, treatment, control, threshold) -> dict:
    metric = "recognition_period_rate"
    quantity = f"final recognition period rate of {behavior}, {treatment}"
    picked = sorted((r for r in rows if r["behavior"] == behavior
                     and r["condition"] == treatment), key=lambda r: r["seed"])
    if not picked:
        return _row("C3", behavior, "-", quantity, math.nan, math.nan, math.nan, UNSURE,
                    f"no {behavior!r} rows in condition {treatment!r}")
    last = max(r["episode"] for r in picked)
    values = np.array([r[metric] for r in picked if r["episode"] == last])
    s = summarize(values, rng_for(f"C3|{behavior}|{treatment}|{last}"))
    if math.isnan(s["ci_low"]):
        verdict = UNSURE
    elif s["ci_low"] >= threshold:
        verdict = HOLDS
    elif s["ci_high"] < threshold:
        verdict = FAILS
    else:
        verdict = UNSURE
    others = [r[metric] for r in sorted(rows, key=lambda r: r["seed"])
              if r["behavior"] == behavior and r["condition"] == control
              and r["episode"] == last]
    other = f"; {control} {_fmt(float(np.mean(others)))}" if others else ""
    return _row("C3", behavior, "-", quantity, s["mean"], s["ci_low"], s["ci_high"], verdict,
                f"at episode {last}, n={s['n']}; threshold {threshold:g} (paper: about 0.85)"
                f"{other}")


def _trace_facts(traces, demo, treatment, early, late) -> dict[int, dict]:
    """Per seed (latest episode): rises of the three modules' values and the demo's reliability."""
    rows = [r for r in traces if r["demo_behavior"] == demo]
    conditions = sorted({r["condition"] for r in rows})
    if not conditions:
        return {}
    condition = treatment if treatment in conditions else conditions[0]
    rows = [r for r in rows if r["condition"] == condition]
    facts = {}
    for seed in sorted({r["seed"] for r in rows}):
        mine = [r for r in rows if r["seed"] == seed]
        episode = max(r["episode"] for r in mine)
        mine = [r for r in mine if r["episode"] == episode]
        series = {}
        for module in (early, late, demo):
            trace = sorted((r for r in mine if r["module"] == module), key=lambda r: r["step"])
            if trace:
                series[module] = (np.array([r["t"] for r in trace]),
                                  np.array([r["value"] for r in trace]),
                                  np.array([r["reliability"] for r in trace]))
        if len(series) < 3:
            continue
        f = {"condition": condition}
        for module, key in ((early, "early"), (late, "late")):
            v = series[module][1]
            h = (v.size - 1) // 2
            f[f"{key}_first"], f[f"{key}_second"] = v[h] - v[0], v[-1] - v[h]
        t, v, g = series[demo]
        f["demo_rise"] = v[-1] - v[0]
        f["demo_nondecreasing"] = float(np.mean(np.diff(v) >= 0)) if v.size > 1 else math.nan
        f["g_max"] = float(g.max())
        full = np.flatnonzero(g >= 1.0 - 1e-9)
        span = t[-1] - t[0]
        f["g_full_at"] = (float((t[full[0]] - t[0]) / span) if full.size and span > 0
                          else math.nan)
        facts[seed] = f
    return facts


def _trace_rows(traces, treatment, demo="pass", early="approach_ball",
                late="approach_teammate") -> list[dict]:
    facts = _trace_facts(traces, demo, treatment, early, late)
    if not facts:
        return [_row("C4", demo, "-", "value and reliability traces", math.nan, math.nan,
                     math.nan, UNSURE,
                     f"traces.csv has no {demo!r} demonstration with modules {early}, {late}, "
                     f"{demo}")]
    condition = next(iter(facts.values()))["condition"]
    n = len(facts)
    out = []
    checks = (
        (early, "early_first", "early_second", "rise of value V' over the first half"),
        (late, "late_second", "late_first", "rise of value V' over the second half"),
        (demo, "demo_rise", None, "rise of value V' over the whole demonstration"),
    )
    for module, key, other, quantity in checks:
        values = np.array([f[key] for f in facts.values()])
        s = summarize(values, rng_for(f"C4|{module}|{key}"))
        if other:
            rest = float(np.mean([f[other] for f in facts.values()]))
            detail = f"{module}; other half {_fmt(rest)}; {condition}, n={n}"
        else:
            share = float(np.nanmean([f["demo_nondecreasing"] for f in facts.values()]))
            detail = f"{module}; value does not fall on {share:.0%} of steps; {condition}, n={n}"
        out.append(_row("C4", module, "-", quantity, s["mean"], s["ci_low"], s["ci_high"],
                        sign_verdict(s["ci_low"], s["ci_high"], +1), detail))
    reached = [f for f in facts.values() if not math.isnan(f["g_full_at"])]
    share = len(reached) / n
    g_max = summarize(np.array([f["g_max"] for f in facts.values()]), rng_for("C4|g_max"))
    when = (f"first at {np.mean([f['g_full_at'] for f in reached]):.0%} of the demonstration "
            f"(mean over those seeds)" if reached else "never")
    out.append(_row("C4", demo, "-", f"share of seeds whose {demo} reliability reaches 1.0",
                    share, math.nan, math.nan, HOLDS if share > 0.5 else FAILS,
                    f"reaches 1.0 in {len(reached)} of {n} seeds, {when}; max g mean "
                    f"{_fmt(g_max['mean'])} [{_fmt(g_max['ci_low'])}, {_fmt(g_max['ci_high'])}]; "
                    f"{condition}"))
    return out


def _contrast_rows(claim, rows, metric, red, blue, treatment, control) -> list[dict]:
    """Per axis: (mean red advantage) − (mean blue advantage), advantage = AUC treatment −
    control; plus each behavior's advantage."""
    label = METRIC_LABELS.get(metric, metric)
    out = []
    present = set(behaviors_of(rows))
    red = [b for b in red if b in present]
    blue = [b for b in blue if b in present]
    for axis in AXES:
        per_seed: dict[str, dict[int, dict[str, float]]] = {treatment: {}, control: {}}
        advantages = {}
        for behavior in [*red, *blue]:
            _, _, adv, low, high = _auc_difference(rows, claim, metric, behavior, axis,
                                                   treatment, control, per_seed)
            advantages[behavior] = adv
            out.append(_row(claim, behavior, axis,
                            f"AUC advantage of {label} ({treatment} − {control})",
                            adv, low, high, sign_verdict(low, high, +1),
                            f"{'red' if behavior in red else 'blue'}-box behavior"))
        if not red or not blue:
            out.append(_row(claim, "red − blue", axis, f"AUC advantage contrast of {label}",
                            math.nan, math.nan, math.nan, UNSURE,
                            "needs at least one red-box and one blue-box behavior"))
            continue
        contrast = {c: {seed: float(np.mean([v[b] for b in red]) - np.mean([v[b] for b in blue]))
                        for seed, v in per_seed[c].items()
                        if all(b in v for b in [*red, *blue])} for c in per_seed}
        a, b = contrast[treatment], contrast[control]
        value = np.mean(list(a.values())) - np.mean(list(b.values())) if a and b else math.nan
        low, high = seed_difference_ci(a, b, rng_for(f"{claim}|contrast|{metric}|{axis}"))
        red_adv = float(np.mean([advantages[x] for x in red]))
        blue_adv = float(np.mean([advantages[x] for x in blue]))
        out.append(_row(claim, "red − blue", axis,
                        f"mean red-box minus mean blue-box AUC advantage of {label}",
                        value, low, high, sign_verdict(low, high, +1),
                        f"red advantage {_fmt(red_adv)}, blue advantage {_fmt(blue_adv)}"))
    return out


def claims_table(rows: Sequence[dict], world: str, traces: Sequence[dict] | None = None,
                 treatment: str = "observation", control: str = "self",
                 threshold: float = RECOGNITION_THRESHOLD) -> list[dict]:
    """The claims C1-C6 (results/README.md) that concern ``world``, measured on metric rows.

    rows: rows of ``metrics.csv``; traces: rows of ``traces.csv`` (for C4; optional).
    ``soccer`` gives C1-C4, ``tabletop`` C5-C6, any other world an empty list. ``threshold`` is
    the recognition threshold C3 compares the final period rate with. Bootstrap generators are
    seeded from the claim, measure, behavior and axis, so the table is the same on every run.
    """
    behaviors = behaviors_of(rows)
    out: list[dict] = []
    if world == "soccer":
        out += _speed_rows("C1", rows, "success_rate", behaviors, treatment, control)
        for metric in RECOGNITION:
            out += _speed_rows("C2", rows, metric, behaviors, treatment, control)
        out.append(_final_rate_row(rows, "pass", treatment, control, threshold))
        if traces:
            out += _trace_rows(traces, treatment)
    elif world == "tabletop":
        out += _contrast_rows("C5", rows, "success_rate", RED_BEHAVIORS, BLUE_BEHAVIORS,
                              treatment, control)
        for metric in RECOGNITION:
            out += _contrast_rows("C6", rows, metric, RED_BEHAVIORS, BLUE_BEHAVIORS,
                                  treatment, control)
    return _below_two_seeds_inconclusive(out, rows, treatment, control)


MIN_SEEDS = 2  # an interval over one seed has zero width; it measures nothing about spread


def _too_few_seeds(seeds: int) -> str:
    return f"only {seeds} seed(s) per condition; a verdict needs at least {MIN_SEEDS}"


def _shared_reason(claims: Sequence[dict]) -> str | None:
    """The too-few-seeds reason when every row carries it (then it is said once)."""
    for seeds in range(MIN_SEEDS):
        why = _too_few_seeds(seeds)
        if all(c["detail"].endswith(why) for c in claims):
            return why
    return None


def _below_two_seeds_inconclusive(claims: list[dict], rows: Sequence[dict], treatment: str,
                                  control: str) -> list[dict]:
    """Every verdict ``inconclusive`` when either condition has fewer than ``MIN_SEEDS``
    seeds; the measured values stay, the detail says why."""
    seeds = min(len({r["seed"] for r in rows if r["condition"] == c})
                for c in (treatment, control))
    if seeds >= MIN_SEEDS:
        return claims
    why = _too_few_seeds(seeds)
    return [{**c, "verdict": UNSURE, "detail": f"{c['detail']}; {why}" if c["detail"] else why}
            for c in claims]


def claims_markdown(claims: Sequence[dict], title: str | None = None) -> str:
    """Markdown of a claims table: per claim, its paraphrase and a table of its measured rows.
    Rows that measured nothing (value NaN) are counted, not listed; a reason every row shares
    (too few seeds) is said once, above the tables."""
    lines = [f"# {title}" if title else "# Claims of the paper, measured", ""]
    if not claims:
        return "\n".join(lines + ["No claims are registered for this world.", ""])
    lines.append("Intervals: 95% percentile bootstrap over seeds. Axis `episode`: episodes of "
                 "both kinds; `own_episodes`: the learner's own trials only. AUC: mean of the "
                 "curve over evaluation points.")
    shared = _shared_reason(claims)
    if shared:
        lines += ["", f"Every verdict is inconclusive: {shared}; run more seeds (`--seeds 2` "
                  "or more) for intervals and verdicts."]
    for claim in dict.fromkeys(c["claim"] for c in claims):
        mine = [c for c in claims if c["claim"] == claim]
        measured = [c for c in mine if not math.isnan(c["value"])]
        lines += ["", f"## {claim}: {mine[0]['statement']}", ""]
        if len(measured) < len(mine):
            lines += [f"{len(mine) - len(measured)} of {len(mine)} quantities not measurable "
                      "here (NaN: too few seeds or points for a spread, or no demonstration "
                      "of the behavior).", ""]
        if not measured:
            continue
        lines += ["| behavior | axis | quantity | value | 95% CI | verdict | detail |",
                  "|---|---|---|---:|---|---|---|"]
        for c in measured:
            ci = ("—" if math.isnan(c["ci_low"]) or (shared and c["ci_low"] == c["ci_high"])
                  else f"[{_fmt(c['ci_low'])}, {_fmt(c['ci_high'])}]")
            detail = c["detail"]
            if shared:
                detail = detail.removesuffix(shared).removesuffix("; ") or "—"
            lines.append(f"| {c['behavior']} | {c['axis']} | {c['quantity']} | "
                         f"{_fmt(c['value'])} | {ci} | {c['verdict']} | {detail} |")
    return "\n".join(lines) + "\n"
