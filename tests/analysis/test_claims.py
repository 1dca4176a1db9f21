"""Claims C1-C6 on synthetic results whose verdicts are known in advance."""

import numpy as np
import pytest

from repro.analysis.claims import (
    claims_markdown,
    claims_table,
    common_grid,
    seed_aucs,
    sign_verdict,
)

SOCCER = ("approach_ball", "pass")
TABLETOP = ("red_to_magenta", "red_to_cyan", "blue_to_magenta", "blue_to_cyan")


def metric_rows(behaviors, gain, seeds=4, points=7, final=None):
    """Self learns along 0.1 * i; observation adds ``gain[behavior]`` at every point after 0.

    Episodes 0, 15, ...; own episodes: self 15 per loop, observation 10. Seed noise of +-0.02,
    the same in both conditions, makes intervals non-degenerate (and a zero gain a true tie).
    ``final`` overrides the last period rate of every row.
    """
    noise = np.random.default_rng(0).uniform(-0.02, 0.02, size=(seeds, points, len(behaviors)))
    rows = []
    for condition in ("observation", "self"):
        for seed in range(seeds):
            for i in range(points):
                for k, b in enumerate(behaviors):
                    base = 0.1 * i + noise[seed, i, k]
                    value = base + (gain[b] if condition == "observation" and i else 0.0)
                    rate = final if final is not None and i == points - 1 else value
                    rows.append({"condition": condition, "seed": seed, "episode": 15 * i,
                                 "own_episodes": (10 if condition == "observation" else 15) * i,
                                 "behavior": b, "success_rate": value,
                                 "recognition_performance": 10 * value,
                                 "recognition_period_rate": rate})
    return rows


def pick(claims, claim, behavior, axis, word):
    found = [c for c in claims if c["claim"] == claim and c["behavior"] == behavior
             and c["axis"] == axis and word in c["quantity"]]
    assert len(found) == 1, found
    return found[0]


def test_sign_verdict():
    assert sign_verdict(0.1, 0.3) == "holds"
    assert sign_verdict(-0.3, -0.1) == "does not hold"
    assert sign_verdict(-0.1, 0.3) == "inconclusive"
    assert sign_verdict(0.0, 0.0) == "inconclusive"
    assert sign_verdict(-0.3, -0.1, sign=-1) == "holds"
    assert sign_verdict(float("nan"), 1.0) == "inconclusive"


def test_own_episode_grid_and_aucs_by_hand():
    rows = []
    for condition, own, values in (("observation", (0, 10, 20), (0.0, 0.5, 1.0)),
                                   ("self", (0, 15, 30), (0.0, 0.3, 0.6))):
        for i in range(3):
            rows.append({"condition": condition, "seed": 0, "episode": 15 * i,
                         "own_episodes": own[i], "behavior": "pass", "success_rate": values[i]})
    # self's own episodes cut to the 20 own episodes that observation reached
    np.testing.assert_array_equal(common_grid(rows, "pass", "own_episodes"), [0, 15])
    # observation at 15 own episodes: halfway between 0.5 and 1.0 -> 0.75
    assert seed_aucs(rows, "success_rate", "pass", "observation", "own_episodes") == {
        0: pytest.approx(0.375)}
    assert seed_aucs(rows, "success_rate", "pass", "self", "own_episodes") == {
        0: pytest.approx(0.15)}
    assert seed_aucs(rows, "success_rate", "pass", "observation") == {0: pytest.approx(0.5)}


@pytest.mark.parametrize("gain, verdict", [
    (0.3, "holds"), (-0.3, "does not hold"), (0.0, "inconclusive")])
def test_soccer_speed_verdicts(gain, verdict):
    claims = claims_table(metric_rows(SOCCER, dict.fromkeys(SOCCER, gain)), "soccer")
    for claim, word in (("C1", "AUC of success rate"), ("C2", "AUC of recognition period"),
                        ("C2", "AUC of recognition performance")):
        for behavior in (*SOCCER, "all"):
            row = pick(claims, claim, behavior, "episode", word)
            assert row["verdict"] == verdict, row
            # 6 of 7 points shifted by the gain
            assert row["value"] == pytest.approx(gain * 6 / 7 * (10 if "performance" in word
                                                                 else 1), abs=0.03)
    # the own-episode axis favours observation further: on a tie there it still wins
    own = pick(claims, "C1", "pass", "own_episodes", "AUC of success rate")
    assert own["verdict"] == ("does not hold" if gain < 0 else "holds")


def test_soccer_early_spread():
    rows = metric_rows(SOCCER, dict.fromkeys(SOCCER, 0.3))
    noisy = np.random.default_rng(1)
    for r in rows:
        if r["condition"] == "self" and r["episode"] > 0:
            r["success_rate"] += noisy.normal(0.0, 0.3)
    claims = claims_table(rows, "soccer")
    row = pick(claims, "C1", "pass", "episode", "early across-seed std")
    assert row["value"] < 0 and row["verdict"] == "holds"


@pytest.mark.parametrize("final, verdict", [(0.9, "holds"), (0.3, "does not hold")])
def test_final_pass_rate(final, verdict):
    claims = claims_table(metric_rows(SOCCER, dict.fromkeys(SOCCER, 0.3), final=final), "soccer")
    (row,) = [c for c in claims if c["claim"] == "C3"]
    assert row["value"] == pytest.approx(final) and row["verdict"] == verdict


def trace_rows(ball_rises=True):
    """40 steps of a passing demonstration; approach_ball rises then holds (or falls)."""
    rows = []
    for seed in (0, 1):
        for module in ("approach_ball", "approach_teammate", "pass"):
            g, last = 0.5, None
            for s in range(40):
                v = {"approach_ball": min(s, 20) / 20 if ball_rises else 1 - min(s, 20) / 20,
                     "approach_teammate": max(0, s - 20) / 20, "pass": s / 40}[module]
                if last is not None:
                    g = min(1.0, g + 0.1) if v > last else g if v == last else max(0.0, g - 0.1)
                last = v
                rows.append({"condition": "observation", "seed": seed, "episode": 90,
                             "demo_behavior": "pass", "module": module, "step": s,
                             "t": 0.2 * s, "value": v, "reliability": round(g, 10)})
    return rows


def test_value_traces_of_a_pass():
    rows = metric_rows(SOCCER, dict.fromkeys(SOCCER, 0.3))
    claims = [c for c in claims_table(rows, "soccer", trace_rows()) if c["claim"] == "C4"]
    assert [c["behavior"] for c in claims] == ["approach_ball", "approach_teammate", "pass",
                                               "pass"]
    assert all(c["verdict"] == "holds" for c in claims), claims
    # step 19 of 40 is the middle: approach_ball 0 -> 19/20
    assert claims[0]["value"] == pytest.approx(0.95)
    assert claims[3]["value"] == 1.0 and "2 of 2 seeds" in claims[3]["detail"]
    fallen = claims_table(rows, "soccer", trace_rows(ball_rises=False))
    row = [c for c in fallen if c["claim"] == "C4"][0]
    assert row["verdict"] == "does not hold" and row["value"] == pytest.approx(-0.95)


@pytest.mark.parametrize("red, blue, verdict", [
    (0.4, 0.05, "holds"), (0.05, 0.4, "does not hold"), (0.2, 0.2, "inconclusive")])
def test_tabletop_red_against_blue(red, blue, verdict):
    gain = {"red_to_magenta": red, "red_to_cyan": red, "blue_to_magenta": blue,
            "blue_to_cyan": blue}
    claims = claims_table(metric_rows(TABLETOP, gain), "tabletop")
    assert {c["claim"] for c in claims} == {"C5", "C6"}
    for claim in ("C5", "C6"):
        row = [c for c in claims if c["claim"] == claim and c["behavior"] == "red − blue"
               and c["axis"] == "episode"][0]
        assert row["verdict"] == verdict, row
    row = pick(claims, "C5", "red − blue", "episode", "success rate")
    assert row["value"] == pytest.approx((red - blue) * 6 / 7, abs=0.02)
    assert row["ci_low"] <= row["value"] <= row["ci_high"]


def test_claims_are_deterministic_and_render():
    rows = metric_rows(SOCCER, dict.fromkeys(SOCCER, 0.3))
    first = claims_table(rows, "soccer", trace_rows())
    seeds_reversed = sorted(rows, key=lambda r: -r["seed"])  # behavior order kept
    assert first == claims_table(seeds_reversed, "soccer", trace_rows())
    text = claims_markdown(first)
    assert text.count("## C") == 4 and "| pass | episode |" in text
    assert claims_table(rows, "elsewhere") == []
    assert "No claims" in claims_markdown([])
