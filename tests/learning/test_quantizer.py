"""Quantizer bins, checked by hand."""

import numpy as np
import pytest

from repro.learning import Quantizer


def test_bin_edges_one_variable():
    q = Quantizer([0.0], [1.0], [4])  # edges 0, .25, .5, .75, 1
    assert q.n_states == 4
    assert [q.index([v]) for v in (0.0, 0.2499, 0.25, 0.5, 0.74, 0.75, 0.999)] == [
        0, 0, 1, 2, 2, 3, 3]


def test_clipping():
    q = Quantizer([-1.0], [1.0], [2])
    assert [q.index([v]) for v in (-5.0, -1.0, 1.0, 7.0)] == [0, 0, 1, 1]


def test_row_major_flattening_by_hand():
    q = Quantizer([0, 0, 0], [2, 3, 4], [2, 3, 4])  # unit bins; index = (i*3 + j)*4 + k
    assert q.n_states == 24
    assert q.index([1.5, 2.5, 3.5]) == 23
    assert q.index([1.0, 0.0, 2.0]) == 12 + 2
    assert q.index([0.0, 1.0, 0.0]) == 4
    seq = q.index(np.array([[0, 0, 0], [0, 0, 1], [0, 1, 0], [1, 0, 0], [9, -9, 9]]))
    assert seq.dtype.kind == "i"
    np.testing.assert_array_equal(seq, [0, 1, 4, 12, 12 + 0 + 3])


def test_single_point_is_int_and_bad_shapes_raise():
    q = Quantizer([0, 0], [1, 1], [11, 11])
    assert isinstance(q.index([0.5, 0.5]), int)
    assert q.index([0.5, 0.5]) == 5 * 11 + 5
    with pytest.raises(ValueError, match=r"^expected 2 variables, got 3$"):
        q.index([0.5, 0.5, 0.5])
    with pytest.raises(ValueError):
        Quantizer([0], [0], [3])


def test_one_point_fast_path_matches_the_array_path_on_edges_and_outside():
    rng = np.random.default_rng(1)
    for _ in range(30):
        k = int(rng.integers(1, 4))
        lows = rng.uniform(-2, 1, k)
        highs = lows + rng.uniform(0.1, 5, k)
        bins = rng.integers(1, 31, k)
        q = Quantizer(lows, highs, bins)
        x = rng.uniform(lows - 1, highs + 1, (500, k))
        # exact bin edges, where rounding differences would show first
        x[:100] = lows + (highs - lows) * rng.integers(0, bins.max() + 1, (100, k)) / bins
        assert q.index(x).tolist() == [q.index_one(list(p)) for p in x]
        assert q.index(x).tolist() == [q.index_at(tuple(p), range(k)) for p in x]


def test_the_constructor_stores_float_ranges_and_int_bins_and_names_what_is_wrong():
    # ints for the ranges, a float for the bins: stored as floats and int64 (as files hold them)
    q = Quantizer([0, 1], [4, 3], [4.0, 2])
    assert repr(q) == "Quantizer(lows=[0.0, 1.0], highs=[4.0, 3.0], bins=[4, 2])"
    assert (q.lows.dtype, q.highs.dtype, q.bins.dtype) == (np.float64, np.float64, np.int64)
    one = Quantizer(0.0, 4.0, 4)  # one variable given as plain numbers
    assert (one.n_vars, one.n_states, one.index([2.5])) == (1, 4, 2)
    for lows, highs, bins in (([0], [1, 2], [3, 3]), ([], [], [])):
        with pytest.raises(ValueError, match=r"^lows, highs and bins need one entry per variable$"):
            Quantizer(lows, highs, bins)
    for lows, highs, bins in (([0], [1], [0]), ([1], [1], [3])):
        with pytest.raises(ValueError, match=r"^each variable needs high > low and at least one "
                           r"bin$"):
            Quantizer(lows, highs, bins)
