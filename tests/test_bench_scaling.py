"""The scaling benchmark's arithmetic, against values worked out by hand, and one real (small)
timed trial."""

from __future__ import annotations

import math

import pytest

from repro.bench import scaling


def test_growth_exponent_recovers_a_power_law():
    # 3 * n**2 at n = 1, 2, 4: slope 2 on log-log axes, whatever the constant
    assert scaling.growth_exponent([1, 2, 4], [3, 12, 48]) == pytest.approx(2.0)
    # sqrt growth from noise-free points at the measured sizes
    sizes = [150, 300, 600]
    assert scaling.growth_exponent(sizes, [math.sqrt(n) for n in sizes]) == pytest.approx(0.5)


def test_predict_by_hand():
    res = {
        "axes": {
            "episodes": {"seconds": [10.0, 20.0, 40.0], "exponent": 1.0},
            "placements": {"seconds": [10.0], "exponent": 1.0},
            "behaviors": {"seconds": [10.0], "exponent": 2.0},
        },
        "study": {"local": {1: 100.0, 2: 62.5}},
    }
    p = scaling.predict(res, episodes=300, placements=126, behaviors=2, seeds=10,
                        conditions=2, workers=4)
    # base 10 s x (300/150) x (126/63) x (2/1)**2 = 160 s per trial
    assert p["trial_s"] == 160.0
    # 20 trials on 4 workers: 5 waves; efficiency 100 / (2 x 62.5) = 0.8 -> 5 x 160 / 0.8 s
    assert p["efficiency"] == 0.8
    assert p["study_min"] == round(5 * 160 / 0.8 / 60, 1)


def test_a_trial_is_timed():
    seconds = scaling.trial_seconds(episodes=2, placements=2, behaviors=1)
    assert 0 < seconds < 60


def test_predict_takes_the_measured_paper_trial_at_the_paper_sizes():
    res = {
        "axes": {
            "episodes": {"sizes": [150], "seconds": [10.0], "exponent": 1.0},
            "placements": {"sizes": [63], "seconds": [10.0], "exponent": 0.0},
            "behaviors": {"sizes": [1], "seconds": [10.0], "exponent": 0.0},
        },
        "study": {"local": {"1": 100.0, "2": 50.0}},  # JSON keys, as a saved result has them
        "study_trials": 4,
        "paper_trial_s": 90.0,
    }
    p = scaling.predict(res)  # the paper's sizes, 100 seeds x 2 conditions on 20 workers
    assert (p["trial_s"], p["trial_from"]) == (90.0, "measured")
    assert p["trial_from_exponents_s"] == 20.0  # 10 s x (300 / 150)
    # 200 trials on 20 workers: 10 waves of 90 s at efficiency 100 / (2 x 50) = 1
    assert p["study_min"] == 15.0
    # other sizes than the paper's: the measured trial does not apply
    q = scaling.predict(res, episodes=600)
    assert (q["trial_s"], q["trial_from"]) == (40.0, "exponents")
    text = scaling.format_scaling(dict(res, base=dict(scaling.BASE)))
    assert "paper-scale trial, measured: 90.0 s" in text and "(measured)" in text
