"""Load spectra (grmtool.output.spectra): rainflow against ASTM E1049-85's worked example and
streamed over chunks; the load duration distribution streamed exactly; the report's
equivalent loads from the same spectra."""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from grmtool import load_mechanism
from grmtool.analysis import inverse_dynamics
from grmtool.analysis.results import take
from grmtool.sizing import loads as ld
from grmtool.output.spectra import (Rainflow, SpectraCollector, _Ldd, rainflow_cycles,
                                    turning_points)

ROOT = Path(__file__).resolve().parents[2]


def _by_range(cycles):
    d = defaultdict(float)
    for r, _m, n in cycles:
        d[r] += n
    return dict(sorted(d.items()))


def test_astm_e1049_rainflow_example():
    # ASTM E1049-85 (2017) section 5.4.4, Fig. 6 and its table: ranges 3, 4, 6, 8, 9 with
    # counts 0.5, 1.5, 0.5, 1.0, 0.5
    got = _by_range(rainflow_cycles([-2, 1, -3, 5, -1, 3, -4, 4, -2]))
    assert got == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}


def test_rainflow_streamed_equals_whole_and_conserves_ranges():
    rng = np.random.default_rng(5)
    x = np.round(np.cumsum(rng.normal(size=20_000)), 1)       # with plateaus
    whole = rainflow_cycles(x)
    for cuts in ([1], [2, 3, 4, 5], list(range(100, 20_000, 997)), [19_999]):
        rf = Rainflow()
        for part in np.split(x, cuts):
            rf.add(part)
        assert rf.finish() == whole
    # the largest range counted is the signal's span (it is at least a half cycle)
    assert max(r for r, _, _ in whole) == pytest.approx(np.ptp(x))


def test_turning_points():
    x = np.array([0, 1, 1, 2, 1, 1, 1, 3, 3])
    assert turning_points(x).tolist() == [0, 3, 4, 7]


@pytest.mark.slow                     # compiles the reductions (numba)
def test_compiled_rainflow_is_the_python_ones(monkeypatch):
    """Rainflow.add by the compiled passes (chunks of COMPILED_MIN_SAMPLES or more) gives
    the turning points of turning_points and the cycles, stack and provisional points of
    the Python passes, exactly: plateaus, ties, NaN, short and constant signals, chunk
    joins."""
    pytest.importorskip("numba")
    from grmtool.output.streamkernels import _turning_points
    rng = np.random.default_rng(9)
    walk = np.round(np.cumsum(rng.normal(size=30_000)), 1)      # with plateaus
    nan = walk.copy()
    nan[[5, 6, 700, 29_999]] = np.nan
    cases = [walk, nan, np.zeros(50), np.array([1.0]), np.array([]), np.array([2.0, 1.0]),
             np.array([0, 1, 1, 2, 1, 1, 1, 3, 3], float), -np.abs(walk),
             np.repeat(rng.normal(size=300), 7)]
    for x in cases:
        idx = np.empty(x.size, np.int64)
        assert idx[:_turning_points(x, idx)].tolist() == turning_points(x).tolist()
    for x in (walk, nan, np.repeat(rng.normal(size=3000), 7)):
        for cuts in ([1], [2, 3, 4, 5], list(range(100, x.size, 997)), [x.size - 1]):
            got = {}
            for limit in (1, 10**9):
                monkeypatch.setattr(Rainflow, "COMPILED_MIN_SAMPLES", limit)
                rf = Rainflow()
                for part in np.split(x, cuts):
                    rf.add(part)
                state = (list(rf.stack), rf.last, rf.pending)
                got[limit] = (state, rf.finish())
            a, b = got[1], got[10**9]
            assert str(a) == str(b)            # NaN compares as text
            assert a[1] and len(a[1]) == len(b[1])


def test_ldd_nan_load_lands_in_the_last_bin():
    """A NaN load (short or long chunk, numpy or compiled path) is binned in the last load
    bin, its sums NaN there, and no index leaves the bins (it was converted to
    INT64_MIN)."""
    N = 60_000
    t = np.arange(N) * 1e-3
    angle = np.linspace(0, 30, N)
    f = 50 * np.sin(np.linspace(0, 20, N))
    f[123] = np.nan
    for n in (1000, N):
        a = _Ldd({"bending": 8.7}, 3)
        a.add(t[:n], f[:n], np.gradient(angle[:n], t[:n]), angle[:n])
        bad = np.isnan(a.data["load_time"])
        assert np.flatnonzero(bad.any(axis=(0, 2))).tolist() == [31]
        assert np.isfinite(a.data["time"]).all() and a.data["time"].sum() > 0


def test_ldd_streamed_weights_are_the_reports():
    rng = np.random.default_rng(2)
    N = 5000
    t = np.cumsum(rng.uniform(0.5e-3, 1.5e-3, N))
    q = np.cumsum(rng.normal(0, 0.01, N))
    f = 100 * np.sin(np.linspace(0, 20, N)) * np.linspace(1, 30, N)   # grows: bins double
    f[100:120] = 0.0
    w = ld.sample_revolutions(q)
    exps = {"bending": 8.7, "contact": 6.6}
    a = _Ldd(exps, 3)
    for sl in np.array_split(np.arange(N), 7):
        a.add(t[sl], f[sl], np.gradient(q, t)[sl], q[sl])
    assert a.data["revolutions"].sum() == pytest.approx(w.sum(), rel=1e-12)
    assert a.data["time"].sum() == pytest.approx(t[-1] - t[0], rel=1e-12)
    assert a.equivalent("bending") == pytest.approx(ld.equivalent_load(f, w, 8.7), rel=1e-12)
    fl = ld.flanks(t, f, w, exps)
    for k, name in enumerate(("positive", "negative")):
        for e in exps:
            assert a.equivalent(e, k) == pytest.approx(fl[name][f"equivalent_{e}"], rel=1e-12)
    # the bins hold their loads: each bin's mean load within its edges
    d = a.data
    for fk, lk, sk in zip(*np.nonzero(d["time"] > 0)):
        mean = d["load_time"][fk, lk, sk] / d["time"][fk, lk, sk]
        assert lk * a.load.h <= mean * (1 + 1e-12) and mean <= (lk + 1) * a.load.h * (1 + 1e-12)


def test_report_equivalent_loads_from_the_spectra():
    """The report's fatigue-equivalent tangential loads (overall and per flank) are those
    of the load spectra collected chunk by chunk from the same analysis."""
    from grmtool.sizing.report import build_report
    from grmtool.trajectory.cycle import Dwell, Move, duty_cycle
    path = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
    mech = load_mechanism(path)
    tr = duty_cycle([0, 0, 0], [Move([1.5, 0.6, -0.8], 0.8), Dwell(0.2), Move([-0.5, 0.2, 0.3], 0.6)],
                    return_to_start=True, return_duration=0.7, rate_hz=2000)
    r = inverse_dynamics(mech, tr.theta, tr.theta_d, tr.theta_dd, t=tr.t)
    rep = build_report(r).data
    for name, g in rep["gears"].items():
        st = g["settings"]
        col = SpectraCollector(mech, {"bending": st["bending_exponent"]["value"],
                                      "contact": st["contact_exponent"]["value"]})
        for sl in np.array_split(np.arange(r.samples), 5):
            col.add(take(r, sl))
        eq = col.gear_equivalents()[name]
        lo = g["loads"]
        for e in ("bending", "contact"):
            assert eq[f"equivalent_{e}"] == pytest.approx(lo["tangential"][f"equivalent_{e}"],
                                                          rel=1e-12)
            for fl in ("positive", "negative"):
                want = lo["flanks"][fl][f"equivalent_{e}"]
                got = eq["flanks"][fl][f"equivalent_{e}"]
                assert (got is None and (want is None or not np.isfinite(want))) or \
                    got == pytest.approx(want, rel=1e-12), (name, e, fl, got, want)


def test_column_and_block_peaks_agree():
    from grmtool.output.streamstats import block_peaks, column_peaks
    rng = np.random.default_rng(9)
    block = rng.normal(size=(5, 1001))
    block[2, 10] = block[2, 20] = 9.0           # a tie: the first, as numpy.argmax
    block[3] = 0.0
    k1, s1 = block_peaks(block)
    k2, s2 = column_peaks(list(block))
    assert k1.tolist() == k2.tolist() == np.argmax(np.abs(block), axis=1).tolist()
    assert np.array_equal(s1, s2)
    np.testing.assert_allclose(s1, np.einsum("ij,ij->i", block, block), rtol=1e-13)


@pytest.mark.slow                     # compiles the reductions (numba)
@pytest.mark.parametrize("cuts", [[60_000, 130_000], [7, 50_007, 100_100, 149_000]])
def test_compiled_ldd_pass_is_the_numpy_paths_to_the_bit(cuts):
    """_Ldd.add_columns (one compiled pass; speed and angle as ±1 combinations of joint
    columns) gives every bin sum of _Ldd.add on the matrix-vector products, bit for bit:
    growing bins, loads of 0 (the unloaded flank), samples without rotation, chunk joins.
    As in the collector, chunks under COMPILED_MIN_SAMPLES take _Ldd.add on both sides
    (numpy's power there is not the C library's pow that the compiled passes call)."""
    pytest.importorskip("numba")
    from grmtool.output.spectra import unit_combination
    from grmtool.output.streamstats import COMPILED_MIN_SAMPLES
    rng = np.random.default_rng(11)
    N = 200_000
    t = np.cumsum(rng.uniform(0.5e-3, 1.5e-3, N))
    Q = np.asfortranarray(np.cumsum(rng.normal(0, 0.01, (N, 4)), axis=0))
    Q[1000:5000] = Q[999]                                   # a dwell: no rotation
    QD = np.asfortranarray(np.gradient(Q, t, axis=0))
    f = 100 * np.sin(np.linspace(0, 40, N)) * np.linspace(1, 30, N)   # grows: bins double
    f[100:120] = 0.0
    f[3000:3100] = -0.0
    x1, x2 = rng.normal(size=N), np.abs(rng.normal(size=N))
    exps = {"bending": 8.7, "contact": 6.6}
    rows = [np.array([0, 1.0, 0, 0]), np.array([-1.0, 0, 0, 1.0]), np.array([0, 1.0, -1.0, 0])]
    for row in rows:
        combo = unit_combination(row)
        assert combo is not None
        for flanks, xs in ((3, (None, None)), (1, (x1, x2))):
            a, b = _Ldd(exps, flanks), _Ldd(exps, flanks)
            for sl in np.split(np.arange(N), cuts):
                a.add(t[sl], f[sl], QD[sl] @ row, Q[sl] @ row,
                      *(None if x is None else x[sl] for x in xs))
                if sl.size >= COMPILED_MIN_SAMPLES:
                    b.add_columns(t[sl], f[sl], QD[sl], Q[sl], combo,
                                  *(None if x is None else x[sl] for x in xs))
                else:
                    b.add(t[sl], f[sl], QD[sl] @ row, Q[sl] @ row,
                          *(None if x is None else x[sl] for x in xs))
            assert a.load.h == b.load.h and a.speed.h == b.speed.h
            for key in a.data:
                assert np.array_equal(a.data[key], b.data[key]), (row, flanks, key)
            assert a._prev == b._prev
    assert unit_combination(np.array([0, 2.0, 0, 0])) is None
    assert unit_combination(np.array([1.0, 1.0, 1.0, 0])) is None
    assert unit_combination(np.zeros(4)) is None


@pytest.mark.slow                     # compiles the reductions (numba)
def test_collector_compiled_and_numpy_chunks_agree(monkeypatch, tmp_path):
    """A collector fed long chunks by the compiled passes holds every bin sum, and writes
    the spectrum files and summary, of one fed the same chunks by _Ldd.add on numpy's
    products (``fused = False``), bit for bit; a gear whose rotation is no ±1 combination
    of joints takes the matrix-vector product path."""
    pytest.importorskip("numba")
    import grmtool.output.spectra as sp
    import grmtool.output.streamstats as ss
    from grmtool.trajectory.cycle import Dwell, Move, duty_cycle
    mech = load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml")
    tr = duty_cycle([0, 0, 0], [Move([1.5, 0.6, -0.8], 0.8), Dwell(0.2), Move([-0.5, 0.2, 0.3], 0.6)],
                    return_to_start=True, return_duration=0.7, rate_hz=60_000)
    r = inverse_dynamics(mech, tr.theta, tr.theta_d, tr.theta_dd, t=tr.t, engine="generated")
    parts = [take(r, sl) for sl in np.array_split(np.arange(r.samples), 2)]
    assert min(p.samples for p in parts) >= ss.COMPILED_MIN_SAMPLES
    real = sp.unit_combination
    taken = []

    def combo(row):                 # gear 1 as if its rotation had general coefficients
        taken.append(1)
        return None if row is mech.gears.rotation_j[1] else real(row)
    monkeypatch.setattr(sp, "unit_combination", combo)
    texts, cols = {}, {}
    for fused in (True, False):
        col = cols[fused] = SpectraCollector(mech)
        col.fused = fused
        for p in parts:
            col.add(p)
        d = tmp_path / str(fused)
        d.mkdir()
        summary = col.write(d)
        texts[fused] = (summary, {n: (d / n).read_bytes() for n in sp.SPECTRUM_FILES})
    assert taken
    for kind in ("gears", "bearings"):
        for name, a in getattr(cols[True], kind).items():
            b = getattr(cols[False], kind)[name]
            for key in a.data:
                assert np.array_equal(a.data[key], b.data[key]), (kind, name, key)
    assert texts[True] == texts[False]
