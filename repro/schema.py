"""What crosses package boundaries as data: the result tables' columns, the metric names, and the
numerical tolerances every comparison of values uses. One place, so a writer, a reader and a
plot can never disagree."""

from __future__ import annotations

# Values closer than this are equal: ties between actions' Q, and a value that "stayed" for the
# reliability rule. Far below any real value difference (rewards are 0/1, gamma^100 ~ 3e-5) and
# far above float noise of a sweep.
TIE_TOL = 1e-12

# The reliability g is rounded to this many decimals after each update, so that thresholds
# compare exactly (0.5 + 0.1 + 0.1 == 0.7).
RELIABILITY_DECIMALS = 12

# The reliability above which a behavior counts as recognized (recognition.threshold), and the
# default recognition period rate at which a watched trajectory is attributed to a module
# (observation.attribution_cutoff). Every default of either is this one number.
RECOGNITION_THRESHOLD = 0.7

METRICS = ("success_rate", "recognition_performance", "recognition_period_rate")

# metrics.csv: one row per trial, evaluation point and behavior; the contract's columns, which
# every reader requires, come first.
METRIC_COLUMNS = ("condition", "seed", "episode", "own_episodes", "behavior", *METRICS)

# The named answer's accuracy: the share of the test demonstrations of the row's behavior whose
# answer under ``recognition.answer`` is exactly that behavior (a tie or none is wrong). Written
# right after the contract columns; results written before it existed lack it, and their
# readers skip it.
ANSWER_ACCURACY = "recognition_answer_accuracy"

# Every measure a run writes, in the column order of metrics.csv (the recognizer columns of
# ``evaluation.recognizers`` follow them).
MEASURES = (*METRICS, ANSWER_ACCURACY)
RUN_COLUMNS = (*METRIC_COLUMNS, ANSWER_ACCURACY)


def measures_of(row) -> tuple[str, ...]:
    """The measures of ``MEASURES`` that a metric row (or a header's set of names) holds: all
    of them for a run of this version, the paper's three for one written before the answer's
    accuracy was a column."""
    return tuple(m for m in MEASURES if m in row)

# Written per recognizer named in ``evaluation.recognizers`` (columns ``<method>_<measure>``,
# after ``RUN_COLUMNS``): the same two measures as the contract's, and
# ``accuracy``, the share of test demonstrations whose recognized behavior (highest period rate)
# is the one shown, and ``latency``, seconds to the first step where the shown behavior is
# recognized (above the threshold, and no other behavior higher), the demonstration's length
# when it never is.
RECOGNIZER_MEASURES = ("performance", "period_rate", "accuracy", "latency")


def recognizer_columns(methods) -> tuple[str, ...]:
    """The extra metrics.csv columns of recognizers ``methods``, in order."""
    return tuple(f"{m}_{k}" for m in methods for k in RECOGNIZER_MEASURES)


# traces.csv: V' and g of every module along one demonstration of each behavior.
TRACE_COLUMNS = (
    "condition", "seed", "episode", "demo_behavior", "module", "step", "t", "value", "reliability",
)

# summary.csv: aggregates over seeds.
SUMMARY_COLUMNS = ("condition", "behavior", "episode", "metric", "mean", "std", "ci_low",
                   "ci_high", "n")
