"""What observation does inside a trained learner, measured from its saved models.

For the learners of a results directory (``models/<condition>-seed<k>.npz``) and each module:

- ``observed_coverage``: share of the module's states with a positive observed value ``V^o``;
- ``decided_by_observation``: share of the states where the learner has tried some action in
  which its greedy choice with ``V'`` (own values and ``eta^n V^o``) shares no action with the
  greedy choice on its own values alone: decisions that observation changed;
- ``observed_policy_success``: success rate over evaluation placements of the greedy policy on
  ``V^o`` alone (``Q^o(s, a) = sum_s' P(s'|s,a) [R(s') + gamma V^o(s')]``, untried actions by
  the module's ``untried`` rule): how good a guide the observed values are by themselves;
- ``final_success``: the same rollouts with the learner's own greedy policy, for comparison.

``learning_course`` replays a saved learner's learning (the trial's own random streams,
without its evaluation) and measures at every evaluation point, for a behavior that gains from
watching and one that does not: when its module was first paid in an own episode, how far
``eta^n`` has decayed on the successors ``V^o`` covers, and the share of its backups the
observed value decides.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from repro.errors import ReproError
from repro.learning import BehaviorModule
from repro.pipeline import seeds as seed_streams
from repro.pipeline.components import build_learner, build_source
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.models import load_models, model_arrays, saved_recognition
from repro.pipeline.protocol import load_protocol
from repro.pipeline.rollouts import GreedyPolicy, greedy_rollout
from repro.pipeline.trial import run_phases
from repro.schema import TIE_TOL


def _greedy_sets(q: np.ndarray) -> list[set]:
    return [set(np.flatnonzero(row >= row.max() - TIE_TOL)) for row in q]


def q_table(module: BehaviorModule) -> np.ndarray:
    """(n_states, n_actions) Q of every state, as ``q_values`` gives it."""
    return np.array([module.q_values(s) for s in range(module.n_states)])


def observed_q_table(module: BehaviorModule) -> np.ndarray:
    """(n_states, n_actions) ``Q^o``: the learner's own forward model, valued by ``V^o``."""
    src, act, dst, cnt = module.forward_model()
    R, Vo, g = module.reward_model, module.observed_value, module.gamma
    S, A = module.n_states, module.n_actions
    q = np.zeros((S, A))
    n = np.zeros((S, A))
    np.add.at(n, (src, act), cnt)
    np.add.at(q, (src, act), cnt * (R[dst] + g * Vo[dst]))
    tried = n > 0
    q = np.divide(q, n, out=np.zeros_like(q), where=tried)
    untried = 0.0 if module.untried == "zero" else (R + g * Vo)[:, None]
    q = np.where(tried, q, untried)
    q[module.goal] = 0.0
    return q


def table_policy(table: np.ndarray, preference: np.ndarray) -> GreedyPolicy:
    """Greedy on a fixed (n_states, n_actions) Q table, ties by the preference array."""
    return GreedyPolicy(table.__getitem__, preference)


def module_mechanisms(module: BehaviorModule) -> dict[str, float]:
    """Coverage of ``V^o`` and the share of tried states whose greedy choice it changed."""
    own = BehaviorModule.from_state_dict(module.state_dict())
    own.set_observed([])
    own.plan(warm_start=False)
    with_obs, alone = _greedy_sets(q_table(module)), _greedy_sets(q_table(own))
    tried = [s for s in range(module.goal) if module.tried(s).any()]
    changed = sum(1 for s in tried if not (with_obs[s] & alone[s]))
    return {
        "observed_coverage": float(np.mean(module.observed_value[: module.goal] > 0)),
        "decided_by_observation": changed / len(tried) if tried else float("nan"),
    }


COLUMNS = ("condition", "seed", "behavior", "observed_coverage", "decided_by_observation",
           "observed_policy_success", "final_success")


def mechanisms_markdown(rows: list[dict]) -> str:
    """Means over seeds per behavior, as a Markdown table."""
    lines = ["| behavior | V^o > 0 (share of states) | greedy choices changed by V^o "
             "(share of tried states) | success of greedy on V^o alone | success of the "
             "learner's greedy policy | seeds |", "|---|---:|---:|---:|---:|---:|"]
    for b in dict.fromkeys(r["behavior"] for r in rows):
        mine = [r for r in rows if r["behavior"] == b]

        def mean(k, mine=mine):
            return float(np.nanmean([r[k] for r in mine]))

        lines.append(f"| {b} | {mean('observed_coverage'):.3f} | "
                     f"{mean('decided_by_observation'):.3f} | "
                     f"{mean('observed_policy_success'):.3f} | {mean('final_success'):.3f} | "
                     f"{len(mine)} |")
    return "\n".join(lines) + "\n"


def mechanisms(results_dir: str | os.PathLike, condition: str = "observation",
               placements: int = 126) -> list[dict]:
    """One row per (seed, module) of ``condition``'s saved learners (see the module docstring).
    Rollouts use every ``ceil(total / placements)``-th evaluation placement."""
    path = Path(results_dir)
    proto = load_protocol(path / "protocol.yaml", [f"evaluation.placements={placements}"])
    rows = []
    for model in sorted((path / "models").glob(f"{condition}-seed*.npz"),
                        key=lambda p: int(p.stem.rsplit("seed", 1)[1])):
        seed = int(model.stem.rsplit("seed", 1)[1])
        world, modules, _ = load_models(model)
        # The trial's own evaluation set-up (placements, tie-break preferences, rollout
        # length, hold), so these rollouts are the ones its evaluation would run.
        setup = EvaluationSetup(proto, seed)
        for j, m in enumerate(modules):
            pref, col = setup.preference[j], setup.goal_col[j]
            own = table_policy(q_table(m), pref)
            obs = table_policy(observed_q_table(m), pref)
            wins_own = wins_obs = 0
            for p in setup.placements:
                wins_own += greedy_rollout(world, m, col, own, p, setup.eval_steps,
                                           setup.hold_limit)[2]
                wins_obs += greedy_rollout(world, m, col, obs, p, setup.eval_steps,
                                           setup.hold_limit)[2]
            chosen = setup.placements
            rows.append({"condition": condition, "seed": seed, "behavior": m.name,
                         **module_mechanisms(m),
                         "observed_policy_success": wins_obs / len(chosen),
                         "final_success": wins_own / len(chosen)})
    return rows


COURSE_COLUMNS = ("condition", "seed", "episode", "own_episodes", "behavior",
                  "first_paid_own_episode", "paid_own_episodes", "observed_coverage",
                  "observed_weight", "observed_backup_share")


def successor_observation(module) -> tuple[float, float]:
    """Its backup's ``observation_share``: for the paper's rule (the mean ``eta^n`` over the
    successor entries ``V^o`` covers, the probability share where the observed value decides
    the backup), for implicit imitation (nan, the share of mentored states the confidence gate
    opens); (nan, nan) for a module with no backup rule (a model-free learner's)."""
    backup = getattr(module, "backup", None)
    if backup is None:
        return float("nan"), float("nan")
    return backup.observation_share(module)


def learning_course(results_dir: str | os.PathLike, condition: str = "observation") -> list[dict]:
    """One row per (seed, evaluation point after episode 0, module) of ``condition``'s saved
    learners, by replaying each trial's learning (see the module docstring). The replayed
    learner must end equal to the saved one, array for array, or a ``ReproError`` says so.
    ``first_paid_own_episode``: 1-based own episode in which the module's goal was first
    reached (shared experience: in any behavior's episode), empty before."""
    path = Path(results_dir)
    proto = load_protocol(path / "protocol.yaml")
    rows = []
    for model in sorted((path / "models").glob(f"{condition}-seed*.npz"),
                        key=lambda p: int(p.stem.rsplit("seed", 1)[1])):
        seed = int(model.stem.rsplit("seed", 1)[1])
        setup = EvaluationSetup(proto, seed)
        learner = build_learner(proto, setup,
                                seed_streams.stream(proto.seed, condition, seed, "modules"))
        journal: list = []
        first: list[int | None] = [None] * len(learner.modules)
        paid = [0] * len(learner.modules)
        seen = 0
        for episode, own in run_phases(proto, condition, seed, setup, learner,
                                       build_source(proto, setup), journal):
            for k, _, flags in journal[seen:]:
                for j in np.flatnonzero(flags):
                    paid[j] += 1
                    first[j] = k + 1 if first[j] is None else first[j]
            seen = len(journal)
            for j, m in enumerate(learner.modules):
                weight, decided = successor_observation(m)
                rows.append({"condition": condition, "seed": seed, "episode": episode,
                             "own_episodes": own, "behavior": m.name,
                             "first_paid_own_episode": "" if first[j] is None else first[j],
                             "paid_own_episodes": paid[j],
                             "observed_coverage": float(np.mean(m.observed_value[: m.goal] > 0)),
                             "observed_weight": weight, "observed_backup_share": decided})
        replayed = model_arrays(learner.modules, proto.world.name, dict(proto.world.params),
                                saved_recognition(proto.recognition))
        with np.load(model, allow_pickle=False) as saved:
            same = set(saved.files) == set(replayed) and all(
                np.array_equal(saved[k], replayed[k]) for k in saved.files if k in replayed)
        if not same:
            raise ReproError("the replayed learning does not end in the saved learner (was it "
                             "written by another version of repro?)", str(model))
    return rows


def course_markdown(rows: list[dict]) -> str:
    """Per behavior: the median first paid own episode over seeds, and the means over seeds of
    the observed weight and backup share at the first, middle and last evaluation points."""
    points = sorted({r["episode"] for r in rows})
    picks = [points[0], points[len(points) // 2], points[-1]]
    head = " | ".join(f"{k} at episode {e}" for e in picks
                      for k in ("eta^n on V^o", "backups V^o decides"))
    lines = [f"| behavior | first paid own episode (median over seeds) | {head} |",
             "|---|---:|" + "---:|" * (2 * len(picks))]
    for b in dict.fromkeys(r["behavior"] for r in rows):
        mine = [r for r in rows if r["behavior"] == b]
        last = [r for r in mine if r["episode"] == points[-1]]
        firsts = [r["first_paid_own_episode"] for r in last]
        never = sum(f == "" for f in firsts)
        med = float(np.median([np.inf if f == "" else f for f in firsts]))
        cells = [("never" if np.isinf(med) else f"{med:g}")
                 + (f" ({never} of {len(firsts)} never)" if never else "")]
        for e in picks:
            at = [r for r in mine if r["episode"] == e]
            for k in ("observed_weight", "observed_backup_share"):
                vals = [r[k] for r in at]
                cells.append("n/a" if all(np.isnan(vals)) else f"{np.nanmean(vals):.3f}")
        lines.append(f"| {b} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
