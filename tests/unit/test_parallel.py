"""Threads over samples (grmtool.parallel): the same numbers, bit for bit, for any count."""
from __future__ import annotations

import numpy as np
import pytest

from grmtool import load_mechanism
from grmtool.analysis import inverse_dynamics
from grmtool.parallel import run_compiled_threads, set_threads, split, threads
from grmtool.results import output_arrays

from pathlib import Path

MECH_DIR = Path(__file__).resolve().parents[2] / "mechanisms"


def _samples(n, N, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-3, 3, (N, n)), rng.uniform(-2, 2, (N, n)), rng.uniform(-5, 5, (N, n)))


def test_split_covers_the_range():
    parts = split(100_001, 3)
    assert parts[0].start == 0 and parts[-1].stop == 100_001
    assert all(a.stop == b.start for a, b in zip(parts[:-1], parts[1:]))
    assert max(p.stop - p.start for p in parts) - min(p.stop - p.start for p in parts) <= 1


@pytest.mark.parametrize("loads", [False, True])
def test_identical_for_any_thread_count(loads):
    mech = load_mechanism(MECH_DIR / "paper-3dof.yaml")
    N = 90_001
    q, qd, qdd = _samples(mech.n_primary, N)
    rng = np.random.default_rng(3)
    lf = rng.normal(size=(N, 3)) if loads else None
    lm = rng.normal(size=(N, 3)) if loads else None
    ref = run_compiled_threads(mech, q, qd, qdd, lf, lm, engine="generated", n_threads=1)
    for n in (2, 3, 4):
        got = run_compiled_threads(mech, q, qd, qdd, lf, lm, engine="generated", n_threads=n)
        for key, a in ref.items():
            if key != "_O":
                assert np.array_equal(a, got[key]), (n, key)
    # and through the public API
    set_threads(1)
    try:
        a = output_arrays(inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm,
                                           engine="generated"))
        set_threads(2)
        b = output_arrays(inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm,
                                           engine="generated"))
    finally:
        set_threads(None)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_angles_beyond_the_trig_range_fall_back_alike():
    mech = load_mechanism(MECH_DIR / "paper-3dof.yaml")
    q, qd, qdd = _samples(mech.n_primary, 60_000, seed=1)
    q[45_000, 0] = 1e6                       # only the last part is beyond the range
    ref = run_compiled_threads(mech, q, qd, qdd, engine="generated", n_threads=1)
    got = run_compiled_threads(mech, q, qd, qdd, engine="generated", n_threads=3)
    for key, a in ref.items():
        assert np.array_equal(a, got[key]), key


def test_threads_setting(monkeypatch):
    monkeypatch.setenv("GRMTOOL_THREADS", "3")
    assert threads() == 3
    set_threads(1)
    assert threads() == 1
    set_threads(None)
    monkeypatch.setenv("GRMTOOL_THREADS", "zero")
    from grmtool.errors import GrmError
    with pytest.raises(GrmError, match="GRMTOOL_THREADS"):
        threads()
