"""The runner: trials in a process pool, each finished trial written at once, then aggregation.

A results directory holds the resolved ``protocol.yaml``, one file per finished trial under
``trials/`` (with its model under ``models/``), and the tables and figures made from them. A
rerun with the same protocol resumes: finished trials are kept, the rest run.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import fcntl
import json
import os
import platform
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from repro import fileio as storage
from repro.errors import Interrupted, ReproError, StopSignal, Terminated
from repro.pipeline import executors
from repro.pipeline.protocol import Protocol
from repro.pipeline.trial import TrialResult, evaluation_points
from repro.schema import METRIC_COLUMNS, TRACE_COLUMNS, recognizer_columns

# What a run writes at the top of its directory (besides identity.json and protocol.yaml);
# --force into another protocol's directory removes them with the old trials.
OUTPUT_FILES = ("metrics.csv", "traces.csv", "diagnostics.json", "summary.csv", "summary.md",
                "manifest.json", "mechanisms.csv", "mechanisms.md")


@dataclass(frozen=True)
class TrialKey:
    condition: str
    seed: int

    @property
    def stem(self) -> str:
        return f"{self.condition}-seed{self.seed}"


def trial_keys(protocol: Protocol) -> list[TrialKey]:
    """Every trial of ``protocol`` in the order results are written: condition, then seed."""
    return [TrialKey(c, k) for c in protocol.conditions for k in range(protocol.seeds)]


# ---------------------------------------------------------------------------------------------
# The results directory


class ResultsDir:
    """One results directory, held by one writer at a time (an flock, so a lock left by a
    killed run never blocks the next one: the kernel drops it with the process)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.trials = self.path / "trials"
        self.models = self.path / "models"
        self.figures = self.path / "figures"
        self._lock_fd: int | None = None

    def open(self, protocol: Protocol, force: bool) -> None:
        if self.path.exists() and not self.path.is_dir():
            raise ReproError("exists and is not a directory; choose another --out",
                             str(self.path))
        try:
            for d in (self.path, self.trials, self.models, self.figures):
                d.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ReproError(f"cannot create results directory ({exc.strerror})",
                             str(self.path)) from None
        for d in (self.path, self.trials, self.models, self.figures):
            if not os.access(d, os.W_OK | os.X_OK):
                raise ReproError("cannot write here (permission denied); choose another --out",
                                 str(d))
        self._lock()
        try:
            self._claim(protocol, force)
        except BaseException:
            self.close()
            raise

    def _claim(self, protocol: Protocol, force: bool) -> None:
        for d in (self.path, self.trials, self.models, self.figures):
            storage.remove_stale_temporaries(d)
        existing = self.path / "identity.json"
        if existing.exists():
            try:
                old = json.loads(existing.read_text())["identity"]
            except (OSError, ValueError, KeyError, TypeError):
                old = None
            finished = any(self.trials.glob("*.json"))
            # A directory without one finished trial (a run that crashed at once) holds
            # nothing to lose, so the corrected protocol may claim it without --force.
            if old is None and finished:
                # identity.json unreadable: the finished trials still carry their identity
                old = _trials_identity(self.trials)
            if old != protocol.identity() and finished and not force:
                what = _differences(self.path, protocol)
                raise ReproError(f"holds the results of a different protocol ({what}); choose "
                                 "another --out, or pass --force to replace them",
                                 str(self.path))
            if old != protocol.identity():
                self._remove_outputs()
        storage.write_json(existing, {"identity": protocol.identity(), "name": protocol.name})
        storage.atomic_write_text(self.path / "protocol.yaml", protocol.to_yaml())

    def _remove_outputs(self) -> None:
        """Everything the old protocol wrote here: trials, models, figures, tables, reports;
        nothing of it may stand beside the new protocol's results."""
        try:
            for d in (self.trials, self.models, self.figures):
                for p in d.iterdir():
                    if p.is_file() or p.is_symlink():
                        p.unlink()
            for name in OUTPUT_FILES:
                with contextlib.suppress(FileNotFoundError):
                    (self.path / name).unlink()
        except OSError as exc:
            raise ReproError(f"cannot remove the old results ({exc.strerror})",
                             str(self.path)) from None

    def _lock(self) -> None:
        try:
            fd = os.open(self.path / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise ReproError(f"cannot write here ({exc.strerror}); choose another --out",
                             str(self.path)) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ReproError("another repro run is writing this directory; wait for it to "
                             "finish or choose another --out", str(self.path)) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._lock_fd = fd

    def close(self) -> None:
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def trial_file(self, key: TrialKey) -> Path:
        return self.trials / f"{key.stem}.json"

    def is_done(self, key: TrialKey, identity: str) -> bool:
        path = self.trial_file(key)
        if not path.exists() or not (self.models / f"{key.stem}.npz").exists():
            return False
        try:
            return json.loads(path.read_text()).get("identity") == identity
        except (OSError, ValueError):
            return False

    def save_trial(self, key: TrialKey, identity: str, result: TrialResult) -> None:
        # The model first, then the trial file: the trial file's presence means both exist.
        storage.write_npz(self.models / f"{key.stem}.npz", result.models)
        storage.write_json(self.trial_file(key), {
            "identity": identity,
            "condition": key.condition,
            "seed": key.seed,
            "metrics": result.metrics,
            "traces": result.traces,
            "diagnostics": result.diagnostics,
        })

    def load_trial(self, key: TrialKey) -> dict:
        return json.loads(self.trial_file(key).read_text())


def _trials_identity(trials: Path) -> str | None:
    """The identity the finished trial files agree on (None if they are unreadable or differ)."""
    found = set()
    for f in trials.glob("*.json"):
        try:
            found.add(json.loads(f.read_text()).get("identity"))
        except (OSError, ValueError, AttributeError):
            return None
    return found.pop() if len(found) == 1 else None


def _differences(path: Path, protocol: Protocol, limit: int = 6) -> str:
    """The key paths where the stored protocol.yaml and ``protocol`` differ, for the refusal."""
    import yaml

    def flat(data, prefix=()):
        if isinstance(data, dict):
            for k, v in data.items():
                yield from flat(v, (*prefix, str(k)))
        else:
            yield ".".join(prefix), data

    try:
        stored = yaml.safe_load((path / "protocol.yaml").read_text())
    except (OSError, yaml.YAMLError):
        return "its protocol.yaml is unreadable"
    if not isinstance(stored, dict):
        return "its protocol.yaml is unreadable"
    old, new = dict(flat(stored)), dict(flat(protocol.to_data()))
    ignored = {"seeds", "observation.demonstrations"}  # not part of the identity
    keys = [k for k in sorted(old.keys() | new.keys())
            if old.get(k) != new.get(k) and k not in ignored]
    if not keys:
        return "the same keys, another version of repro"
    shown = ", ".join(f"{k}: {_short(old.get(k))} -> {_short(new.get(k))}" for k in keys[:limit])
    return f"differs in {shown}" + (f" and {len(keys) - limit} more" if len(keys) > limit else "")


def _short(value) -> str:
    text = "(absent)" if value is None else json.dumps(value)
    return text if len(text) <= 30 else text[:27] + "..."


# ---------------------------------------------------------------------------------------------
# The whole run


def _git_state() -> dict:
    src = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "-C", str(src), "rev-parse", "HEAD"], capture_output=True,
                                text=True, timeout=10, check=True).stdout.strip()
        dirty = bool(subprocess.run(["git", "-C", str(src), "status", "--porcelain",
                                     "--untracked-files=no"], capture_output=True, text=True,
                                    timeout=10).stdout.strip())
        return {"commit": commit, "dirty": dirty}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def _previous_runs(path: Path, identity: str) -> list[dict]:
    """The ``runs`` of an existing manifest of the same protocol (none if absent or other)."""
    try:
        old = json.loads(path.read_text())
    except (OSError, ValueError):
        return []
    if not isinstance(old, dict) or old.get("identity") != identity:
        return []
    runs = old.get("runs")
    return runs if isinstance(runs, list) else []


def _versions() -> dict:
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in ("repro", "numpy", "pymunk", "pydantic", "matplotlib", "click"):
        with contextlib.suppress(md.PackageNotFoundError):
            out[pkg] = md.version(pkg)
    return out


# While a finished trial is written the stop handler only notes the signal; the stop is raised
# once the files are complete. (Blocking the signal would not do: the kernel hands a
# process-wide signal to any thread not blocking it, and Python runs the handler at once.)
_HOLD = {"depth": 0, "pending": None}


@contextlib.contextmanager
def _signals_held():
    """Defer a stop signal that arrives while a finished trial is written until the files are
    complete (a handler that raised inside the zip writer left a traceback)."""
    _HOLD["depth"] += 1
    try:
        yield
    finally:
        _HOLD["depth"] -= 1
        pending, _HOLD["pending"] = _HOLD["pending"], None
        if _HOLD["depth"] == 0 and pending is not None:
            raise StopSignal(pending)


@contextlib.contextmanager
def _stop_signals():
    """SIGINT and SIGTERM raise ``StopSignal`` in the driver, once: a second signal while the
    finished trials are being saved and the workers stopped is ignored, so cleanup completes."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired = []

    def handler(signum, frame):
        if not fired:
            fired.append(signum)
            if _HOLD["depth"]:
                _HOLD["pending"] = signum
                return
            raise StopSignal(signum)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def run_protocol(
    protocol: Protocol,
    out: Path,
    jobs: int = 1,
    force: bool = False,
    progress: bool = True,
    command: Sequence[str] | None = None,
    plots: bool = True,
    executor: str = "local",
    scheduler: str | None = None,
    log=None,
) -> Path:
    """Run every trial of ``protocol`` into ``out`` (resuming), then write the tables and
    figures. ``executor`` is ``local`` (a process pool of ``jobs``), ``dask`` (the cluster at
    ``scheduler``) or ``dask-local`` (a LocalCluster of ``jobs`` workers). ``log`` gets a line
    when every trial was already finished. Returns ``out``."""
    from tqdm import tqdm

    started = time.time()
    git = _git_state()  # the code that runs is the code at the start
    results = ResultsDir(out)
    results.open(protocol, force)
    identity = protocol.identity()
    try:
        keys = trial_keys(protocol)
        todo = [k for k in keys if not results.is_done(k, identity)]
        per_trial = {c: len(evaluation_points(protocol, c)) for c in protocol.conditions}
        bar = tqdm(total=sum(per_trial[k.condition] for k in todo), unit="eval",
                   desc=f"{protocol.name}: {len(keys) - len(todo)}/{len(keys)} trials done",
                   disable=not progress, dynamic_ncols=True, file=sys.stderr)
        finished = [len(keys) - len(todo)]

        def on_result(key: TrialKey, result: TrialResult) -> None:
            with _signals_held():  # an interrupt lands after the trial is saved, not inside
                results.save_trial(key, identity, result)
            finished[0] += 1
            bar.set_description(f"{protocol.name}: {finished[0]}/{len(keys)} trials done")

        try:
            with _stop_signals():
                if executor == "local":
                    executors.run_local(protocol, todo, jobs, on_result, bar.update)
                else:
                    executors.run_dask(protocol, todo, on_result, bar.update,
                                       scheduler=scheduler if executor == "dask" else None,
                                       jobs=jobs, per_trial=per_trial)
        except KeyboardInterrupt as exc:
            bar.close()
            # the trials this run finished count too: a resumed run's manifest lists it
            _write_manifest(out, protocol, keys, _run_record(
                command, started, finished[0] - (len(keys) - len(todo)), jobs, executor, git,
                stopped="interrupted"))
            term = isinstance(exc, StopSignal) and exc.signum == signal.SIGTERM
            raise (Terminated if term else Interrupted)(
                f"{'terminated (SIGTERM)' if term else 'interrupted'}; {finished[0]} of "
                f"{len(keys)} trials are saved. Run the same command again to resume",
                str(out)) from None
        finally:
            bar.close()
        if not todo and log is not None:
            log(f"nothing to run: all {len(keys)} trials of {protocol.name} are finished in "
                f"{out}/ (figures are redrawn only where missing or their tables changed; "
                f"`repro plot {out}` redraws all)")
        aggregate(results, protocol, keys, plots=plots, only_changed=not todo)
        if todo or not (out / "manifest.json").exists():
            _write_manifest(out, protocol, keys, _run_record(command, started, len(todo), jobs,
                                                             executor, git))
    finally:
        results.close()
    return out


def _run_record(command, started: float, trials_run: int, jobs: int, executor: str, git: dict,
                stopped: str | None = None) -> dict:
    """One invocation of ``repro run`` as the manifest records it."""
    record = {
        "command": list(command) if command is not None else sys.argv,
        "started": _dt.datetime.fromtimestamp(started, _dt.timezone.utc).isoformat(),
        "seconds": round(time.time() - started, 3),
        "trials_run": trials_run,
        "jobs": jobs,
        "executor": executor,
        "host": {"name": platform.node(), "machine": platform.machine(),
                 "cpus": os.cpu_count()},
        "versions": _versions(),
        "git": git,
    }
    if stopped:
        record["stopped"] = stopped
    return record


def _write_manifest(out: Path, protocol: Protocol, keys: Sequence[TrialKey], this_run: dict):
    storage.write_json(out / "manifest.json", {
        "protocol": protocol.name,
        "identity": protocol.identity(),
        "seeds": protocol.seeds,
        "conditions": list(protocol.conditions),
        "trials_total": len(keys),
        **this_run,
        # Every invocation that finished trials here, oldest first, interrupted ones included:
        # a resumed run keeps the record of the runs that computed the trials it kept.
        "runs": [*_previous_runs(out / "manifest.json", protocol.identity()), this_run],
    })


def report(results_dir: Path) -> str:
    """The claims of the paper measured on a results directory, as Markdown, from its CSV
    files and protocol.yaml alone (``repro report``)."""
    from repro.analysis import claims, tables

    path = Path(results_dir)
    rows = tables.read_metrics(path / "metrics.csv")
    traces = tables.read_traces(path / "traces.csv") if (path / "traces.csv").exists() else None
    world = tables.world_name(path) or ""
    threshold = tables.recognition_threshold(path)
    table = claims.claims_table(rows, world, traces, threshold=threshold)
    return claims.claims_markdown(table, title=f"Claims of the paper, measured ({world})")


def aggregate(results: ResultsDir, protocol: Protocol, keys: Sequence[TrialKey],
              plots: bool = True, only_changed: bool = False) -> None:
    """metrics.csv, traces.csv, diagnostics.json, summary.csv, summary.md and figures from
    the trial files, in trial order (so the bytes never depend on completion order). With
    ``only_changed`` the figures are drawn only if a table they read changed or one is missing."""
    from repro.analysis import plots as plotting
    from repro.analysis import tables

    behavior_order = {b: i for i, b in enumerate(protocol.behavior_names())}
    metrics, traces, diagnostics = [], [], {}
    for key in keys:
        data = results.load_trial(key)
        metrics.extend(sorted(data["metrics"],
                              key=lambda r: (r["episode"], behavior_order[r["behavior"]])))
        traces.extend(data["traces"])
        diagnostics[key.stem] = data["diagnostics"]
    path = results.path
    columns = METRIC_COLUMNS + recognizer_columns(protocol.evaluation.recognizers)
    storage.atomic_write_text(path / "metrics.csv", storage.csv_text(columns, metrics))
    storage.atomic_write_text(path / "traces.csv", storage.csv_text(TRACE_COLUMNS, traces))
    storage.write_json(path / "diagnostics.json", diagnostics)
    rows = tables.read_metrics(path / "metrics.csv")
    tables.write_summary_csv(rows, path / "summary.csv")
    storage.atomic_write_text(path / "summary.md", tables.summary_markdown(rows) + "\n" +
                              report(path))
    if not plots:
        return
    stamp = results.figures / FIGURES_STAMP
    digest = _tables_digest(path)
    if only_changed and _figures_current(stamp, digest):
        return
    drawn = plotting.plot_all(path)
    storage.write_json(stamp, {"tables_sha256": digest, "figures": sorted(p.name for p in drawn)})


# What the figures of a results directory were drawn from, so a rerun that changed no table
# redraws none (``figures/.drawn.json``, git-ignored).
FIGURES_STAMP = ".drawn.json"


def _tables_digest(path: Path) -> str:
    import hashlib

    h = hashlib.sha256()
    for name in ("metrics.csv", "traces.csv", "summary.csv", "protocol.yaml"):
        with contextlib.suppress(OSError):
            h.update(name.encode() + b"\0" + (path / name).read_bytes())
    return h.hexdigest()


def _figures_current(stamp: Path, digest: str) -> bool:
    """The figures named in ``stamp`` all exist and were drawn from tables of ``digest``."""
    try:
        data = json.loads(stamp.read_text())
        names = data["figures"]
        return data["tables_sha256"] == digest and all((stamp.parent / n).is_file()
                                                       for n in names)
    except (OSError, ValueError, KeyError, TypeError):
        return False
