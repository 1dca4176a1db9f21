"""The one error type a user ever sees: a single line naming the file, the place and the fault."""

from __future__ import annotations


class ReproError(Exception):
    """A user-facing mistake (bad protocol, override, demonstration file, results directory).

    The CLI prints ``str(error)`` as one line and exits with status 2. ``where`` is a file name,
    optionally with ``:LINE``; ``key`` a dotted key path or other place inside it.
    """

    def __init__(self, message: str, where: str | None = None, key: str | None = None):
        self.message = " ".join(str(message).split())  # always one line
        self.where = where
        self.key = key
        super().__init__(str(self))

    def __str__(self) -> str:
        parts = [p for p in (self.where, self.key) if p]
        return ": ".join([*parts, self.message])


class ReproErrors(ReproError):
    """Several faults found in one pass (a protocol's validation). ``str`` is the first;
    ``faults`` holds every one, each a ``ReproError`` printed on its own line."""

    def __init__(self, faults: list[ReproError]):
        first = faults[0]
        super().__init__(first.message, first.where, first.key)
        self.faults = list(faults)


class Interrupted(ReproError):
    """The user stopped a run (Ctrl-C); finished work is kept. Exit status 130, as shells do."""

    exit_code = 130


class Terminated(Interrupted):
    """The run was sent SIGTERM; handled like Ctrl-C. Exit status 143 (128 + 15), as shells do."""

    exit_code = 143


class StopSignal(KeyboardInterrupt):
    """Raised in the driver by SIGINT or SIGTERM, so cleanup runs as for Ctrl-C.
    ``signum`` says which signal came."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signum)


ReproError.exit_code = 2
