"""The kernel cache's entries on disk: where the cache is, an entry's files and its
entry.json (written to a temporary file and renamed into place; trusted only when every
file matches its recorded size and SHA-256), the advisory lock of an entry across
processes, the size cap, the listing and the clearing (``grmtool cache``). The
compiling and loading are :mod:`.kernelcache`'s."""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

DEFAULT_MAX_MB = 256            # cache size cap (MB); $GRMTOOL_CACHE_MAX_MB overrides it


def configured_dir() -> Path:
    """``$GRMTOOL_CACHE_DIR``, else ``$XDG_CACHE_HOME/grmtool/kernels``, else
    ``~/.cache/grmtool/kernels``."""
    env = os.environ.get("GRMTOOL_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "grmtool" / "kernels"


def _file_record(folder: Path) -> dict[str, list]:
    rec = {}
    for p in sorted(folder.rglob("*")):
        if p.is_file() and p.name != "entry.json" and not p.name.endswith(".tmp"):
            data = p.read_bytes()
            rec[p.relative_to(folder).as_posix()] = [len(data), hashlib.sha256(data).hexdigest()]
    return rec


def read_entry(folder: Path, key: str) -> tuple[dict | None, str | None]:
    """(entry.json, None) when the entry of ``key`` is whole, else (None, what is wrong);
    (None, None) when there is no entry."""
    if not folder.exists():
        return None, None
    meta_path = folder / "entry.json"
    try:
        meta = json.loads(meta_path.read_text())
    except FileNotFoundError:
        return None, "no entry.json (an interrupted compile?)"
    except (OSError, ValueError) as exc:
        return None, f"entry.json unreadable ({type(exc).__name__})"
    if not isinstance(meta, dict) or meta.get("key") != key:
        return None, "entry.json belongs to another kernel"
    files = meta.get("files")
    if not isinstance(files, dict) or not files:
        return None, "entry.json lists no files"
    for rel, want in files.items():
        p = folder / rel
        try:
            data = p.read_bytes()
        except OSError:
            return None, f"{rel} is missing"
        if [len(data), hashlib.sha256(data).hexdigest()] != want:
            return None, f"{rel} is damaged (size or checksum)"
    if not any(r.endswith(".nbc") for r in files):
        return None, "no machine code"
    return meta, None


def _write_entry(folder: Path, key: str, signatures: list[str], parts: dict) -> None:
    meta = {"key": key, "parts": parts, "signatures": sorted(set(signatures)),
            "files": _file_record(folder), "created": time.time()}
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(meta, fh, indent=1)
    os.replace(tmp, folder / "entry.json")


@contextlib.contextmanager
def _entry_lock(root: Path, key: str):
    """An advisory lock of one entry across processes (none where fcntl is missing)."""
    try:
        import fcntl
    except ImportError:                          # pragma: no cover - not POSIX
        yield
        return
    fd = os.open(root / f".{key}.lock", os.O_RDWR | os.O_CREAT, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _remove(path: Path) -> None:
    shutil.rmtree(path, ignore_errors=True)


def _touch(folder: Path) -> None:
    with contextlib.suppress(OSError):
        os.utime(folder / "entry.json")


def max_bytes() -> int:
    try:
        mb = float(os.environ.get("GRMTOOL_CACHE_MAX_MB", DEFAULT_MAX_MB))
    except ValueError:
        mb = DEFAULT_MAX_MB
    return int(mb * 1024 * 1024)


def entries(root: Path | None = None) -> list[dict]:
    """The cache's entries: folder, bytes, last use (s since the epoch), whole or not."""
    root = configured_dir() if root is None else root
    out = []
    if not root.is_dir():
        return out
    for d in root.iterdir():
        if not d.is_dir() or d.name.startswith("."):
            continue
        size = sum(p.stat().st_size for p in d.rglob("*") if p.is_file())
        meta, why = read_entry(d, d.name)
        try:
            used = (d / "entry.json").stat().st_mtime
        except OSError:
            used = d.stat().st_mtime
        out.append({"folder": d, "bytes": size, "last_used": used, "ok": meta is not None,
                    "problem": why})
    return sorted(out, key=lambda e: e["last_used"])


def evict(root: Path, keep: str | None = None, limit: int | None = None) -> list[Path]:
    """Delete least recently used entries of ``root`` until it is within ``limit`` bytes."""
    limit = max_bytes() if limit is None else limit
    es = entries(root)
    total = sum(e["bytes"] for e in es)
    gone = []
    for e in es:
        if total <= limit:
            break
        if e["folder"].name == keep:
            continue
        _remove(e["folder"])
        total -= e["bytes"]
        gone.append(e["folder"])
    return gone


def info() -> dict:
    root = configured_dir()
    es = entries(root)
    return {"folder": str(root), "entries": len(es), "bytes": sum(e["bytes"] for e in es),
            "damaged": sum(not e["ok"] for e in es), "max_bytes": max_bytes()}


def clear_entries() -> int:
    """Delete every entry (and stale lock files); returns how many entries went."""
    root = configured_dir()
    n = 0
    if root.is_dir():
        for d in root.iterdir():
            if d.is_dir() and not d.name.startswith("."):
                _remove(d)
                n += 1
            elif d.name.startswith(".") and d.name.endswith(".lock"):
                with contextlib.suppress(OSError):
                    d.unlink()
    return n
