"""Reading the runner's CSV files and writing ``summary.csv`` / ``summary.md``
(docs/method.md#metrics).

Rows are plain dicts with typed values. Three kinds flow through this module:

- metric rows (``metrics.csv``): ``condition, seed, episode, own_episodes, behavior`` and the
  measures of docs/method.md#metrics (the paper's three and the named answer's accuracy, which
  a directory written before that column existed lacks), one row per condition x seed x
  evaluation point x behavior;
- trace rows (``traces.csv``): each module's value V' and reliability g at every step of one
  demonstration per behavior;
- summary rows (:func:`summary_rows`): one per condition x behavior x evaluation point x measure,
  aggregated over seeds (mean, std, 95% bootstrap interval, n).

Ordering of summary rows: condition (sorted by name), behavior (order of first appearance in the
metrics), episode (ascending), metric (the column order of ``metrics.csv``). Floats in
``summary.csv`` are written with ``format(x, ".6g")`` (negative zero as ``0``, missing as ``nan``).
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from repro.analysis.stats import rng_for, summarize
from repro.errors import ReproError
from repro.fileio import atomic_write_text
from repro.schema import (
    ANSWER_ACCURACY,
    MEASURES,
    METRIC_COLUMNS,
    METRICS,
    RECOGNITION_THRESHOLD,
    SUMMARY_COLUMNS,
    TRACE_COLUMNS,
    measures_of,
)

#: Human names of the measures, with units, for tables and axis labels.
METRIC_LABELS = {
    "success_rate": "success rate",
    "recognition_performance": "recognition performance [s]",
    "recognition_period_rate": "recognition period rate",
    ANSWER_ACCURACY: "named-answer accuracy",
}

_METRICS_TYPES = {"seed": int, "episode": int, "own_episodes": int,
                  **{m: float for m in MEASURES}}
_TRACES_TYPES = {"seed": int, "episode": int, "step": int, "t": float, "value": float,
                 "reliability": float}


def _parse_int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        x = float(text)  # "15.0" from a writer that made every number a float
        if not x.is_integer():
            raise
        return int(x)


def _read_table(path, columns: Sequence[str], types: dict, key: Sequence[str],
                lines: list[int] | None = None) -> list[dict]:
    """Rows of a CSV whose header starts with ``columns`` (more columns may follow, kept as text).
    ``lines``, when given, receives each row's line number in the file.

    Raises ``ReproError(where="PATH:LINE")`` on a missing file, a wrong header, a short row, a
    value that is not a number where one is needed, or two rows with the same ``key`` fields.
    """
    path = Path(path)
    try:
        handle = open(path, newline="", encoding="utf-8-sig")  # a spreadsheet BOM is fine
    except OSError as error:
        raise ReproError(f"cannot read ({error.strerror or error})", where=str(path)) from None
    rows: list[dict] = []
    seen: dict[tuple, int] = {}
    with handle:
        reader = csv.reader(handle)
        try:
            header = next(reader, None)
            if header is None:
                raise ReproError("empty file, expected header " + ",".join(columns),
                                 where=f"{path}:1")
            header = [h.strip() for h in header]
            if tuple(header[: len(columns)]) != tuple(columns):
                raise ReproError(
                    f"header is {','.join(header)!r}, expected it to start with "
                    f"{','.join(columns)!r}",
                    where=f"{path}:1",
                )
            for record in reader:
                line = reader.line_num
                if not record or all(not field.strip() for field in record):
                    continue
                if len(record) != len(header):
                    raise ReproError(
                        f"{len(record)} fields, the header has {len(header)}",
                        where=f"{path}:{line}",
                    )
                row: dict = {}
                for name, text in zip(header, record, strict=True):
                    text = text.strip()
                    parse = types.get(name)
                    if parse is None:
                        row[name] = text
                        continue
                    try:
                        row[name] = _parse_int(text) if parse is int else float(text)
                    except ValueError:
                        kind = "an integer" if parse is int else "a number"
                        raise ReproError(f"{name}: {text!r} is not {kind}",
                                         where=f"{path}:{line}") from None
                ident = tuple(row[k] for k in key)
                if ident in seen:
                    raise ReproError(
                        f"duplicate row for {dict(zip(key, ident, strict=True))} "
                        f"(first at line {seen[ident]})",
                        where=f"{path}:{line}",
                    )
                seen[ident] = line
                rows.append(row)
                if lines is not None:
                    lines.append(line)
        except csv.Error as error:
            raise ReproError(f"malformed CSV: {error}", where=f"{path}:{reader.line_num}") from None
        except UnicodeDecodeError:
            raise ReproError("not UTF-8 text", where=str(path)) from None
        except OSError as error:  # a read fault mid-file (EIO, a file on a vanished mount)
            raise ReproError(f"cannot read ({error.strerror or error})", where=str(path)) from None
    return rows


def read_metrics(path: str | os.PathLike, lines: list[int] | None = None) -> list[dict]:
    """The rows of a ``metrics.csv``, typed (seed, episode, own_episodes int; measures float);
    ``lines``, when given, receives each row's line number.

    Raises ``ReproError(message, where="PATH:LINE")`` on a malformed file.
    """
    return _read_table(path, METRIC_COLUMNS, _METRICS_TYPES,
                       key=("condition", "seed", "episode", "behavior"), lines=lines)


def read_traces(path: str | os.PathLike) -> list[dict]:
    """The rows of a ``traces.csv``, typed (seed, episode, step int; t, value, reliability float).

    Raises ``ReproError(message, where="PATH:LINE")`` on a malformed file.
    """
    return _read_table(path, TRACE_COLUMNS, _TRACES_TYPES,
                       key=("condition", "seed", "episode", "demo_behavior", "module", "step"))


def ordered_unique(values: Iterable) -> list:
    """The distinct values in order of first appearance."""
    return list(dict.fromkeys(values))


def behaviors_of(rows: Iterable[dict]) -> list[str]:
    """The behaviors of metric or summary rows, in order of first appearance."""
    return ordered_unique(r["behavior"] for r in rows)


def conditions_of(rows: Iterable[dict]) -> list[str]:
    """The conditions of metric or summary rows, sorted by name."""
    return sorted({r["condition"] for r in rows})


def is_summary(rows: Sequence[dict]) -> bool:
    """Whether ``rows`` are summary rows (have ``metric`` and ``mean``) rather than metric rows."""
    return bool(rows) and "metric" in rows[0] and "mean" in rows[0]


def summary_rows(metric_rows: Sequence[dict], metrics: Sequence[str] | None = None
                 ) -> list[dict]:
    """Aggregate metric rows over seeds: one row per condition x behavior x episode x metric.

    ``metrics`` defaults to the measures the rows hold (``repro.schema.measures_of``): the
    four a run writes, or the paper's three of a directory written before the answer's
    accuracy was a column.

    Each row holds ``condition, behavior, episode, metric, mean, std, ci_low, ci_high, n`` (see
    :func:`repro.analysis.stats.summarize`) and ``own_episodes``, the mean over seeds of the own
    learning episodes at that point (the same for every seed of a protocol). The bootstrap
    generator of a group is seeded from the key ``"summary|condition|behavior|episode|metric"``
    and takes the values in seed order, so the result does not depend on the input row order.
    """
    if is_summary(metric_rows):
        return list(metric_rows)
    if metrics is None:
        metrics = measures_of(metric_rows[0]) if metric_rows else METRICS
    groups: dict[tuple, list[dict]] = {}
    for row in metric_rows:
        groups.setdefault((row["condition"], row["behavior"], row["episode"]), []).append(row)
    order = {b: i for i, b in enumerate(behaviors_of(metric_rows))}
    out = []
    for condition, behavior, episode in sorted(groups, key=lambda k: (k[0], order[k[1]], k[2])):
        group = sorted(groups[(condition, behavior, episode)], key=lambda r: r["seed"])
        own = float(np.mean([r["own_episodes"] for r in group]))
        for metric in metrics:
            values = np.array([r[metric] for r in group], dtype=float)
            key = f"summary|{condition}|{behavior}|{episode}|{metric}"
            stats = summarize(values, rng_for(key))
            out.append({"condition": condition, "behavior": behavior, "episode": episode,
                        "own_episodes": own, "metric": metric, **stats})
    return out


def format_float(x: float) -> str:
    """The one float format of ``summary.csv``: ``format(x, ".6g")``; -0 as 0, nan as ``nan``."""
    x = float(x)
    if math.isnan(x):
        return "nan"
    return format(x + 0.0, ".6g")


def summary_csv_text(rows: Sequence[dict]) -> str:
    """The text of ``summary.csv`` for metric rows (or ready summary rows), ``\\n`` line ends."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(SUMMARY_COLUMNS)
    for r in summary_rows(rows):
        writer.writerow([r["condition"], r["behavior"], r["episode"], r["metric"],
                         *(format_float(r[k]) for k in ("mean", "std", "ci_low", "ci_high")),
                         int(r["n"])])
    return buffer.getvalue()


def write_summary_csv(rows: Sequence[dict], path: str | os.PathLike) -> Path:
    """Write ``summary.csv`` for metric rows (or ready summary rows), atomically.

    Header: ``condition,behavior,episode,metric,mean,std,ci_low,ci_high,n``. Returns the path.
    """
    return atomic_write_text(path, summary_csv_text(rows))


def default_episodes(episodes: Sequence[int]) -> list[int]:
    """First, middle (index k // 2) and last of the sorted distinct evaluation points."""
    points = sorted(set(episodes))
    if not points:
        return []
    return ordered_unique([points[0], points[len(points) // 2], points[-1]])


def _cell(stats: dict | None) -> str:
    if stats is None or stats["n"] == 0:
        return "—"
    return (f"{stats['mean']:.3g} ± {stats['std']:.3g} "
            f"[{stats['ci_low']:.3g}, {stats['ci_high']:.3g}] (n={int(stats['n'])})")


def summary_markdown(rows: Sequence[dict], episodes: Sequence[int] | None = None,
                     title: str | None = None) -> str:
    """Markdown tables of the measures at chosen evaluation points.

    rows: metric rows (or ready summary rows). One table per measure; a row per behavior x
    episode; a column per condition holding ``mean ± std [95% CI] (n=..)`` over seeds.
    ``episodes`` defaults to :func:`default_episodes` (first, middle, last evaluation points).
    """
    summary = summary_rows(rows)
    conditions = conditions_of(summary)
    behaviors = behaviors_of(summary)
    if episodes is None:
        episodes = default_episodes([r["episode"] for r in summary])
    index = {(r["condition"], r["behavior"], r["episode"], r["metric"]): r for r in summary}
    lines = [f"# {title}" if title else "# Summary over seeds", ""]
    lines.append("Each cell: mean ± standard deviation over seeds, [95% percentile bootstrap "
                 "interval of the mean], (n seeds). Episodes count observation and learning "
                 "episodes together.")
    metrics = ordered_unique(r["metric"] for r in summary)
    for metric in metrics:
        lines += ["", f"## {METRIC_LABELS.get(metric, metric)}", ""]
        lines.append("| behavior | episode | " + " | ".join(conditions) + " |")
        lines.append("|---|---:|" + "---|" * len(conditions))
        for behavior in behaviors:
            for episode in episodes:
                cells = [_cell(index.get((c, behavior, episode, metric))) for c in conditions]
                lines.append(f"| {behavior} | {episode} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def results_protocol(results_dir: str | os.PathLike):
    """The resolved protocol of ``results_dir/protocol.yaml`` through the pipeline's loader (the
    one reader of protocols), or None when the directory has none. ``ReproError`` naming the
    file and line when it does not load."""
    from repro.pipeline.protocol import load_protocol

    path = Path(results_dir) / "protocol.yaml"
    if not path.is_file():
        return None
    return load_protocol(path)


def world_name(results_dir: str | os.PathLike) -> str | None:
    """The world of ``results_dir/protocol.yaml``, or None when there is no protocol file."""
    protocol = results_protocol(results_dir)
    return protocol.world.name if protocol is not None else None


def recognition_threshold(results_dir: str | os.PathLike,
                          default: float = RECOGNITION_THRESHOLD) -> float:
    """``recognition.threshold`` of ``results_dir/protocol.yaml``; ``default`` without one."""
    protocol = results_protocol(results_dir)
    return protocol.recognition.threshold if protocol is not None else default
