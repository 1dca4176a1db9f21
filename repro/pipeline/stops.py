"""Stopping a run cleanly: SIGINT and SIGTERM become one ``StopSignal`` in the driver, raised
where it is safe (not while a finished trial is written, not inside the physics)."""

from __future__ import annotations

import contextlib
import os
import signal

from repro.errors import StopSignal

# While a finished trial is written the stop handler only notes the signal; the stop is raised
# once the files are complete. (Blocking the signal would not do: the kernel hands a
# process-wide signal to any thread not blocking it, and Python runs the handler at once.)
_HOLD = {"depth": 0, "pending": None}


@contextlib.contextmanager
def signals_held():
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
def stop_signals():
    """SIGINT and SIGTERM raise ``StopSignal`` in the driver, once: a second signal while the
    finished trials are being saved and the workers stopped is ignored, so cleanup completes."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired = []
    waiting = []  # the signal held back while the physics ran, until it is safe to raise

    def raise_now(signum, frame):
        if _in_physics(frame):
            # Raised here, the stop would unwind through pymunk's callbacks or the compiled
            # period (cffi prints it and drops it, or Chipmunk aborts mid-step): look again
            # once the physics call has returned, a few milliseconds on.
            waiting[:] = [signum]
            signal.setitimer(signal.ITIMER_REAL, 0.005)
            return
        waiting.clear()
        raise StopSignal(signum)

    def handler(signum, frame):
        if not fired:
            fired.append(signum)
            if _HOLD["depth"]:
                _HOLD["pending"] = signum
                return
            raise_now(signum, frame)

    def again(_signum, frame):
        if waiting and not _HOLD["depth"]:
            raise_now(waiting[0], frame)
        elif waiting:
            _HOLD["pending"] = waiting.pop()

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    old[signal.SIGALRM] = signal.signal(signal.SIGALRM, again)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        for s, h in old.items():
            signal.signal(s, h)


def _physics_dirs() -> tuple[str, ...]:
    import cffi
    import pymunk

    import repro.worlds

    return tuple(os.path.dirname(m.__file__) + os.sep for m in (pymunk, cffi, repro.worlds))


def _in_physics(frame) -> bool:
    """Whether the innermost running Python code is pymunk's, cffi's or a world's."""
    name = frame.f_code.co_filename if frame is not None else ""
    return name.startswith(_physics_dirs())
