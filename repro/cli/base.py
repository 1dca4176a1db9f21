"""What every command shares: the group, the one-line error style, registry-backed choices and
the checks of paths and protocols made before anything is computed."""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from pathlib import Path

import click

from repro.errors import Interrupted, ReproError


def user_errors(fn):
    """Turn ``ReproError`` into one line on stderr (one per fault) and exit status 2; so too
    an OS error no check named (naming its path), and a full or failing standard output. A
    closed pipe (the reader left, as ``| head`` does) ends the command quietly with status
    141, as shells do."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            needs_stdout(fn.__name__)
            rv = fn(*args, **kwargs)
            if sys.stdout is not None:
                sys.stdout.flush()  # a full disk under `> FILE` shows here, not at exit
            return rv
        except ReproError as exc:
            for fault in getattr(exc, "faults", None) or [exc]:
                say(f"repro: error: {fault}")
            if isinstance(exc, Interrupted) and not in_test_runner():
                # Finished trials are saved and the workers stopped. A worker stopped while it
                # sent a result leaves the process pool's reader thread waiting forever for
                # the rest; the interpreter's exit would join that thread, so leave at once.
                _flush_quietly()
                os._exit(exc.exit_code)
            sys.exit(exc.exit_code)
        except BrokenPipeError:
            _quiet_exit_on_closed_pipe()
        except OSError as exc:
            # What no check named: with a path, an OS fault of that file; without, the
            # output stream (a full disk under `> FILE`, a device error).
            error = (ReproError(exc.strerror or str(exc), str(exc.filename)) if exc.filename
                     else ReproError(f"cannot write ({exc.strerror or exc})", "standard output"))
            say(f"repro: error: {error}")
            _discard_stdout()
            sys.exit(2)

    return wrapper


def say(line: str) -> None:
    """One line on stderr; nowhere when stderr is closed (the exit status still tells)."""
    if sys.stderr is None:
        return
    with contextlib.suppress(OSError, ValueError):
        click.echo(line, err=True)


def _flush_quietly() -> None:
    for stream in (sys.stdout, sys.stderr):
        if stream is not None:
            with contextlib.suppress(OSError, ValueError):
                stream.flush()


def _discard_stdout() -> None:
    """Point stdout at /dev/null, so the interpreter's own flush at exit finds nothing left
    to fail on (it would print a second, unasked-for message)."""
    if sys.stdout is None or in_test_runner():
        return
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _quiet_exit_on_closed_pipe() -> None:
    _discard_stdout()
    sys.exit(141)  # 128 + SIGPIPE, what a shell reports for a command whose reader left


def needs_stdout(command: str) -> None:
    """Refuse to compute what would be printed nowhere (stdout closed, as with ``>&-``):
    every command prints what it did or found, and a silent exit 0 would hide it."""
    if sys.stdout is None:
        raise ReproError("standard output is closed, so what it prints would be lost; give it "
                         "a file or a terminal", f"repro {command}")


def in_test_runner() -> bool:
    # click's CliRunner swaps sys.stdout for its own buffer; os._exit would end the tests
    return not hasattr(sys.stdout, "fileno") or type(sys.stdout).__module__.startswith("click")


class _OneLineErrors(click.Group):
    """click's own usage errors (unknown option, bad value) in the one style of every error:
    one line ``repro: error: ...``, exit status 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.NoArgsIsHelpError as exc:
            # `repro` alone: the help is what was asked for, not a mistake
            click.echo(exc.ctx.get_help())
            click.echo("\nrepro: give a command, e.g. `repro run protocols/soccer-quick.yaml`;"
                       " `repro COMMAND --help` tells its options", err=True)
            sys.exit(0)
        except click.ClickException as exc:
            ctx = getattr(exc, "ctx", None)
            sub = ctx is not None and ctx.parent is not None
            hint = f" (see repro {ctx.info_name} --help)" if sub else " (see repro --help)"
            message = " ".join(exc.format_message().split())
            place = f"{ctx.info_name}: " if sub else ""  # the group's own errors need no place
            click.echo(f"repro: error: {place}{message}{hint}", err=True)
            sys.exit(exc.exit_code)
        except click.exceptions.Abort:
            click.echo("repro: error: aborted", err=True)
            sys.exit(130)
        if not standalone_mode:
            return rv
        sys.exit(rv if isinstance(rv, int) else 0)


@click.group(cls=_OneLineErrors,
             context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(package_name="repro")
def main() -> None:
    """Reproduce Takahashi, Tamura & Asada, "Mutual Development of Behavior Acquisition and
    Recognition based on Value System": robots learn behaviors by model-based reinforcement
    learning, recognize others' behaviors by the rise of their own state values, and learn
    faster by folding in the values of what they watched.

    Start with `repro run protocols/soccer-quick.yaml`, then look in runs/soccer-quick/
    (summary.md, figures/); `repro COMMAND --help` tells each command.
    """


class Registered(click.ParamType):
    """A name registered in one of repro's registries (``repro.registry``); the choices are
    read from the registry when the value is parsed (so a world or method registered later is
    accepted too). ``registry`` returns the registry, imported only when asked for."""

    def __init__(self, metavar: str, registry):
        self.name, self._registry = metavar, registry

    def convert(self, value, param, ctx):
        known = self._registry().names()
        if value not in known:
            self.fail(f"unknown {self.name.lower()} {value!r} (known: {', '.join(known)})",
                      param, ctx)
        return value

    def rows(self) -> list[tuple[str, str]]:
        """(name, help) of every member, from the registry's ``help_text``."""
        return [tuple(line.split(": ", 1)) for line in self._registry().help_text().splitlines()]


class ListsChoices(click.Command):
    """A command whose --help ends with the members of every registry its arguments and
    options choose from, each with its line of help (``Registry.help_text``)."""

    def format_epilog(self, ctx, formatter):
        for param in self.get_params(ctx):
            if isinstance(param.type, Registered):
                with formatter.section(f"{param.type.name} is one of"):
                    formatter.write_dl(param.type.rows())
        super().format_epilog(ctx, formatter)


def registered_worlds():
    from repro.worlds import WORLDS

    return WORLDS


def recognizers():
    from repro.learning.recognizers import RECOGNIZERS

    return RECOGNIZERS


def value_readings():
    from repro.learning.recognizers import VALUE_READINGS

    return VALUE_READINGS


def answer_rules():
    from repro.learning.answers import ANSWERS

    return ANSWERS


def load_cli_protocol(protocol_path: str, overrides: tuple[str, ...], seeds=None, episodes=None):
    from repro.pipeline.protocol import load_protocol

    extra = list(overrides)
    typed = {}  # the override text -> what the user typed, for the error's blame
    if seeds is not None:
        extra.append(f"seeds={seeds}")
        typed[f"--set seeds={seeds}"] = f"--seeds {seeds}"
    if episodes is not None:
        extra.append(f"episodes={episodes}")
        typed[f"--set episodes={episodes}"] = f"--episodes {episodes}"
    try:
        return load_protocol(protocol_path, extra)
    except ReproError as exc:
        if exc.where in typed:
            raise ReproError(exc.message, typed[exc.where], exc.key) from None
        raise


def study_dir(study_file: str) -> Path:
    """Where `repro ablate` writes a study and `repro baselines` reads it, by default:
    ``runs/<the file's folder>/<its stem>``, so protocols/ablations/soccer.yaml and
    protocols/baselines/soccer.yaml go to runs/ablations/soccer and runs/baselines/soccer."""
    p = Path(study_file)
    return Path("runs") / p.resolve().parent.name / p.stem


def check_output_file(path: str, option: str) -> None:
    """Refuse an output file that cannot be written, before anything is computed or written."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise ReproError(f"{option}: is a directory, expected a file name", str(p))
    if not parent.is_dir():
        raise ReproError(f"{option}: no such directory {str(parent)!r}", str(p))
    if not os.access(parent, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ReproError(f"{option}: cannot write here (permission denied)", str(p))


def resolved(proto) -> dict:
    """The protocol as data with the world's defaults filled in where the protocol leaves a
    key to the world (bins, ranges, episode lengths, behaviors, what is shown)."""
    import dataclasses

    from repro.worlds import make_world

    world = make_world(proto.world.name, proto.world.params)
    data = proto.to_data()
    data["world"]["params"] = {k: list(v) if isinstance(v, tuple) else v
                               for k, v in dataclasses.asdict(world.params).items()}
    data["behaviors"] = list(proto.behavior_names())
    data["observation"]["show"] = list(proto.shown_behaviors())
    learner = data["learner"]
    if learner["bins"] is None:
        learner["bins"] = {v.name: v.bins for v in world.variables}
    elif isinstance(learner["bins"], int):
        learner["bins"] = {v.name: learner["bins"] for v in world.variables}
    else:
        learner["bins"] = {v.name: learner["bins"].get(v.name, v.bins) for v in world.variables}
    learner["ranges"] = {v.name: list(proto.learner.ranges.get(v.name, (v.low, v.high)))
                         for v in world.variables}
    if learner["episode_steps"] is None:
        learner["episode_steps"] = world.episode_steps
    if data["evaluation"]["steps"] is None:
        data["evaluation"]["steps"] = world.episode_steps
    return data


