"""Ablations: one base protocol run under several readings side by side.

An ablation file is YAML::

    base: ../soccer.yaml            # the protocol every variant starts from (relative path)
    overrides: [seeds=5]            # --set overrides applied to every variant (the scale)
    variants:                       # name -> overrides that make this reading
      default: []
      untried_zero: [learner.untried=zero]

Each variant runs into ``OUT/<variant>/`` as an ordinary results directory (so it resumes and
can be plotted or reported on its own); ``OUT/ablation.md`` and ``OUT/ablation.csv`` put the
variants side by side.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Annotated

from pydantic import BeforeValidator, Field, ValidationError

from repro.errors import ReproError
from repro.pipeline.protocol import Protocol, _parse_yaml, load_protocol, read_text
from repro.pipeline.protocol_spec import _as_tuple, _Model

Overrides = Annotated[tuple[str, ...], BeforeValidator(_as_tuple)]


class AblationSpec(_Model):
    """An ablation file (see the module docstring)."""

    base: str
    overrides: Overrides = ()
    variants: dict[Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")],
                   Overrides]
    x_label: str | None = None  # a numeric parameter the variants vary (a sensitivity study)
    x_values: dict[str, float] | None = None  # variant -> value of that parameter
    compare_to: str | None = None  # also tabulate every variant against this one's `self`


def load_ablation(path: str | os.PathLike) -> tuple[AblationSpec, dict[str, Protocol]]:
    """The ablation file and the resolved protocol of every variant (validated up front, so a
    bad variant is reported before anything runs)."""
    where = str(path)
    data, lines = _parse_yaml(read_text(path), where)
    try:
        spec = AblationSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"])
        line = lines.get(tuple(str(p) for p in err["loc"]), lines.get((), 1))
        raise ReproError(err["msg"], f"{where}:{line}", key or None) from None
    base = (Path(path).parent / spec.base).resolve()
    protocols = {}
    for name, extra in spec.variants.items():
        proto = load_protocol(base, [*spec.overrides, *extra])
        protocols[name] = proto
    if not protocols:
        raise ReproError("no variants", where, "variants")
    if spec.compare_to is not None and spec.compare_to not in protocols:
        raise ReproError(f"compare_to: {spec.compare_to!r} is not a variant (known: "
                         f"{', '.join(protocols)})", where, "compare_to")
    return spec, protocols


def _reuse_identical(protocol: Protocol, target: Path, root: Path) -> None:
    """Seed ``target`` with the finished trials of another study that resolves to the same
    protocol: a variant of another ablation under ``root`` (e.g. the baseline shared by several
    ablation files), a full study beside ``root`` (e.g. ``results/soccer`` for the
    ``model_based`` arm of ``results/model-free/soccer``, or ``results/soccer-push`` for the
    ``push`` variant of ``results/ablations/soccer-readings``), or a variant of another
    folder's ablation there. A trial is a pure function of its
    protocol and seed, so its file is the same whoever ran it; only the seeds this protocol
    runs are copied, and the runner still checks each file's identity before it skips a trial."""
    if (target / "trials").is_dir() and any((target / "trials").iterdir()):
        return
    from repro.pipeline.runner import trial_keys

    ident = protocol.identity()
    # Every study under the results folder that holds ``root`` (e.g. results/), nearest first.
    candidates = [*sorted(root.glob("*/*/identity.json")),
                  *sorted(root.parent.glob("*/identity.json")),
                  *sorted(root.parent.glob("*/*/*/identity.json"))]
    for other in candidates:
        try:
            same = json.loads(other.read_text()).get("identity") == ident
        except (OSError, ValueError):
            continue
        if not same or other.parent.resolve() == target.resolve():
            continue
        for key in trial_keys(protocol):
            trial = other.parent / "trials" / f"{key.stem}.json"
            model = other.parent / "models" / f"{key.stem}.npz"
            if trial.is_file() and model.is_file():
                (target / "trials").mkdir(parents=True, exist_ok=True)
                (target / "models").mkdir(parents=True, exist_ok=True)
                # The model first, then the trial file, as the runner itself saves them.
                shutil.copyfile(model, target / "models" / model.name)
                shutil.copyfile(trial, target / "trials" / trial.name)
        return


def run_ablation(path: str | os.PathLike, out: Path, jobs: int = 1, progress: bool = True,
                 variants: list[str] | None = None, tables_only: bool = False) -> Path:
    """Run every variant (or those named) into ``out/<variant>/``, then the side-by-side
    tables and figures. With ``tables_only`` nothing runs: the tables and figures are made
    from the variants' finished ``metrics.csv`` (a committed study, whose trial files are not
    kept, is redrawn so). Returns ``out``."""
    from repro.analysis.ablation import write_ablation
    from repro.pipeline.runner import run_protocol

    spec, protocols = load_ablation(path)
    chosen = variants or list(protocols)
    for name in chosen:
        if name not in protocols:
            raise ReproError(f"unknown variant {name!r} (known: {', '.join(protocols)})",
                             str(path))
    for name in [] if tables_only else chosen:
        _reuse_identical(protocols[name], out / name, out.parent)
        run_protocol(protocols[name], out / name, jobs=jobs, progress=progress)
    done = [n for n in protocols if (out / n / "metrics.csv").exists()]
    write_ablation(out, {n: spec.variants[n] for n in done}, spec.x_values, spec.x_label,
                   spec.compare_to)
    return out
