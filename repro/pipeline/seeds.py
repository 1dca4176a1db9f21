"""Randomness from identity: every stream a trial uses is keyed by (root seed, condition, seed
index, purpose), so trial k gives the same numbers whatever runs beside it or in which order."""

from __future__ import annotations

import zlib

import numpy as np

# Purposes get fixed numbers: adding a new purpose never shifts the streams of the old ones.
PURPOSES = {
    "learning": 1,  # starts and epsilon-greedy choices of learning episodes
    "observation": 2,  # starts, expert noise, observer noise and order of observed episodes
    "evaluation_demos": 3,  # the fixed recognition set (shared by all conditions of a seed)
    "evaluation": 4,  # tie-breaking of greedy evaluation rollouts
    "difficulty": 5,  # random-exploration rollouts that measure how hard a behavior is
    "modules": 6,  # the modules' own randomness (Dyna-Q's model sampling)
}


def _key(text: str) -> int:
    return zlib.crc32(text.encode("utf-8"))


def stream(root: int, condition: str | None, seed_index: int, purpose: str) -> np.random.Generator:
    """The generator for one purpose of one trial. ``condition=None`` gives a stream shared by
    every condition of seed ``seed_index`` (so conditions are compared on the same test set)."""
    cond = 0 if condition is None else 1 + _key(condition)
    seq = np.random.SeedSequence(entropy=root, spawn_key=(cond, seed_index, PURPOSES[purpose]))
    return np.random.Generator(np.random.PCG64(seq))
