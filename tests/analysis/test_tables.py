"""Reading metrics.csv and writing summary.csv / summary.md, on files checked by hand."""

import os

import pytest

from repro.analysis.tables import (
    default_episodes,
    read_metrics,
    read_traces,
    summary_markdown,
    summary_rows,
    write_summary_csv,
)
from repro.errors import ReproError
from repro.fileio import atomic_write_text

HEADER = ("condition,seed,episode,own_episodes,behavior,success_rate,recognition_performance,"
          "recognition_period_rate")

# Two seeds of one condition, two evaluation points, two behaviors.
METRICS = "\n".join([
    HEADER,
    "self,0,0,0,pass,0.0,1.0,0.1",
    "self,0,0,0,shoot,0.2,2.0,0.2",
    "self,0,15,15,pass,0.4,3.0,0.5",
    "self,0,15,15,shoot,0.6,2.0,0.3",
    "self,1,0,0,pass,0.5,1.0,0.3",
    "self,1,0,0,shoot,0.2,4.0,0.4",
    "self,1,15,15,pass,0.8,5.0,0.7",
    "self,1,15,15,shoot,0.6,2.0,0.5",
]) + "\n"


def write(tmp_path, text, name="metrics.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_read_metrics_types(tmp_path):
    rows = read_metrics(write(tmp_path, METRICS))
    assert len(rows) == 8
    assert rows[2] == {"condition": "self", "seed": 0, "episode": 15, "own_episodes": 15,
                       "behavior": "pass", "success_rate": 0.4,
                       "recognition_performance": 3.0, "recognition_period_rate": 0.5}


def test_read_metrics_rejects_a_wrong_header(tmp_path):
    path = write(tmp_path, METRICS.replace("own_episodes,", "own,", 1))
    with pytest.raises(ReproError) as error:
        read_metrics(path)
    assert str(error.value).startswith(f"{path}:1: ")
    assert error.value.where == f"{path}:1"


@pytest.mark.parametrize("bad, line, word", [
    ("self,1,0,0,pass,zero,1.0,0.3", 6, "success_rate"),
    ("self,1,0.5,0,pass,0.5,1.0,0.3", 6, "episode"),
    ("self,1,0,0,pass,0.5,1.0", 6, "fields"),
    ("self,0,0,0,pass,0.5,1.0,0.3", 6, "duplicate"),
])
def test_read_metrics_names_the_bad_line(tmp_path, bad, line, word):
    path = write(tmp_path, METRICS.replace("self,1,0,0,pass,0.5,1.0,0.3", bad))
    with pytest.raises(ReproError) as error:
        read_metrics(path)
    assert error.value.where == f"{path}:{line}"
    assert word in str(error.value)


def test_read_metrics_missing_file(tmp_path):
    with pytest.raises(ReproError, match="cannot read"):
        read_metrics(tmp_path / "nothing.csv")


def test_summary_csv_by_hand(tmp_path):
    out = tmp_path / "summary.csv"
    write_summary_csv(read_metrics(write(tmp_path, METRICS)), out)
    lines = out.read_text().splitlines()
    assert lines[0] == "condition,behavior,episode,metric,mean,std,ci_low,ci_high,n"
    # behaviors in order of first appearance (pass before shoot), then episode, then metric
    assert [line.split(",")[1:4] for line in lines[1:4]] == [
        ["pass", "0", "success_rate"], ["pass", "0", "recognition_performance"],
        ["pass", "0", "recognition_period_rate"]]
    assert len(lines) == 1 + 2 * 2 * 3
    by_key = {tuple(line.split(",")[1:4]): line.split(",")[4:] for line in lines[1:]}
    # pass, episode 0: success 0.0 and 0.5 -> mean 0.25, std sqrt(2 * 0.25**2) = 0.353553;
    # two values: resampled means 0, 0.25, 0.5 -> interval [0, 0.5]
    assert by_key[("pass", "0", "success_rate")] == ["0.25", "0.353553", "0", "0.5", "2"]
    # pass, episode 15: performance 3 and 5 -> mean 4, std sqrt(2) = 1.41421
    assert by_key[("pass", "15", "recognition_performance")] == ["4", "1.41421", "3", "5", "2"]
    # shoot, episode 15: success 0.6 twice -> std 0, interval the constant
    assert by_key[("shoot", "15", "success_rate")] == ["0.6", "0", "0.6", "0.6", "2"]


def test_summary_csv_is_byte_stable(tmp_path):
    rows = read_metrics(write(tmp_path, METRICS))
    first, second, shuffled = (tmp_path / n for n in ("a.csv", "b.csv", "c.csv"))
    write_summary_csv(rows, first)
    write_summary_csv(rows, second)
    assert first.read_bytes() == second.read_bytes()
    # seeds listed in another order (behavior order kept) give the same bytes
    reordered = sorted(rows, key=lambda r: (-r["seed"], r["episode"]))
    write_summary_csv(reordered, shuffled)
    assert first.read_bytes() == shuffled.read_bytes()


def test_summary_rows_carry_own_episodes_and_single_seed(tmp_path):
    rows = read_metrics(write(tmp_path, METRICS))
    one_seed = [r for r in rows if r["seed"] == 1]
    summary = summary_rows(one_seed)
    first = summary[0]
    assert (first["behavior"], first["episode"], first["metric"]) == ("pass", 0, "success_rate")
    assert first["mean"] == 0.5 and first["std"] == 0.0 and first["n"] == 1
    assert first["ci_low"] == first["ci_high"] == 0.5
    assert summary[-1]["own_episodes"] == 15.0


def test_default_episodes():
    assert default_episodes([0, 15, 30, 45, 60]) == [0, 30, 60]
    assert default_episodes([0, 15]) == [0, 15]
    assert default_episodes([30, 0, 30]) == [0, 30]


def test_summary_markdown(tmp_path):
    rows = read_metrics(write(tmp_path, METRICS))
    text = summary_markdown(rows, episodes=[15])
    assert "## success rate" in text and "## recognition performance [s]" in text
    assert "| behavior | episode | self |" in text
    # pass at 15: success 0.4, 0.8 -> mean 0.6, std 0.28284
    assert "| pass | 15 | 0.6 ± 0.283 [0.4, 0.8] (n=2) |" in text
    assert "| pass | 0 |" not in text


def test_read_traces(tmp_path):
    path = write(tmp_path, "condition,seed,episode,demo_behavior,module,step,t,value,reliability\n"
                           "observation,0,300,pass,pass,0,0.0,0.1,0.5\n", "traces.csv")
    assert read_traces(path) == [{"condition": "observation", "seed": 0, "episode": 300,
                                  "demo_behavior": "pass", "module": "pass", "step": 0,
                                  "t": 0.0, "value": 0.1, "reliability": 0.5}]


def test_atomic_write_leaves_only_the_file(tmp_path):
    target = tmp_path / "out.md"
    atomic_write_text(target, "a\r\nb\n")
    atomic_write_text(target, "c\n")
    assert os.listdir(tmp_path) == ["out.md"]
    assert target.read_bytes() == b"c\n"
    assert target.stat().st_mode & 0o400


def _with_answer_column(text: str, values) -> str:
    """METRICS with recognition_answer_accuracy appended, one value per row."""
    lines = text.splitlines()
    return "\n".join([lines[0] + ",recognition_answer_accuracy",
                      *(f"{line},{v}" for line, v in zip(lines[1:], values, strict=True))]) + "\n"


def test_the_answer_accuracy_is_summarized_where_the_rows_have_it(tmp_path):
    old = read_metrics(write(tmp_path, METRICS))
    assert "recognition_answer_accuracy" not in old[0]
    assert {r["metric"] for r in summary_rows(old)} == {
        "success_rate", "recognition_performance", "recognition_period_rate"}
    assert "named-answer accuracy" not in summary_markdown(old)
    new = read_metrics(write(tmp_path, _with_answer_column(
        METRICS, ["0.0", "0.5", "1.0", "0.5", "0.0", "0.0", "0.5", "1.0"]), "new.csv"))
    assert new[2]["recognition_answer_accuracy"] == 1.0
    summary = summary_rows(new)
    # metric order: the column order of metrics.csv, the new measure last
    assert [r["metric"] for r in summary[:4]] == [
        "success_rate", "recognition_performance", "recognition_period_rate",
        "recognition_answer_accuracy"]
    # pass at 15: 1.0 and 0.5 -> mean 0.75
    text = summary_markdown(new, episodes=[15])
    assert "## named-answer accuracy" in text
    assert "| pass | 15 | 0.75 ± 0.354 [0.5, 1] (n=2) |" in text
    out = tmp_path / "summary.csv"
    write_summary_csv(new, out)
    assert "self,pass,15,recognition_answer_accuracy,0.75,0.353553,0.5,1,2" in out.read_text()
