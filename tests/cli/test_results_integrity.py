"""A careful user's bad day, as a corpus: results directories damaged between runs, files
copied by hand, runs nested in runs, closed and full output streams, OS errors on the way in
and out. Every case ends one of two ways: refused in one line ``repro: error: ...`` (exit 2,
nothing valid lost, no traceback), or recomputed to exactly the bytes an undisturbed run
writes."""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from repro.cli import main

# Two conditions, one seed, two evaluation points: a whole run in a few seconds.
MINI = """\
name: mini
world: {name: soccer}
behaviors: [approach_goal, shoot]
conditions:
  self: [{learn: 2}]
  observation: [{observe: 1}, {learn: 1}]
evaluation: {placements: 2, demonstrations: 1, steps: 10}
learner: {episode_steps: 10}
episodes: 2
seeds: 1
"""
# The same but for one behavior: another protocol (another identity, other rows).
OTHER = MINI.replace("name: mini", "name: other").replace("[approach_goal, shoot]",
                                                          "[approach_goal]")
TABLES = ("metrics.csv", "traces.csv", "summary.csv", "summary.md", "diagnostics.json")
QUICK = Path(__file__).resolve().parents[2] / "results" / "soccer-quick"


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def one_line_error(result, *words):
    assert result.exit_code == 2, (result.exit_code, result.output)
    text = result.output.strip()
    assert "Traceback" not in result.output, result.output
    assert "\n" not in text and text.startswith("repro: error: "), text
    for w in words:
        assert w in text, (w, text)
    return text


def snapshot(d: Path) -> dict:
    """Every file under ``d`` (relative path -> bytes)."""
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*"))
            if p.is_file() and p.name != ".lock"}


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    """One undisturbed run of MINI (and OTHER, for foreign files), made once."""
    base = tmp_path_factory.mktemp("pristine")
    (base / "mini.yaml").write_text(MINI)
    (base / "other.yaml").write_text(OTHER)
    for name in ("mini", "other"):
        result = cli("run", base / f"{name}.yaml", "--out", base / name, "--quiet", "--jobs", 1,
                     "--no-plots")
        assert result.exit_code == 0, result.output
    return base


@pytest.fixture
def run_dir(pristine, tmp_path):
    """A fresh copy of the pristine run, with the protocols beside it."""
    shutil.copytree(pristine / "mini", tmp_path / "run")
    for name in ("mini.yaml", "other.yaml"):
        shutil.copy(pristine / name, tmp_path / name)
    shutil.copytree(pristine / "other", tmp_path / "other")
    return tmp_path / "run"


def rerun(run_dir: Path, protocol: str = "mini", *extra, out: Path | None = None):
    """``repro run`` of a protocol beside ``run_dir`` into ``out`` (default ``run_dir``)."""
    return cli("run", run_dir.parent / f"{protocol}.yaml", "--out", out or run_dir, "--quiet",
               "--jobs", 1, "--no-plots", *extra)


# ---------------------------------------------------------------------------------------------
# The protocol of a directory: identity.json missing or unreadable


IDENTITY_DAMAGE = {
    "deleted": lambda p: p.unlink(),
    "empty": lambda p: p.write_text(""),
    "garbage": lambda p: p.write_bytes(b"\x00\xff{not json"),
    "null": lambda p: p.write_text("null"),
    "no_identity_key": lambda p: p.write_text('{"name": "mini"}'),
    "identity_not_a_string": lambda p: p.write_text('{"identity": 7}'),
    "another_protocols": lambda p: p.write_text('{"identity": "0123456789abcdef"}'),
}


@pytest.mark.parametrize("damage", IDENTITY_DAMAGE)
def test_a_different_protocol_is_refused_by_the_trial_files(run_dir, damage):
    """The trial files say whose directory it is; identity.json missing, unreadable or even
    naming another protocol does not let a different protocol replace them."""
    IDENTITY_DAMAGE[damage](run_dir / "identity.json")
    before = snapshot(run_dir / "trials") | snapshot(run_dir / "models")
    one_line_error(rerun(run_dir, "other"), "different protocol", "--force")
    assert snapshot(run_dir / "trials") | snapshot(run_dir / "models") == before


@pytest.mark.parametrize("damage", IDENTITY_DAMAGE)
def test_the_same_protocol_resumes_whatever_identity_json_says(run_dir, damage):
    """Never 'a different protocol' (nor the advice --force) when the trials are this one's:
    the run resumes, keeps every trial, recomputes nothing and repairs identity.json."""
    tables = {n: (run_dir / n).read_bytes() for n in TABLES}
    trials = snapshot(run_dir / "trials") | snapshot(run_dir / "models")
    IDENTITY_DAMAGE[damage](run_dir / "identity.json")
    result = rerun(run_dir)
    assert result.exit_code == 0, result.output
    assert "different protocol" not in result.output and "--force" not in result.output
    assert "the trial files here are of this protocol; they are kept" in result.output
    assert snapshot(run_dir / "trials") | snapshot(run_dir / "models") == trials
    assert {n: (run_dir / n).read_bytes() for n in TABLES} == tables
    assert json.loads((run_dir / "identity.json").read_text())["name"] == "mini"


def test_force_replaces_a_different_protocol(run_dir):
    (run_dir / "identity.json").unlink()
    result = rerun(run_dir, "other", "--force")
    assert result.exit_code == 0, result.output
    assert (run_dir / "metrics.csv").read_bytes() == (
        run_dir.parent / "other" / "metrics.csv").read_bytes()


# ---------------------------------------------------------------------------------------------
# Damaged trial and model files: recomputed, and the user told


def _cut(p: Path, keep: float) -> None:
    data = p.read_bytes()
    p.write_bytes(data[: int(len(data) * keep)])


def _trial_edit(fn):
    def damage(p: Path) -> None:
        data = json.loads(p.read_text())
        p.write_text(json.dumps(fn(data)))
    return damage


def _drop_row(d):
    d["metrics"].pop()
    return d


def _nan_measure(d):
    d["metrics"][0]["success_rate"] = float("nan")
    return d


def _text_measure(d):
    d["metrics"][0]["success_rate"] = "0.5"
    return d


def _wrong_episode(d):
    d["metrics"][0]["own_episodes"] = 99
    return d


def _before_the_answer_column(d):
    """A trial as written before metrics.csv had recognition_answer_accuracy."""
    for row in d["metrics"]:
        del row["recognition_answer_accuracy"]
    return d


TRIAL_DAMAGE = {
    "zero_bytes": lambda p: p.write_bytes(b""),
    "truncated": lambda p: _cut(p, 0.5),
    "null": lambda p: p.write_text("null"),
    "a_list": lambda p: p.write_text("[]"),
    "no_metrics": _trial_edit(lambda d: {k: v for k, v in d.items() if k != "metrics"}),
    "metrics_null": _trial_edit(lambda d: {**d, "metrics": None}),
    "a_row_missing": _trial_edit(_drop_row),
    "nan_measure": _trial_edit(_nan_measure),
    "text_measure": _trial_edit(_text_measure),
    "wrong_own_episodes": _trial_edit(_wrong_episode),
    "written_before_the_answer_column": _trial_edit(_before_the_answer_column),
    "traces_null": _trial_edit(lambda d: {**d, "traces": None}),
}

def _other_arrays(p: Path) -> None:
    """A valid archive holding none of the arrays a model must."""
    with open(p, "wb") as handle:
        np.savez(handle, x=np.zeros(1))


MODEL_DAMAGE = {
    "zero_bytes": lambda p: p.write_bytes(b""),
    "truncated": lambda p: _cut(p, 0.6),
    "one_byte_flipped": lambda p: p.write_bytes(
        p.read_bytes()[:200] + bytes([p.read_bytes()[200] ^ 0xFF]) + p.read_bytes()[201:]),
    "not_an_archive": lambda p: p.write_text("hello"),
    "arrays_missing": lambda p: _other_arrays(p),
    "deleted": lambda p: p.unlink(),
    # whole, and of this protocol, but another trial's: its trial file's hash tells
    "another_trials_model": lambda p: shutil.copy(p.parent / "observation-seed0.npz", p),
}


def _assert_recomputed(run_dir, result, tables, stem, said=True):
    assert result.exit_code == 0, result.output
    if said:
        assert f"trial {stem} is computed again" in result.output, result.output
    assert {n: (run_dir / n).read_bytes() for n in TABLES} == tables


@pytest.mark.slow
@pytest.mark.parametrize("damage", TRIAL_DAMAGE)
def test_a_damaged_trial_file_is_recomputed(run_dir, damage):
    tables = {n: (run_dir / n).read_bytes() for n in TABLES}
    good = (run_dir / "trials" / "observation-seed0.json").read_bytes()
    TRIAL_DAMAGE[damage](run_dir / "trials" / "observation-seed0.json")
    _assert_recomputed(run_dir, rerun(run_dir), tables, "observation-seed0")
    assert (run_dir / "trials" / "observation-seed0.json").read_bytes() == good


@pytest.mark.slow
@pytest.mark.parametrize("damage", MODEL_DAMAGE)
def test_a_damaged_model_file_is_recomputed(run_dir, damage):
    tables = {n: (run_dir / n).read_bytes() for n in TABLES}
    good = (run_dir / "models" / "self-seed0.npz").read_bytes()
    MODEL_DAMAGE[damage](run_dir / "models" / "self-seed0.npz")
    result = rerun(run_dir)
    _assert_recomputed(run_dir, result, tables, "self-seed0")
    assert (run_dir / "models" / "self-seed0.npz").read_bytes() == good


@pytest.mark.parametrize("damage", ["zero_bytes", "truncated", "arrays_missing"])
def test_recognize_refuses_a_damaged_model_in_one_line(run_dir, damage, tmp_path):
    MODEL_DAMAGE[damage](run_dir / "models" / "self-seed0.npz")
    demos = tmp_path / "d.jsonl"
    demos.write_text(json.dumps({"world": "soccer", "label": None, "frames": [
        {"t": 0.0, "demonstrator": [1, 1], "ball": [2, 2], "teammate": [3, 3]}]}) + "\n")
    one_line_error(cli("recognize", run_dir / "models" / "self-seed0.npz", demos),
                   "self-seed0.npz")


# ---------------------------------------------------------------------------------------------
# Mixed directories: files copied by hand are refused, naming them


def test_a_trial_copied_under_another_trials_name_is_refused(run_dir):
    trials = run_dir / "trials"
    shutil.copy(trials / "self-seed0.json", trials / "observation-seed0.json")
    before = snapshot(run_dir)
    text = one_line_error(rerun(run_dir), "observation-seed0.json", "self-seed0")
    assert "different protocol" not in text
    assert snapshot(run_dir) == before  # metrics.csv, summary.md and the manifest untouched


def test_a_trial_of_another_protocol_is_refused(run_dir):
    other = run_dir.parent / "other" / "trials" / "self-seed0.json"
    shutil.copy(other, run_dir / "trials" / "self-seed0.json")
    before = snapshot(run_dir)
    one_line_error(rerun(run_dir), "self-seed0.json", "another protocol")
    assert snapshot(run_dir) == before


def test_a_model_of_other_behaviors_is_refused(run_dir):
    shutil.copy(run_dir.parent / "other" / "models" / "self-seed0.npz",
                run_dir / "models" / "self-seed0.npz")
    before = snapshot(run_dir)
    one_line_error(rerun(run_dir), "self-seed0.npz", "behaviors")
    assert snapshot(run_dir) == before


def test_a_model_whose_world_disagrees_with_its_arrays_is_refused(run_dir, tmp_path):
    from repro.fileio import write_npz

    path = run_dir / "models" / "self-seed0.npz"
    arrays = dict(np.load(path))
    info = json.loads(str(arrays["_meta/info"]))
    arrays["_meta/info"] = np.array(json.dumps({**info, "world": "tabletop",
                                                "world_params": {}}))
    write_npz(tmp_path / "m.npz", arrays)
    demos = tmp_path / "t.jsonl"
    demos.write_text(json.dumps({"world": "tabletop", "label": None, "frames": [
        {"t": 0.0, "palm": [0.6, 0.1], "red_box": [1.05, 0.65], "blue_box": [0.5, 0.3]}]})
        + "\n")
    one_line_error(cli("recognize", tmp_path / "m.npz", demos), "m.npz", "approach_goal")


# ---------------------------------------------------------------------------------------------
# Nesting: no run inside another's directory, and --force removes only what a run wrote


@pytest.mark.parametrize("inner", ["figures", "models", "trials/deeper", "somewhere/else"])
def test_no_run_inside_another_runs_directory(run_dir, inner):
    before = snapshot(run_dir)
    one_line_error(rerun(run_dir, out=run_dir / inner), "inside the results directory",
                   str(run_dir))
    assert snapshot(run_dir) == before
    assert not (run_dir / inner).exists() or inner in ("figures", "models")


def test_no_run_around_another_runs_directory(run_dir):
    """A run already nested (say, made before this check) is not mixed with nor removed by a
    run, even with --force, into the directory around it."""
    nested = run_dir / "figures"
    shutil.copytree(run_dir.parent / "other", nested, dirs_exist_ok=True)
    before = snapshot(run_dir)
    one_line_error(rerun(run_dir, "mini", "--force"), "holds the results directory",
                   str(nested))
    assert snapshot(run_dir) == before


def test_force_removes_only_what_a_run_wrote(run_dir):
    mine = {run_dir / "figures" / "notes.txt": b"a person's notes",
            run_dir / "trials" / "README": b"keep me",
            run_dir / "models" / "my-own.npz.bak": b"backup",
            run_dir / "paper.pdf": b"%PDF"}
    for p, data in mine.items():
        p.write_bytes(data)
    (run_dir / "figures" / "success_rate.png").write_bytes(b"old figure")
    result = rerun(run_dir, "other", "--force")
    assert result.exit_code == 0, result.output
    assert all(p.read_bytes() == data for p, data in mine.items())
    assert not (run_dir / "figures" / "success_rate.png").exists()
    assert sorted(p.name for p in (run_dir / "trials").glob("*.json")) == [
        "observation-seed0.json", "self-seed0.json"]
    assert json.loads((run_dir / "trials" / "self-seed0.json").read_text())["identity"] == (
        json.loads((run_dir.parent / "other" / "identity.json").read_text())["identity"])


# ---------------------------------------------------------------------------------------------
# report and plot check what they read


def _results(tmp_path) -> Path:
    """A copy of the committed soccer-quick tables (no figures)."""
    d = tmp_path / "sq"
    d.mkdir()
    for name in ("metrics.csv", "traces.csv", "protocol.yaml"):
        shutil.copy(QUICK / name, d / name)
    return d


def _cut_lines(p: Path, n: int) -> None:
    p.write_text("".join(p.read_text().splitlines(keepends=True)[:n]))


def _replace_field(p: Path, line: int, column: int, value: str) -> None:
    lines = p.read_text().splitlines(keepends=True)
    cells = lines[line - 1].rstrip("\n").split(",")
    cells[column] = value
    lines[line - 1] = ",".join(cells) + "\n"
    p.write_text("".join(lines))


def _other_world(d: Path) -> None:
    shutil.copy(QUICK.parent / "tabletop-quick" / "protocol.yaml", d / "protocol.yaml")


READ_DAMAGE = {
    # case: (damage, words the one line must hold)
    "metrics_cut_short": (lambda d: _cut_lines(d / "metrics.csv", 5), ["metrics.csv", "missing"]),
    "metrics_last_row_gone": (lambda d: _cut_lines(d / "metrics.csv", 330),
                              ["metrics.csv", "1 of the 330", "missing"]),
    "metrics_only_header": (lambda d: _cut_lines(d / "metrics.csv", 1), ["only its header"]),
    "metrics_nan": (lambda d: _replace_field(d / "metrics.csv", 7, 5, "nan"),
                    ["metrics.csv:7", "finite"]),
    "metrics_inf": (lambda d: _replace_field(d / "metrics.csv", 9, 6, "inf"),
                    ["metrics.csv:9", "finite"]),
    "metrics_negative_inf": (lambda d: _replace_field(d / "metrics.csv", 3, 7, "-inf"),
                             ["metrics.csv:3", "finite"]),
    "metrics_unknown_seed": (lambda d: _replace_field(d / "metrics.csv", 4, 1, "7"),
                             ["metrics.csv:4", "does not imply"]),
    "metrics_wrong_own_episodes": (lambda d: _replace_field(d / "metrics.csv", 20, 3, "1"),
                                   ["metrics.csv:20", "does not imply"]),
    "protocol_of_the_other_world": (_other_world, ["metrics.csv:2", "not one of protocol.yaml",
                                                   "tabletop"]),
    "protocol_more_seeds": (lambda d: (d / "protocol.yaml").write_text(
        (d / "protocol.yaml").read_text().replace("seeds: 3", "seeds: 4")),
        ["metrics.csv", "missing", "seed 3"]),
    "protocol_missing": (lambda d: (d / "protocol.yaml").unlink(), ["no protocol.yaml"]),
    "protocol_not_yaml": (lambda d: (d / "protocol.yaml").write_text("world: [unclosed\n"),
                          ["protocol.yaml:"]),
    "traces_missing": (lambda d: (d / "traces.csv").unlink(), ["no traces.csv", "C4"]),
    "traces_cut_short": (lambda d: _cut_lines(d / "traces.csv", 100), ["traces.csv",
                                                                       "no traces of"]),
    "traces_nan": (lambda d: _replace_field(d / "traces.csv", 2, 7, "nan"), ["traces.csv",
                                                                            "finite"]),
    "metrics_missing": (lambda d: (d / "metrics.csv").unlink(), ["no metrics.csv"]),
    "metrics_a_directory": (lambda d: ((d / "metrics.csv").unlink(),
                                       (d / "metrics.csv").mkdir()), ["no metrics.csv"]),
}


@pytest.mark.parametrize("command", ["report", "plot"])
@pytest.mark.parametrize("case", READ_DAMAGE)
def test_report_and_plot_refuse_what_does_not_match_its_protocol(tmp_path, command, case):
    d = _results(tmp_path)
    damage, words = READ_DAMAGE[case]
    damage(d)
    one_line_error(cli(command, d), *words)
    assert not (d / "figures").exists()


def test_report_is_the_claims_a_run_writes(tmp_path):
    """From the committed tables alone, ``repro report`` gives the claims section of the
    committed summary.md (which the run made from its rows in memory), then says that the
    confusion of the named answer needs the models this copy lacks. The committed tables
    were written before metrics.csv had recognition_answer_accuracy: read all the same."""
    d = _results(tmp_path)
    result = cli("report", d)
    assert result.exit_code == 0, result.output
    claims = (QUICK / "summary.md").read_text().split("\n# Claims of the paper", 1)[1]
    text, answers = result.output.split("\n## The named answer at the last evaluation point", 1)
    assert text == "# Claims of the paper" + claims
    assert answers.startswith(" (soccer)\n\nNo `models/` here")


def _drop_column(p: Path, name: str) -> None:
    lines = [line.split(",") for line in p.read_text().splitlines()]
    k = lines[0].index(name)
    p.write_text("".join(",".join(f[:k] + f[k + 1:]) + "\n" for f in lines))


@pytest.mark.slow  # draws two directories' figures
def test_plot_draws_the_answer_accuracy_only_where_the_rows_have_it(tmp_path, run_dir):
    """Tables written before metrics.csv had recognition_answer_accuracy are plotted without
    its figure; a run of this version has it and gets it."""
    old = tmp_path / "old"
    shutil.copytree(run_dir, old)
    shutil.rmtree(old / "figures", ignore_errors=True)
    _drop_column(old / "metrics.csv", "recognition_answer_accuracy")
    assert cli("plot", old).exit_code == 0
    assert not list((old / "figures").glob("recognition_answer_accuracy*"))
    assert (old / "figures" / "recognition_period_rate.png").is_file()
    assert cli("plot", run_dir).exit_code == 0
    assert {p.name for p in (run_dir / "figures").glob("recognition_answer_accuracy*")} == {
        f"recognition_answer_accuracy{s}.{e}" for s in ("", "_own") for e in ("png", "pdf")}


def test_report_and_plot_refuse_an_answer_accuracy_that_is_not_a_number(run_dir):
    header = (run_dir / "metrics.csv").read_text().splitlines()[0].split(",")
    _replace_field(run_dir / "metrics.csv", 3, header.index("recognition_answer_accuracy"),
                   "nan")
    for command in ("report", "plot"):
        one_line_error(cli(command, run_dir), "metrics.csv:3",
                       "recognition_answer_accuracy", "finite")


def test_report_ends_with_the_named_answer_of_every_condition(run_dir):
    result = cli("report", run_dir)
    assert result.exit_code == 0, result.output
    answers = result.output.split("\n## The named answer at the last evaluation point", 1)[1]
    for condition in ("observation", "self"):
        assert f"### {condition} (episode 2): shown x named" in answers
    assert "| shown \\ named | approach_goal | shoot | tie | none | demonstrations |" in answers


# ---------------------------------------------------------------------------------------------
# Output streams: closed, full, or a reader that left


def _env() -> dict:
    """This tree's repro, in a child process."""
    return {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}


@pytest.mark.slow
def test_report_with_stdout_closed_says_so(tmp_path):
    d = _results(tmp_path)
    proc = subprocess.run(
        f'"{sys.executable}" -m repro.cli report "{d}" >&-', shell=True, capture_output=True,
        text=True, timeout=120,
        env=_env())
    assert proc.returncode == 2, proc
    assert proc.stderr.count("\n") == 1 and "standard output is closed" in proc.stderr


@pytest.mark.slow
def test_report_into_a_full_disk_says_so(tmp_path):
    d = _results(tmp_path)
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "repro.cli", "report", str(d)],
                              stdout=full, stderr=subprocess.PIPE, text=True, timeout=120,
                              env=_env())
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert "No space left on device" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.slow
def test_report_into_a_closed_pipe_exits_quietly(tmp_path):
    d = _results(tmp_path)
    proc = subprocess.Popen([sys.executable, "-m", "repro.cli", "report", str(d)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=_env())
    proc.stdout.close()  # the reader leaves before a byte is read
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141, err
    assert err == ""


@pytest.mark.slow
@pytest.mark.parametrize("redirect", ["2>/dev/full", "2>&-"])
def test_run_with_stderr_full_or_closed_still_runs(tmp_path, redirect):
    """Progress is lost, not the run."""
    (tmp_path / "mini.yaml").write_text(MINI)
    proc = subprocess.run(
        f'"{sys.executable}" -m repro.cli run mini.yaml --out out --jobs 1 --no-plots '
        f'{redirect}', shell=True, capture_output=True, text=True, timeout=300, cwd=tmp_path,
        env=_env())
    assert proc.returncode == 0, proc
    assert "results in out/" in proc.stdout
    assert (tmp_path / "out" / "summary.md").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("command", ["run mini.yaml --out out --jobs 1 --no-plots",
                                     "validate mini.yaml"])
def test_any_command_with_stdout_closed_says_so(tmp_path, command):
    (tmp_path / "mini.yaml").write_text(MINI)
    proc = subprocess.run(f'"{sys.executable}" -m repro.cli {command} >&-', shell=True,
                          capture_output=True, text=True, timeout=300, cwd=tmp_path, env=_env())
    assert proc.returncode == 2, proc
    assert proc.stderr.count("\n") == 1 and "standard output is closed" in proc.stderr
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------------------------------------
# OS errors on the way in and out: one line naming the path


def test_out_a_dangling_symlink(run_dir, tmp_path):
    link = tmp_path / "dangling"
    link.symlink_to(tmp_path / "nowhere")
    one_line_error(rerun(run_dir, out=link), "dangling", str(link))
    assert not (tmp_path / "nowhere").exists()


def test_out_a_symlink_loop(run_dir, tmp_path):
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    one_line_error(rerun(run_dir, out=tmp_path / "a"), "symbolic links", str(tmp_path / "a"))


@pytest.mark.parametrize("command", ["report", "plot"])
def test_report_and_plot_on_a_symlink_loop(tmp_path, command):
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    one_line_error(cli(command, tmp_path / "a"), "symbolic links", str(tmp_path / "a"))


def test_out_below_a_file(run_dir, tmp_path):
    (tmp_path / "plain").write_text("x")
    one_line_error(rerun(run_dir, out=tmp_path / "plain" / "out"), "plain")


@pytest.mark.parametrize("sub", ["figures", "trials", "models"])
def test_a_results_subfolder_that_is_a_file(run_dir, sub):
    shutil.rmtree(run_dir / sub)
    (run_dir / sub).write_text("not a folder")
    one_line_error(rerun(run_dir), sub)


def test_plot_with_figures_a_file(tmp_path):
    d = _results(tmp_path)
    (d / "figures").write_text("not a folder")
    one_line_error(cli("plot", d), "figures")


def _fail_with(monkeypatch, target, name, code):
    real = getattr(target, name)

    def failing(*args, **kwargs):
        path = args[0] if args else ""
        if str(path).startswith(str(failing.only)):
            raise OSError(code, os.strerror(code), str(path))
        return real(*args, **kwargs)

    monkeypatch.setattr(target, name, failing)
    return failing


@pytest.mark.parametrize("code", [errno.EROFS, errno.ENOSPC, errno.EACCES, errno.EIO])
def test_an_atomic_write_on_a_failing_file_system(tmp_path, monkeypatch, code):
    """The error is the write's, in one line naming the place, even when the cleanup of the
    temporary fails too (a read-only file system answers EROFS even for a missing file)."""
    from repro.errors import ReproError
    from repro.fileio import atomic_write_text

    failing = _fail_with(monkeypatch, os, "open", code)
    failing.only = tmp_path
    real_unlink = Path.unlink
    monkeypatch.setattr(Path, "unlink", lambda self, missing_ok=False: (
        _raise(OSError(code, os.strerror(code), str(self))) if str(self).startswith(
            str(tmp_path)) else real_unlink(self, missing_ok)))
    with pytest.raises(ReproError) as error:
        atomic_write_text(tmp_path / "summary.md", "text")
    assert str(error.value) == f"{tmp_path}: cannot write summary.md ({os.strerror(code)})"


def _raise(exc):
    raise exc


@pytest.mark.slow
@pytest.mark.parametrize("code", [errno.EROFS, errno.ENOSPC, errno.EACCES, errno.EIO])
def test_plot_on_a_failing_file_system(tmp_path, monkeypatch, code):
    """A read-only or full file system under plot: the cleanup of the temporary file fails
    too (EROFS even for a missing file), and the first error is still the one line."""
    d = _results(tmp_path)
    (d / "figures").mkdir()
    failing = _fail_with(monkeypatch, os, "open", code)
    failing.only = d / "figures"
    real_unlink = Path.unlink

    def unlink(self, missing_ok=False):
        if str(self).startswith(str(d / "figures")):
            raise OSError(code, os.strerror(code), str(self))
        return real_unlink(self, missing_ok)

    monkeypatch.setattr(Path, "unlink", unlink)
    one_line_error(cli("plot", d), os.strerror(code), "figures")


def test_disk_full_when_the_lock_is_taken(run_dir, monkeypatch):
    real = os.write

    def write(fd, data):
        if data.strip().isdigit():  # the pid written into .lock
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)

    monkeypatch.setattr(os, "write", write)
    before = snapshot(run_dir)
    one_line_error(rerun(run_dir), "No space left on device", ".lock")
    assert snapshot(run_dir) == before
    monkeypatch.setattr(os, "write", real)
    assert rerun(run_dir).exit_code == 0  # and the lock was let go


def test_disk_full_while_the_tables_are_written(run_dir, monkeypatch):
    failing = _fail_with(monkeypatch, os, "open", errno.ENOSPC)
    failing.only = run_dir / ".tmp-metrics.csv"
    before = (run_dir / "metrics.csv").read_bytes()
    one_line_error(rerun(run_dir), "metrics.csv", "No space left on device")
    assert (run_dir / "metrics.csv").read_bytes() == before
