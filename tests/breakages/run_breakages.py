"""Break the trial loop on purpose and show which behavior test catches each breakage.

Not part of the test suite (pytest collects only ``test_*.py``; this takes a few minutes).
Run from the repository root:

    PYTHONPATH=$PWD .venv/bin/python tests/breakages/run_breakages.py [NAME ...] [-- PYTEST ARGS]

Each breakage is one or more ``Edit(file, old text, new text)`` substitutions, each in the
file of ``repro/`` that holds the logic it breaks, each ``old`` occurring exactly once in its
file. For each breakage it copies ``repro/``, ``tests/`` and ``pyproject.toml`` into a
temporary directory, applies the substitutions there, runs pytest on the behavior tests with
that copy first on the path, and prints ``name [files] -> caught by test ...`` or ``NOT
CAUGHT``. Every substitution is checked to apply before anything runs; the unbroken copy runs
first and must pass. When the loop is rewritten, update the ``old``/``new``
texts (the descriptions say what each breaks) and rerun; exit status 1 if a breakage is not
caught, 2 if a substitution no longer applies or the unbroken copy fails.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TESTS = ["tests/test_trial_behavior.py"]
TRIAL = "repro/pipeline/trial.py"
EVALUATION = "repro/pipeline/evaluation.py"
COMPONENTS = "repro/pipeline/components.py"
SOURCES = "repro/pipeline/sources.py"
LEARNERS = "repro/learning/learners.py"


@dataclass(frozen=True)
class Edit:
    """Replace ``old`` (which must occur exactly once in ``path``) by ``new``."""

    path: str
    old: str
    new: str


@dataclass(frozen=True)
class Breakage:
    """One deliberate breakage: its edits, applied together (one or more, in any files)."""

    name: str
    description: str
    edits: tuple[Edit, ...]

    @property
    def files(self) -> str:
        return ", ".join(dict.fromkeys(e.path for e in self.edits))


def breakage(name: str, description: str, *edits: Edit) -> Breakage:
    return Breakage(name, description, tuple(edits))


BREAKAGES = [
    # -- the four a review found ------------------------------------------------------------------
    breakage(
        "only_practised_module_records",
        "only the practised module records own transitions (no shared experience)",
        Edit(LEARNERS, "        self.decisions += 1\n",
             "        self.decisions += 1\n        self.practised = target\n"),
        Edit(LEARNERS,
             "        for j, m in enumerate(self.modules):\n            if states[j] == m.goal:",
             "        for j, m in [(self.practised, self.modules[self.practised])]:\n"
             "            if states[j] == m.goal:"),
    ),
    breakage(
        "attribution_never_runs",
        "attribution and V^o never run: no trajectory goes to any module",
        Edit(LEARNERS,
             "        self.attributed = self.rule.attribute(self.history, self.modules, "
             "self.recognition,\n                                              self.cutoff)\n",
             "        self.attributed = [[] for _ in self.modules]\n"),
    ),
    breakage(
        "cache_reused_unchecked",
        "cached evaluation rollouts are reused without checking their greedy actions",
        Edit(EVALUATION, "if all(policy(st) == a for st, a in zip(visited, actions)):",
             "if True:"),
    ),
    breakage(
        "no_exploration",
        "no exploration: learning episodes act greedily whatever epsilon says",
        Edit(LEARNERS, "action = module.epsilon_greedy(states[target], epsilon, rng)",
             "action = module.greedy(states[target], rng)"),
    ),
    # -- our own ----------------------------------------------------------------------------------
    breakage(
        "attribution_only_at_the_end",
        "the history is assimilated only once, after the last evaluation (V^o never reaches "
        "the planning that is evaluated)",
        Edit(TRIAL, "            learner.assimilate()  # the whole history, with the current "
             "values\n", ""),
        Edit(TRIAL, "    result.models = model_arrays(",
             "    learner.assimilate()\n    result.models = model_arrays("),
    ),
    breakage(
        "planning_never_runs",
        "planning never runs: values stay zero",
        Edit(LEARNERS, "    def plan(self) -> None:\n        for m in self.modules:\n"
             "            m.plan()",
             "    def plan(self) -> None:\n        return"),
    ),
    breakage(
        "evaluation_explores",
        "the evaluation takes a non-greedy action at about one decision in five",
        Edit(EVALUATION, "        a = policy(s)\n",
             "        a = policy(s) if (len(visited) * 7 + s) % 5 else (s + len(visited)) % "
             "module.n_actions\n"),
    ),
    breakage(
        "observed_rewards_not_fed",
        "the rewards the demonstrator was seen to receive do not enter the reward models",
        Edit(LEARNERS, "        observe_trajectory_rewards(self.modules, state_vars, goals)\n",
             ""),
    ),
    breakage(
        "round_robin_stuck",
        "the practised behavior never advances: every own episode practises the first module",
        Edit(TRIAL, "target = own % len(learner.modules)", "target = 0"),
    ),
    breakage(
        "learning_stream_shared_by_conditions",
        "the learning stream is keyed without the condition, so all conditions of a seed explore "
        "alike",
        Edit(TRIAL, 'rng_learn = seeds.stream(protocol.seed, condition, seed_index, "learning")',
             'rng_learn = seeds.stream(protocol.seed, None, seed_index, "learning")'),
    ),
    breakage(
        "tie_break_per_condition",
        "the evaluation's tie-break preferences are drawn per condition (episode 0 no longer "
        "evaluates the same learner identically across conditions)",
        Edit(TRIAL, "    setup = EvaluationSetup(protocol, seed_index)\n",
             "    setup = EvaluationSetup(protocol, seed_index)\n"
             '    rng_pref = seeds.stream(protocol.seed, condition, seed_index, "evaluation")\n'
             "    setup.preference = [rng_pref.random(p.shape) for p in setup.preference]\n"),
    ),
    breakage(
        "hold_ignores_state_change",
        "an action is held for max_hold periods even after the practised module's state changed",
        Edit(EVALUATION, "        if module.project(x, False) != s_target:\n            break\n",
             ""),
    ),
    breakage(
        "goal_not_absorbing",
        "arrival at a goal is recorded as the bin the agent is in, not the absorbing goal state",
        Edit(LEARNERS, "nxt = m.goal if latched[j] else m.project(state_vars, False)",
             "nxt = m.project(state_vars, False)"),
    ),
    breakage(
        "episode_runs_past_goal",
        "a learning episode does not stop when the practised goal is reached",
        Edit(TRIAL, "while steps < setup.learn_steps and not flags[target]:",
             "while steps < setup.learn_steps:"),
    ),
    # -- possible only since the loop's parts sit behind their own interfaces ---------------------
    breakage(
        "source_ignores_shuffled_cycle",
        "the expert source draws each demonstration's behavior independently instead of from a "
        "shuffled cycle of the shown behaviors",
        Edit(SOURCES, "        if not self._queue:\n"
             "            self._queue = list(rng.permutation(self.shown))\n"
             "        return self.watch(int(self._queue.pop(0)), rng)",
             "        return self.watch(int(rng.choice(self.shown)), rng)"),
    ),
    breakage(
        "evaluator_wrong_goal_column",
        "the evaluator's rollouts of module j stop at the goal column of module j + 1",
        Edit(EVALUATION,
             "greedy_rollout(s.world, modules[j], s.goal_col[j], self.policies[j],",
             "greedy_rollout(s.world, modules[j], s.goal_col[(j + 1) % len(modules)], "
             "self.policies[j],"),
    ),
    breakage(
        "attribution_uses_recognition_threshold",
        "attribution's cut-off is read from recognition.threshold instead of "
        "observation.attribution_cutoff",
        Edit(COMPONENTS, "cutoff=protocol.observation.attribution_cutoff",
             "cutoff=protocol.recognition.threshold"),
    ),
]


def make_copy(tmp: Path, breakage: Breakage | None) -> None:
    shutil.copytree(ROOT / "repro", tmp / "repro",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "tests", tmp / "tests",
                    ignore=shutil.ignore_patterns("__pycache__", "breakages"))
    shutil.copy(ROOT / "pyproject.toml", tmp / "pyproject.toml")
    for edit in breakage.edits if breakage is not None else ():
        target = tmp / edit.path
        text = target.read_text()
        n = text.count(edit.old)
        if n != 1:
            raise LookupError(f"{breakage.name}: the old text occurs {n} times in {edit.path}")
        target.write_text(text.replace(edit.old, edit.new))
    for path in dict.fromkeys(e.path for e in (breakage.edits if breakage else ())):
        # A broken copy that does not even compile would "fail" every test for no reason.
        compile((tmp / path).read_text(), path, "exec")


def failing_tests(breakage: Breakage | None, pytest_args: list[str]) -> tuple[list[str], str]:
    """The test ids that fail (or error) with ``breakage`` applied, and pytest's last line."""
    with tempfile.TemporaryDirectory(prefix="repro-breakage-") as tmp:
        make_copy(Path(tmp), breakage)
        env = {**os.environ, "PYTHONPATH": tmp}
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-rfE", "-p", "no:cacheprovider", *TESTS,
             *pytest_args], cwd=tmp, env=env, capture_output=True, text=True)
    out = proc.stdout
    failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", out, flags=re.M)
    last = out.strip().splitlines()[-1] if out.strip() else proc.stderr.strip()[-200:]
    return [f.split("::", 1)[-1] for f in failed], last


def main(argv: list[str]) -> int:
    pytest_args = argv[argv.index("--") + 1:] if "--" in argv else []
    names = argv[: argv.index("--")] if "--" in argv else argv
    chosen = [b for b in BREAKAGES if not names or b.name in names]
    stale = [f"{b.name}: {e.path}: the old text occurs {n} times"
             for b in chosen for e in b.edits
             if (n := (ROOT / e.path).read_text().count(e.old)) != 1]
    if stale:
        print("SUBSTITUTIONS DO NOT APPLY:\n  " + "\n  ".join(stale))
        return 2
    failed, last = failing_tests(None, pytest_args)
    print(f"unbroken -> {last}", flush=True)
    if failed:
        print("the unbroken copy fails: " + ", ".join(failed))
        return 2
    missed = 0
    for b in chosen:
        try:
            failed, last = failing_tests(b, pytest_args)
        except LookupError as exc:
            print(f"{b.name} -> SUBSTITUTION DOES NOT APPLY ({exc})")
            return 2
        if failed:
            print(f"{b.name} [{b.files}] ({b.description}) -> caught by {len(failed)}: "
                  + ", ".join(failed), flush=True)
        else:
            missed += 1
            print(f"{b.name} [{b.files}] ({b.description}) -> NOT CAUGHT ({last})",
                  flush=True)
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
