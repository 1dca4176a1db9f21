"""The run of a protocol and what reads its results: run, validate, plot, report."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import click

from repro.cli.base import (
    check_output_file,
    load_cli_protocol,
    main,
    resolved,
    say,
    user_errors,
)
from repro.errors import ReproError


@main.command()
@click.argument("protocol", type=click.Path(dir_okay=False))
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Results directory [default: runs/<protocol name>, git-ignored; the committed "
              "results/ folders are written only when named here].")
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
@user_errors
def run(protocol, out, seeds, episodes, jobs, overrides, force, no_plots, quiet, executor,
        scheduler):
    """Run every trial of PROTOCOL (a YAML file) and write tables and figures.

    Each finished trial is saved at once; running the same command again resumes where it
    stopped. Seed k gives the same rows whatever --seeds, --jobs or completion order.
    """
    from repro.pipeline.runner import run_protocol

    if executor == "dask" and not scheduler:
        raise ReproError("--executor dask needs --scheduler tcp://HOST:PORT")
    proto = load_cli_protocol(protocol, overrides, seeds, episodes)
    if executor != "local":
        import logging

        # Interrupting a Dask client makes distributed's own sync() log an internal
        # NameError through tornado; the run's own one-line stop message is what counts.
        logging.getLogger("tornado.application").setLevel(logging.CRITICAL)
    out_dir = Path(out) if out else Path("runs") / proto.name
    jobs = jobs or os.cpu_count() or 1
    # With stderr closed there is nowhere to draw progress; the run itself goes on.
    run_protocol(proto, out_dir, jobs=jobs, force=force,
                 progress=not quiet and sys.stderr is not None, command=sys.argv,
                 plots=not no_plots, executor=executor, scheduler=scheduler,
                 log=click.echo, notice=lambda line: say(f"repro: note: {line}"))
    click.echo(f"results in {out_dir}/ (summary.md, metrics.csv, summary.csv, traces.csv"
               + (")" if no_plots else ", figures/)"))


@main.command()
@click.argument("protocol", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY.PATH=VALUE",
              help="Override a protocol key before validating (repeatable).")
@click.option("--show", is_flag=True, help="Print the resolved protocol, defaults filled in.")
@user_errors
def validate(protocol, overrides, show):
    """Check PROTOCOL; exit 0 when valid, else print every fault found in one pass (up to 20,
    one line each: FILE:LINE: key.path: fault, with the closest known name) and exit 2."""
    proto = load_cli_protocol(protocol, overrides)
    if show:
        import yaml

        click.echo(yaml.safe_dump(resolved(proto), sort_keys=False, default_flow_style=None),
                   nl=False)
    else:
        click.echo(f"{protocol}: valid ({proto.world.name}, {len(proto.conditions)} conditions,"
                   f" {proto.seeds} seeds, {proto.episodes} episodes)")


@main.command()
@click.argument("results_dir", type=click.Path(file_okay=False))
@user_errors
def plot(results_dir):
    """Redraw every figure of RESULTS_DIR from its CSV files and protocol.yaml, read once and
    checked against each other."""
    from repro.analysis.plots import draw_all
    from repro.pipeline.integrity import read_results

    path = Path(results_dir)
    results = read_results(path)  # read once, checked against its protocol
    written = draw_all(path / "figures", results.metrics, results.traces, world=results.world,
                       threshold=results.threshold)
    click.echo(f"{len(written)} figure files in {path / 'figures'}/")


@main.command()
@click.argument("results_dir", type=click.Path(file_okay=False))
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Also write the report (Markdown) to this file [default: print only].")
@user_errors
def report(results_dir, out):
    """Print, for each claim of the paper (C1-C6), the measured quantity with its 95% interval
    over seeds and a verdict, from the CSV files of RESULTS_DIR; then, per condition, which
    behavior each trial's final modules name for its test demonstrations (shown x named)."""
    from repro.fileio import atomic_write_text
    from repro.pipeline.integrity import read_results
    from repro.studies.answers import report as full_report

    results = read_results(Path(results_dir))
    if out:
        check_output_file(out, "--out")
    text = full_report(results)
    click.echo(text, nl=False)
    if out:
        atomic_write_text(Path(out), text)
        click.echo(f"wrote {out}", err=True)
