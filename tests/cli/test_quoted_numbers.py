"""Every number README.md and results/README.md quote from a committed result equals that
result, recomputed here from the committed files: a claims row from metrics.csv (the same seeded
interval `repro report` prints), a cell of a committed CSV, or the output of the README's own
Gymnasium example. A quoted number of d decimals must be the value rounded to d decimals (either
way at a tie); a percentage is a share. When a result is recomputed, this test names every
sentence that went stale."""

from __future__ import annotations

import csv
import functools
import re
import subprocess
import sys
from pathlib import Path

import pytest

from repro.analysis import claims, tables

ROOT = Path(__file__).resolve().parents[2]
NUMBER = re.compile(r"[+−-]?\d*\.\d+|\d+%")


@functools.cache
def claims_rows(study: str) -> list[dict]:
    path = ROOT / "results" / study
    rows = tables.read_metrics(path / "metrics.csv")
    traces = tables.read_traces(path / "traces.csv")
    return claims.claims_table(rows, tables.world_name(path) or "", traces,
                               threshold=tables.recognition_threshold(path))


def claim(study, name, behavior, axis, quantity, what=("value", "ci_low", "ci_high")):
    """The (value, low, high) of one row of the claims table of results/<study>."""
    found = [c for c in claims_rows(study) if c["claim"] == name and c["behavior"] == behavior
             and c["axis"] == axis and c["quantity"].startswith(quantity)]
    assert len(found) == 1, (study, name, behavior, axis, quantity, len(found))
    return [found[0][k] for k in what]


def value(*args):
    return claim(*args, what=("value",))


def auc(study, name, behavior, axis="episode", metric="success rate"):
    quantity = ("AUC of " if name in ("C1", "C2") else "AUC advantage of ") + metric
    return claim(study, name, behavior, axis, quantity)


@functools.cache
def csv_rows(path: str) -> list[dict]:
    with open(ROOT / path, newline="") as fh:
        return list(csv.DictReader(fh))


def cell(path, columns, **match):
    found = [r for r in csv_rows(path) if all(r[k] == v for k, v in match.items())]
    assert len(found) == 1, (path, match, len(found))
    return [float(found[0][c]) for c in columns]


SOCCER, TABLE, PUSH = "soccer", "tabletop", "soccer-push"
OWN = "own_episodes"
RATE = "recognition period rate"

# (document, the text it quotes, the committed values of the text's numbers in order; computed
# when the test runs)
QUOTES = [
    ("README.md", "(area-under-curve advantage +0.64 and +0.68;",
     lambda: value(TABLE, "C5", "red_to_magenta", "episode", "AUC advantage of success rate")
     + value(TABLE, "C5", "red_to_cyan", "episode", "AUC advantage of success rate")),
    ("README.md", "helps the near blue-box ones less (+0.23, +0.01)",
     lambda: value(TABLE, "C5", "blue_to_magenta", "episode", "AUC advantage of success rate")
     + value(TABLE, "C5", "blue_to_cyan", "episode", "AUC advantage of success rate")),
    ("README.md", "follows (red minus blue +0.58)",
     lambda: value(TABLE, "C6", "red − blue", "episode", "mean red-box minus mean blue-box AUC "
           "advantage of recognition period rate")),
    ("README.md", "(shoot −0.11 [−0.19, −0.03], pass −0.07 [−0.12, −0.01], 10",
     lambda: auc(SOCCER, "C1", "shoot") + auc(SOCCER, "C1", "pass")),
    ("README.md", "at parity (shoot −0.00, pass +0.00 [−0.06, 0.07])",
     lambda: auc(SOCCER, "C1", "shoot", OWN)[:1] + auc(SOCCER, "C1", "pass", OWN)),
    ("README.md", "for 71% of its length [0.63, 0.77]",
     lambda: claim(SOCCER, "C3", "pass", "-", "final recognition period rate")),
    ("results/README.md",
     "AUC advantage red_to_magenta **+0.64** [0.58, 0.70], red_to_cyan **+0.68** [0.51, 0.83]; "
     "blue_to_magenta +0.23 [0.06, 0.44], blue_to_cyan +0.01 [−0.03, 0.06]; red minus blue "
     "**+0.54** [0.39, 0.67].",
     lambda: auc(TABLE, "C5", "red_to_magenta") + auc(TABLE, "C5", "red_to_cyan")
     + auc(TABLE, "C5", "blue_to_magenta") + auc(TABLE, "C5", "blue_to_cyan")
     + claim(TABLE, "C5", "red − blue", "episode", "mean red-box minus mean blue-box AUC "
             "advantage of success rate")),
    ("results/README.md",
     "period-rate AUC advantage red +0.83, +0.62, blue +0.28, +0.03; red minus blue **+0.58** "
     "[0.45, 0.69]",
     lambda: [auc(TABLE, "C6", b, metric=RATE)[0]
      for b in ("red_to_magenta", "red_to_cyan", "blue_to_magenta", "blue_to_cyan")]
     + claim(TABLE, "C6", "red − blue", "episode", "mean red-box minus mean blue-box AUC "
             "advantage of recognition period rate")),
    ("results/README.md",
     "AUC advantage approach_ball −0.01 [−0.02, 0.00], approach_goal −0.009 [−0.023, 0.003], "
     "approach_teammate −0.01 [−0.01, 0.00], shoot **−0.11** [−0.19, −0.03], pass **−0.07** "
     "[−0.12, −0.01]. Per own episode: −0.00, −0.01, +0.00, shoot −0.00 [−0.07, 0.06], pass "
     "+0.00 [−0.06, 0.07].",
     lambda: auc(SOCCER, "C1", "approach_ball") + auc(SOCCER, "C1", "approach_goal")
     + auc(SOCCER, "C1", "approach_teammate") + auc(SOCCER, "C1", "shoot")
     + auc(SOCCER, "C1", "pass")
     + [auc(SOCCER, "C1", b, OWN)[0] for b in ("approach_ball", "approach_goal",
                                                "approach_teammate")]
     + auc(SOCCER, "C1", "shoot", OWN) + auc(SOCCER, "C1", "pass", OWN)),
    ("results/README.md",
     "approach_ball **−0.01**, approach_goal **−0.02**, approach_teammate **−0.02**, shoot "
     "**−0.12** [−0.17, −0.06], pass **−0.07** [−0.12, −0.02]; per own episode shoot −0.01, "
     "pass +0.02 [−0.04, 0.07]",
     lambda: [auc(PUSH, "C1", b)[0]
              for b in ("approach_ball", "approach_goal", "approach_teammate")]
     + auc(PUSH, "C1", "shoot") + auc(PUSH, "C1", "pass")
     + auc(PUSH, "C1", "shoot", OWN)[:1] + auc(PUSH, "C1", "pass", OWN)),
    ("results/README.md",
     "(shoot +0.02 [−0.01, 0.05], pass **+0.06** [0.01, 0.12]); per own episode shoot **+0.06** "
     "[0.02, 0.09], pass **+0.08** [0.02, 0.14]",
     lambda: auc(SOCCER, "C2", "shoot", metric=RATE) + auc(SOCCER, "C2", "pass", metric=RATE)
     + auc(SOCCER, "C2", "shoot", OWN, RATE) + auc(SOCCER, "C2", "pass", OWN, RATE)),
    ("results/README.md", "shoot −0.01 [−0.05, 0.03], pass **+0.06** [0.01, 0.11]",
     lambda: auc(PUSH, "C2", "shoot", metric=RATE) + auc(PUSH, "C2", "pass", metric=RATE)),
    ("results/README.md", "final period rate of pass with observation **0.71** [0.63, 0.77]",
     lambda: claim(SOCCER, "C3", "pass", "-", "final recognition period rate")),
    ("results/README.md", "| 0.74 [0.65, 0.82] (self 0.74) |",
     lambda: claim(PUSH, "C3", "pass", "-", "final recognition period rate")
     + [float(claim(PUSH, "C3", "pass", "-", "final recognition period rate",
                    ("detail",))[0].split("self ")[1].split(")")[0].split(";")[0])]),
    ("results/README.md",
     "approach_ball rises +0.36 [0.28, 0.43] over the first half; approach_teammate +0.22 "
     "[0.11, 0.32] over the second; pass +0.53 [0.36, 0.70] overall",
     lambda: claim(SOCCER, "C4", "approach_ball", "-", "rise of value V' over the first half")
     + claim(SOCCER, "C4", "approach_teammate", "-", "rise of value V' over the second half")
     + claim(SOCCER, "C4", "pass", "-", "rise of value V' over the whole")),
]


def numbers(text: str) -> list[tuple[float, int]]:
    """The numbers of ``text`` with their decimals (a percentage as a share)."""
    out = []
    for tok in NUMBER.findall(text):
        tok = tok.replace("−", "-").lstrip("+")
        if tok.endswith("%"):
            out.append((float(tok[:-1]) / 100, 2))
        else:
            out.append((float(tok), len(tok.split(".")[1])))
    return out


def agrees(quoted: float, decimals: int, actual: float) -> bool:
    return abs(quoted - actual) <= 0.5 * 10 ** -decimals + 1e-9


def ablation(study, variant, behavior, axis="episode", what=("advantage", "ci_low", "ci_high")):
    return cell(f"results/{study}/ablation.csv", list(what), variant=variant, behavior=behavior,
                axis=axis)


def adv(study, variant, *behaviors, axis="episode"):
    return [ablation(study, variant, b, axis, ("advantage",))[0] for b in behaviors]


BASE_T, BASE_S = "baselines/tabletop", "baselines/soccer"
READINGS = "ablations/soccer-readings"
MF_S, MF_T = "model-free/soccer", "model-free/tabletop"


def never_reach(study, level="0.8"):
    """``level`` when neither model-free learner with observation reaches it on a red-box
    behavior in reach.csv (its ``first`` column is empty), else None: "neither reaches 80%"."""
    rows = [r for r in csv_rows(f"results/{study}/reach.csv")
            if r["variant"] in ("q_learning", "dyna_q") and r["condition"] == "observation"
            and r["behavior"].startswith("red_") and r["axis"] == "episode"
            and r["level"] == level]
    assert len(rows) == 4
    return float(level) if all(r["first"] == "" for r in rows) else None


def versus(variant, condition, behavior, axis="episode", study=MF_S):
    """(difference, low, high) of a model-free study's arm against the model-based learner alone."""
    return cell(f"results/{study}/versus.csv", ["difference", "ci_low", "ci_high"],
                variant=variant, condition=condition, behavior=behavior, axis=axis)
RED = ("red_to_magenta", "red_to_cyan")
QUOTES += [
    ("README.md", "(red-box AUC advantage +0.58/+0.74 against +0.58/+0.75)",
     lambda: adv(BASE_T, "paper", *RED) + adv(BASE_T, "labelled", *RED)),
    ("README.md", "Implicit imitation learns the far behaviors too (+0.56, +0.58)",
     lambda: adv(BASE_T, "implicit_imitation", *RED)),
    ("README.md", "it costs the near blue_to_cyan −0.14 [−0.24, −0.05].",
     lambda: ablation(BASE_T, "implicit_imitation", "blue_to_cyan")),
    ("README.md", "(shoot −0.11 paper, −0.09 implicit imitation, −0.07 labelled)",
     lambda: [adv(BASE_S, v, "shoot")[0] for v in ("paper", "implicit_imitation", "labelled")]),
    ("README.md", "(+0.035 [−0.006, 0.071], the paper's rule −0.002), and on pass all three sit "
     "near parity (−0.031 to +0.000)",
     lambda: ablation(BASE_S, "labelled", "shoot", OWN) + adv(BASE_S, "paper", "shoot", axis=OWN)
     + [min(adv(BASE_S, v, "pass", axis=OWN)[0] for v in ("paper", "implicit_imitation",
                                                           "labelled")),
        max(adv(BASE_S, v, "pass", axis=OWN)[0] for v in ("paper", "implicit_imitation",
                                                           "labelled"))]),
    ("results/README.md", "red_to_magenta +0.54 [0.42, 0.66] interpolated against +0.51 [0.40, "
     "0.62] binned, red_to_cyan +0.65 against +0.64.",
     lambda: ablation("ablations/tabletop-readings", "default", "red_to_magenta")
     + ablation("ablations/tabletop-readings", "binned", "red_to_magenta")
     + adv("ablations/tabletop-readings", "default", "red_to_cyan")
     + adv("ablations/tabletop-readings", "binned", "red_to_cyan")),
    *[("results/README.md", f"{label} | " + row,
       lambda variant=variant: ablation(READINGS, variant, "shoot")
       + adv(READINGS, variant, "shoot", axis=OWN) + ablation(READINGS, variant, "pass")
       + adv(READINGS, variant, "pass", axis=OWN)
       + claim(f"{READINGS}/{variant}", "C3", "pass", "-", "final recognition period rate"))
      for label, variant, row in [
          ("| position, interpolated (default)", "default",
           "**−0.11** [−0.19, −0.03] (own −0.002) | **−0.07** [−0.12, −0.01] (own +0.000) | "
           "0.71 [0.63, 0.77] |"),
          ("| position, binned", "binned",
           "**−0.10** [−0.14, −0.06] (own +0.006) | **−0.09** [−0.13, −0.04] (own −0.021) | "
           "0.61 [0.51, 0.70] |"),
          ("| push, interpolated", "push",
           "**−0.12** [−0.17, −0.06] (own −0.014) | **−0.07** [−0.12, −0.02] (own +0.018) | "
           "0.74 [0.65, 0.82] |"),
          ("binned (0.1's readings)".split()[-1], "push_binned",   # not the version number
           "**−0.11** [−0.15, −0.06] (own −0.008) | **−0.07** [−0.10, −0.03] (own +0.014) | "
           "0.62 [0.56, 0.67] |")]],
    ("results/README.md", "(interpolation lifts it by +0.10 under positioned ball actions and "
     "+0.12 under pushes)",
     lambda: [value(f"{READINGS}/{a}", "C3", "pass", "-", "final recognition period rate")[0]
              - value(f"{READINGS}/{b}", "C3", "pass", "-", "final recognition period rate")[0]
              for a, b in (("default", "binned"), ("push", "push_binned"))]),
    ("results/README.md", "(approach_teammate −0.017 [−0.026, −0.009], own −0.013)",
     lambda: ablation(READINGS, "push", "approach_teammate")
     + adv(READINGS, "push", "approach_teammate", axis=OWN)),
    ("README.md", "Q-learning loses −0.28 [−0.34, −0.21] on shoot and −0.23 [−0.30, −0.17] on "
     "pass, Dyna-Q −0.12 [−0.17, −0.06] and −0.10 [−0.14, −0.06];",
     lambda: [x for v in ("q_learning", "dyna_q") for b in ("shoot", "pass")
              for x in versus(v, "self", b)]),
    ("README.md", "gains on shoot +0.06 [0.03, 0.09] and pass +0.05 [0.02, 0.09] against its own "
     "learning alone (the paper's rule with the model: −0.11 and −0.07), but it stays far below "
     "the model (shoot −0.21 against the model-based learner alone); for Dyna-Q it costs pass "
     "−0.09 [−0.14, −0.02].",
     lambda: ablation(MF_S, "q_learning", "shoot") + ablation(MF_S, "q_learning", "pass")
     + adv(MF_S, "model_based", "shoot", "pass") + versus("q_learning", "observation", "shoot")[:1]
     + ablation(MF_S, "dyna_q", "pass")),
    ("results/README.md", "per-loop observation 3, 5, 8 of 15 gave shoot −0.10, −0.11, −0.16 and "
     "pass −0.05, −0.07, −0.17)",
     lambda: [adv("ablations/soccer-share", f"observe_{k}", b)[0] for b in ("shoot", "pass")
              for k in (3, 5, 8)]),
    ("results/README.md", "only the 50-period episodes give shoot one (+0.05), and valuing "
     "never-tried actions at zero costs it (−0.06)",
     lambda: adv("ablations/soccer", "short_episodes", "shoot", axis=OWN)
     + adv("ablations/soccer", "untried_zero", "shoot", axis=OWN)),
    ("README.md", "Q-learning loses −0.31 [−0.57, −0.02] on blue_to_magenta and −0.05 [−0.11, "
     "0.01] on blue_to_cyan.",
     lambda: versus("q_learning", "self", "blue_to_magenta", study=MF_T)
     + versus("q_learning", "self", "blue_to_cyan", study=MF_T)),
    ("README.md", "(AUC +0.22 and +0.35 for Q-learning against its own learning alone) but "
     "neither reaches 80%, and it costs them the near blue_to_cyan (−0.29 [−0.38, −0.21] for "
     "Q-learning, −0.38 for Dyna-Q), where the paper's rule gains +0.01.",
     lambda: adv(MF_T, "q_learning", "red_to_magenta", "red_to_cyan") + [never_reach(MF_T)]
     + ablation(MF_T, "q_learning", "blue_to_cyan") + adv(MF_T, "dyna_q", "blue_to_cyan")
     + adv(MF_T, "model_based", "blue_to_cyan")),
]


@pytest.mark.parametrize("doc, text, actual", QUOTES,
                         ids=[f"{d}:{t[:40]}" for d, t, _ in QUOTES])
def test_a_quoted_number_is_the_committed_one(doc, text, actual):
    actual = actual()
    page = (ROOT / doc).read_text()
    assert text in " ".join(page.split()), f"{doc} no longer says: {text}"
    quoted = numbers(text)
    assert len(quoted) == len(actual), (quoted, actual)
    stale = [(q, round(a, d)) for (q, d), a in zip(quoted, actual) if not agrees(q, d, a)]
    assert not stale, f"{doc}: {text!r} quotes (quoted, committed) {stale}"


def test_the_difficulty_table_is_worlds_csv():
    """Every row of results/README.md's table of random-exploration success against advantage
    is the committed difficulty/worlds.csv (the claims table's own interval)."""
    page = (ROOT / "results/README.md").read_text()
    row = re.compile(r"^\| (soccer|tabletop) \| (\w+) \| ([\d.]+) \| ([^|]+) \|$", re.M)
    found = row.findall(page)
    assert len(found) >= 8
    for world, behavior, success, adv in found:
        actual = cell("results/difficulty/worlds.csv",
                      ["random_success", "advantage", "ci_low", "ci_high"],
                      study=world, behavior=behavior, axis="episode")
        quoted = numbers(f"{success} {adv}")
        assert [agrees(q, d, a) for (q, d), a in zip(quoted, actual)] == [True] * 4, \
            (world, behavior, quoted, actual)
        # and the difficulty figure's interval is the claims table's
        name = "C5" if world == "tabletop" else "C1"
        assert actual[1:] == pytest.approx(auc(world, name, behavior), abs=1e-12)


def test_a_rounding_that_is_off_by_one_is_caught():
    assert agrees(-0.08, 2, -0.0848) and not agrees(-0.09, 2, -0.0848)
    assert numbers("−0.04 [−0.08, 0.01] and 72%") == [(-0.04, 2), (-0.08, 2), (0.01, 2),
                                                       (0.72, 2)]


@pytest.mark.slow
def test_the_gymnasium_example_prints_what_the_readme_says():
    page = (ROOT / "README.md").read_text()
    code = page.split("Tabular Q-learning through `gymnasium.make`")[1]
    code = code.split("```python\n")[1].split("```")[0]
    said = re.search(r"It prints `([^`]+)`", page).group(1)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == said


SWEEP = {"push, 100-period episodes": "push_100", "position, 100": "position_100",
         "position, 30": "position_30", "push, 30": "push_30",
         "push, 30, 0.5 m goal mouth": "push_narrow_30", "position, 20": "position_20",
         "push, 15": "push_15"}


def test_the_soccer_sweep_table_is_soccer_sweep_csv():
    page = (ROOT / "results/README.md").read_text()
    row = re.compile(r"^\| ([^|]+) \| ([^|]+) \| ([^|]+) \|$", re.M)
    found = [m for m in row.findall(page) if m[0] in SWEEP]
    assert len(found) == len(SWEEP)
    for point, *cells in found:
        for behavior, text in zip(("shoot", "pass"), cells):
            actual = cell("results/difficulty/soccer-sweep.csv",
                          ["random_success", "advantage", "ci_low", "ci_high"],
                          study=SWEEP[point], behavior=behavior, axis="episode")
            quoted = numbers(text)
            assert [agrees(q, d, a) for (q, d), a in zip(quoted, actual)] == [True] * 4, \
                (point, behavior, quoted, [round(a, 3) for a in actual])


OPEN = {"0.1's defaults": "default", "`untried: zero`": "untried_zero",
        "`action_hold: fixed`": "fixed_hold", "`eta_count: pair`": "eta_count_pair",
        "`observation.collapse_repeats`": "collapse_repeats",
        "demonstrator shows only shoot and pass": "show_shoot_pass",
        "50-period episodes (harder)": "short_episodes", "`gamma: 0.95`": "gamma_0.95",
        "7 bins (soccer) / 15 bins (tabletop)": "bins_7",
        "a 0.5 m goal mouth (random shooting 0.15)": "narrow_goal"}


def test_the_open_readings_table_is_the_soccer_ablation():
    page = (ROOT / "results/README.md").read_text()
    row = re.compile(r"^\| ([^|]+) \| ([^|]+) \| ([^|]+) \|$", re.M)
    found = {m[0]: m[1] for m in row.findall(page) if m[0] in OPEN}
    assert set(found) == set(OPEN)
    for reading, text in found.items():
        actual = [ablation("ablations/soccer", OPEN[reading], b, axis, ("advantage",))[0]
                  for axis in ("episode", OWN) for b in ("shoot", "pass")]
        quoted = numbers(text)
        assert [agrees(q, d, a) for (q, d), a in zip(quoted, actual)] == [True] * 4, \
            (reading, quoted, [round(a, 3) for a in actual])
    eta = [l for l in page.splitlines() if l.startswith("| `eta` 0.5 / 0.7 / 1.0")]
    assert len(eta) == 1
    actual = [ablation("ablations/soccer-eta", f"eta_{e}", b, axis, ("advantage",))[0]
              for axis in ("episode", OWN) for b in ("shoot", "pass")
              for e in ("0.5", "0.7", "1.0")]
    quoted = numbers(eta[0].split("|")[2])
    assert len(quoted) == len(actual)
    assert all(agrees(q, d, a) for (q, d), a in zip(quoted, actual)), (quoted, actual)
