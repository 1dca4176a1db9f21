"""Studies over several runs or inside one: ablate, baselines, difficulty, mechanisms, bench."""

from __future__ import annotations

import json
import os
from pathlib import Path

import click

from repro.cli.base import check_output_file, main, study_dir, user_errors
from repro.errors import ReproError


@main.command()
@click.argument("ablation", type=click.Path(dir_okay=False))
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Folder of the variants [default: runs/<folder>/<file name>, e.g. "
              "runs/ablations/soccer for protocols/ablations/soccer.yaml].")
@click.option("--jobs", type=click.IntRange(1, 512), default=None,
              help="Worker processes [default: the number of cores].")
@click.option("--variant", "variants", multiple=True,
              help="Run only this variant (repeatable); the table covers every finished one.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--tables-only", is_flag=True,
              help="Run nothing: remake the side-by-side tables and figures from the variants' "
              "finished metrics.csv.")
@user_errors
def ablate(ablation, out, jobs, variants, quiet, tables_only):
    """Run the variants of an ABLATION file (a base protocol and named sets of --set
    overrides), each into its own results directory, and write ablation.md / ablation.csv
    comparing observation's advantage per behavior under each reading."""
    from repro.studies.ablation import run_ablation

    out_dir = Path(out) if out else study_dir(ablation)
    run_ablation(ablation, out_dir, jobs=jobs or os.cpu_count() or 1, progress=not quiet,
                 variants=list(variants) or None, tables_only=tables_only)
    click.echo(f"ablation table in {out_dir}/ablation.md (also ablation.csv, figures/)")


@main.command()
@click.argument("ablation", type=click.Path(dir_okay=False))
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Folder of the variants, as given to `repro ablate` [default: "
              "runs/<folder>/<file name>, as there].")
@click.option("--no-plots", is_flag=True, help="Write the tables but not the figures.")
@click.option("--figures-only", is_flag=True, help="Only redraw the figures, from the variants' "
              "metrics.csv (a committed study keeps no models, which the tables need).")
@user_errors
def baselines(ablation, out, no_plots, figures_only):
    """Tabulate a finished baselines study (run it first with `repro ablate ABLATION`): each
    learning rule's advantage over learning alone, and each recognizer's period rate, accuracy
    and latency, also on noisier demonstrations. Writes baselines.md, baselines.csv, figures/."""
    from repro.studies.baselines import run_baselines_report

    out_dir = Path(out) if out else study_dir(ablation)
    path = run_baselines_report(ablation, out_dir, plots=not no_plots,
                                figures_only=figures_only)
    if figures_only:
        click.echo(f"figures in {out_dir / 'figures'}/")
        return
    click.echo(path.read_text(), nl=False)
    click.echo(f"wrote {path} and baselines.csv" + ("" if no_plots else ", figures/")
               + f" in {out_dir}/", err=True)


@main.command()
@click.argument("results_dirs", nargs=-1, required=True, type=click.Path(file_okay=False))
@click.option("--out", type=click.Path(dir_okay=False), default="runs/difficulty",
              show_default=True, help="Figure path without suffix (PNG and PDF are written; "
              "the committed results/difficulty is `make investigation`'s).")
@click.option("--behaviors", default=None, metavar="NAME[,NAME...]",
              help="Only these behaviors (e.g. shoot,pass for a soccer sweep) [default: all].")
@user_errors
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
        check_output_file(str(Path(out).with_suffix(suffix)), "--out")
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
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Folder of the tables [default: RESULTS_DIR itself, beside its summary].")
@click.option("--course", is_flag=True,
              help="Instead, replay each saved learner's learning (without its evaluation) and "
              "measure at every evaluation point when each module was first paid, eta^n on the "
              "successors V^o covers and the share of backups V^o decides; writes course.csv "
              "and course.md.")
@user_errors
def mechanisms(results_dir, condition, placements, out, course):
    """Measure what observation does inside the trained learners of RESULTS_DIR: how much of
    the state space V^o covers, how many greedy choices it changed, and how well the greedy
    policy on V^o alone succeeds. Writes mechanisms.csv and mechanisms.md (into --out)."""
    from repro.fileio import csv_text
    from repro.studies.mechanisms import COLUMNS, mechanisms_markdown
    from repro.studies.mechanisms import mechanisms as measure

    path = Path(results_dir)
    dest = Path(out) if out else path
    if not (path / "protocol.yaml").is_file() or not (path / "models").is_dir():
        raise ReproError("no protocol.yaml and models/ here (not a results directory)",
                         str(path))
    if course:
        from repro.studies.mechanisms import COURSE_COLUMNS, course_markdown, learning_course

        rows = learning_course(path, condition=condition)
        if not rows:
            raise ReproError(f"no saved learners of condition {condition!r}",
                             str(path / "models"))
        text = course_markdown(rows)
        _write_tables(dest, "course", csv_text(COURSE_COLUMNS, rows), text)
        return
    rows = measure(path, condition=condition, placements=placements)
    if not rows:
        raise ReproError(f"no saved learners of condition {condition!r}", str(path / "models"))
    _write_tables(dest, "mechanisms", csv_text(COLUMNS, rows), mechanisms_markdown(rows))


def _write_tables(dest: Path, stem: str, csv: str, markdown: str) -> None:
    """STEM.csv and STEM.md into ``dest``; the Markdown on stdout, what was written on stderr."""
    from repro.fileio import atomic_write_text

    try:
        dest.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReproError(f"--out: cannot create the folder ({exc.strerror})", str(dest)) from None
    atomic_write_text(dest / f"{stem}.csv", csv)
    atomic_write_text(dest / f"{stem}.md", markdown)
    click.echo(markdown, nl=False)
    click.echo(f"wrote {dest / stem}.csv and {dest / stem}.md", err=True)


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
@click.argument("results_dir", type=click.Path(file_okay=False))
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Markdown file for the tables (a CSV of the counts is written beside it) "
              "[default: print them].")
@click.option("--placements", type=click.IntRange(1), default=None,
              help="Use every k-th evaluation placement, for a quick look [default: all].")
@click.option("--view", type=click.Choice(["true", "observed"]), default="true",
              show_default=True,
              help="The demonstrations as recorded, or seen through the world's noisy observer "
              "(the view a trial's observer has).")
@user_errors
def answers(results_dir, out, placements, view):
    """How often each answer rule names the shown behavior: the final modules of every seed in
    RESULTS_DIR name the scripted expert's demonstrations of every behavior from every
    evaluation placement, under every rule side by side (confusion matrices shown x named)."""
    from repro.fileio import atomic_write_text, csv_text
    from repro.studies.answers import (
        BUDGET_COLUMNS,
        COLUMNS,
        WHY_COLUMNS,
        answer_rows,
        answers_markdown,
    )

    if out:
        check_output_file(out, "--out")
    rows, budget, why = answer_rows(results_dir, placements=placements, view=view,
                               progress=lambda name: click.echo(f"named with {name}", err=True))
    from repro.pipeline.models import load_models

    world = load_models(sorted(Path(results_dir, "models").glob("*.npz"))[0])[0].name
    text = answers_markdown(rows, budget, why, world)
    if out:
        atomic_write_text(out, text + "\n")
        csv_path = Path(out).with_suffix(".csv")
        budget_path = Path(out).with_name(Path(out).stem + "-budget.csv")
        why_path = Path(out).with_name(Path(out).stem + "-why.csv")
        atomic_write_text(csv_path, csv_text(COLUMNS, rows))
        atomic_write_text(budget_path, csv_text(BUDGET_COLUMNS, budget))
        atomic_write_text(why_path, csv_text(WHY_COLUMNS, why))
        click.echo(f"wrote {out}, {csv_path}, {budget_path} and {why_path}")
    else:
        click.echo(text)


# the docstring's first sentence ends at "Fig." in the command list; say it whole
@main.command(short_help="The paper's Fig. 4: three recognizers along grid paths.")
@click.argument("results_dir", type=click.Path(file_okay=False))
@click.option("--demos", type=click.IntRange(1, 1000), default=20, show_default=True,
              help="Demonstrations per behavior and kind of path, for every trained learner.")
@user_errors
def fig4(results_dir, demos):
    """The paper's Fig. 4 measured on a `repro run protocols/grid.yaml` directory: the value
    rise, inverse planning and action matching along optimal, detoured and random grid paths;
    writes fig4.csv, fig4.md (with the verdict) and figures/fig4.png there."""
    from repro.studies.fig4 import run as run_fig4

    run_fig4(results_dir, demos=demos)
    click.echo(f"Fig. 4 in {results_dir}/ (fig4.md, fig4.csv, figures/fig4.png)")


@main.command()
@click.argument("protocol", type=click.Path(dir_okay=False))
@click.option("--behavior", default="approach_ball", show_default=True,
              help="The module to follow.")
@click.option("--condition", default="observation", show_default=True,
              help="Whose learning to replay.")
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True,
              help="The trial's seed index.")
@click.option("--bins", default="0,1", show_default=True, metavar="S[,S...]",
              help="The module's states to read its model at.")
@click.option("--compare", type=click.IntRange(0), default=None, metavar="EPISODE",
              help="Also name the placements the greedy policy reaches its goal from at this "
              "evaluation point and no longer at the last [default: the point of highest "
              "success].")
@click.option("--set", "overrides", multiple=True, metavar="KEY.PATH=VALUE",
              help="Override a protocol key, e.g. --set learner.shared_hold=own (repeatable).")
@click.option("--out", type=click.Path(file_okay=False), required=True,
              help="Folder of holds.csv and holds.md.")
@user_errors
def holds(protocol, behavior, condition, seed, bins, compare, overrides, out):
    """Follow one module of one trial of PROTOCOL through its learning: at every evaluation
    point, where its transitions near its goal came from (holds it chose, or other modules'),
    where they went, Q and the greedy action per bin, and its greedy success; and what its
    greedy rollouts do where they fail at the end. Writes holds.csv and holds.md."""
    from repro.cli.base import load_cli_protocol
    from repro.fileio import csv_text
    from repro.studies.holds import FOLLOW_COLUMNS, holds_report

    try:
        states = tuple(int(b) for b in bins.split(",") if b.strip())
    except ValueError:
        raise ReproError(f"not a list of state indices: {bins!r}", "--bins") from None
    proto = load_cli_protocol(protocol, overrides)
    rows, text = holds_report(proto, condition, seed, behavior, states, compare)
    _write_tables(Path(out), "holds", csv_text(FOLLOW_COLUMNS, rows), text)


@main.command()
@click.argument("protocol", type=click.Path(dir_okay=False))
@click.option("--episodes", type=click.IntRange(1), default=10000, show_default=True,
              help="Exploratory episodes (random actions, round-robin practice).")
@click.option("--results", type=click.Path(file_okay=False), default=None,
              help="A results directory of the same protocol whose final learners are set "
              "beside the ceiling [default: none].")
@click.option("--set", "overrides", multiple=True, metavar="KEY.PATH=VALUE",
              help="Override a protocol key (repeatable).")
@click.option("--out", type=click.Path(file_okay=False), required=True,
              help="Folder of ceiling.csv and ceiling.md.")
@user_errors
def ceiling(protocol, episodes, results, overrides, out):
    """The ceiling of PROTOCOL's state space: each module's greedy success over the evaluation
    placements when its model is estimated from EPISODES exploratory episodes with shared
    experience, beside the final learners of --results and the scripted expert. Writes
    ceiling.csv and ceiling.md."""
    from repro.cli.base import load_cli_protocol
    from repro.fileio import csv_text
    from repro.studies.ceiling import COLUMNS, ceiling_markdown, ceiling_rows

    if results and not (Path(results) / "metrics.csv").is_file():
        raise ReproError("no metrics.csv here (not a results directory)", results)
    proto = load_cli_protocol(protocol, overrides)
    rows = ceiling_rows(proto, episodes, results)
    title = f"{proto.name}, learner.shared_hold: {proto.learner.shared_hold}"
    _write_tables(Path(out), "ceiling", csv_text(COLUMNS, rows), ceiling_markdown(rows, title))
