"""The kernel cache cannot break a run: damaged, missing or foreign entries give one
warning line and a rebuild, with right results; the key covers what changes machine code;
an unsafe cache folder is replaced by a private temporary one; two processes compiling
the same kernel both succeed; the size cap evicts the least recently used entries;
compiles leave stderr and LLVM's options as they found them.

Most tests use a tiny kernel (compiled in well under a second); the generated kernel of a
real mechanism runs once through a damaged cache against the numpy reference."""
from __future__ import annotations

import json
import os
import re
import stat
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from grmtool.dynamics import kernelcache as kc
from grmtool.dynamics.fast import HAVE_NUMBA

pytestmark = [pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed"),
              pytest.mark.slow]       # compiles kernels
ROOT = Path(__file__).resolve().parents[2]

TINY = '''import numba
import numpy as np
from numba import njit


@njit(cache=True)
def kernel(x, out):
    for i in range(x.shape[0]):
        out[i] = 2.0 * x[i] + {c}
    return x.shape[0]
'''


def tiny(c: float = 1.0) -> str:
    return TINY.format(c=repr(float(c)))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache folder, and no kernel loaded in this process."""
    folder = tmp_path / "kernels"
    monkeypatch.setenv("GRMTOOL_CACHE_DIR", str(folder))
    kc._LOADED.clear()
    yield folder
    kc._LOADED.clear()


def run_tiny(c: float = 1.0, n: int = 7):
    x = np.arange(n, dtype=float)
    out = np.zeros(n)
    assert kc.load(tiny(c), estimate_s=1)(x, out) == n
    np.testing.assert_array_equal(out, 2.0 * x + c)


def entry(folder: Path, c: float = 1.0) -> Path:
    return folder / kc.kernel_key(tiny(c))


def warnings_of(capfd) -> list[str]:
    return [ln for ln in capfd.readouterr().err.splitlines() if ln.startswith("warning:")]


def test_a_kernel_is_compiled_once_then_loaded(cache, capfd):
    run_tiny()
    assert "compiling a kernel for this mechanism, once" in capfd.readouterr().err
    e = entry(cache)
    meta, why = kc.read_entry(e, e.name)
    assert why is None and any(f.endswith(".nbc") for f in meta["files"])
    assert meta["parts"]["numba"] == kc._version("numba")
    kc._LOADED.clear()
    assert kc.is_cached(tiny())
    run_tiny()                                   # from the cache: not announced
    assert "compiling" not in capfd.readouterr().err


def _garbage(p: Path):
    p.write_bytes(b"\x80\x04garbage" * 50)


def _truncate(p: Path):
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _only(suffix):
    return lambda e: next(p for p in (e / "__pycache__").iterdir() if p.name.endswith(suffix))


DAMAGE = {
    "garbage-nbi": (_only(".nbi"), _garbage),
    "truncated-nbi": (_only(".nbi"), _truncate),
    "garbage-nbc": (_only(".nbc"), _garbage),
    "truncated-nbc": (_only(".nbc"), _truncate),
    "missing-nbc": (_only(".nbc"), Path.unlink),
    "missing-nbi": (_only(".nbi"), Path.unlink),
    "garbage-entry-json": (lambda e: e / "entry.json", _garbage),
    "truncated-entry-json": (lambda e: e / "entry.json", _truncate),
    "missing-entry-json (interrupted compile)": (lambda e: e / "entry.json", Path.unlink),
    "foreign-source": (lambda e: e / f"k_{e.name}.py",
                       lambda p: p.write_text(tiny(5.0))),
    "missing-source": (lambda e: e / f"k_{e.name}.py", Path.unlink),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_damaged_entry_gives_one_warning_and_is_rebuilt(cache, capfd, damage):
    run_tiny()
    e = entry(cache)
    which, how = DAMAGE[damage]
    how(which(e))
    kc._LOADED.clear()
    capfd.readouterr()
    assert not kc.is_cached(tiny())              # a damaged entry is not "compiled"
    run_tiny()                                   # right results ...
    w = warnings_of(capfd)
    assert len(w) == 1 and "unusable" in w[0] and str(e) in w[0], w   # ... one line
    assert kc.read_entry(e, e.name)[1] is None   # ... and a whole entry again
    kc._LOADED.clear()
    run_tiny()
    assert warnings_of(capfd) == []


def test_a_foreign_entry_json_is_not_trusted(cache, capfd):
    run_tiny(1.0)
    run_tiny(2.0)
    a, b = entry(cache, 1.0), entry(cache, 2.0)
    (a / "entry.json").write_bytes((b / "entry.json").read_bytes())
    kc._LOADED.clear()
    capfd.readouterr()
    run_tiny(1.0)
    assert "belongs to another kernel" in " ".join(warnings_of(capfd))


def test_machine_code_that_passes_its_checksum_but_fails_to_load(cache, capfd):
    """Damage the machine code and its recorded checksum alike: numba's load fails; the
    kernel is compiled afresh, with one warning line, never a traceback."""
    run_tiny()
    e = entry(cache)
    nbc = _only(".nbc")(e)
    _garbage(nbc)
    meta = json.loads((e / "entry.json").read_text())
    meta["files"] = kc._file_record(e)
    (e / "entry.json").write_text(json.dumps(meta))
    kc._LOADED.clear()
    capfd.readouterr()
    run_tiny()
    w = warnings_of(capfd)
    assert len(w) == 1 and "failed to load" in w[0], w
    assert kc.read_entry(e, e.name)[1] is None


def test_the_key_covers_what_changes_the_machine_code(monkeypatch):
    base = kc.kernel_key(tiny())
    assert kc.kernel_key(tiny(2.0)) != base
    changes = [
        ("GENERATOR_VERSION", "999"),
        ("_version", lambda dist: "0.0-" + dist),
        ("cpu", lambda: ("othercpu", "sse2")),
        ("llvm_options", lambda: [("-force-vector-width", "2", "0")]),
    ]
    for name, value in changes:
        with monkeypatch.context() as m:
            m.setattr(kc, name, value)
            assert kc.kernel_key(tiny()) != base, name
    parts = kc.key_parts(tiny())
    assert {"generator", "llvm_options", "numba", "llvmlite", "cpu",
            "cpu_features_sha256"} <= set(parts)


@pytest.mark.parametrize("unsafe", ["a file", "writable by others"])
def test_an_unsafe_cache_folder_is_replaced_by_a_private_one(tmp_path, monkeypatch, capfd,
                                                            unsafe):
    target = tmp_path / "kernels"
    if unsafe == "a file":
        target.write_text("not a folder")
    else:
        target.mkdir()
        target.chmod(0o777)
    monkeypatch.setenv("GRMTOOL_CACHE_DIR", str(target))
    monkeypatch.setattr(kc, "_FALLBACK", None)
    kc._LOADED.clear()
    run_tiny()
    folder = kc.cache_dir()
    assert folder != target and folder.name.startswith("grmtool-kernels-")
    st = folder.stat()
    assert stat.S_IMODE(st.st_mode) == 0o700 and st.st_uid == os.getuid()
    assert len(warnings_of(capfd)) == 1
    kc._LOADED.clear()


CONCURRENT = r'''
import sys, numpy as np
from grmtool.dynamics import kernelcache as kc
x = np.arange(1000.0); out = np.zeros(1000)
kc.load(sys.argv[1])(x, out)
print("ok" if np.array_equal(out, 2.0 * x + 3.0) else "WRONG")
'''


def test_two_processes_compiling_one_kernel_both_succeed(cache):
    env = dict(os.environ, GRMTOOL_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([sys.executable, "-c", CONCURRENT, tiny(3.0)], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0 and out.strip() == "ok", err
        assert "warning" not in err and "Traceback" not in err, err
    e = entry(cache, 3.0)
    assert kc.read_entry(e, e.name)[1] is None


def test_the_size_cap_evicts_the_least_recently_used(cache, monkeypatch):
    for c in (1.0, 2.0):
        run_tiny(c)
    one = sum(p.stat().st_size for p in entry(cache, 1.0).rglob("*") if p.is_file())
    os.utime(entry(cache, 2.0) / "entry.json", (1, 1))     # 2.0: used long ago
    monkeypatch.setenv("GRMTOOL_CACHE_MAX_MB", str(2.5 * one / 2**20))
    run_tiny(3.0)
    assert entry(cache, 1.0).exists() and entry(cache, 3.0).exists()
    assert not entry(cache, 2.0).exists()
    assert kc.max_bytes() == int(2.5 * one)


def test_cache_info_and_clear_commands(cache):
    from typer.testing import CliRunner
    from grmtool.cli.app import app
    run_tiny()
    r = CliRunner().invoke(app, ["cache", "info"])
    assert r.exit_code == 0, r.output
    assert str(cache) in r.output and "entries: 1 (0 damaged" in r.output
    assert f"of {kc.DEFAULT_MAX_MB} MB" in r.output
    r = CliRunner().invoke(app, ["cache", "clear"])
    assert r.exit_code == 0 and "removed 1 kernel from" in r.output, r.output
    assert kc.info()["entries"] == 0


def test_stderr_is_redirected_only_while_compiling_and_always_restored(cache, capfd):
    """Several threads compile and call one kernel at once; a write to stderr from
    another thread during the compile arrives, and so does one after them all."""
    x = np.arange(50.0)
    errors = []

    def work():
        try:
            out = np.zeros(50)
            for _ in range(200):
                kc.load(tiny(4.0), estimate_s=1)(x, out)
            np.testing.assert_array_equal(out, 2.0 * x + 4.0)
        except Exception as exc:                 # pragma: no cover - reported below
            errors.append(exc)

    def chatter():
        for i in range(20):
            os.write(2, f"chatter {i}\n".encode())
    threads = [threading.Thread(target=work) for _ in range(4)] + [threading.Thread(target=chatter)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    os.write(2, b"after the threads\n")
    print("python-level stderr", file=sys.stderr)
    err = capfd.readouterr().err
    assert "after the threads" in err and "python-level stderr" in err
    assert all(f"chatter {i}\n" in err for i in range(20))
    assert "loop not vectorized" not in err


USER_FN = r'''
import sys, numpy as np, numba
if sys.argv[1] == "after-grmtool":
    import grmtool
    from grmtool.dynamics import kernelcache as kc
    kc.load(sys.argv[2])(np.arange(3.0), np.zeros(3))     # a grmtool compile first
if sys.argv[1] == "leaked":                                 # (shows the test can fail)
    import llvmlite.binding as llvm
    llvm.set_option("", "-force-vector-width=8")
    llvm.set_option("", "-vectorize-memory-check-threshold=4096")
@numba.njit
def user(a, b, c):
    for i in range(a.shape[0]):
        a[i] = b[i] * c[i] + 1.0
x = np.zeros(1000)
user(x, x, x)
print(user.inspect_asm(user.signatures[0]))
'''


def test_a_user_numba_function_gets_llvm_defaults_after_grmtool(cache):
    env = dict(os.environ, GRMTOOL_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT),
               NUMBA_DISABLE_JIT="0")
    runs = [subprocess.run([sys.executable, "-c", USER_FN, mode, tiny(6.0)], env=env,
                           capture_output=True, text=True, timeout=300)
            for mode in ("plain", "after-grmtool", "leaked")]
    for r in runs:
        assert r.returncode == 0, r.stderr
    # the machine code, without numba's per-process counter in the mangled names
    plain, after, leaked = (re.sub(r"B2v\d+B", "B2vB", r.stdout) for r in runs)
    assert after == plain
    assert leaked != plain


def test_grmtool_options_are_set_only_during_its_compiles(monkeypatch):
    import llvmlite.binding as llvm
    calls = []
    real = llvm.set_option
    monkeypatch.setattr(llvm, "set_option", lambda name, opt: (calls.append(opt), real(name, opt)))
    with kc.compiling():
        inside = list(calls)
    assert inside == [f"{o}={v}" for o, v, _ in kc.llvm_options()]
    assert calls[len(inside):] == [f"{o}={d}" for o, _, d in kc.llvm_options()]


def test_the_generated_kernel_through_a_damaged_cache_is_right(cache, capfd):
    import grmtool
    from grmtool.dynamics import generated
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "ring-1dof.yaml")
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-2, 2, (40, mech.n_primary)) for _ in range(3))
    ref = grmtool.inverse_dynamics(mech, q, qd, qdd, engine="numpy")
    first = grmtool.inverse_dynamics(mech, q, qd, qdd, engine="generated")
    key = kc.kernel_key(generated._source(mech, False, False, 3))
    _garbage(_only(".nbi")(cache / key))
    _truncate(_only(".nbc")(cache / key))
    kc._LOADED.clear()
    capfd.readouterr()
    again = grmtool.inverse_dynamics(mech, q, qd, qdd, engine="generated")
    assert len(warnings_of(capfd)) == 1
    for r in (first, again):
        np.testing.assert_allclose(r.motor_torque.array, ref.motor_torque.array,
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(r.joint_force, ref.joint_force, rtol=1e-12, atol=1e-10)


def test_a_compile_is_announced_once_to_the_progress_display(cache, capfd):
    """Within ``on_compile`` (the CLI's progress bar) the hook gets the estimate instead
    of the printed line; a cache load is not announced."""
    seen = []
    with kc.on_compile(seen.append):
        run_tiny(7.0)
        kc._LOADED.clear()
        run_tiny(7.0)
    assert seen == [1]
    assert "compiling" not in capfd.readouterr().err
    assert kc.compile_message(3.6) == ("compiling a kernel for this mechanism, once, about 4 s"
                                       " (later runs load it from the cache)")
