"""Crashes, interruptions, concurrent runs and dying workers: nothing lost, nothing half-written."""

from __future__ import annotations

import filecmp
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support.tinyprotocols import tiny_soccer

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

TINY = tiny_soccer(episodes=12, seeds=3)
OUTPUTS = ("metrics.csv", "summary.csv", "traces.csv", "summary.md")


def repro(*args, **kw):
    cmd = [sys.executable, "-m", "repro.cli", *map(str, args)]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def finish(*args):
    proc = repro(*args)
    out, err = proc.communicate(timeout=300)
    return proc.returncode, out, err


@pytest.fixture(scope="module")
def protocol(tmp_path_factory):
    path = tmp_path_factory.mktemp("p") / "tiny.yaml"
    path.write_text(TINY)
    return path


@pytest.fixture(scope="module")
def clean(tmp_path_factory, protocol):
    out = tmp_path_factory.mktemp("clean") / "run"
    code, _, err = finish("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert code == 0, err
    return out


def temporaries(folder: Path):
    return [p for p in folder.rglob("*") if p.name.startswith(".tmp-")]


def wait_for(predicate, timeout=60.0):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return False


@pytest.mark.parametrize("moment", ["startup", "first_trial", "mid_run", "aggregation"])
def test_sigkill_at_any_moment_then_rerun_gives_the_clean_bytes(protocol, clean, tmp_path,
                                                                moment):
    out = tmp_path / "run"
    proc = repro("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    trials = out / "trials"
    if moment == "startup":
        wait_for(lambda: (out / "protocol.yaml").exists())
    elif moment == "first_trial":
        wait_for(lambda: trials.is_dir() and len(list(trials.glob("*.json"))) >= 1)
    elif moment == "mid_run":
        wait_for(lambda: trials.is_dir() and len(list(trials.glob("*.json"))) >= 3)
    else:
        wait_for(lambda: trials.is_dir() and len(list(trials.glob("*.json"))) >= 6)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stdout.close()
    proc.stderr.close()
    code, _, err = finish("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert code == 0, err
    for name in OUTPUTS:
        assert filecmp.cmp(clean / name, out / name, shallow=False), name
    assert temporaries(out) == []


@pytest.fixture(scope="module")
def longer(tmp_path_factory):
    """A protocol of 16 trials and its clean run: enough work left after the first trial that
    the interrupt lands mid-run even on a loaded machine (6 fast trials could all finish
    between the test seeing the first one and the signal arriving)."""
    path = tmp_path_factory.mktemp("p") / "longer.yaml"
    path.write_text(tiny_soccer(episodes=12, seeds=8, name="longer"))
    out = tmp_path_factory.mktemp("clean") / "longer"
    code, _, err = finish("run", path, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert code == 0, err
    return path, out


def test_ctrl_c_stops_cleanly_and_says_how_to_resume(longer, tmp_path):
    protocol, clean = longer
    out = tmp_path / "run"
    proc = repro("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert wait_for(lambda: len(list((out / "trials").glob("*.json"))) >= 1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0] and "again to resume" in lines[0]
    assert "Traceback" not in err
    code, _, err = finish("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert code == 0, err
    assert filecmp.cmp(clean / "metrics.csv", out / "metrics.csv", shallow=False)


def test_a_second_run_on_a_busy_directory_is_refused(protocol, tmp_path):
    out = tmp_path / "run"
    first = repro("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    try:
        assert wait_for(lambda: (out / "protocol.yaml").exists())
        code, _, err = finish("run", protocol, "--out", out, "--jobs", 1, "--quiet")
        assert code == 2
        assert "another repro run is writing this directory" in err and str(out) in err
        assert len(err.strip().splitlines()) == 1
    finally:
        first.kill()
        first.communicate()


def test_a_lock_left_by_a_killed_run_does_not_block(protocol, clean, tmp_path):
    out = tmp_path / "run"
    proc = repro("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert wait_for(lambda: (out / ".lock").exists())
    proc.kill()
    proc.communicate()
    assert (out / ".lock").exists()
    code, _, err = finish("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots")
    assert code == 0, err


def _children(pid: int) -> list[int]:
    kids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == pid and b"spawn_main" in cmdline:
            kids.append(int(entry.name))
    return kids


def test_a_killed_pool_worker_is_retried_and_the_bytes_are_right(protocol, clean, tmp_path):
    out = tmp_path / "run"
    proc = repro("run", protocol, "--out", out, "--jobs", 2, "--quiet", "--no-plots")
    assert wait_for(lambda: len(_children(proc.pid)) >= 1, timeout=60)
    time.sleep(0.5)
    victims = _children(proc.pid)
    os.kill(victims[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    for name in OUTPUTS:
        assert filecmp.cmp(clean / name, out / name, shallow=False), name


def test_unwritable_output_directory_is_one_clear_line(protocol, tmp_path):
    if os.geteuid() == 0:
        target = Path("/proc/repro-cannot-write-here")  # even root cannot create this
    else:
        target = tmp_path / "ro" / "run"
        (tmp_path / "ro").mkdir(mode=0o500)
    code, _, err = finish("run", protocol, "--out", target, "--quiet")
    assert code == 2
    assert str(target) in err and "cannot create results directory" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_full_disk_is_one_clear_line_and_leaves_no_temporary(tmp_path, monkeypatch):
    import errno

    from click.testing import CliRunner

    from repro import fileio
    from repro.cli import main

    class FullDisk:
        def __init__(self, fd, mode):
            self.fd = fd

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            os.close(self.fd)

        def write(self, data):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(fileio.os, "fdopen", FullDisk)
    path = tmp_path / "p.yaml"
    path.write_text(TINY)
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--jobs", "1",
                                       "--quiet"])
    assert result.exit_code == 2, result.output
    line = result.output.strip()
    assert "\n" not in line and "No space left on device" in line and str(out) in line
    assert temporaries(out) == [] and not (out / "metrics.csv").exists()


def _descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (workers, Dask nannies, the resource tracker)."""
    parent = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parent[int(entry.name)] = int(
                    (entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parent.items() if pp in frontier} - found
        found |= frontier
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ("Z", "X")  # a zombie has stopped; only its exit status is left


# (executor, signal, exit status, resume too): the resume costs a run, so two of the four do it
@pytest.mark.parametrize("executor, sig, code, resume", [
    ("local", signal.SIGINT, 130, True), ("local", signal.SIGTERM, 143, False),
    ("dask-local", signal.SIGINT, 130, False), ("dask-local", signal.SIGTERM, 143, True),
])
def test_a_signal_saves_finished_trials_stops_every_process_and_resumes_to_the_same_bytes(
        protocol, clean, tmp_path, executor, sig, code, resume):
    out = tmp_path / "run"
    proc = repro("run", protocol, "--out", out, "--jobs", 2, "--quiet", "--no-plots",
                 "--executor", executor)
    assert wait_for(lambda: len(list((out / "trials").glob("*.json"))) >= 1, timeout=180)
    family = _descendants(proc.pid)
    assert family, "the run has worker processes"
    proc.send_signal(sig)
    start = time.time()
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert time.time() - start < 15, "the workers stop within seconds, not at the end of a trial"
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert "Traceback" not in err and "again to resume" in line
    saved = sorted(p.name for p in (out / "trials").glob("*.json"))
    assert f"; {len(saved)} of 6 trials are saved" in line
    for name in saved:  # every saved trial is whole and the same as an uninterrupted run's
        assert filecmp.cmp(clean / "trials" / name, out / "trials" / name, shallow=False)
    assert wait_for(lambda: not any(_alive(p) for p in family), timeout=5), \
        [p for p in family if _alive(p)]
    if not resume:
        return
    code2, _, err = finish("run", protocol, "--out", out, "--jobs", 2, "--quiet", "--no-plots")
    assert code2 == 0, err
    for name in OUTPUTS:
        assert filecmp.cmp(clean / name, out / name, shallow=False), name


def test_a_directory_without_a_finished_trial_takes_a_corrected_protocol(protocol, tmp_path):
    out = tmp_path / "run"
    (out / "trials").mkdir(parents=True)
    (out / "models").mkdir()
    (out / "identity.json").write_text('{"identity": "0123456789abcdef", "name": "old"}\n')
    (out / "protocol.yaml").write_text("name: old\n")
    code, _, err = finish("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots",
                          "--seeds", 1, "--episodes", 6)
    assert code == 0, err


def test_force_removes_every_output_of_the_old_protocol(protocol, clean, tmp_path):
    import shutil

    out = tmp_path / "run"
    shutil.copytree(clean, out)
    (out / "figures" / "old_figure.png").write_bytes(b"old")
    (out / "mechanisms.md").write_text("old\n")
    code, _, err = finish("run", protocol, "--out", out, "--jobs", 1, "--quiet", "--no-plots",
                          "--seeds", 1, "--episodes", 6, "--force")
    assert code == 0, err
    assert list((out / "figures").iterdir()) == []
    assert not (out / "mechanisms.md").exists()
    assert sorted(p.name for p in (out / "trials").iterdir()) == [
        "observation-seed0.json", "self-seed0.json"]


def test_a_rerun_into_a_directory_that_became_unwritable_is_one_line(protocol, clean,
                                                                      tmp_path):
    import shutil
    import subprocess

    out = tmp_path / "run"
    shutil.copytree(clean, out)
    # Root writes through permission bits; the immutable attribute stops root too (CI runs as
    # root).
    if os.geteuid() == 0:
        subprocess.run(["chattr", "+i", str(out)], check=True)
        undo = ["chattr", "-i", str(out)]
    else:
        out.chmod(0o500)
        undo = None
    try:
        code, _, err = finish("run", protocol, "--out", out, "--quiet")
    finally:
        if undo:
            subprocess.run(undo, check=True)
        else:
            out.chmod(0o700)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_signal_during_a_trial_save_lands_after_the_files_are_written():
    import os
    import signal as sig

    from repro.errors import StopSignal
    from repro.pipeline.stops import signals_held as _signals_held
    from repro.pipeline.stops import stop_signals as _stop_signals

    written = []
    with pytest.raises(StopSignal):
        with _stop_signals():
            with _signals_held():
                os.kill(os.getpid(), sig.SIGTERM)  # arrives mid-save
                written.append("model")
                written.append("trial")
            written.append("after")  # never reached: the held signal stops the run here
    assert written == ["model", "trial"]


def test_a_stop_that_lands_in_the_physics_is_raised_once_it_has_returned():
    """Raised inside pymunk's callbacks or the compiled period, a stop was dropped by cffi or
    aborted the process mid-step; it is held back and raised from the next Python code outside
    the physics (the SIGALRM handler's look a few milliseconds on)."""
    from types import SimpleNamespace

    import pymunk

    from repro.errors import StopSignal
    from repro.pipeline.stops import stop_signals as _stop_signals

    in_pymunk = SimpleNamespace(f_code=SimpleNamespace(co_filename=pymunk.__file__))
    outside = SimpleNamespace(f_code=SimpleNamespace(co_filename=__file__))
    with _stop_signals():
        signal.setitimer(signal.ITIMER_REAL, 0)  # the test calls the handlers itself
        signal.getsignal(signal.SIGINT)(signal.SIGINT, in_pymunk)  # held back, no raise
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 0  # a second look is scheduled
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.getsignal(signal.SIGALRM)(signal.SIGALRM, in_pymunk)  # still inside: again
        signal.setitimer(signal.ITIMER_REAL, 0)
        with pytest.raises(StopSignal) as stop:
            signal.getsignal(signal.SIGALRM)(signal.SIGALRM, outside)
        assert stop.value.signum == signal.SIGINT
