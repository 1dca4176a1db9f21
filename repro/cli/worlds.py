"""A world by itself: demonstrate its expert, recognize demonstrations, play it by hand."""

from __future__ import annotations

import json
from pathlib import Path

import click

from repro.cli.base import (
    ListsChoices,
    Registered,
    answer_rules,
    check_output_file,
    main,
    recognizers,
    registered_worlds,
    user_errors,
    value_readings,
)
from repro.errors import ReproError


@main.command(cls=ListsChoices)
@click.argument("world", type=Registered("WORLD", registered_worlds))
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
@click.option("--set", "overrides", multiple=True, metavar="[world.params.]PARAM=VALUE",
              help="Set a world parameter, the protocol key world.params.PARAM as in "
                   "`repro run --set` (the prefix may be left out: ball_actions=position); "
                   "repeatable.")
@user_errors
def demonstrate(world, behavior, out, seed, gif, models, as_json, overrides):
    """Run the scripted expert for BEHAVIOR of WORLD from every evaluation placement, write
    the demonstrations (JSON Lines) and print the expert's success rate."""
    from repro.pipeline.protocol import world_from_overrides
    from repro.worlds import demofile
    from repro.worlds.expert import demonstrate_all

    # the same key path as `repro run --set`, or the parameter alone
    w = world_from_overrides(world, [o.removeprefix("world.params.") for o in overrides])
    names = [b.name for b in w.behaviors]
    if behavior not in names:
        raise ReproError(f"unknown behavior {behavior!r} of world {world!r} "
                         f"(known: {', '.join(names)})")
    out = out or f"{world}-{behavior}.jsonl"
    check_output_file(out, "--out")
    if gif:
        check_output_file(gif, "--gif")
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
                   f"placements; demonstrations in {out}" + (f", GIF in {gif}" if gif else ""))


@main.command(cls=ListsChoices)
@click.argument("models", type=click.Path(dir_okay=False))
@click.argument("demos", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object per demonstration.")
@click.option("--method", type=Registered("METHOD", recognizers), default=None,
              help="Recognizer, one of those listed below (see docs/method.md) [default: the "
              "one the models were trained with].")
@click.option("--value", type=Registered("READING", value_readings), default=None,
              help="Value a module reads at the demonstrator's state, one of those listed "
              "below [default: the models' own].")
@click.option("--answer", type=Registered("RULE", answer_rules), default=None,
              help="Rule that names one behavior per demonstration, one of those listed below "
              "[default: the models' own, else rewarded].")
@click.option("--gif", type=click.Path(dir_okay=False), default=None,
              help="Also draw the first demonstration with its recognition as an animated GIF.")
@user_errors
def recognize(models, demos, as_json, method, value, answer, gif):
    """Recognize the demonstrations in DEMOS (JSON Lines) with the trained modules in MODELS
    (a models/<condition>-seed<k>.npz of a run): which behaviors' values rise along each (the
    paper's set, over time) and the one behavior the answer rule names."""
    import zipfile

    from repro.pipeline.models import load_models
    from repro.studies.recognize import named_right, set_segments
    from repro.studies.recognize import recognize as run_recognition

    if not Path(models).is_file():
        raise ReproError("no such models file (expected models/<condition>-seed<k>.npz of a "
                         "results directory)", models)
    if not zipfile.is_zipfile(models):
        raise ReproError("not a models file written by repro run (expected an .npz archive)",
                         models)
    if gif:
        check_output_file(gif, "--gif")
    results = run_recognition(models, demos, method=method, value=value, answer=answer)
    if gif:
        from repro.studies.live import save_recognition_gif
        from repro.worlds.demofile import read as read_demos

        save_recognition_gif(models, read_demos(demos)[0], gif, method=method, value=value)
    if as_json:
        click.echo(json.dumps(results))  # machine output: JSON only
        return
    dt = load_models(models)[0].control_period
    for i, r in enumerate(results):
        named = " = ".join(r["answer"]) if len(r["answer"]) > 1 else r["recognized"] or "none"
        tie = " (a tie)" if len(r["answer"]) > 1 else ""
        click.echo(f"{i}: label={r['label']} answer={named}{tie}")
        runs = [f"{a:.1f}-{b:.1f} s {{{', '.join(names)}}}"
                for a, b, names in set_segments(r["set"], dt) if names]
        click.echo("   set: " + ("; ".join(runs) if runs else "empty (no g above the threshold)"))
        rates = " ".join(f"{k}={v:.2f}" for k, v in r["period_rate"].items())
        click.echo(f"   period rates: {rates}")
    for label, (k, n) in named_right(results).items():
        click.echo(f"{label}: {k} of {n} named right")
    unlabelled = sum(r["label"] is None for r in results)
    if unlabelled:
        click.echo(f"{unlabelled} demonstration(s) without a label")
    if gif:
        click.echo(f"GIF of the first demonstration in {gif}")


@main.command(cls=ListsChoices)
@click.argument("world", type=Registered("WORLD", registered_worlds))
@click.option("--models", type=click.Path(dir_okay=False), default=None,
              help="Trained modules (models/<condition>-seed<k>.npz of a run): show live "
              "recognition beside the field.")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Append each kept demonstration to this demonstration file.")
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True,
              help="Seed of the start placements.")
@click.option("--behavior", default=None,
              help="Label the demonstrations and end each when this behavior's goal is reached.")
@click.option("--screenshot", type=click.Path(dir_okay=False), default=None,
              help="Save the window to this PNG file when F12 is pressed and when it closes.")
@user_errors
def play(world, models, out, seed, behavior, screenshot):
    """Drive the demonstrator of WORLD yourself in a window (needs the extra `play`): arrows
    or WASD (tabletop: also the mouse, Space to grasp), Enter keeps a demonstration and starts
    the next, Backspace discards it, F12 saves --screenshot, Esc quits. One frame per control
    period."""
    from repro.play import play as run_play

    if screenshot:
        check_output_file(screenshot, "--screenshot")
    kept = run_play(world, models=models, out=out, seed=seed, behavior=behavior,
                    log=click.echo, screenshot=screenshot)
    click.echo(f"{len(kept)} demonstration(s) kept" + (f" in {out}" if out and kept else ""))
