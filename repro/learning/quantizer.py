"""Uniform quantization of a module's state variables into one flat state index
(docs/method.md#quantizer)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class Quantizer:
    """Equal-width bins per variable, flattened row-major (the last variable varies fastest).

    Variable ``i`` has ``bins[i]`` bins of width ``(highs[i] - lows[i]) / bins[i]``; bin ``k``
    holds ``[low + k w, low + (k+1) w)``. Values outside the range clip to the first or last bin,
    so ``high`` itself falls in the last bin.
    """

    def __init__(self, lows: Sequence[float], highs: Sequence[float], bins: Sequence[int]):
        self.lows = np.asarray(lows, dtype=float).reshape(-1)
        self.highs = np.asarray(highs, dtype=float).reshape(-1)
        self.bins = np.asarray(bins, dtype=np.int64).reshape(-1)
        if not (len(self.lows) == len(self.highs) == len(self.bins)) or len(self.bins) == 0:
            raise ValueError("lows, highs and bins need one entry per variable")
        if np.any(self.highs <= self.lows) or np.any(self.bins < 1):
            raise ValueError("each variable needs high > low and at least one bin")
        self.n_states = int(np.prod(self.bins))
        # Plain-float copies for the one-point path, which runs at every decision of every
        # rollout; the same IEEE operations in the same order give the same bins as numpy.
        self._scalar = [(float(lo), float(hi - lo), int(n))
                        for lo, hi, n in zip(self.lows, self.highs, self.bins)]

    # The one-point paths truncate with int() where index floors: the two differ only on
    # (-inf, 0), where both bins clip to 0 (and both raise on nan and inf); int() is cheaper.

    def index_one(self, values) -> int:
        """Flat bin index of one point given as a sequence of k floats (fast path)."""
        flat = 0
        for v, (lo, span, n) in zip(values, self._scalar):
            k = int((v - lo) / span * n)
            flat = flat * n + (0 if k < 0 else n - 1 if k >= n else k)
        return flat

    def index_at(self, values, positions) -> int:
        """``index_one`` of ``values[i]`` for i in ``positions`` (one per variable): the bin of
        one point picked out of a longer vector, without building the picked list."""
        flat = 0
        for i, (lo, span, n) in zip(positions, self._scalar):
            k = int((values[i] - lo) / span * n)
            flat = flat * n + (0 if k < 0 else n - 1 if k >= n else k)
        return flat

    @property
    def n_vars(self) -> int:
        return len(self.bins)

    def index(self, values) -> int | np.ndarray:
        """Flat bin index.

        Args:
            values: (k,) one point, or (T, k) a sequence of points, k = number of variables.

        Returns:
            int for one point, (T,) int64 array for a sequence.
        """
        v = np.asarray(values, dtype=float)
        single = v.ndim == 1
        v = np.atleast_2d(v)
        if v.shape[1] != self.n_vars:
            raise ValueError(f"expected {self.n_vars} variables, got {v.shape[1]}")
        k = np.floor((v - self.lows) / (self.highs - self.lows) * self.bins).astype(np.int64)
        k = np.clip(k, 0, self.bins - 1)
        flat = np.ravel_multi_index(tuple(k.T), tuple(self.bins))
        return int(flat[0]) if single else flat

    def __repr__(self) -> str:
        return (f"Quantizer(lows={self.lows.tolist()}, highs={self.highs.tolist()}, "
                f"bins={self.bins.tolist()})")
