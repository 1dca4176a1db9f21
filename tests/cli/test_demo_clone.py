"""`make demo` on a fresh clone: it really runs the quick protocols (here reduced through the
Makefile's own DEMO_ARGS, so the same recipe runs in seconds), writes only into the git-ignored
runs/, leaves every tracked file as it was, and says where the results are and whether their
tables match the committed results/<name>/ byte for byte."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # out of make test-fast (see the Makefile)

ROOT = Path(__file__).resolve().parents[2]
REDUCED = ("--episodes 2 --seeds 1 --jobs 1 --quiet --no-plots --set evaluation.placements=4 "
           "--set evaluation.steps=20 --set learner.episode_steps=20")
TABLES = ("metrics.csv", "summary.csv", "traces.csv")


def make_demo(clone: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(clone)}
    # -o: the venv stamp counts as up to date; the tests' interpreter stands in for .venv
    return subprocess.run(
        ["make", "-o", ".venv/.installed", "demo", f"REPRO={sys.executable} -m repro.cli",
         f"DEMO_ARGS={REDUCED}"],
        cwd=clone, env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.skipif(shutil.which("make") is None or shutil.which("git") is None,
                    reason="needs make and git")
def test_make_demo_on_a_fresh_clone_runs_into_runs_and_leaves_the_tree_clean(tmp_path):
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True, timeout=120)
    done = make_demo(clone)
    assert done.returncode == 0, done.stderr
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"],
                            cwd=clone, capture_output=True, text=True, check=True).stdout
    assert status == "", status
    lines = done.stdout.strip().splitlines()
    for name in ("soccer-quick", "tabletop-quick"):
        for table in TABLES:
            assert (clone / "runs" / name / table).stat().st_size > 0
        [said] = [ln for ln in lines if ln.startswith(f"{name}: ")]
        assert f"results in runs/{name}/" in said
        assert f"differ from results/{name}/" in said  # a reduced study is not the committed one

    # Put the demo's tables in place of the committed ones: the same recipe must now say so.
    for name in ("soccer-quick", "tabletop-quick"):
        for table in TABLES:
            shutil.copyfile(clone / "runs" / name / table, clone / "results" / name / table)
    again = make_demo(clone)
    assert again.returncode == 0, again.stderr
    for name in ("soccer-quick", "tabletop-quick"):
        [said] = [ln for ln in again.stdout.splitlines() if ln.startswith(f"{name}: ")]
        assert f"match results/{name}/ byte for byte" in said
