"""The command line: parses, then delegates. Every user mistake is one line and exit 2."""

from __future__ import annotations

import functools
import json
import os
import sys
from pathlib import Path

import click

from repro.errors import Interrupted, ReproError


def _user_errors(fn):
    """Turn ``ReproError`` into one line on stderr and exit status 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ReproError as exc:
            click.echo(f"repro: error: {exc}", err=True)
            if isinstance(exc, Interrupted) and not _in_test_runner():
                # Finished trials are saved and the workers stopped. A worker stopped while it
                # sent a result leaves the process pool's reader thread waiting forever for
                # the rest; the interpreter's exit would join that thread, so leave at once.
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(exc.exit_code)
            sys.exit(exc.exit_code)

    return wrapper


def _in_test_runner() -> bool:
    # click's CliRunner swaps sys.stdout for its own buffer; os._exit would end the tests
    return not hasattr(sys.stdout, "fileno") or type(sys.stdout).__module__.startswith("click")


class _OneLineErrors(click.Group):
    """click's own usage errors (unknown option, bad value) in the one style of every error:
    one line ``repro: error: ...``, exit status 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.ClickException as exc:
            ctx = getattr(exc, "ctx", None)
            command = ctx.info_name if ctx is not None and ctx.parent is not None else "repro"
            hint = f" (see repro {command} --help)" if command != "repro" else " (see --help)"
            message = " ".join(exc.format_message().split())
            click.echo(f"repro: error: {command}: {message}{hint}", err=True)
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

    Start with `repro run protocols/soccer-quick.yaml`, then look in results/.
    """


class Registered(click.ParamType):
    """A name registered in one of repro's registries; the choices are read from the registry
    when the value is parsed (so a world or method registered later is accepted too)."""

    def __init__(self, metavar: str, names):
        self.name, self._names = metavar, names

    def convert(self, value, param, ctx):
        known = self._names()
        if value not in known:
            self.fail(f"unknown {self.name.lower()} {value!r} (known: {', '.join(known)})",
                      param, ctx)
        return value


def _world_names():
    from repro.worlds import world_names

    return world_names()


def _recognizers():
    from repro.learning.recognizers import RECOGNIZERS

    return RECOGNIZERS.names()


def _value_readings():
    from repro.learning.recognizers import VALUE_READINGS

    return VALUE_READINGS.names()


def _load(protocol_path: str, overrides: tuple[str, ...], seeds=None, episodes=None):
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


def _check_output_file(path: str, option: str) -> None:
    """Refuse an output file that cannot be written, before anything is computed or written."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise ReproError(f"{option}: is a directory, expected a file name", str(p))
    if not parent.is_dir():
        raise ReproError(f"{option}: no such directory {str(parent)!r}", str(p))
    if not os.access(parent, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ReproError(f"{option}: cannot write here (permission denied)", str(p))


def _check_metrics_rows(path: Path) -> None:
    """A results directory whose metrics.csv has rows (not only its header)."""
    from repro.analysis.tables import read_metrics

    metrics = path / "metrics.csv"
    if not metrics.is_file():
        raise ReproError("no metrics.csv here (not a results directory)", str(path))
    if not read_metrics(metrics):
        raise ReproError("has only its header: no finished trial to plot or report",
                         f"{metrics}:1")


def _resolved(proto) -> dict:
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


@main.command()
@click.argument("protocol", type=click.Path(dir_okay=False))
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Results directory [default: results/<protocol name>].")
@click.option("--seeds", type=click.IntRange(1, 10000), default=None,
              help="Trials per condition (overrides the protocol's `seeds`).")
@click.option("--episodes", type=click.IntRange(1), default=None,
              help="Episodes per trial (overrides the protocol's `episodes`).")
@click.option("--jobs", type=click.IntRange(1, 512), default=None,
              help="Worker processes [default: the number of cores].")
@click.option("--set", "overrides", multiple=True, metavar="KEY.PATH=VALUE",
              help="Override a protocol key, e.g. --set learner.eta=0.8 (repeatable).")
@click.option("--force", is_flag=True,
              help="Replace the results of a different protocol in --out.")
@click.option("--no-plots", is_flag=True, help="Write the tables but not the figures.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--executor", type=click.Choice(["local", "dask", "dask-local"]), default="local",
              show_default=True, help="Local process pool, an existing Dask cluster "
              "(--scheduler), or a Dask LocalCluster on 127.0.0.1 of --jobs workers.")
@click.option("--scheduler", metavar="tcp://HOST:PORT", default=None,
              help="Address of the Dask scheduler, with --executor dask.")
@_user_errors
def run(protocol, out, seeds, episodes, jobs, overrides, force, no_plots, quiet, executor,
        scheduler):
    """Run every trial of PROTOCOL (a YAML file) and write tables and figures.

    Each finished trial is saved at once; running the same command again resumes where it
    stopped. Seed k gives the same rows whatever --seeds, --jobs or completion order.
    """
    from repro.pipeline.runner import run_protocol

    if executor == "dask" and not scheduler:
        raise ReproError("--executor dask needs --scheduler tcp://HOST:PORT")
    proto = _load(protocol, overrides, seeds, episodes)
    if executor != "local":
        import logging

        # Interrupting a Dask client makes distributed's own sync() log an internal
        # NameError through tornado; the run's own one-line stop message is what counts.
        logging.getLogger("tornado.application").setLevel(logging.CRITICAL)
    out_dir = Path(out) if out else Path("results") / proto.name
    jobs = jobs or os.cpu_count() or 1
    run_protocol(proto, out_dir, jobs=jobs, force=force, progress=not quiet,
                 command=sys.argv, plots=not no_plots, executor=executor, scheduler=scheduler)
    click.echo(f"results in {out_dir}/ (summary.md, metrics.csv, figures/)")


@main.command()
@click.argument("protocol", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY.PATH=VALUE",
              help="Override a protocol key before validating (repeatable).")
@click.option("--show", is_flag=True, help="Print the resolved protocol, defaults filled in.")
@_user_errors
def validate(protocol, overrides, show):
    """Check PROTOCOL; exit 0 when valid, else print FILE:LINE: key.path: fault and exit 2."""
    proto = _load(protocol, overrides)
    if show:
        import yaml

        click.echo(yaml.safe_dump(_resolved(proto), sort_keys=False, default_flow_style=None),
                   nl=False)
    else:
        click.echo(f"{protocol}: valid ({proto.world.name}, {len(proto.conditions)} conditions,"
                   f" {proto.seeds} seeds, {proto.episodes} episodes)")


@main.command()
@click.argument("results_dir", type=click.Path(file_okay=False))
@_user_errors
def plot(results_dir):
    """Redraw every figure of RESULTS_DIR from its CSV files alone."""
    from repro.analysis.plots import plot_all

    path = Path(results_dir)
    _check_metrics_rows(path)
    written = plot_all(path)
    click.echo(f"{len(written)} figure files in {path / 'figures'}/")


@main.command()
@click.argument("ablation", type=click.Path(dir_okay=False))
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Folder of the variants [default: results/ablations/<file name>].")
@click.option("--jobs", type=click.IntRange(1, 512), default=None,
              help="Worker processes [default: the number of cores].")
@click.option("--variant", "variants", multiple=True,
              help="Run only this variant (repeatable); the table covers every finished one.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@_user_errors
def ablate(ablation, out, jobs, variants, quiet):
    """Run the variants of an ABLATION file (a base protocol and named sets of --set
    overrides), each into its own results directory, and write ablation.md / ablation.csv
    comparing observation's advantage per behavior under each reading."""
    from repro.studies.ablation import run_ablation

    out_dir = Path(out) if out else Path("results") / "ablations" / Path(ablation).stem
    run_ablation(ablation, out_dir, jobs=jobs or os.cpu_count() or 1, progress=not quiet,
                 variants=list(variants) or None)
    click.echo(f"ablation table in {out_dir}/ablation.md")


@main.command()
@click.argument("ablation", type=click.Path(dir_okay=False))
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Folder of the variants [default: results/baselines/<file name>].")
@click.option("--no-plots", is_flag=True, help="Write the tables but not the figures.")
@_user_errors
def baselines(ablation, out, no_plots):
    """Tabulate a finished baselines study (run it first with `repro ablate ABLATION`): each
    learning rule's advantage over learning alone, and each recognizer's period rate, accuracy
    and latency, also on noisier demonstrations. Writes baselines.md, baselines.csv, figures/."""
    from repro.studies.baselines import run_baselines_report

    out_dir = Path(out) if out else Path("results") / "baselines" / Path(ablation).stem
    path = run_baselines_report(ablation, out_dir, plots=not no_plots)
    click.echo(path.read_text(), nl=False)


@main.command()
@click.argument("results_dirs", nargs=-1, required=True, type=click.Path(file_okay=False))
@click.option("--out", type=click.Path(dir_okay=False), default="runs/difficulty",
              show_default=True, help="Figure path without suffix (PNG and PDF are written; "
              "the committed results/difficulty is `make investigation`'s).")
@click.option("--behaviors", default=None, metavar="NAME[,NAME...]",
              help="Only these behaviors (e.g. shoot,pass for a soccer sweep) [default: all].")
@_user_errors
def difficulty(results_dirs, out, behaviors):
    """Draw observation's learning-speed advantage against task difficulty (how often random
    exploration succeeds, measured anew from each directory's protocol.yaml) for every
    behavior of RESULTS_DIRS, e.g. both worlds; also writes the numbers as CSV."""
    import matplotlib.style

    from repro.analysis.ablation import difficulty_points, plot_advantage_vs_difficulty, save_figure
    from repro.analysis.plots import STYLE
    from repro.fileio import atomic_write_text, csv_text
    from repro.pipeline.protocol import load_protocol
    from repro.studies.difficulty import random_exploration_success

    dirs = [Path(d) for d in results_dirs]
    for d in dirs:
        if not (d / "metrics.csv").is_file() or not (d / "protocol.yaml").is_file():
            raise ReproError("no metrics.csv and protocol.yaml here (not a results directory)",
                             str(d))
    try:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReproError(f"--out: cannot create the folder ({exc.strerror})", out) from None
    for suffix in (".png", ".pdf", ".csv"):
        _check_output_file(str(Path(out).with_suffix(suffix)), "--out")
    chosen = None if behaviors is None else [b.strip() for b in behaviors.split(",") if b.strip()]
    protocols = [load_protocol(d / "protocol.yaml") for d in dirs]
    if chosen is not None:
        known = {b for p in protocols for b in p.behaviors}
        unknown = [b for b in chosen if b not in known]
        if unknown or not chosen:
            raise ReproError(f"{', '.join(unknown) or 'none given'}: not a behavior of these "
                             f"studies (known: {', '.join(sorted(known))})", "--behaviors")
    diffs = [random_exploration_success(p) for p in protocols]
    points = difficulty_points(dirs, diffs, behaviors=chosen)
    with matplotlib.style.context(["default", STYLE]):
        paths = save_figure(plot_advantage_vs_difficulty(points), Path(out))
    atomic_write_text(Path(out).with_suffix(".csv"), csv_text(
        ["world", "study", "behavior", "axis", "random_success", "advantage", "ci_low",
         "ci_high"],
        points))
    click.echo(" ".join(str(p) for p in [*paths, Path(out).with_suffix(".csv")]))


@main.command()
@click.argument("results_dir", type=click.Path(file_okay=False))
@click.option("--condition", default="observation", show_default=True,
              help="Whose saved learners to examine.")
@click.option("--placements", type=click.IntRange(1), default=126, show_default=True,
              help="Evaluation placements for the rollouts (a spread-out subset).")
@click.option("--course", is_flag=True,
              help="Instead, replay each saved learner's learning (without its evaluation) and "
              "measure at every evaluation point when each module was first paid, eta^n on the "
              "successors V^o covers and the share of backups V^o decides; writes course.csv "
              "and course.md.")
@_user_errors
def mechanisms(results_dir, condition, placements, course):
    """Measure what observation does inside the trained learners of RESULTS_DIR: how much of
    the state space V^o covers, how many greedy choices it changed, and how well the greedy
    policy on V^o alone succeeds. Writes mechanisms.csv and mechanisms.md there."""
    from repro.fileio import atomic_write_text, csv_text
    from repro.studies.mechanisms import COLUMNS, mechanisms_markdown
    from repro.studies.mechanisms import mechanisms as measure

    path = Path(results_dir)
    if not (path / "protocol.yaml").is_file() or not (path / "models").is_dir():
        raise ReproError("no protocol.yaml and models/ here (not a results directory)",
                         str(path))
    if course:
        from repro.studies.mechanisms import COURSE_COLUMNS, course_markdown, learning_course

        rows = learning_course(path, condition=condition)
        if not rows:
            raise ReproError(f"no saved learners of condition {condition!r}",
                             str(path / "models"))
        atomic_write_text(path / "course.csv", csv_text(COURSE_COLUMNS, rows))
        text = course_markdown(rows)
        atomic_write_text(path / "course.md", text)
        click.echo(text, nl=False)
        return
    rows = measure(path, condition=condition, placements=placements)
    if not rows:
        raise ReproError(f"no saved learners of condition {condition!r}", str(path / "models"))
    atomic_write_text(path / "mechanisms.csv", csv_text(COLUMNS, rows))
    text = mechanisms_markdown(rows)
    atomic_write_text(path / "mechanisms.md", text)
    click.echo(text, nl=False)


@main.command()
@click.argument("results_dir", type=click.Path(file_okay=False))
@_user_errors
def report(results_dir):
    """Print, for each claim of the paper (C1-C6), the measured quantity with its 95% interval
    over seeds and a verdict, from the CSV files of RESULTS_DIR."""
    from repro.pipeline.runner import report as claims_report

    path = Path(results_dir)
    _check_metrics_rows(path)
    click.echo(claims_report(path), nl=False)


@main.command()
@click.argument("results_dir", type=click.Path(file_okay=False))
@click.option("--demos", type=click.IntRange(1, 1000), default=20, show_default=True,
              help="Demonstrations per behavior and kind of path, for every trained learner.")
@_user_errors
def fig4(results_dir, demos):
    """The paper's Fig. 4 measured on a `repro run protocols/grid.yaml` directory: the value
    rise, inverse planning and action matching along optimal, detoured and random grid paths;
    writes fig4.csv, fig4.md (with the verdict) and figures/fig4.png there."""
    from repro.studies.fig4 import run as run_fig4

    run_fig4(results_dir, demos=demos)
    click.echo(f"Fig. 4 in {results_dir}/ (fig4.md, fig4.csv, figures/fig4.png)")


@main.command()
@click.argument("world", type=Registered("WORLD", _world_names))
@click.argument("behavior")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Demonstration file to write [default: <world>-<behavior>.jsonl].")
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True,
              help="Seed of the expert's execution noise.")
@click.option("--gif", type=click.Path(dir_okay=False), default=None,
              help="Also draw the first demonstration as an animated GIF.")
@click.option("--models", type=click.Path(dir_okay=False), default=None,
              help="With --gif: trained modules (models/<condition>-seed<k>.npz) whose "
              "recognition is drawn beside the field.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Set a world parameter, as world.params.KEY in a protocol "
                   "(e.g. ball_actions=position); repeatable.")
@_user_errors
def demonstrate(world, behavior, out, seed, gif, models, as_json, overrides):
    """Run the scripted expert for BEHAVIOR of WORLD from every evaluation placement, write
    the demonstrations (JSON Lines) and print the expert's success rate."""
    from repro.pipeline.protocol import world_from_overrides
    from repro.worlds import demofile
    from repro.worlds.expert import demonstrate_all

    w = world_from_overrides(world, overrides)
    names = [b.name for b in w.behaviors]
    if behavior not in names:
        raise ReproError(f"unknown behavior {behavior!r} of world {world!r} "
                         f"(known: {', '.join(names)})")
    out = out or f"{world}-{behavior}.jsonl"
    _check_output_file(out, "--out")
    if gif:
        _check_output_file(gif, "--gif")
    if models:
        from repro.pipeline.models import load_models

        load_models(models)  # a bad models file is refused before anything is written
    demos = demonstrate_all(w, names.index(behavior), seed=seed)
    demofile.write(out, demos)
    if gif and models:
        from repro.studies.live import save_recognition_gif

        save_recognition_gif(models, demos[0], gif)
    elif gif:
        from repro.worlds.render import save_gif

        save_gif(w, demos[0], gif)
    rate = sum(d.success for d in demos) / len(demos)
    if as_json:
        click.echo(json.dumps({"world": world, "behavior": behavior, "success_rate": rate,
                               "n": len(demos)}))
    else:
        click.echo(f"{world} {behavior}: expert succeeded in {rate:.1%} of {len(demos)} "
                   f"placements; demonstrations in {out}")


@main.command()
@click.argument("models", type=click.Path(dir_okay=False))
@click.argument("demos", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object per demonstration.")
@click.option("--method", type=Registered("METHOD", _recognizers), default=None,
              help="Recognizer (value_rise: the paper's rise of value; see docs/method.md) "
              "[default: the one the models were trained with].")
@click.option("--value", type=Registered("READING", _value_readings), default=None,
              help="Value a module reads at the demonstrator's state (binned or "
              "interpolated) [default: the models' own].")
@click.option("--gif", type=click.Path(dir_okay=False), default=None,
              help="Also draw the first demonstration with its recognition as an animated GIF.")
@_user_errors
def recognize(models, demos, as_json, method, value, gif):
    """Recognize the demonstrations in DEMOS (JSON Lines) with the trained modules in MODELS
    (a models/<condition>-seed<k>.npz of a run): which behavior's value rises along each."""
    import zipfile

    from repro.studies.recognize import recognize as run_recognition

    if not Path(models).is_file():
        raise ReproError("no such models file (expected models/<condition>-seed<k>.npz of a "
                         "results directory)", models)
    if not zipfile.is_zipfile(models):
        raise ReproError("not a models file written by repro run (expected an .npz archive)",
                         models)
    if gif:
        _check_output_file(gif, "--gif")
    results = run_recognition(models, demos, method=method, value=value)
    if gif:
        from repro.studies.live import save_recognition_gif
        from repro.worlds.demofile import read as read_demos

        save_recognition_gif(models, read_demos(demos)[0], gif, method=method, value=value)
    if as_json:
        click.echo(json.dumps(results))
        return
    for i, r in enumerate(results):
        rates = " ".join(f"{k}={v:.2f}" for k, v in r["period_rate"].items())
        click.echo(f"{i}: label={r['label']} recognized={r['recognized'] or 'none'}  "
                   f"period rates: {rates}")
    labelled = [r for r in results if r["label"] is not None]
    hits = sum(r["recognized"] == r["label"] for r in labelled)
    unlabelled = len(results) - len(labelled)
    click.echo(f"{hits} of {len(labelled)} recognized as their label"
               + (f" ({unlabelled} without a label)" if unlabelled else ""))


@main.command()
@click.option("--json", "as_json", is_flag=True, help="Print the measurements as JSON.")
@click.option("--quick", is_flag=True, help="Fewer repetitions and a smaller workload.")
@click.option("--scaling", is_flag=True,
              help="Instead: time one trial against episodes, placements and behaviors (fitted "
                   "growth exponents), one paper-scale soccer trial, and the study against "
                   "workers, and predict 100 seeds on 20 workers; takes about ten minutes.")
def bench(as_json, quick, scaling):
    """Measure the cost of the study: each world's macro-step against its bare physics (also
    the evaluation macro-step, which checks only the rollout's own goal), rollouts per second,
    one evaluation point, planning a full module (sparse against the dense reference), and the
    speed-up of 2 workers over 1. Medians of repetitions; quote ratios."""
    if scaling:
        from repro.bench.scaling import format_scaling, scaling_benchmark

        res = scaling_benchmark(log=lambda line: click.echo(line, err=True))
        click.echo(json.dumps(res, indent=1) if as_json else format_scaling(res),
                   nl=not as_json)
        return
    from repro.bench.suite import format_report, run_all

    res = run_all(quick=quick)
    click.echo(json.dumps(res, indent=1) if as_json else format_report(res), nl=not as_json)


@main.command()
@click.argument("world", type=Registered("WORLD", _world_names))
@click.option("--models", type=click.Path(dir_okay=False), default=None,
              help="Trained modules (models/<condition>-seed<k>.npz of a run): show live "
              "recognition beside the field.")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Append each kept demonstration to this demonstration file.")
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True,
              help="Seed of the start placements.")
@click.option("--behavior", default=None,
              help="Label the demonstrations and end each when this behavior's goal is reached.")
@_user_errors
def play(world, models, out, seed, behavior):
    """Drive the demonstrator of WORLD yourself in a window (needs the extra `play`): arrows
    or WASD (tabletop: also the mouse, Space to grasp), Enter keeps a demonstration and starts
    the next, Backspace discards it, Esc quits. One frame per control period."""
    from repro.play import play as run_play

    kept = run_play(world, models=models, out=out, seed=seed, behavior=behavior,
                    log=click.echo)
    click.echo(f"{len(kept)} demonstration(s) kept" + (f" in {out}" if out and kept else ""))

