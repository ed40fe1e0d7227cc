"""The on-disk cache of grmtool's compiled kernels, built so that it cannot break a run.

Every kernel (each topology kernel of :mod:`.fast` and each mechanism's generated one of
:mod:`.generated`, both written by :mod:`.emit`) is the Python source of a small module,
compiled by numba on its first call. An *entry* of the cache is one folder, named by the kernel's key::

    <cache>/<key>/k_<key>.py          the module's source
    <cache>/<key>/__pycache__/...     numba's index (.nbi) and machine code (.nbc)
    <cache>/<key>/entry.json          the key's parts, the signatures compiled, and the
                                      size and SHA-256 of every file above

The key hashes everything that changes the machine code: the source, the generator's
version, the LLVM options of grmtool's compiles, numba's and llvmlite's versions, the
CPU's name and features, and Python's version. An entry is used only when entry.json
names that key and every file matches its size and hash; anything else (a missing,
truncated, corrupted or foreign file, an interrupted compile) is reported in one warning
line and the entry is rebuilt; if loading still fails, the kernel is compiled afresh.

Compiles run one at a time in a process (a lock, inside numba's own compiler lock) and
one at a time per entry across processes (an advisory file lock); entry.json is written
to a temporary file and renamed into place. During a compile only, and under that lock,
LLVM's notes on loops are filtered out of file descriptor 2 (everything else written to
stderr meanwhile is passed on), and grmtool's LLVM options are set, then reset to LLVM's
defaults. Nothing here imports numba until a kernel is compiled or loaded.

The cache's size is capped (:data:`DEFAULT_MAX_MB`, or ``$GRMTOOL_CACHE_MAX_MB``); when a
new entry takes it over the cap, the least recently used entries are deleted. The files
of an entry, the cap and the listing are :mod:`.cache_entries`'s; the stderr filter is
:mod:`.stderr_filter`'s.
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import json
import os
import stat
import sys
import tempfile
import threading
from collections import OrderedDict
from pathlib import Path

from . import cache_entries as _entries
from .cache_entries import (DEFAULT_MAX_MB, _entry_lock, _file_record, _remove,  # noqa: F401
                            _touch, _write_entry, configured_dir, entries, info, max_bytes,
                            read_entry)
from .stderr_filter import _StderrFilter

# bump when the generator (emit.py and its stages) changes what it emits
GENERATOR_VERSION = "7"
LOADED_MAX = 64                 # kernels kept loaded in one process (least recently used go)

# (option, value for grmtool's compiles, LLVM's default)
_LLVM_OPTIONS_BASE = [
    # the loops over samples touch many rows of one work array; let LLVM's vectoriser
    # emit the run-time overlap checks it needs for them (LLVM's default allows 128)
    ("-vectorize-memory-check-threshold", "4096", "128"),
]
# on AVX-512, 8 lanes measured ~25 % faster than LLVM's own choice of 4
_LLVM_OPTIONS_AVX512 = [("-force-vector-width", "8", "0")]

_LOCK = threading.RLock()        # one compile (or first load) at a time in this process
_LOADED: OrderedDict[str, "Kernel"] = OrderedDict()
_FALLBACK: Path | None = None
_announce_hooks: list = []


def have_numba() -> bool:
    return importlib.util.find_spec("numba") is not None


# ---------------------------------------------------------------- where, and the key

def _safe_folder(folder: Path) -> str | None:
    """Why ``folder`` may not hold the cache (None: it may): it must be a folder of this
    user, writable by no one else."""
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        st = folder.lstat()
    except OSError as exc:
        return f"cannot create it ({exc.strerror or exc})"
    if not stat.S_ISDIR(st.st_mode):
        return "it is not a folder"
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return "it belongs to another user"
    if st.st_mode & 0o022:
        return "others may write to it"
    if not os.access(folder, os.W_OK | os.X_OK):
        return "it is not writable"
    return None


def cache_dir() -> Path:
    """The cache folder in use: the configured one when it is safe, else a private
    temporary folder of this process (made by mkdtemp: mode 0700, this user's)."""
    global _FALLBACK
    folder = configured_dir()
    why = _safe_folder(folder)
    if why is None:
        return folder
    with _LOCK:
        if _FALLBACK is None or not _FALLBACK.is_dir():
            _FALLBACK = Path(tempfile.mkdtemp(prefix="grmtool-kernels-"))
            warn(f"kernel cache {folder} not used ({why}); using {_FALLBACK} for this run")
    return _FALLBACK


def llvm_options() -> list[tuple[str, str, str]]:
    opts = list(_LLVM_OPTIONS_BASE)
    if "avx512f" in cpu()[1].split(","):
        opts += _LLVM_OPTIONS_AVX512
    return opts


_CPU: tuple[str, str] | None = None


def cpu() -> tuple[str, str]:
    """LLVM's name and feature string of this CPU (llvmlite only; numba is not imported)."""
    global _CPU
    if _CPU is None:
        try:
            import llvmlite.binding as llvm
            feats = llvm.get_host_cpu_features()
            on = sorted(k for k, v in feats.items() if v)
            _CPU = (llvm.get_host_cpu_name(), ",".join(on))
        except Exception:                       # no llvmlite: no compiled kernel either
            _CPU = ("unknown", "")
    return _CPU


@functools.lru_cache(maxsize=None)     # (installed versions do not change in a process;
def _version(dist: str) -> str:        # the lookup costs ~1 ms, once per kernel call)
    try:
        from importlib.metadata import version
        return version(dist)
    except Exception:
        return "none"


def key_parts(source: str) -> dict:
    name, feats = cpu()
    return {"source_sha256": hashlib.sha256(source.encode()).hexdigest(),
            "generator": GENERATOR_VERSION,
            "llvm_options": [f"{o}={v}" for o, v, _ in llvm_options()],
            "numba": _version("numba"), "llvmlite": _version("llvmlite"),
            "cpu": name, "cpu_features_sha256": hashlib.sha256(feats.encode()).hexdigest(),
            "python": sys.version.split()[0]}


def kernel_key(source: str) -> str:
    return hashlib.sha256(json.dumps(key_parts(source), sort_keys=True).encode()).hexdigest()[:24]


# ---------------------------------------------------------------- messages

def warn(text: str) -> None:
    """One line on stderr."""
    try:
        print(f"warning: {text}", file=sys.stderr, flush=True)
    except Exception:                            # a closed stderr must not break a run
        pass


@contextlib.contextmanager
def on_compile(hook):
    """Call ``hook(seconds_estimate)`` (instead of printing the line) when a kernel is
    about to be compiled, within this block (the CLI's progress display)."""
    _announce_hooks.append(hook)
    try:
        yield
    finally:
        _announce_hooks.remove(hook)


def _announce(estimate_s: float) -> None:
    if _announce_hooks:
        _announce_hooks[-1](estimate_s)
        return
    try:
        print(compile_message(estimate_s), file=sys.stderr, flush=True)
    except Exception:
        pass


def compile_message(estimate_s: float) -> str:
    return (f"compiling a kernel for this mechanism, once, about {max(1, round(estimate_s))} s"
            " (later runs load it from the cache)")


# ---------------------------------------------------------------- compiling safely

@contextlib.contextmanager
def compiling():
    """The state of one of grmtool's compiles: numba's compiler lock and ours, LLVM's notes
    filtered from stderr, grmtool's LLVM options; all restored after, whatever happens."""
    import llvmlite.binding as llvm
    from numba.core.compiler_lock import global_compiler_lock
    opts = llvm_options()
    with _LOCK, global_compiler_lock:
        with _StderrFilter():
            try:
                for o, v, _ in opts:
                    llvm.set_option("", f"{o}={v}")
                yield
            finally:
                for o, _, default in opts:
                    llvm.set_option("", f"{o}={default}")


class Kernel:
    """A cached compiled function. Calls with argument types already compiled run it
    directly; new argument types compile (or load) it under :func:`compiling`."""

    def __init__(self, source: str, name: str, estimate_s: float, key: str,
                 any_layout: tuple[int, ...] = ()):
        self.source, self.name, self.estimate_s, self.key = source, name, estimate_s, key
        # arguments compiled for arrays of any layout (one machine code for C, F and
        # strided views: e.g. an output (N, 1) is C-contiguous, an output (N, 3) is not)
        self.any_layout = any_layout
        self.fn = None
        self.folder: Path | None = None
        self.ready = False           # compiled at least once; new types raise TypeError

    # the module of the entry, imported (its machine code is loaded on the first call)
    def _import(self, folder: Path):
        path = folder / f"k_{self.key}.py"
        spec = importlib.util.spec_from_file_location(f"grmtool_kernel_{self.key}", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module       # numba's cached code looks its module up by name
        spec.loader.exec_module(module)
        self.fn, self.folder, self.ready = getattr(module, self.name), folder, False

    def _prepare(self, root: Path) -> dict | None:
        """Import from a whole entry (its entry.json), or from a fresh one (None)."""
        folder = root / self.key
        meta, why = read_entry(folder, self.key)
        if meta is not None:
            try:
                if (folder / f"k_{self.key}.py").read_text() == self.source:
                    self._import(folder)
                    return meta
                why = "its source is another kernel's"
            except Exception as exc:
                why = f"it does not import ({type(exc).__name__})"
        if why is not None:
            warn(f"kernel cache entry {folder} is unusable: {why}; rebuilding it")
        _remove(folder)
        folder.mkdir(parents=True, mode=0o700)
        (folder / f"k_{self.key}.py").write_text(self.source)
        self._import(folder)
        return None

    def __call__(self, *args):
        if self.ready:
            try:
                return self.fn(*args)
            except TypeError as exc:          # new argument types: compile (below)
                if "No matching definition" not in str(exc):
                    raise
        return self._compile_and_call(args)

    def _compile_and_call(self, args):
        import numba
        types = [numba.typeof(a) for a in args]
        for i in self.any_layout:
            if isinstance(types[i], numba.types.Array):
                types[i] = types[i].copy(layout="A")
        sig = ", ".join(map(str, types))
        root = cache_dir()
        with _LOCK, _entry_lock(root, self.key):
            meta = None
            if self.fn is None:
                meta = self._prepare(root)
            else:
                meta, _ = read_entry(self.folder, self.key)
            known = meta is not None and sig in meta.get("signatures", [])
            if not known:
                _announce(self.estimate_s)
            try:
                result = self._first_call(args, types)
            except Exception as exc:
                if not known:
                    raise
                # machine code that passed its checksum and still fails to load
                warn(f"kernel cache entry {self.folder} failed to load"
                     f" ({type(exc).__name__}); compiling the kernel afresh")
                _remove(self.folder)
                self.fn = None
                self._prepare(root)
                meta, known = None, False
                _announce(self.estimate_s)
                result = self._first_call(args, types)
            sigs = list(meta.get("signatures", [])) if meta else []
            if not known:
                try:
                    _write_entry(self.folder, self.key, sigs + [sig], key_parts(self.source))
                except OSError as exc:
                    warn(f"kernel cache entry {self.folder} not saved ({exc.strerror or exc})")
            else:
                _touch(self.folder)
        if not known:
            evict(keep=self.key)
        return result

    def _first_call(self, args, types):
        with compiling():
            self.fn.disable_compile(False)
            try:
                if self.any_layout:
                    self.fn.compile(tuple(types))     # (or load it from the cache)
                    self.fn.disable_compile()         # the call converts C/F to any layout
                    return self.fn(*args)
                return self.fn(*args)
            finally:
                if self.fn.signatures:
                    self.fn.disable_compile()
                    self.ready = True


def load(source: str, name: str = "kernel", estimate_s: float = 5.0,
         any_layout: tuple[int, ...] = ()) -> Kernel:
    """The kernel ``name`` of the module ``source`` (compiled or loaded on its first call;
    ``any_layout``: see :class:`Kernel`)."""
    key = kernel_key(source)
    with _LOCK:
        k = _LOADED.get(key)
        if k is not None:
            _LOADED.move_to_end(key)
            return k
        k = Kernel(source, name, estimate_s, key, any_layout)
        _LOADED[key] = k
        while len(_LOADED) > LOADED_MAX:        # forget the least recently used one
            old, _ = _LOADED.popitem(last=False)
            sys.modules.pop(f"grmtool_kernel_{old}", None)
    return k


def is_cached(source: str) -> bool:
    """Whether the kernel of ``source`` is loaded here or whole in the cache (then using
    it costs no compile). Imports no numba."""
    if not have_numba():
        return False
    root = configured_dir()
    if not _LOADED and not (root.is_dir() and any(root.iterdir())):
        return False                   # (an empty cache: no need to ask llvmlite the CPU)
    key = kernel_key(source)
    k = _LOADED.get(key)
    if k is not None and k.ready:
        return True
    try:
        stamp = (root / key / "entry.json").stat().st_mtime_ns
    except OSError:
        return False
    if _WHOLE.get(key) == stamp:     # checked whole before, unchanged since (the loader
        return True                  # checks again before it trusts the entry)
    meta, _ = read_entry(root / key, key)
    if meta is not None:
        _WHOLE[key] = stamp
    return meta is not None


_WHOLE: dict[str, int] = {}


# ---------------------------------------------------------------- size, info, clear

def evict(keep: str | None = None, limit: int | None = None) -> list[Path]:
    """Delete least recently used entries until the cache is within ``limit`` bytes."""
    return _entries.evict(cache_dir(), keep, limit)


def clear() -> int:
    """Delete every entry (and stale lock files); returns how many entries went."""
    n = _entries.clear_entries()
    with _LOCK:
        _LOADED.clear()
    return n
