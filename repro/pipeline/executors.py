"""Where trials run: inline, a local process pool, or a Dask cluster. Each executor calls
``on_result`` in the driver process as trials finish; only the driver writes files, so workers
need no shared filesystem."""

from __future__ import annotations

import contextlib
import logging
import os
import queue
import signal
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from repro.errors import ReproError
from repro.pipeline.protocol import Protocol
from repro.pipeline.trial import TrialResult, run_trial

WORKER_RETRIES = 2  # times a trial is resubmitted after its worker process died
CONNECT_TIMEOUT = 30  # seconds to reach a Dask scheduler before giving up
ROLLOUT_KEY_PREFIX = "rollouts-"  # Dask keys of evaluation chunks split off a trial

OnResult = Callable[[object, TrialResult], None]
OnProgress = Callable[[int], None]

_PROGRESS = None


def _init_worker(progress_queue=None) -> None:
    global _PROGRESS
    _PROGRESS = progress_queue
    # The driver alone decides what an interrupt means (save what finished, then stop the
    # workers); a Ctrl-C sent to the whole process group must not kill a worker mid-reply.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def stop_workers(grace: float = 2.0) -> None:
    """Terminate every live child process of this one (pool workers, Dask nannies): asked
    with SIGTERM, then killed after ``grace`` seconds, so nothing of a run outlives it."""
    import multiprocessing as mp

    children = mp.active_children()
    for child in children:
        with contextlib.suppress(OSError, ValueError):
            child.terminate()
    deadline = time.monotonic() + grace
    for child in children:
        child.join(max(0.0, deadline - time.monotonic()))
        if child.is_alive():
            with contextlib.suppress(OSError, ValueError):
                child.kill()
            child.join(1.0)


def _save_finished(futures: dict, on_result: OnResult, saved: set) -> None:
    """Hand every trial that finished (and was not yet handed over) to ``on_result``."""
    for fut, key in futures.items():
        if key in saved or not fut.done() or fut.cancelled() or fut.exception() is not None:
            continue
        on_result(key, fut.result())
        saved.add(key)


def _report(n: int) -> None:
    if _PROGRESS is not None:
        _PROGRESS.put(n)


def _run_in_worker(protocol: Protocol, key) -> TrialResult:
    return run_trial(protocol, key.condition, key.seed, progress=_report)


def execute_trial(protocol: Protocol, condition: str, seed: int,
                  rollout_chunks: int = 1) -> TrialResult:
    """The unit of work shipped to a Dask worker (a plain module-level function). With
    ``rollout_chunks`` > 1 each evaluation point's rollouts are split into that many tasks
    for the other workers of the cluster."""
    _single_thread_env()
    if rollout_chunks > 1:
        return run_trial(protocol, condition, seed, rollout_map=_dask_rollout_map,
                         rollout_chunks=rollout_chunks)
    return run_trial(protocol, condition, seed)


def _dask_rollout_map(fn, chunks) -> list:
    """``fn`` over ``chunks`` as tasks of the cluster this task runs on, results in order."""
    from distributed import worker_client

    tag = uuid.uuid4().hex
    # worker_client secedes this task from its worker's thread pool while it waits, so the
    # thread it held can run one of the chunks instead of idling.
    with worker_client() as client:
        futures = client.map(fn, chunks, pure=False,
                             key=[f"{ROLLOUT_KEY_PREFIX}{tag}-{k}" for k in range(len(chunks))])
        return client.gather(futures)


# An interrupted run leaves at once (see repro.cli); the resource tracker then unlinks the
# pool's semaphores itself, which is what it is for, and need not warn about it on stderr.
_QUIET_TRACKER = "ignore::UserWarning:multiprocessing.resource_tracker"


def _quiet_resource_tracker() -> None:
    current = os.environ.get("PYTHONWARNINGS", "")
    if _QUIET_TRACKER not in current:
        os.environ["PYTHONWARNINGS"] = f"{current},{_QUIET_TRACKER}" if current else (
            _QUIET_TRACKER)


def _single_thread_env() -> None:
    # Each worker is one core's worth of work; numpy's own threads would only oversubscribe.
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def run_inline(protocol: Protocol, keys: Sequence, on_result: OnResult,
               on_progress: OnProgress) -> None:
    """Run trials one after another in this process."""
    for key in keys:
        on_result(key, run_trial(protocol, key.condition, key.seed, progress=on_progress))


def _run_alone(protocol: Protocol, key, jobs: int, ctx, on_result: OnResult,
               on_progress: OnProgress) -> None:
    """One trial and several cores: the trial runs here and spreads each evaluation point's
    rollouts over ``jobs`` worker processes (the same chunks a Dask cluster gets)."""
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker)
    try:
        def rollout_map(fn, chunks):
            return list(pool.map(fn, chunks))

        result = run_trial(protocol, key.condition, key.seed, progress=on_progress,
                           rollout_map=rollout_map, rollout_chunks=jobs)
    except BrokenProcessPool:
        raise ReproError(f"a worker process died running trial {key.stem} (killed or out of "
                         "memory); rerun the same command to resume") from None
    except BaseException:
        stop_workers()  # an interrupt: the trial is lost either way, so do not wait for it
        raise
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    on_result(key, result)


def run_local(protocol: Protocol, keys: Sequence, jobs: int, on_result: OnResult,
              on_progress: OnProgress) -> None:
    """Run ``keys`` on ``jobs`` local processes (inline when 1; a lone trial spreads its
    evaluation over them). A trial whose worker dies is resubmitted up to ``WORKER_RETRIES``
    times; then ``ReproError`` (finished trials are already saved by ``on_result``)."""
    if jobs <= 1:
        run_inline(protocol, keys, on_result, on_progress)
        return
    import multiprocessing as mp

    _single_thread_env()
    _quiet_resource_tracker()  # before the first pool starts the tracker, which reads it
    ctx = mp.get_context("spawn")  # no inherited threads or locks from the driver
    if len(keys) == 1:
        _run_alone(protocol, keys[0], jobs, ctx, on_result, on_progress)
        return
    pending = list(keys)
    failures: dict = {}
    while pending:
        progress_q = ctx.Queue()
        stop = threading.Event()

        def drain(q=progress_q, stop=stop) -> None:
            while not stop.is_set():
                try:
                    on_progress(q.get(timeout=0.1))
                except queue.Empty:
                    continue
                except (EOFError, OSError, ValueError):
                    return

        drainer = threading.Thread(target=drain, daemon=True)
        drainer.start()
        pool = ProcessPoolExecutor(max_workers=min(jobs, len(pending)), mp_context=ctx,
                                   initializer=_init_worker, initargs=(progress_q,))
        futures = {pool.submit(_run_in_worker, protocol, k): k for k in pending}
        broken = False
        saved: set = set()
        try:
            remaining = set(futures)
            while remaining:
                done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
                for fut in done:
                    key = futures[fut]
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    on_result(key, result)
                    saved.add(key)
                    pending.remove(key)
        except BaseException:
            # An interrupt (SIGINT, SIGTERM): keep every trial that has finished, then stop
            # the workers at once rather than waiting for the trials they are still running.
            broken = True
            try:
                _save_finished(futures, on_result, saved)
            finally:
                stop_workers()
            raise
        finally:
            pool.shutdown(wait=not broken, cancel_futures=True)
            stop.set()
            drainer.join()
        if broken and pending:
            for key in pending:
                failures[key] = failures.get(key, 0) + 1
            worst = max(pending, key=lambda k: failures[k])
            if failures[worst] > WORKER_RETRIES:
                raise ReproError(
                    f"a worker process died {failures[worst]} times running trial "
                    f"{worst.stem} (killed or out of memory); finished trials are kept, rerun "
                    "the same command to resume")


def local_cluster(jobs: int):
    """A Dask ``LocalCluster`` of ``jobs`` single-threaded worker processes on 127.0.0.1
    (dashboard on a free port) whose logs, in the driver and in every worker it spawns or
    respawns, stay below CRITICAL. The run reports its own faults in one line; what the
    cluster would add is its shutdown chatter: a worker whose scheduler was stopped by an
    interrupt logs a failed heartbeat, with a traceback, at ERROR."""
    import dask
    from distributed import LocalCluster

    # distributed sets its loggers' levels when a worker process imports it, from the
    # environment it was spawned with; the nanny applies this before every spawn.
    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ", default={}),
               "DASK_LOGGING__DISTRIBUTED": "critical"}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        return LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address="127.0.0.1:0",
                            silence_logs=logging.CRITICAL)


def run_dask(protocol: Protocol, keys: Sequence, on_result: OnResult, on_progress: OnProgress,
             scheduler: str | None = None, jobs: int = 1, per_trial: dict | None = None) -> None:
    """Run trials on a Dask cluster: the one at ``scheduler`` (``tcp://HOST:PORT``), or, with
    ``scheduler=None``, a ``LocalCluster`` of ``jobs`` single-threaded worker processes bound
    to 127.0.0.1 (dashboard on a free port). Dask reschedules the task of a worker that dies;
    results come back to this process, which alone writes files. With fewer trials than
    worker threads, each trial splits its evaluation rollouts into one task per thread, so the
    whole cluster works (results are the same bytes either way)."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ReproError("the dask executors need the optional extra: pip install "
                         "'repro[dask]'") from None
    _single_thread_env()
    cluster = None
    try:
        if scheduler is None:
            cluster = local_cluster(jobs)
            client = Client(cluster)
        else:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise ReproError(f"cannot reach the Dask scheduler ({exc})", scheduler) from None
    try:
        threads = sum(client.nthreads().values())
        chunks = threads if len(keys) < threads else 1
        futures = {}
        for key in keys:
            fut = client.submit(execute_trial, protocol, key.condition, key.seed, chunks,
                                key=f"trial-{protocol.identity()}-{key.stem}", pure=False,
                                retries=WORKER_RETRIES)
            futures[fut] = key
        saved: set = set()
        try:
            for fut in as_completed(futures):
                key = futures[fut]
                on_result(key, fut.result())
                saved.add(key)
                on_progress((per_trial or {}).get(key.condition, 1))
        except BaseException:
            # An interrupt: keep every trial the cluster has finished, then stop it.
            with contextlib.suppress(Exception):
                for fut, key in futures.items():
                    if key not in saved and fut.status == "finished":
                        on_result(key, fut.result(timeout=5))
                        saved.add(key)
            raise
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=5)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=5)
            stop_workers()
