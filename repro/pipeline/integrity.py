"""What a results directory's files claim to be, checked before anything trusts them.

Two directions, one set of rules:

- on the way in to a run (resume): a trial file ``trials/<condition>-seed<k>.json`` must be a
  JSON object whose ``identity``, ``condition`` and ``seed`` are the protocol's and its name's,
  holding every metric row the protocol implies for that trial, with finite numbers; its model
  ``models/<condition>-seed<k>.npz`` must open and hold the protocol's world and behaviors. A
  file that fails to parse or is incomplete is *damaged* (:class:`Damaged`: the trial is
  recomputed and the user told); a file that parses but belongs to another protocol or another
  trial is *foreign* (``ReproError`` naming it: nothing of it is trusted or deleted).
- on the way out (``repro plot``, ``repro report``): :func:`read_results` reads a directory
  once into :class:`Results`, checking that ``protocol.yaml`` loads, that ``metrics.csv`` holds
  exactly the rows the protocol implies with finite numbers and behaviors of the protocol's
  world, and that ``traces.csv`` is present and of the same trials.

Measures added after a directory was written (``recognition_answer_accuracy``): a
``metrics.csv`` without the column is read without it (its readers summarize and draw the
measures it has), while a trial file without it is damaged, so a resumed run computes it
rather than write a ``metrics.csv`` where some trials lack a column.
"""

from __future__ import annotations

import errno
import hashlib
import json
import math
import os
import re
import zipfile
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from repro.errors import ReproError
from repro.pipeline.protocol import Protocol
from repro.schema import MEASURES, RUN_COLUMNS, TRACE_COLUMNS, measures_of

# The stem of a trial's files: ``<condition>-seed<k>`` (condition names are letters, digits,
# ``_`` and ``-``, so the last ``-seed`` splits it).
TRIAL_STEM = re.compile(r"^(?P<condition>[A-Za-z0-9_-]+)-seed(?P<seed>[0-9]+)$")


class Damaged(Exception):
    """A file that cannot be what it claims (unreadable, cut short, malformed): recompute it.
    ``str()`` says what is wrong, in a few words."""


def os_error(exc: OSError, path: str | os.PathLike, doing: str = "cannot read") -> ReproError:
    """The one line of an OS error on ``path`` (no space, read-only, not a directory, a
    symlink loop): ``PATH: cannot read (Too many levels of symbolic links)``."""
    return ReproError(f"{doing} ({exc.strerror or exc})", str(exc.filename or path))


# ---------------------------------------------------------------------------------------------
# The rows a protocol implies


def implied_metric_keys(protocol: Protocol, condition: str) -> dict[tuple, int]:
    """``{(episode, behavior): own_episodes}`` of every metric row of one trial of
    ``condition`` (the same for every seed)."""
    from repro.pipeline.trial import evaluation_points

    return {(episode, b): own for episode, own in evaluation_points(protocol, condition)
            for b in protocol.behavior_names()}


def _finite_number(value, integer: bool = False) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    if integer:
        return isinstance(value, int)
    return math.isfinite(value)


def check_metric_rows(rows, protocol: Protocol, condition: str, seed: int) -> str | None:
    """What is wrong with one trial's metric rows (None when nothing): each a mapping with the
    columns of ``metrics.csv``, of this condition and seed, finite measures, and together
    exactly the (episode, behavior) pairs the protocol implies."""
    if not isinstance(rows, list):
        return "metrics is not a list of rows"
    expected = implied_metric_keys(protocol, condition)
    seen = set()
    for i, row in enumerate(rows):
        if not isinstance(row, dict):
            return f"metric row {i} is not a row of metrics.csv"
        lacking = [c for c in RUN_COLUMNS if c not in row]
        if lacking:
            # A trial of an earlier version lacks the newest measure: recomputed, not trusted
            return f"metric row {i} lacks {', '.join(lacking)} of metrics.csv"
        if row["condition"] != condition or row["seed"] != seed:
            return f"metric row {i} is of {row['condition']}-seed{row['seed']}"
        if not all(_finite_number(row[c], integer=True) for c in ("episode", "own_episodes")):
            return f"metric row {i}: episode and own_episodes must be integers"
        if not all(_finite_number(row[m]) for m in MEASURES):
            return f"metric row {i}: a measure is not a finite number"
        key = (row["episode"], row["behavior"])
        if expected.get(key) != row["own_episodes"] or key in seen:
            return f"metric row {i} ({key[1]} at episode {key[0]}) is not one the protocol implies"
        seen.add(key)
    if len(seen) != len(expected):
        return f"{len(expected) - len(seen)} of {len(expected)} metric rows are missing"
    return None


# ---------------------------------------------------------------------------------------------
# Trial and model files (the way in)


def load_trial(path: Path, protocol: Protocol, condition: str, seed: int,
               identity: str | None = None) -> dict:
    """The content of trial file ``path`` of ``condition``-seed``seed``, checked.

    Raises ``Damaged`` when it cannot be a complete trial; ``ReproError`` naming the file when
    it is whole but another protocol's (``identity``, default the protocol's) or another
    trial's."""
    identity = identity or protocol.identity()
    try:
        data = json.loads(path.read_bytes())
    except FileNotFoundError:
        raise Damaged("missing") from None
    except OSError as exc:
        if exc.errno in (errno.EISDIR, errno.EACCES):  # the place's fault, not the content's
            raise os_error(exc, path) from None
        raise Damaged(f"unreadable ({exc.strerror})") from None
    except (ValueError, UnicodeDecodeError):
        raise Damaged("not complete JSON") from None
    if not isinstance(data, dict):
        raise Damaged(f"holds {type(data).__name__}, not a trial")
    missing = [k for k in ("identity", "condition", "seed", "metrics", "traces", "diagnostics")
               if k not in data]
    if missing:
        raise Damaged(f"lacks {', '.join(missing)}")
    if data["identity"] != identity:
        raise ReproError(f"a trial of another protocol (identity {data['identity']!r}, this "
                         f"one is {identity!r}); move it away and the trial is recomputed",
                         str(path))
    if (data["condition"], data["seed"]) != (condition, seed):
        raise ReproError(f"holds trial {data['condition']}-seed{data['seed']}, not "
                         f"{condition}-seed{seed} as its name says (a copied file?); move it "
                         "away and the trial is recomputed", str(path))
    fault = check_metric_rows(data["metrics"], protocol, condition, seed)
    if fault is not None:
        raise Damaged(fault)
    traces = data["traces"]
    if not isinstance(traces, list) or not all(
            isinstance(r, dict) and all(c in r for c in TRACE_COLUMNS) for r in traces):
        raise Damaged("traces are not rows of traces.csv")
    return data


def check_model(path: Path, protocol: Protocol, sha256: str | None = None) -> None:
    """``models/<condition>-seed<k>.npz`` opens, holds every array of the protocol's modules,
    records the protocol's world and behaviors over the protocol's variables and bins, and,
    given its trial's ``sha256``, is the very file that trial wrote.

    Raises ``Damaged`` (cut short, empty, not an archive, arrays missing, another file of this
    protocol put in its place) or ``ReproError`` naming the file (a model of another world,
    other behaviors or other bins: another protocol's)."""
    from repro.pipeline.models import load_models

    try:
        if not zipfile.is_zipfile(path):
            raise Damaged("missing" if not path.exists() else "not a complete .npz archive")
        with zipfile.ZipFile(path) as zf:
            bad = zf.testzip()  # every member's checksum: a file cut or overwritten inside
        if bad is not None:
            raise Damaged(f"archive member {bad} is corrupt")
    except (OSError, zipfile.BadZipFile, EOFError, zlib.error) as exc:
        raise Damaged(f"not a complete .npz archive ({exc})") from None
    try:
        world, modules, _ = load_models(path)
    except ReproError as exc:
        raise Damaged(exc.message) from None
    names = tuple(m.name for m in modules)
    if world.name != protocol.world.name or names != tuple(protocol.behavior_names()):
        raise ReproError(f"a model of world {world.name!r} with behaviors {', '.join(names)}; "
                         f"this protocol's world is {protocol.world.name!r} with "
                         f"{', '.join(protocol.behavior_names())}; move it away and the "
                         "trial is recomputed", str(path))
    from repro.pipeline.evaluation import module_layouts
    from repro.worlds import make_world

    for m, lay in zip(modules, module_layouts(protocol, make_world(protocol.world.name,
                                                                   protocol.world.params)),
                      strict=True):
        q, want = m.quantizer, lay.quantizer
        if not (np.array_equal(q.bins, want.bins) and np.array_equal(q.lows, want.lows)
                and np.array_equal(q.highs, want.highs)):
            raise ReproError(f"module {m.name!r} has other bins or ranges than this protocol's "
                             "(a model of another protocol); move it away and the trial is "
                             "recomputed", str(path))
    if sha256 is not None:
        try:
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError as exc:
            raise Damaged(f"unreadable ({exc.strerror})") from None
        if digest != sha256:
            raise Damaged("not the model its trial file wrote (another content)")


def trial_identities(trials: Path) -> dict[str, Path]:
    """``{identity: first file}`` over the trial files under ``trials`` that parse and name
    one (what a directory's own trials say its protocol is, when ``identity.json`` cannot)."""
    found: dict[str, Path] = {}
    if not trials.is_dir():
        return found
    for path in sorted(trials.glob("*.json")):
        if not TRIAL_STEM.match(path.stem):
            continue
        try:
            data = json.loads(path.read_bytes())
        except (OSError, ValueError, UnicodeDecodeError):
            continue
        if isinstance(data, dict) and isinstance(data.get("identity"), str):
            found.setdefault(data["identity"], path)
    return found


# ---------------------------------------------------------------------------------------------
# A whole results directory (the way out)


@dataclass(frozen=True)
class Results:
    """One results directory read once and checked: its resolved protocol, its metric rows
    (typed, as :func:`repro.analysis.tables.read_metrics` gives them), its trace rows and,
    when read from disk, its ``path`` (where its models lie)."""

    protocol: Protocol
    metrics: list[dict]
    traces: list[dict]
    path: Path | None = None

    @property
    def world(self) -> str:
        return self.protocol.world.name

    @property
    def threshold(self) -> float:
        """The recognition threshold the protocol ran with."""
        return self.protocol.recognition.threshold


def check_results(protocol: Protocol, metrics: Sequence[dict], traces: Sequence[dict],
                  where: str, lines: Sequence[int] | None = None) -> None:
    """Rows against the protocol that made them: every implied metric row there once, no row
    it does not imply, every measure finite, every trial with traces. ``ReproError`` naming
    ``where`` (the directory) and, with ``lines``, the line of ``metrics.csv`` at fault."""
    metrics_file = f"{where}/metrics.csv"
    behaviors = protocol.behavior_names()
    expected: dict[tuple, int] = {}
    for c in protocol.conditions:
        for k in range(protocol.seeds):
            for (episode, b), own in implied_metric_keys(protocol, c).items():
                expected[(c, k, episode, b)] = own
    for i, row in enumerate(metrics):
        place = f"{metrics_file}:{lines[i]}" if lines else metrics_file
        if row["behavior"] not in behaviors:
            raise ReproError(f"behavior {row['behavior']!r} is not one of protocol.yaml "
                             f"(world {protocol.world.name}: {', '.join(behaviors)}); the "
                             "rows and the protocol are of different runs", place)
        for m in measures_of(row):
            if not math.isfinite(row[m]):
                raise ReproError(f"{m}: {row[m]!r} is not a finite number (repro writes "
                                 "none); the file was edited or damaged", place)
        key = (row["condition"], row["seed"], row["episode"], row["behavior"])
        if expected.get(key) != row["own_episodes"]:
            raise ReproError(f"a row protocol.yaml does not imply ({row['condition']}, seed "
                             f"{row['seed']}, episode {row['episode']}, own_episodes "
                             f"{row['own_episodes']}, {row['behavior']})", place)
    have = {(r["condition"], r["seed"], r["episode"], r["behavior"]) for r in metrics}
    missing = [k for k in expected if k not in have]
    if missing:
        c, k, episode, b = missing[0]
        raise ReproError(f"{len(missing)} of the {len(expected)} rows protocol.yaml implies are "
                         f"missing (first: {c}, seed {k}, episode {episode}, {b}); the file is "
                         "cut short or the run unfinished: rerun `repro run` into this "
                         "directory", metrics_file)
    trials = {(c, k) for c in protocol.conditions for k in range(protocol.seeds)}
    traced = set()
    for r in traces:
        if (r["condition"], r["seed"]) not in trials or r["demo_behavior"] not in behaviors \
                or r["module"] not in behaviors:
            raise ReproError(f"a row of {r['condition']}-seed{r['seed']} ({r['demo_behavior']}"
                             f", {r['module']}) not of protocol.yaml's trials and behaviors",
                             f"{where}/traces.csv")
        if not all(math.isfinite(r[c]) for c in ("t", "value", "reliability")):
            raise ReproError("a value is not a finite number (repro writes none)",
                             f"{where}/traces.csv")
        traced.add((r["condition"], r["seed"]))
    untraced = sorted(trials - traced)
    if untraced:
        c, k = untraced[0]
        raise ReproError(f"no traces of {len(untraced)} of the {len(trials)} trials (first: "
                         f"{c}-seed{k}); the file is cut short", f"{where}/traces.csv")


def read_results(results_dir: str | os.PathLike) -> Results:
    """Read a results directory once, checked (see :func:`check_results`). Raises
    ``ReproError`` with one line naming the file and what is missing or wrong."""
    from repro.analysis.tables import read_metrics, read_traces
    from repro.pipeline.protocol import load_protocol

    path = Path(results_dir)
    try:
        os.stat(path)  # a symlink loop or a file in the path says so, not "no such directory"
    except FileNotFoundError:
        pass
    except OSError as exc:
        raise os_error(exc, path) from None
    needs = {"metrics.csv": "the rows",
             "protocol.yaml": "the resolved protocol, which says what the rows must be",
             "traces.csv": "the traces of claim C4 and the trace figures"}
    try:
        if not path.is_dir():
            raise ReproError("no such results directory" if not path.exists() else
                             "not a directory", str(path))
        absent = [name for name in needs if not (path / name).is_file()]
    except OSError as exc:
        raise os_error(exc, path) from None
    if "metrics.csv" in absent:
        raise ReproError("no metrics.csv here (not a results directory)", str(path))
    lines: list[int] = []
    metrics = read_metrics(path / "metrics.csv", lines=lines)
    if not metrics:
        raise ReproError("has only its header: no finished trial to plot or report",
                         f"{path / 'metrics.csv'}:1")
    if absent:
        raise ReproError(f"no {absent[0]} here ({needs[absent[0]]}); not a complete results "
                         "directory", str(path))
    protocol = load_protocol(path / "protocol.yaml")
    traces = read_traces(path / "traces.csv")
    check_results(protocol, metrics, traces, str(path), lines)
    return Results(protocol, metrics, traces, path)


def nested_run(path: Path) -> Path | None:
    """A results directory (one holding ``identity.json``) that ``path`` lies inside, or one
    inside ``path`` (at most three levels down, not through symlinks); None when neither."""
    resolved = path.resolve()
    for parent in resolved.parents:
        if (parent / "identity.json").is_file():
            return parent
    if resolved.is_dir():
        for root, dirs, files in os.walk(resolved):
            here = Path(root)
            if here != resolved and "identity.json" in files:
                return here
            depth = len(here.relative_to(resolved).parts)
            dirs[:] = [] if depth >= 3 else [d for d in dirs if not (here / d).is_symlink()]
    return None

