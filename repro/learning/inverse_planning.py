"""Recognition by Bayesian inverse planning: Baker, Saxe & Tenenbaum, "Action understanding as
inverse planning", Cognition 113 (2009), 329-349.

Each behavior module is one goal hypothesis. Under goal ``i`` the demonstrator acts by a
Boltzmann policy of the module's action values, ``P(a|s,i) ∝ exp(beta Q_i(s,a))``, and the
world moves by the module's own forward model, so a seen state change has likelihood
``P_i(s'|s) = sum_a P_i(s'|s,a) P(a|s,i)``. The observer sees states, never actions, hence the
sum over actions. The goal is filtered online as the hidden state of an HMM that may switch
goals between steps, after Baker et al.'s changing-goals model (their M2; there the new goal is
drawn from the goal prior, here uniformly among all M, the old one included):
``prior_t = (1 - switch) post_{t-1} + switch / M``, ``post_t ∝ prior_t * P_i(s_t|s_{t-1})``,
uniform at ``t = 0``. Baker et al. score observed actions on a known maze; here only state
changes are seen and each goal's dynamics are its module's learned forward model.

Choices the method leaves to us:

- every module has its own state space (its projection of the demonstrator's continuous
  state): step t under goal i uses module i's states ``s_i[t-1] -> s_i[t]``;
- never-seen transitions: ``P_i(s'|s) = max(sum_a ..., floor)``, so one step the model never
  saw cannot zero a goal for good;
- a step that stays (``s == s'``, frequent when the demonstration is read every control
  period while a module's state is coarse) is scored like any other, by the forward model's
  own ``P_i(s|s,a)``: the self-transitions it counted (held actions that timed out, and the
  other modules' share of every own transition) and, for untried pairs under the
  ``self_loop`` rule, 1. Models trained with ``until_change`` holds count few self-loops for
  their target behavior, so repeats there mostly fall to the floor, for every goal alike;
- a step into or within the module's goal state: the goal absorbs (``successor_probs`` gives
  1 for goal -> goal, and 0, i.e. the floor, for leaving it).
"""

from __future__ import annotations

import numpy as np

from repro.learning.recognition import RECOGNIZERS


def boltzmann(q: np.ndarray, beta: float) -> np.ndarray:
    """(A,) ``exp(beta q) / sum exp(beta q)``, computed stably."""
    z = beta * (np.asarray(q, dtype=float) - np.max(q))
    e = np.exp(z)
    return e / e.sum()


@RECOGNIZERS.register("inverse_planning", help="Bayesian inverse planning (Baker, Saxe & "
                      "Tenenbaum 2009): the posterior over goals of a Boltzmann-rational "
                      "demonstrator")
class InversePlanning:
    """Goal posterior of every module along a demonstration.

    Args:
        beta: inverse temperature of the Boltzmann policy (1 / value units).
        switch: probability per step that the goal is redrawn uniformly (``0 <= switch <= 1``).
        floor: lower bound of a step's likelihood (``floor > 0``).
        repeats: ``"score"`` (the default, as above) scores a step that stays in a module's
            state like any other; ``"skip"`` gives it likelihood 1 under that module's goal
            (no evidence for or against it), so only state changes move the posterior apart
            and the switching prior alone acts on the steps that stay. Not a protocol key: the
            ``repro baselines`` report uses it to measure what the repeats cost.
    """

    name = "inverse_planning"
    REPEATS = ("score", "skip")

    def __init__(self, beta: float = 10.0, switch: float = 0.01, floor: float = 1e-3,
                 repeats: str = "score"):
        if not beta >= 0.0 or not 0.0 <= switch <= 1.0 or not floor > 0.0:
            raise ValueError("need beta >= 0, 0 <= switch <= 1 and floor > 0")
        if repeats not in self.REPEATS:
            raise ValueError(f"repeats must be one of {self.REPEATS}, got {repeats!r}")
        self.beta = float(beta)
        self.switch = float(switch)
        self.floor = float(floor)
        self.repeats = repeats

    def params(self) -> dict:
        """The constructor's keyword arguments."""
        return {"beta": self.beta, "switch": self.switch, "floor": self.floor,
                "repeats": self.repeats}

    def likelihood(self, module, s: int, s_next: int) -> float:
        """``max(sum_a P(s_next|s,a) P(a|s), floor)`` under ``module`` as the goal."""
        pi = boltzmann(module.q_values(s), self.beta)
        p = float(np.dot(module.successor_probs(s, s_next), pi))
        return max(p, self.floor)

    def reliabilities(self, modules, states, values=None) -> np.ndarray:
        """(M, T) posterior of each goal at each step; column 0 is the uniform prior.

        Args:
            modules: M modules offering ``q_values(s) -> (A,)`` and
                ``successor_probs(s, s_next) -> (A,)``.
            states: M (T,) int sequences, ``states[i]`` the demonstration in module i's states.
            values: unused (the signature is shared with ``ValueRise``).
        """
        M = len(modules)
        seqs = [np.asarray(s, dtype=np.int64).reshape(-1) for s in states]
        if len(seqs) != M or len({len(s) for s in seqs}) > 1:
            raise ValueError("need one state sequence per module, all of one length")
        T = len(seqs[0]) if M else 0
        post = np.empty((M, T))
        if M == 0 or T == 0:
            return post
        cache: list[dict] = [{} for _ in modules]
        cur = np.full(M, 1.0 / M)
        post[:, 0] = cur
        for t in range(1, T):
            lik = np.empty(M)
            for i, (m, seq) in enumerate(zip(modules, seqs, strict=True)):
                key = (int(seq[t - 1]), int(seq[t]))
                if key[0] == key[1] and self.repeats == "skip":
                    lik[i] = 1.0
                    continue
                if key not in cache[i]:
                    cache[i][key] = self.likelihood(m, *key)
                lik[i] = cache[i][key]
            prior = (1.0 - self.switch) * cur + self.switch / M
            joint = prior * lik
            cur = joint / joint.sum()
            post[:, t] = cur
        return post
