"""A real Dask cluster on loopback: same bytes as the local pool; a killed worker loses and
duplicates nothing; a trial alone on the cluster splits its evaluation over the workers."""

from __future__ import annotations

import filecmp
import os
import random
import signal
import threading
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")  # the optional extra; make test installs it

from repro.pipeline.executors import ROLLOUT_KEY_PREFIX  # noqa: E402
from repro.pipeline.protocol import protocol_from_data  # noqa: E402
from repro.pipeline.runner import ResultsDir, run_protocol  # noqa: E402
from repro.pipeline.trial import run_trial  # noqa: E402

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

DATA = {
    "name": "tiny-dask", "world": {"name": "soccer"}, "behaviors": ["approach_goal", "shoot"],
    "conditions": {"self": [{"learn": 3}], "observation": [{"observe": 1}, {"learn": 2}]},
    "evaluation": {"placements": 8, "demonstrations": 1, "steps": 40},
    "learner": {"episode_steps": 40}, "episodes": 12, "seeds": 3,
}
# One trial: fewer trials than the cluster's workers, so its evaluation is split.
ONE = {**DATA, "name": "tiny-dask-one", "seeds": 1,
       "conditions": {"observation": DATA["conditions"]["observation"]}}


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "run"
    run_protocol(protocol_from_data(DATA), out, jobs=1, progress=False, plots=False)
    return out


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=40) as c:
        yield c


def same(a, b, names=("metrics.csv", "summary.csv", "traces.csv")):
    return all(filecmp.cmp(a / n, b / n, shallow=False) for n in names)


def test_dask_local_executor_gives_the_local_bytes(local_run, tmp_path):
    out = tmp_path / "dask-local"
    run_protocol(protocol_from_data(DATA), out, jobs=2, progress=False, plots=False,
                 executor="dask-local")
    assert same(local_run, out)


def test_an_existing_cluster_gives_the_local_bytes(local_run, cluster, tmp_path):
    out = tmp_path / "dask"
    run_protocol(protocol_from_data(DATA), out, progress=False, plots=False, executor="dask",
                 scheduler=cluster.scheduler_address)
    assert same(local_run, out)


def test_a_killed_worker_loses_and_duplicates_no_trial(local_run, cluster, tmp_path,
                                                       monkeypatch):
    out = tmp_path / "killed"
    saved = []
    original = ResultsDir.save_trial

    def counting(self, key, identity, result):
        saved.append(key.stem)
        original(self, key, identity, result)

    monkeypatch.setattr(ResultsDir, "save_trial", counting)
    errors = []

    def drive():
        try:
            run_protocol(protocol_from_data(DATA), out, progress=False, plots=False,
                         executor="dask", scheduler=cluster.scheduler_address)
        except Exception as exc:  # surfaced in the main thread below
            errors.append(exc)

    thread = threading.Thread(target=drive)
    thread.start()
    deadline = time.time() + 120
    while not saved and time.time() < deadline:
        time.sleep(0.05)
    pids = [w.process.pid for w in cluster.workers.values() if w.process is not None]
    os.kill(pids[0], signal.SIGKILL)  # mid-run: one trial is lost with this worker
    thread.join(timeout=300)
    assert not thread.is_alive() and not errors, errors
    assert sorted(saved) == sorted(set(saved)) and len(saved) == 6
    assert same(local_run, out)


def test_unreachable_scheduler_is_one_clear_error(tmp_path, monkeypatch):
    from repro.errors import ReproError
    from repro.pipeline import executors

    monkeypatch.setattr(executors, "CONNECT_TIMEOUT", 2)
    with pytest.raises(ReproError) as info:
        run_protocol(protocol_from_data(DATA), tmp_path / "x", progress=False, plots=False,
                     executor="dask", scheduler="tcp://127.0.0.1:1")
    assert "Dask scheduler" in str(info.value)


def _rollout_chunks_run(dask_worker) -> list:
    """Keys of the evaluation chunks this worker computed (its log outlives the tasks)."""
    return sorted({str(e[0]) for e in dask_worker.state.log
                   if str(e[0]).startswith(ROLLOUT_KEY_PREFIX)
                   and e[1:3] == ("executing", "memory")})


def test_a_lone_trial_splits_its_evaluation_over_the_cluster(cluster, tmp_path):
    local, out = tmp_path / "local", tmp_path / "dask"
    run_protocol(protocol_from_data(ONE), local, jobs=1, progress=False, plots=False)
    with distributed.Client(cluster.scheduler_address) as client:
        client.wait_for_workers(2, timeout=60)  # a worker killed by another test comes back
        before = client.run(_rollout_chunks_run)
        run_protocol(protocol_from_data(ONE), out, progress=False, plots=False,
                     executor="dask", scheduler=cluster.scheduler_address)
        after = client.run(_rollout_chunks_run)
    assert same(local, out, ("metrics.csv", "summary.csv", "traces.csv", "diagnostics.json"))
    stem = "observation-seed0.npz"
    assert filecmp.cmp(local / "models" / stem, out / "models" / stem, shallow=False)
    ran = {w: set(after[w]) - set(before.get(w, [])) for w in after}
    assert sum(map(len, ran.values())) >= 4, ran  # two chunks at each of several points
    assert all(ran.values()), ran  # and both workers took some


def test_a_rollout_map_changes_no_result():
    protocol = protocol_from_data(ONE)
    calls = []

    def shuffled(fn, chunks):
        order = list(range(len(chunks)))
        random.Random(len(calls)).shuffle(order)
        calls.append(len(chunks))
        done = {k: fn(chunks[k]) for k in order}
        return [done[k] for k in range(len(chunks))]

    plain = run_trial(protocol, "observation", 0)
    split = run_trial(protocol, "observation", 0, rollout_map=shuffled, rollout_chunks=3)
    assert calls and max(calls) == 3
    assert split.metrics == plain.metrics and split.traces == plain.traces
    assert split.diagnostics == plain.diagnostics
    assert split.models.keys() == plain.models.keys()
    for name, array in plain.models.items():
        assert split.models[name].dtype == array.dtype
        assert np.array_equal(split.models[name], array), name


def test_the_local_clusters_workers_log_nothing_below_critical():
    # An interrupted run stops the scheduler before its workers; their failed heartbeats,
    # logged at ERROR with a traceback, once broke the one-line stop message.
    import logging

    from repro.pipeline.executors import local_cluster

    def levels():
        return {name: logging.getLogger(name).getEffectiveLevel()
                for name in ("distributed.worker", "distributed.core", "distributed.nanny")}

    with local_cluster(2) as c, distributed.Client(c) as client:
        seen = client.run(levels)
        assert len(seen) == 2
        assert all(v == logging.CRITICAL for worker in seen.values() for v in worker.values())
        # A respawned worker (after a crash, Dask retries the trial there) is quiet too.
        client.restart()
        assert all(v == logging.CRITICAL
                   for worker in client.run(levels).values() for v in worker.values())
