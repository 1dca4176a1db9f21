"""Golden trials: one short trial per real world, rerun and compared with the committed rows.

Each world's quick protocol (protocols/<world>-quick.yaml) runs seed 0 of both conditions for its
first 30 episodes (two learning loops, three evaluation points); its metrics rows must equal,
float for float, the rows of those points in results/<world>-quick/metrics.csv, which the
full 150-episode study wrote. A trial's randomness is its own streams, keyed by condition and
seed, and the loop evaluates after each loop, so the first points of a shorter trial are the
first points of the long one. Any change of behavior in a real world -- physics, controllers,
learning, evaluation -- that moves a success rate or a recognition rate in the first loops
fails here (about 10 s for both worlds on an idle core).
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from repro.pipeline.protocol import load_protocol
from repro.pipeline.trial import run_trial

ROOT = Path(__file__).resolve().parents[2]
EPISODES = 30
COLUMNS = ("own_episodes", "success_rate", "recognition_performance", "recognition_period_rate")


def committed_rows(name: str, condition: str, episodes: int) -> dict:
    with open(ROOT / "results" / name / "metrics.csv", newline="") as f:
        return {(int(r["episode"]), r["behavior"]): r for r in csv.DictReader(f)
                if r["condition"] == condition and r["seed"] == "0"
                and int(r["episode"]) <= episodes}


@pytest.mark.slow
@pytest.mark.parametrize("condition", ["self", "observation"])
@pytest.mark.parametrize("name", ["soccer-quick", "tabletop-quick"])
def test_a_short_trial_reproduces_the_committed_rows(name, condition):
    protocol = load_protocol(ROOT / "protocols" / f"{name}.yaml", [f"episodes={EPISODES}"])
    result = run_trial(protocol, condition, 0)
    expected = committed_rows(name, condition, EPISODES)
    got = {(r["episode"], r["behavior"]): r for r in result.metrics}
    assert sorted(got) == sorted(expected)
    assert {e for e, _ in got} == {0, 15, 30}
    for key, row in got.items():
        assert {c: float(row[c]) for c in COLUMNS} == \
            {c: float(expected[key][c]) for c in COLUMNS}, key
