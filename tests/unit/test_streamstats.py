"""The compiled peaks pass of the streamed summary (grmtool.output.streamstats.peaks_of) gives
numpy's numbers to the bit: the first index of the largest |value|, that |value|, Σ value²
in numpy's pairwise order, and the C library's hypot for bearing magnitudes."""
from __future__ import annotations

import numpy as np
import pytest

from grmtool.output import streamstats as ss

pytest.importorskip("numba")


def _numpy(specs):
    cols = [s[0] if len(s) == 1 else np.hypot(s[0], s[1]) for s in specs]
    k, sumsq = ss.column_peaks(cols)
    return k, np.array([abs(float(y[i])) for y, i in zip(cols, k)]), sumsq, cols


@pytest.mark.slow                     # compiles the reductions (numba)
@pytest.mark.parametrize("N", [ss.FUSED_MIN_SAMPLES, 50_001, 65_536, 200_003])
@pytest.mark.parametrize("threads", [1, 2])
def test_fused_peaks_are_numpys_to_the_bit(N, threads):
    rng = np.random.default_rng(N)
    O = rng.normal(size=(12, N)) * rng.uniform(1e-3, 1e4, size=(12, 1))
    O[3] = 0.0                                  # an all-zero column
    O[4, 100] = O[4, 900] = -1e6                # a tie, negative: the first
    specs = [(O[i],) for i in range(8)] + [(O[8], O[9]), (O[10], O[11]), (O[3], O[3])]
    specs += [(O[4],), (O[8],)]                # a row again; a row of a hypot, plain
    hyp = np.empty((3, N))
    calls = []
    real = ss._fused_kernel

    def spy():
        calls.append(1)
        return real()
    ss._fused_kernel, orig = spy, ss._fused_kernel
    try:
        k, peak, sumsq, made = ss.peaks_of(specs, n_threads=threads, hypot_out=hyp)
    finally:
        ss._fused_kernel = orig
    assert calls, "the compiled pass was not taken"
    kn, pn, sn, cols = _numpy(specs)
    assert k.tolist() == kn.tolist() and k[4] == 100
    assert np.array_equal(peak, pn) and np.array_equal(sumsq, sn)
    assert sorted(made) == [8, 9, 10]
    for c in made:
        assert np.array_equal(made[c], cols[c])
        assert np.shares_memory(made[c], hyp)   # written into the given buffer


def test_nan_and_foreign_columns_take_numpy():
    N = ss.FUSED_MIN_SAMPLES
    rng = np.random.default_rng(3)
    O = rng.normal(size=(4, N))
    O[1, 7] = np.nan
    other = rng.normal(size=N)                  # not a row of O
    specs = [(O[0],), (O[1],), (other,), (O[2], O[3]), (other, O[0])]
    k, peak, sumsq, made = ss.peaks_of(specs)
    kn, pn, sn, cols = _numpy(specs)
    assert k.tolist() == kn.tolist()
    np.testing.assert_array_equal(peak, pn)     # NaN where numpy gives NaN
    np.testing.assert_array_equal(sumsq, sn)
    assert np.array_equal(made[3], cols[3]) and np.array_equal(made[4], cols[4])


def test_short_or_loose_columns_take_numpy():
    rng = np.random.default_rng(4)
    O = rng.normal(size=(3, 1000))
    specs = [(O[0],), (O[1], O[2])]
    k, peak, sumsq, made = ss.peaks_of(specs)
    kn, pn, sn, cols = _numpy(specs)
    assert k.tolist() == kn.tolist()
    assert np.array_equal(peak, pn) and np.array_equal(sumsq, sn)


def test_compiled_hypot_is_the_c_librarys_to_the_bit():
    """The compiled hypot (glibc's algorithm) against np.hypot (the C library's): every
    branch (hypot_sample) and another random draw, bit for bit, NaN where NaN; on a C
    library it does not reproduce, hypot_port_ok is False and the C library's is used."""
    from grmtool.output.streamkernels import _hypot_row
    if not ss.hypot_port_ok():
        pytest.skip("this C library's hypot is not glibc's algorithm: the C library's is used")
    for seed in (20, 21):
        x, y = ss.hypot_sample(seed=seed)
        h = np.empty_like(x)
        _hypot_row(x, y, h)
        with np.errstate(all="ignore"):
            ref = np.hypot(x, y)
        assert np.array_equal(np.isnan(h), np.isnan(ref))
        keep = ~np.isnan(ref)
        assert np.array_equal(h[keep].view(np.uint64), ref[keep].view(np.uint64))
    # and the rows of a block, as the summary pass takes them
    rng = np.random.default_rng(7)
    O = rng.normal(size=(2, ss.FUSED_MIN_SAMPLES)) * 1e3
    O[1, :500] = 0.0
    *_, made = ss.peaks_of([(O[0], O[1])])
    assert np.array_equal(made[0].view(np.uint64), np.hypot(O[0], O[1]).view(np.uint64))


def test_long_columns_of_their_own_take_the_compiled_pass():
    """A long contiguous column that is no row of the block (the motor power, a product)
    takes the compiled pass too, with numpy's numbers; a NaN in it gives numpy's."""
    N = ss.FUSED_MIN_SAMPLES + 3
    rng = np.random.default_rng(8)
    O = rng.normal(size=(2, N))
    own = rng.normal(size=N) * 50.0
    own[17] = own[40_000] = -400.0
    with_nan = rng.normal(size=N)
    with_nan[5] = np.nan
    specs = [(O[0],), (own,), (O[1],), (with_nan,)]
    calls = []
    real = ss._fused_kernel
    ss._fused_kernel, orig = (lambda: calls.append(1) or real()), ss._fused_kernel
    try:
        k, peak, sumsq, _ = ss.peaks_of(specs)
        k2, peak2, sumsq2, _ = ss.peaks_of([(own,)])     # no block at all
    finally:
        ss._fused_kernel = orig
    assert len(calls) >= 2
    kn, pn, sn, _ = _numpy(specs)
    assert k.tolist() == kn.tolist() and k[1] == 17
    np.testing.assert_array_equal(peak, pn)
    np.testing.assert_array_equal(sumsq, sn)
    assert (k2[0], peak2[0], sumsq2[0]) == (kn[1], pn[1], sn[1])
