"""What a long command runs under: a progress bar (and a line when a kernel compiles),
``--threads`` for the command only, the row estimate the bar is sized from."""
from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Optional

from .common import _console


def with_progress(fn, total: int, label: str):
    """Run ``fn(callback)`` with a progress bar on long runs (``callback(done)``). A kernel
    compile is announced in one line, and shown as its own moving task on the bar."""
    from ..dynamics import kernelcache
    if total < 200_000 or not sys.stderr.isatty():
        return fn(None)
    from rich.progress import Progress
    with Progress(console=_console(stderr=True), transient=True) as bar:
        task = bar.add_task(label, total=total)
        state = {}

        def compiling(estimate_s):
            bar.console.print(kernelcache.compile_message(estimate_s), markup=False)
            state["c"] = bar.add_task("compiling", total=None)

        def cb(done):
            if "c" in state:
                bar.remove_task(state.pop("c"))
            bar.update(task, completed=min(done, total))
        with kernelcache.on_compile(compiling):
            return fn(cb)


@contextmanager
def command_threads(threads: Optional[int]):
    """--threads N for the kernels (grmtool.dynamics.parallel) while the command runs, restored
    after it (an in-process caller keeps its own setting); None keeps the default."""
    if threads is None:
        yield
        return
    from ..errors import GrmError
    if threads < 1:
        raise GrmError(f"--threads takes a whole number >= 1, got {threads}", key="--threads")
    from ..dynamics import parallel
    previous = parallel._state["threads"]
    parallel.set_threads(threads)
    try:
        yield
    finally:
        parallel.set_threads(previous)


def estimate_rows(path: Path, fmt: str) -> int:
    """Number of samples, for the progress bar (Parquet metadata; CSV by its size)."""
    try:
        if fmt == "parquet":
            import pyarrow.parquet as pq
            return pq.ParquetFile(path).metadata.num_rows
        size = path.stat().st_size
        if size < 5_000_000:
            return 0
        with open(path, "rb") as fh:
            head = fh.read(1_000_000)
        return int(size / max(len(head) / max(head.count(b"\n"), 1), 1))
    except Exception:            # only a progress estimate; the reader reports real errors
        return 0
