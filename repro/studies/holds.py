"""How one module's model is made, followed through a trial's learning: which holds its
transitions come from, what they say near its goal, and what its greedy policy then does
(used to show why, under `learner.shared_hold: acting`, soccer's approach_ball got worse
with experience: results/README.md, "Where a shared transition ends").

``follow`` replays a trial's learning (its own random streams, as ``repro mechanisms
--course`` does) and, at every evaluation point, reads the module's model at a few bins: per
action, how many transitions it counted, how many were recorded in holds the module itself
chose (``own``) and how many in the holds of another module (``shared``), where they went
(its goal, the same bin, elsewhere), ``Q`` and the greedy action; and the module's greedy
success over the evaluation placements. ``failures`` takes the greedy rollouts of one point
and names what the robot does where it fails: the last decisions of each failed rollout, as
(bin, action) pairs, counted.
"""

from __future__ import annotations

from collections import Counter

from repro.errors import ReproError
from repro.pipeline import seeds as seed_streams
from repro.pipeline.components import build_learner, build_source
from repro.pipeline.evaluation import EvaluationSetup
from repro.pipeline.protocol import Protocol
from repro.pipeline.rollouts import GreedyPolicy, greedy_rollout
from repro.pipeline.trial import run_phases

FOLLOW_COLUMNS = ("episode", "own_episodes", "bin", "action", "n", "n_own", "n_shared",
                  "p_goal", "p_stay", "p_other", "p_goal_own", "p_stay_own", "p_goal_shared",
                  "p_stay_shared", "q", "greedy", "success_rate")


class _Tagger:
    """Counts every transition module ``j`` records, by (state, action, successor, whether
    the module itself chose the held action), by wrapping its ``record`` and the learner's
    ``act`` (which says who chose)."""

    def __init__(self, learner, j: int):
        self.counts: Counter = Counter()
        self.target = -1
        module = learner.modules[j]
        inner_act, inner_record = learner.act, module.record

        def act(target, states, epsilon, rng):
            self.target = target
            return inner_act(target, states, epsilon, rng)

        def record(s, a, s_next, reward=None):
            if int(s) != module.goal:
                self.counts[int(s), int(a), int(s_next), self.target == j] += 1
            inner_record(s, a, s_next, reward)

        learner.act, module.record = act, record


def _success(setup: EvaluationSetup, module, j: int, cache: dict) -> tuple[float, list]:
    """Greedy success of module ``j`` over the placements, reusing a rollout whose decisions
    are unchanged (physics is deterministic); returns the rate and the rollouts."""
    policy = GreedyPolicy(module.q_values, setup.preference[j])
    out = []
    for i, p in enumerate(setup.placements):
        old = cache.get(i)
        if old is None or any(policy(s) != a for s, a in zip(old[0], old[1])):
            old = cache[i] = greedy_rollout(setup.world, module, setup.goal_col[j], policy, p,
                                            setup.eval_steps, setup.hold_limit)
        out.append(old)
    return sum(r[2] for r in out) / len(out), out


def follow(protocol: Protocol, condition: str, seed: int, behavior: str,
           bins: tuple[int, ...] = (0, 1, 2), keep_rollouts_at=()):
    """Replay trial (``condition``, ``seed``) of ``protocol`` and follow module ``behavior``.

    Returns (rows, rollouts): rows with ``FOLLOW_COLUMNS``, one per (evaluation point after
    episode 0, bin of ``bins``, action); ``rollouts[episode]`` the greedy rollouts
    (states, actions, reached) of every placement at each episode of ``keep_rollouts_at``.
    The bins are the module's flattened states (for a one-variable module, its bins)."""
    names = protocol.behavior_names()
    if behavior not in names:
        raise ReproError(f"unknown behavior {behavior!r} (known: {', '.join(names)})",
                         "--behavior")
    if condition not in protocol.conditions:
        raise ReproError(f"unknown condition {condition!r} (known: "
                         f"{', '.join(protocol.conditions)})", "--condition")
    j = names.index(behavior)
    setup = EvaluationSetup(protocol, seed)
    n_states = setup.layouts[j].n_states - 1
    if any(not 0 <= s < n_states for s in bins):
        raise ReproError(f"a state of {behavior} is 0..{n_states - 1}", "--bins")
    learner = build_learner(protocol, setup,
                            seed_streams.stream(protocol.seed, condition, seed, "modules"))
    tagger = _Tagger(learner, j)
    module = learner.modules[j]
    A = module.n_actions
    rows, kept, cache = [], {}, {}
    for episode, own in run_phases(protocol, condition, seed, setup, learner,
                                   build_source(protocol, setup)):
        rate, rollouts = _success(setup, module, j, cache)
        if episode in keep_rollouts_at:
            kept[episode] = rollouts
        policy = GreedyPolicy(module.q_values, setup.preference[j])
        for s in bins:
            q = module.q_values(s)
            for a in range(A):
                by = {flag: Counter() for flag in (True, False)}
                for (s0, a0, s1, mine), c in tagger.counts.items():
                    if s0 == s and a0 == a:
                        kind = "goal" if s1 == module.goal else "stay" if s1 == s else "other"
                        by[mine][kind] += c
                n_own, n_sh = sum(by[True].values()), sum(by[False].values())
                n = n_own + n_sh
                tot = by[True] + by[False]

                def share(counter, key, total):
                    return counter[key] / total if total else float("nan")

                rows.append({
                    "episode": episode, "own_episodes": own, "bin": s,
                    "action": setup.world.actions[a], "n": n, "n_own": n_own, "n_shared": n_sh,
                    "p_goal": share(tot, "goal", n), "p_stay": share(tot, "stay", n),
                    "p_other": share(tot, "other", n),
                    "p_goal_own": share(by[True], "goal", n_own),
                    "p_stay_own": share(by[True], "stay", n_own),
                    "p_goal_shared": share(by[False], "goal", n_sh),
                    "p_stay_shared": share(by[False], "stay", n_sh),
                    "q": float(q[a]), "greedy": int(policy(s) == a), "success_rate": rate})
    return rows, kept


def failures(rollouts: list, actions: tuple[str, ...], tail: int = 4) -> Counter:
    """The last ``tail`` decisions of every failed rollout, as a tuple of "bin:action"
    strings, counted over the failed rollouts."""
    out: Counter = Counter()
    for states, acts, ok in rollouts:
        if not ok:
            out[tuple(f"{s}:{actions[a]}" for s, a in zip(states[-tail:], acts[-tail:]))] += 1
    return out


def lost_placements(before: list, after: list) -> list[int]:
    """Indices of the placements a greedy policy reached its goal from in ``before`` and no
    longer in ``after`` (two lists of rollouts over the same placements)."""
    return [i for i, (b, a) in enumerate(zip(before, after)) if b[2] and not a[2]]


def follow_markdown(rows: list[dict], behavior: str) -> str:
    """A table per bin: each action's counts and where its transitions went, own holds
    against shared ones, Q and the greedy action, at every evaluation point."""
    lines = [f"## {behavior}: its model at each evaluation point", "",
             "n: transitions counted (own: in holds this module chose; shared: in other "
             "modules' holds); goal / stay: share reaching the goal / staying in the bin; "
             "* marks the greedy action.", ""]
    for s in sorted({r["bin"] for r in rows}):
        lines += [f"### bin {s}", "",
                  "| episode | success | action | n (own / shared) | goal | stay | goal own / "
                  "shared | stay own / shared | Q |", "|---:|---:|---|---|---:|---:|---|---|---:|"]
        for r in (r for r in rows if r["bin"] == s):
            lines.append(
                f"| {r['episode']} | {r['success_rate']:.2f} | {r['action']}"
                f"{' *' if r['greedy'] else ''} | {r['n']} ({r['n_own']} / {r['n_shared']}) | "
                f"{_f(r['p_goal'])} | {_f(r['p_stay'])} | {_f(r['p_goal_own'])} / "
                f"{_f(r['p_goal_shared'])} | {_f(r['p_stay_own'])} / {_f(r['p_stay_shared'])} | "
                f"{r['q']:.3f} |")
        lines.append("")
    return "\n".join(lines)


def _f(x: float) -> str:
    return "–" if x != x else f"{x:.2f}"


def holds_report(protocol: Protocol, condition: str, seed: int, behavior: str,
                 bins: tuple[int, ...], compare: int | None = None) -> tuple[list[dict], str]:
    """``follow``'s rows and a Markdown report: the model tables, the failures of the last
    point's greedy rollouts, and the placements lost between ``compare`` (default: the first
    point of highest success) and the last point, with what the robot does there."""
    rows, kept = follow(protocol, condition, seed, behavior, bins, keep_rollouts_at=_All())
    success = {r["episode"]: r["success_rate"] for r in rows}
    last = max(success)
    if compare is None:
        compare = max(success, key=lambda e: (success[e], -e))
    if compare not in kept:
        raise ReproError(f"not an evaluation point (they are {', '.join(map(str, kept))})",
                         "--compare")
    actions = EvaluationSetup(protocol, seed).world.actions
    lost = lost_placements(kept[compare], kept[last])
    n = len(kept[last])
    lines = [f"# {behavior}, {condition} seed {seed}, learner.shared_hold: "
             f"{protocol.learner.shared_hold}", "",
             "Greedy success at each evaluation point: "
             + ", ".join(f"{e}: {success[e]:.2f}" for e in sorted(success)) + ".", "",
             follow_markdown(rows, behavior),
             f"## The last point's failures (episode {last}): {sum(not r[2] for r in kept[last])}"
             f" of {n} placements", "", "| last four decisions (bin:action) | rollouts |",
             "|---|---:|"]
    lines += [f"| {' → '.join(k)} | {c} |" for k, c in failures(kept[last], actions)
              .most_common(8)]
    lost_tails = failures([kept[last][i] for i in lost], actions)
    lines += ["", f"## Placements lost between episode {compare} and {last}: {len(lost)} of "
              f"{n}", "", "| last four decisions at the end (bin:action) | placements |",
              "|---|---:|"]
    lines += [f"| {' → '.join(k)} | {c} |" for k, c in lost_tails.most_common(8)]
    return rows, "\n".join(lines) + "\n"


class _All:
    """Contains every episode: keep the rollouts of every evaluation point."""

    def __contains__(self, _) -> bool:
        return True


__all__ = ["FOLLOW_COLUMNS", "failures", "follow", "follow_markdown", "holds_report",
           "lost_placements"]
