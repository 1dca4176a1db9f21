"""The named answer (repro.learning.answers): each rule on reliabilities and goal flags worked
out by hand, the per-step set, ties reported as ties, and what `repro recognize` and
`repro answers` make of it."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from repro.learning.answers import (
    ANSWERS,
    answer_label,
    by_final,
    by_period_rate,
    by_reward,
    recognized_set,
)
from repro.pipeline.models import saved_recognition
from repro.pipeline.protocol import RecognitionSpec, load_protocol

ROOT = Path(__file__).resolve().parents[2]
T = 0.7

# Three modules over 6 steps, like a pass: 0 (approach_ball) rises early, 1 (approach_teammate)
# late, 2 (pass) throughout. Period rates count steps 1..5: 0 -> 3/5, 1 -> 2/5, 2 -> 5/5.
G = np.array([
    [0.5, 0.8, 0.9, 1.0, 0.6, 0.5],
    [0.5, 0.4, 0.5, 0.6, 0.8, 0.9],
    [0.5, 0.8, 0.9, 1.0, 1.0, 1.0],
])


def flags(T_, paid: dict[int, list[int]], m=3):
    out = np.zeros((T_, m), dtype=bool)
    for i, steps in paid.items():
        out[steps, i] = True
    return out


def test_the_set_at_every_step_is_the_modules_above_the_threshold():
    assert recognized_set(G, T) == [(), (0, 2), (0, 2), (0, 2), (1, 2), (1, 2)]
    # strictly above: a reliability at the threshold is not in the set
    assert recognized_set([[0.5, 0.7, 0.7 + 1e-9]], T) == [(), (), (0,)]


def test_period_rate_names_the_highest_rate_and_reports_ties():
    assert by_period_rate(G, flags(6, {}), T) == (2,)
    tied = G.copy()
    tied[0] = tied[2]
    assert by_period_rate(tied, flags(6, {}), T) == (0, 2)  # a tie, not the first in order
    assert by_period_rate(np.full((3, 6), 0.5), flags(6, {}), T) == ()


def test_final_names_the_highest_reliability_of_the_last_set():
    assert by_final(G, flags(6, {}), T) == (2,)
    g = G.copy()
    g[2, -1] = 0.9  # 1 and 2 both at 0.9 at the end
    assert by_final(g, flags(6, {}), T) == (1, 2)
    g[:, -1] = 0.6
    assert by_final(g, flags(6, {}), T) == ()


def test_rewarded_names_the_goal_reached_last_among_the_set():
    # The ball is touched at step 2 (module 0 paid) and reaches the teammate at step 5 (2 paid):
    # touching the ball was a stage of the pass.
    assert by_reward(G, flags(6, {0: [2, 3, 5], 2: [5]}), T) == (2,)
    # The first time a goal holds counts: 0 holding again at the end does not make it last.
    assert by_reward(G, flags(6, {0: [1], 2: [3]}), T) == (2,)
    # Two goals first reached at the same step are a tie.
    assert by_reward(G, flags(6, {0: [4], 2: [4]}), T) == (0, 2)


def test_rewarded_ignores_a_goal_of_a_behavior_never_recognized():
    g = G.copy()
    g[2] = 0.5  # pass never above the threshold: its goal seen reached does not name it
    assert by_reward(g, flags(6, {0: [2], 2: [5]}), T) == (0,)


def test_rewarded_without_a_paid_member_falls_back_to_the_period_rate():
    assert by_reward(G, flags(6, {}), T) == (2,)
    assert by_reward(np.full((3, 6), 0.5), flags(6, {1: [3]}), T) == ()


def test_every_rule_is_registered_and_the_protocol_validates_against_them(tmp_path):
    assert set(ANSWERS.names()) == {"period_rate", "final", "rewarded"}
    assert RecognitionSpec().answer == "rewarded"
    path = tmp_path / "p.yaml"
    path.write_text("name: p\nworld: {name: tabletop}\nrecognition: {answer: final}\n")
    assert load_protocol(path).recognition.answer == "final"
    path.write_text("name: p\nworld: {name: tabletop}\nrecognition: {answer: loudest}\n")
    with pytest.raises(Exception, match="loudest"):
        load_protocol(path)


def test_the_default_answer_rule_leaves_identities_and_saved_models_as_they_were(tmp_path):
    # The rule decides recognition_answer_accuracy, so another rule is another protocol; at
    # its default it is left out: the committed runs keep their identity, and a models file
    # keeps the rule only when it is not the default.
    for name in ("soccer-quick", "tabletop-quick", "soccer-watch-first"):
        stored = json.loads((ROOT / "results" / name / "identity.json").read_text())["identity"]
        assert load_protocol(ROOT / "protocols" / f"{name}.yaml").identity() == stored
    assert "answer" not in saved_recognition(RecognitionSpec())
    assert saved_recognition(RecognitionSpec(answer="final"))["answer"] == "final"
    base = tmp_path / "q.yaml"
    base.write_text("name: p\nworld: {name: tabletop}\n")
    for rule, same in (("final", False), ("period_rate", False), ("rewarded", True)):
        path = tmp_path / f"{rule}.yaml"
        path.write_text(f"name: p\nworld: {{name: tabletop}}\nrecognition: {{answer: {rule}}}\n")
        assert (load_protocol(path).identity() == load_protocol(base).identity()) is same


def _repro(*args, cwd):
    return subprocess.run([sys.executable, "-m", "repro.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.slow
def test_recognize_prints_the_set_and_the_answer_and_counts_the_named_right(tmp_path):
    demos = tmp_path / "rc.jsonl"
    r = _repro("demonstrate", "tabletop", "red_to_cyan", "--out", demos, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    models = ROOT / "results" / "tabletop" / "models" / "observation-seed0.npz"
    r = _repro("recognize", models, demos, "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert len(out) == 81
    for d in out:
        assert d["recognized"] == (d["answer"][0] if len(d["answer"]) == 1 else None)
        # the set is read off the reliabilities: the final step's set is those above 0.7
        assert set(d["set"][-1]) == {b for b, g in d["final_reliability"].items() if g > 0.7}
    right = sum(d["answer"] == ["red_to_cyan"] for d in out)
    by_rate = _repro("recognize", models, demos, "--answer", "period_rate", cwd=tmp_path)
    text = _repro("recognize", models, demos, cwd=tmp_path)
    assert f"red_to_cyan: {right} of 81 named right" in text.stdout
    assert "set: " in text.stdout and "answer=" in text.stdout
    assert "named right" in by_rate.stdout
    bad = _repro("recognize", models, demos, "--answer", "loudest", cwd=tmp_path)
    assert bad.returncode == 2 and "loudest" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.slow
def test_answers_counts_every_demonstration_once_per_rule_and_models_file(tmp_path):
    from repro.studies.answers import accuracy_by_seed, answer_rows

    rows, budget, why = answer_rows(ROOT / "results" / "tabletop-quick", placements=27)
    per = {}
    for r in rows:
        key = (r["condition"], r["seed"], r["rule"], r["shown"])
        per[key] = per.get(key, 0) + r["count"]
    # 81 placements, every 27th: 3 demonstrations of each behavior, for every rule and file
    assert set(per.values()) == {3}
    rules = {k[2] for k in per}
    assert rules == set(ANSWERS.names())
    acc = accuracy_by_seed(rows, "observation", "rewarded", "blue_to_magenta")
    # every demonstration the default rule named wrong has one reason
    for w in why:
        wrong = sum(r["count"] for r in rows if (r["condition"], r["seed"], r["rule"],
                    r["shown"]) == (w["condition"], w["seed"], "rewarded", w["shown"])
                    and r["named"] != w["shown"])
        assert 0 < w["count"] <= wrong
    # the budget adds up: every step 1..T-1 is above, lost before the first rise or after
    for b in budget:
        assert b["demonstrations"] == 3
        assert b["above"] + b["lost_before_first_rise"] + b["lost_after"] == b["steps"]
    observed, _, _ = answer_rows(ROOT / "results" / "tabletop-quick", placements=27,
                              view="observed")
    assert {r["view"] for r in observed} == {"observed"}
    assert all(0.0 <= a <= 1.0 for a in acc) and len(acc) == len({k[1] for k in per})


def test_why_wrong_tells_the_reasons_apart():
    from repro.studies.answers import why_wrong

    flat = np.full((3, 6), 0.5)
    assert why_wrong(flat, flags(6, {}), 2, T) == "nothing_above"
    g = G.copy()
    g[2] = 0.5
    assert why_wrong(g, flags(6, {0: [2]}), 2, T) == "never_above"
    assert why_wrong(G, flags(6, {0: [3], 2: [3]}), 2, T) == "tie_same_step"
    # the tail is the last 3 steps (3, 4, 5): module 1 first paid at 4, after pass at 2
    assert why_wrong(G, flags(6, {2: [2], 1: [4]}), 2, T) == "other_goal_in_tail"
    assert why_wrong(G, flags(6, {2: [0], 1: [1]}), 2, T) == "other"


def test_answer_label_by_hand():
    names = ("a", "b", "c")
    assert answer_label((1,), names) == "b"
    assert answer_label((0, 2), names) == "tie"
    assert answer_label((), names) == "none"


def test_by_final_reads_the_last_step_strictly_above_the_threshold():
    # two steps are enough to have a last step; exactly at the threshold is not in the set
    g = np.array([[0.5, 0.8], [0.5, 0.7]])
    goals = np.zeros((2, 2), dtype=bool)
    assert ANSWERS.get("final")(g, goals, 0.7) == (0,)
    assert ANSWERS.get("final")(g, goals, 0.65) == (0,)   # 0.8 beats 0.7
    at = np.array([[0.5, 0.7], [0.5, 0.6]])
    assert ANSWERS.get("final")(at, goals, 0.7) == ()     # 0.7 is not above 0.7
    assert ANSWERS.get("final")(np.array([[0.9], [0.1]]), np.zeros((1, 2), bool), 0.7) == ()


def test_the_rules_use_the_threshold_they_are_given():
    # g of module 0 is above 0.5 but never above 0.7 (the default); module 1 never above 0.5
    g = np.array([[0.5, 0.6, 0.6, 0.6], [0.5, 0.4, 0.3, 0.2]])
    goals = np.zeros((4, 2), dtype=bool)
    assert ANSWERS.get("period_rate")(g, goals, 0.55) == (0,)
    assert ANSWERS.get("period_rate")(g, goals, 0.7) == ()
    assert ANSWERS.get("rewarded")(g, goals, 0.55) == (0,)   # no goal seen: the period rate
    assert ANSWERS.get("rewarded")(g, goals, 0.7) == ()
