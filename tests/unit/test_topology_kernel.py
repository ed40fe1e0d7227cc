"""One source for the compiled kernels (grmtool.dynamics.emit): the topology kernel
(constants as the argument C) serves every mechanism of one topology with one compile,
equals the numpy reference and the generated kernel (constants as literals) for each of
them; the production kernels hold no profiling branch; angles beyond the kernels' own
sine and cosine go through the C-library variant of the same source; any thread count
gives the same numbers, bit for bit."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.dynamics import emit, fast, generated, kernelcache, kernels
from grmtool.dynamics.fastmodel import get_fast_model

ROOT = Path(__file__).resolve().parents[2]
MECHS = sorted(p for p in (ROOT / "mechanisms").glob("*.yaml") if not p.name.endswith("-sweep.yaml"))
PAPER = ROOT / "mechanisms" / "paper-3dof.yaml"
KEYS = ("motor_torque", "motor_speed", "tangential", "radial", "axial", "joint_force",
        "joint_moment", "kinetic_energy", "potential_energy", "power_residual")


def _motion(mech, N, seed=7):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(3, N, mech.n_primary))


def _reference(mech, q, qd, qdd, lf=None, lm=None):
    r = grmtool.inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm, engine="numpy")
    out = {k: getattr(r, k).array for k in KEYS[:5]}
    out.update({k: getattr(r, k) for k in KEYS[5:]})
    return out


def _close(a: dict, b: dict, rel: float) -> None:
    for key in KEYS:
        x, y = np.asarray(a[key]), np.asarray(b[key])
        assert x.shape == y.shape, key
        scale = max(float(np.abs(y).max()), 1.0)
        assert np.abs(x - y).max() <= rel * scale, key


def _variant(tmp_path, text_changes) -> object:
    """paper-3dof with other numbers (masses, centres of mass, a bearing offset)."""
    text = PAPER.read_text()
    for old, new in text_changes:
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / "variant.yaml"
    path.write_text(text)
    return grmtool.load_mechanism(path)


# other numbers, the same topology and pattern (which constants are 0 or ±1)
CHANGES = [("hand:   {mass: 1.5,", "hand:   {mass: 2.5,"),
           ("column: {mass: 6.0, com: [0, -0.15, 0]", "column: {mass: 7.5, com: [0, -0.1, 0]"),
           ("upper:  {mass: 4.0, com: [-0.25, 0, 0]", "upper:  {mass: 3.0, com: [-0.3, 0, 0]"),
           ("bearing: {offset: 0.02}", "bearing: {offset: 0.05}")]
# and a centre of mass off the axis: another pattern, so another topology kernel
OFF_AXIS = [("hand:   {mass: 1.5, com: [0, 0, 0]", "hand:   {mass: 1.5, com: [0.01, 0.02, 0]")]


@pytest.mark.parametrize("path", MECHS, ids=lambda p: p.stem)
@pytest.mark.parametrize("loads", [(False, False), (True, False), (True, True)])
def test_the_topology_source_is_written_once_and_its_constants_gathered(path, loads):
    """The source written from the tagged model (each constant its index) is the one
    written from the mechanism itself, and the gathered C its constants in order."""
    mech = grmtool.load_mechanism(path)
    direct = emit.kernel_source(get_fast_model(mech), emit.output_rows(mech), *loads,
                                mode="argument")
    ks = kernels.source_of(mech, "argument", *loads)
    assert ks.source == direct.source
    assert np.array_equal(ks.constants, direct.constants)
    assert "k_0 = C[0]" in ks.source


def test_the_production_kernels_hold_no_profiling_branch():
    mech = grmtool.load_mechanism(PAPER)
    for mode in kernels.MODES:
        full = kernels.source_of(mech, mode, True, True).source
        assert "stop" not in full
        # no branch: the only conditionals are the sine and cosine's selects (quadrant,
        # and the count of angles beyond their range)
        lines = [ln.strip() for ln in full.splitlines()]
        assert not [ln for ln in lines if ln.startswith(("if ", "elif ", "while "))]
        ifs = [ln for ln in lines if " if " in ln]
        assert ifs and all(" else " in ln and ("q_" in ln or ln.startswith("over +=")) for ln in ifs)
        one = kernels.source_of(mech, mode, True, True, stop=1).source
        two = kernels.source_of(mech, mode, True, True, stop=2).source
        assert len(one) < len(two) < len(full)


@pytest.mark.slow
def test_one_compile_serves_every_mechanism_of_a_topology(tmp_path):
    base = grmtool.load_mechanism(PAPER)
    other = _variant(tmp_path, CHANGES)
    # the generated kernels differ (literals), the topology kernel is one source
    assert generated.kernel_source(base, False, False) != generated.kernel_source(other, False, False)
    assert fast.topology_source(base) == fast.topology_source(other)
    a = kernels.source_of(base, "argument", False, False)
    b = kernels.source_of(other, "argument", False, False)
    assert not np.array_equal(a.constants, b.constants)
    q, qd, qdd = _motion(base, 333)
    outs = []
    for mech in (base, other):
        got = fast.two_step_fast(mech, q, qd, qdd)
        _close(got, _reference(mech, q, qd, qdd), 1e-12)
        # the same operations as the generated kernel: the same numbers
        gen = generated.two_step_generated(mech, q, qd, qdd)
        for key in KEYS + ("axial_residual",):
            assert np.array_equal(got[key], gen[key]), key
        outs.append(got)
    assert not np.allclose(outs[0]["motor_torque"], outs[1]["motor_torque"])
    k1 = kernelcache.load(a.source, "kernel")
    k2 = kernelcache.load(b.source, "kernel")
    assert k1 is k2 and len(k1.fn.signatures) == 1       # one machine code for both


def test_a_constant_that_becomes_zero_is_another_pattern(tmp_path):
    base = grmtool.load_mechanism(PAPER)
    off = _variant(tmp_path, OFF_AXIS)
    assert fast.topology_source(base) != fast.topology_source(off)
    assert len(kernels.source_of(off, "argument", False, False).constants) > \
        len(kernels.source_of(base, "argument", False, False).constants)


@pytest.mark.slow
def test_profiling_variants_of_the_topology_kernel():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "spur-1dof.yaml")
    q, qd, qdd = _motion(mech, 40)
    full = fast.two_step_fast(mech, q, qd, qdd)
    one = fast.two_step_fast(mech, q, qd, qdd, stop=1)
    two = fast.two_step_fast(mech, q, qd, qdd, stop=2)
    np.testing.assert_array_equal(one["kinetic_energy"], full["kinetic_energy"])
    np.testing.assert_array_equal(two["motor_torque"], full["motor_torque"])
    np.testing.assert_array_equal(two["tangential"], full["tangential"])


@pytest.mark.slow
def test_angles_beyond_the_trig_range_take_the_c_library_variant():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "ring-1dof.yaml")
    q, qd, qdd = _motion(mech, 50)
    q[17, 0] = 3.0e5
    _close(fast.two_step_fast(mech, q, qd, qdd), _reference(mech, q, qd, qdd), 1e-12)
    assert kernels.run(mech, "argument", q, qd, qdd, libm_fallback=False) is None


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["compiled", "generated"])
def test_identical_for_any_thread_count(engine):
    from grmtool.analysis.engine import run_compiled_threads
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "bendix-wrist.yaml")
    N = 70_001
    q, qd, qdd = _motion(mech, N)
    ref = run_compiled_threads(mech, q, qd, qdd, engine=engine, n_threads=1)
    for n in (2, 3):
        got = run_compiled_threads(mech, q, qd, qdd, engine=engine, n_threads=n)
        for key in KEYS + ("axial_residual",):
            assert np.array_equal(ref[key], got[key]), (n, key)
    sl = slice(0, 3000)
    part = {k: np.asarray(ref[k])[sl] for k in KEYS}
    _close(part, _reference(mech, q[sl], qd[sl], qdd[sl]), 1e-12)
