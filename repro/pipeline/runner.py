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
from repro.pipeline import executors, integrity
from repro.pipeline.protocol import Protocol
from repro.pipeline.stops import signals_held, stop_signals
from repro.pipeline.trial import TrialResult, evaluation_points
from repro.schema import RUN_COLUMNS, TRACE_COLUMNS, recognizer_columns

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
    killed run never blocks the next one: the kernel drops it with the process).

    What the directory holds is trusted only after :mod:`repro.pipeline.integrity` checked it:
    its protocol is read from its own trial files (``identity.json`` is the fallback when it
    has none), a damaged trial or model is recomputed (and the user told), a foreign one is
    refused naming it."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.trials = self.path / "trials"
        self.models = self.path / "models"
        self.figures = self.path / "figures"
        self._lock_fd: int | None = None

    def open(self, protocol: Protocol, force: bool, keys: Sequence[TrialKey] = (),
             notice=None) -> list[TrialKey]:
        """Claim the directory for ``protocol`` and return the ``keys`` still to run (missing,
        damaged, or with ``force`` foreign); ``notice(line)`` hears of every trial recomputed
        because its files were damaged. ``ReproError`` before anything is written when the
        place cannot hold this run."""
        notice = notice or _stderr_notice
        self._check_place()
        try:
            for d in (self.path, self.trials, self.models, self.figures):
                d.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ReproError(f"cannot create results directory ({exc.strerror})",
                             str(exc.filename or self.path)) from None
        for d in (self.path, self.trials, self.models, self.figures):
            if not d.is_dir():
                raise ReproError("exists and is not a directory; a run writes a folder here",
                                 str(d))
            if not os.access(d, os.W_OK | os.X_OK):
                raise ReproError("cannot write here (permission denied); choose another --out",
                                 str(d))
        self._lock()
        try:
            self._claim(protocol, force, notice)
            todo = self._survey(protocol, keys, force, notice)
            storage.write_json(self.path / "identity.json",
                               {"identity": protocol.identity(), "name": protocol.name})
            storage.atomic_write_text(self.path / "protocol.yaml", protocol.to_yaml())
        except BaseException:
            self.close()
            raise
        return todo

    def _check_place(self) -> None:
        """The path names a directory or nothing, through no dangling or looping symlink, and
        lies neither inside another run's directory nor around one."""
        try:
            os.stat(self.path)
        except FileNotFoundError:
            if os.path.islink(self.path):
                raise ReproError("a symbolic link to nothing (dangling); choose another --out",
                                 str(self.path)) from None
        except OSError as exc:
            raise integrity.os_error(exc, self.path, "cannot use as results directory") from None
        if self.path.exists() and not self.path.is_dir():
            raise ReproError("exists and is not a directory; choose another --out",
                             str(self.path))
        try:
            other = integrity.nested_run(self.path)
        except OSError as exc:
            raise integrity.os_error(exc, self.path, "cannot use as results directory") from None
        if other is not None:
            inside = other in self.path.resolve().parents
            raise ReproError(
                f"lies inside the results directory {other} of another run; choose an --out "
                "outside it" if inside else
                f"holds the results directory {other} of another run, whose files a run here "
                "would mix with or remove; move it out or choose another --out",
                str(self.path))

    def _recorded_identity(self) -> tuple[str | None, str]:
        """(identity named by identity.json, or None; what is wrong with the file if so)."""
        path = self.path / "identity.json"
        try:
            identity = json.loads(path.read_bytes())["identity"]
        except FileNotFoundError:
            return None, "missing"
        except (OSError, ValueError, KeyError, TypeError):
            return None, "unreadable"
        if not isinstance(identity, str):
            return None, "unreadable"
        return identity, ""

    def _claim(self, protocol: Protocol, force: bool, notice) -> None:
        """Whose directory this is, by its trial files first (each names its protocol), by
        identity.json where there is none; another protocol's is refused without ``force``."""
        for d in (self.path, self.trials, self.models, self.figures):
            storage.remove_stale_temporaries(d)
        identity = protocol.identity()
        recorded, fault = self._recorded_identity()
        found = integrity.trial_identities(self.trials)
        foreign = {i: p for i, p in found.items() if i != identity}
        if found and identity not in found:
            # Every trial here is another protocol's: the directory is that protocol's.
            if not force:
                raise ReproError(
                    "holds the results of a different protocol "
                    f"({_differences(self.path, protocol)}), as its trial files say (e.g. "
                    f"{next(iter(foreign.values())).name}); choose another --out or pass "
                    "--force to replace them", str(self.path))
            self._remove_outputs()
        elif foreign:
            # Some trials are this protocol's, some another's: _survey names the foreign ones.
            pass
        elif found and recorded != identity:
            notice(f"{self.path / 'identity.json'}: {fault or 'names another protocol'}, but "
                   "the trial files here are of this protocol; they are kept")
        elif not found and (recorded not in (None, identity) or fault == "unreadable"):
            # Another protocol claimed the directory but finished no trial: nothing to lose.
            self._remove_outputs()

    def _survey(self, protocol: Protocol, keys: Sequence[TrialKey], force: bool,
                notice) -> list[TrialKey]:
        todo = []
        for key in keys:
            trial, model = self.trial_file(key), self.model_file(key)
            if not trial.exists():
                todo.append(key)  # unfinished (a model without its trial file is one too)
                continue
            try:
                data = integrity.load_trial(trial, protocol, key.condition, key.seed)
                try:
                    integrity.check_model(model, protocol, data.get("model_sha256"))
                except integrity.Damaged as exc:
                    raise integrity.Damaged(f"{model}: {exc}") from None
            except integrity.Damaged as exc:
                where = str(exc) if str(exc).startswith(str(model)) else f"{trial}: {exc}"
                notice(f"{where}; damaged, so trial {key.stem} is computed again")
                todo.append(key)
            except ReproError as exc:
                if not force:
                    raise
                notice(f"{exc}; replaced (--force)")
                todo.append(key)
        return todo

    def _remove_outputs(self) -> None:
        """What the replaced run wrote here, and only that: its trial and model files, its
        figures, its tables and reports."""
        patterns = ((self.trials, ".json"), (self.models, ".npz"))
        try:
            for d, suffix in patterns:
                for p in d.iterdir():
                    if p.suffix == suffix and integrity.TRIAL_STEM.match(p.stem) and (
                            p.is_file() or p.is_symlink()):
                        p.unlink()
            for p in self.figures.iterdir():
                if p.suffix in (".png", ".pdf") and (p.is_file() or p.is_symlink()):
                    p.unlink()
            for name in OUTPUT_FILES:
                with contextlib.suppress(FileNotFoundError):
                    (self.path / name).unlink()
        except OSError as exc:
            raise ReproError(f"cannot remove the old results ({exc.strerror})",
                             str(exc.filename or self.path)) from None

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
        self._lock_fd = fd
        try:
            # The pid is for a person looking; the flock is the lock.
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError as exc:
            self.close()
            raise ReproError(f"cannot write here ({exc.strerror}); choose another --out",
                             str(self.path / ".lock")) from None

    def close(self) -> None:
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def trial_file(self, key: TrialKey) -> Path:
        return self.trials / f"{key.stem}.json"

    def model_file(self, key: TrialKey) -> Path:
        return self.models / f"{key.stem}.npz"

    def save_trial(self, key: TrialKey, identity: str, result: TrialResult) -> None:
        # The model first, then the trial file: the trial file's presence means both exist.
        digest = storage.write_npz(self.model_file(key), result.models)
        storage.write_json(self.trial_file(key), {
            "identity": identity,
            "condition": key.condition,
            "seed": key.seed,
            "model_sha256": digest,  # which model is this trial's: a copied one is not
            "metrics": result.metrics,
            "traces": result.traces,
            "diagnostics": result.diagnostics,
        })

    def load_trial(self, key: TrialKey, protocol: Protocol) -> dict:
        """A finished trial's file, checked; ``ReproError`` naming it if it is not whole."""
        path = self.trial_file(key)
        try:
            return integrity.load_trial(path, protocol, key.condition, key.seed)
        except integrity.Damaged as exc:
            raise ReproError(f"{exc} (changed while the run wrote it?); run again to "
                             "recompute it", str(path)) from None


class _Progress:
    """The stream the progress bar draws on, which no fault of it stops a run with: a full
    or closed stderr (``2>/dev/full``, ``2>&-``) loses the bar, not the trials."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        if self._stream is not None:
            try:
                return self._stream.write(text)
            except (OSError, ValueError):
                self._stream = None
        return len(text)

    def flush(self) -> None:
        if self._stream is not None:
            try:
                self._stream.flush()
            except (OSError, ValueError):
                self._stream = None


def _stderr_notice(line: str) -> None:
    """A note to the person running (a damaged file recomputed), on stderr when there is one."""
    if sys.stderr is not None:
        with contextlib.suppress(OSError, ValueError):
            print(f"repro: note: {line}", file=sys.stderr, flush=True)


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
    notice=None,
) -> Path:
    """Run every trial of ``protocol`` into ``out`` (resuming), then write the tables and
    figures. ``executor`` is ``local`` (a process pool of ``jobs``), ``dask`` (the cluster at
    ``scheduler``) or ``dask-local`` (a LocalCluster of ``jobs`` workers). ``log`` gets a line
    when every trial was already finished; ``notice(line)`` hears of damaged files recomputed
    (default: a line on stderr). Returns ``out``."""
    from tqdm import tqdm

    started = time.time()
    git = _git_state()  # the code that runs is the code at the start
    results = ResultsDir(out)
    keys = trial_keys(protocol)
    todo = results.open(protocol, force, keys, notice)
    identity = protocol.identity()
    try:
        per_trial = {c: len(evaluation_points(protocol, c)) for c in protocol.conditions}
        bar = tqdm(total=sum(per_trial[k.condition] for k in todo), unit="eval",
                   desc=f"{protocol.name}: {len(keys) - len(todo)}/{len(keys)} trials done",
                   disable=not progress, dynamic_ncols=True,
                   file=_Progress(sys.stderr))
        finished = [len(keys) - len(todo)]

        def on_result(key: TrialKey, result: TrialResult) -> None:
            with signals_held():  # an interrupt lands after the trial is saved, not inside
                results.save_trial(key, identity, result)
            finished[0] += 1
            bar.set_description(f"{protocol.name}: {finished[0]}/{len(keys)} trials done")

        try:
            with stop_signals():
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
        aggregate(results, protocol, keys, plots=plots, only_changed=not todo)
        if not todo and log is not None:  # said once the tables stand, so a failure is alone
            log(f"nothing to run: all {len(keys)} trials of {protocol.name} are finished in "
                f"{out}/ (figures are redrawn only where missing or their tables changed; "
                f"`repro plot {out}` redraws all)")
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


def report(results) -> str:
    """The claims of the paper measured on a run's rows, as Markdown (``repro report``).
    ``results``: an ``integrity.Results``, or a results directory, read and checked once."""
    from repro.analysis import claims

    if not isinstance(results, integrity.Results):
        results = integrity.read_results(results)
    table = claims.claims_table(results.metrics, results.world, results.traces or None,
                                threshold=results.threshold)
    return claims.claims_markdown(table, title=f"Claims of the paper, measured ({results.world})")


def aggregate(results: ResultsDir, protocol: Protocol, keys: Sequence[TrialKey],
              plots: bool = True, only_changed: bool = False) -> None:
    """metrics.csv, traces.csv, diagnostics.json, summary.csv, summary.md and figures from
    the trial files, in trial order (so the bytes never depend on completion order). Data
    flows one way: every table and figure is made from the rows in memory, none by reading
    back a file this function wrote. With ``only_changed`` the figures are drawn only if a
    table they read changed or one is missing."""
    from repro.analysis import plots as plotting
    from repro.analysis import tables

    behavior_order = {b: i for i, b in enumerate(protocol.behavior_names())}
    metrics, traces, diagnostics = [], [], {}
    for key in keys:
        data = results.load_trial(key, protocol)
        metrics.extend(sorted(data["metrics"],
                              key=lambda r: (r["episode"], behavior_order[r["behavior"]])))
        traces.extend(data["traces"])
        diagnostics[key.stem] = data["diagnostics"]
    path = results.path
    columns = RUN_COLUMNS + recognizer_columns(protocol.evaluation.recognizers)
    storage.atomic_write_text(path / "metrics.csv", storage.csv_text(columns, metrics))
    storage.atomic_write_text(path / "traces.csv", storage.csv_text(TRACE_COLUMNS, traces))
    storage.write_json(path / "diagnostics.json", diagnostics)
    rows = [{c: r[c] for c in columns} for r in metrics]
    trace_rows = [{c: r[c] for c in TRACE_COLUMNS} for r in traces]
    integrity.check_results(protocol, rows, trace_rows, str(path))
    run = integrity.Results(protocol, rows, trace_rows)
    tables.write_summary_csv(rows, path / "summary.csv")
    storage.atomic_write_text(path / "summary.md", tables.summary_markdown(rows) + "\n" +
                              report(run))
    if not plots:
        return
    stamp = results.figures / FIGURES_STAMP
    digest = _tables_digest(path)
    if only_changed and _figures_current(stamp, digest):
        return
    drawn = plotting.draw_all(results.figures, rows, trace_rows, world=run.world,
                              threshold=run.threshold)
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
