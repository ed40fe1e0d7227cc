"""Safe outputs: results are staged in a temporary folder beside the target and moved into
place only when complete; an existing folder is replaced only with --force and only if it
is a grmtool result folder; an interrupted run (Ctrl-C mid-write, an error in a later
chunk, a crash, a SIGKILL) leaves the old results exactly as they were.

(tests/cli/test_analyze.py covers --force, a foreign folder with and without --force, a
file as --out and a bad trajectory over old results; these tests cover the rest.)
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import grmtool.output.tables as output_module
import grmtool.output.sink as sink_module
import grmtool.trajectory.stream as stream_module
from hardening_helpers import (PAPER, console_script, error_line, leftovers, run, snapshot)

CHUNK = 80          # rows per chunk in the in-process tests (at least HALO): 5 chunks
ROWS = 400


def paper_trajectory(path: Path, rows: int = ROWS, start: float = 0.0) -> Path:
    """A smooth paper-3dof motion with its rates; CSV, or Parquet by the suffix."""
    t = start + np.arange(rows) * 1e-3
    w = np.array([1.1, 1.7, 2.3])
    q = 0.4 * np.sin(w * t[:, None])
    qd = 0.4 * w * np.cos(w * t[:, None])
    qdd = -0.4 * w ** 2 * np.sin(w * t[:, None])
    cols = {"t": t}
    for j, name in enumerate(("waist", "shoulder", "elbow")):
        cols[name], cols[name + "_d"], cols[name + "_dd"] = q[:, j], qd[:, j], qdd[:, j]
    if path.suffix == ".parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq
        pq.write_table(pa.table(cols), path)
    else:
        table = np.column_stack(list(cols.values()))
        header = ",".join(cols)
        np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.17g")
    return path


@pytest.fixture
def old_results(tmp_path):
    """A finished analysis in tmp_path/out, and its bytes."""
    traj = paper_trajectory(tmp_path / "old.csv", rows=120)
    out = tmp_path / "out"
    r = run("analyze", PAPER, traj, "--out", out, "--no-plots")
    assert r.exit_code == 0, r.stderr
    return out, snapshot(out)


def _small_chunks(monkeypatch):
    monkeypatch.setattr(stream_module, "CHUNK_ROWS", CHUNK)


def test_results_are_staged_beside_the_target(tmp_path, old_results, monkeypatch):
    """While a run writes, the old results are untouched and the new tables grow in a
    `.out.partial-…` folder beside them; at the end the folder replaces them whole."""
    out, before = old_results
    _small_chunks(monkeypatch)
    seen = []
    original = sink_module.AnalysisSink.add

    def spying_add(self, r):
        original(self, r)
        partial = [p for p in tmp_path.iterdir() if p.name.startswith(".out.partial-")]
        seen.append((snapshot(out) == before, len(partial),
                     partial and (partial[0] / "actuators.csv").stat().st_size,
                     self.folder.parent == tmp_path))
    monkeypatch.setattr(sink_module.AnalysisSink, "add", spying_add)
    traj = paper_trajectory(tmp_path / "new.csv")
    r = run("analyze", PAPER, traj, "--out", out, "--no-plots", "--force")
    assert r.exit_code == 0, r.stderr
    assert len(seen) == ROWS // CHUNK
    assert all(old_intact and n == 1 and beside for old_intact, n, _, beside in seen)
    sizes = [size for _, _, size, _ in seen]
    assert sizes == sorted(sizes) and sizes[-1] > 0      # appended chunk by chunk
    assert json.loads((out / "summary.json").read_text())["samples"] == ROWS
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("force", [False, True], ids=["first-run", "with-force"])
def test_ctrl_c_mid_write_keeps_old_results(tmp_path, old_results, monkeypatch, force):
    """Ctrl-C (KeyboardInterrupt) after the first chunk is written: exit code 130, one
    line, the old results byte for byte (or, on a first run, no folder at all), nothing
    left beside them."""
    out, before = old_results
    target = out if force else tmp_path / "fresh"
    _small_chunks(monkeypatch)
    original = sink_module.AnalysisSink.add
    calls = []

    def interrupted_add(self, r):
        original(self, r)
        calls.append(r.samples)
        if len(calls) == 2:
            assert (self.folder / "actuators.csv").exists()
            raise KeyboardInterrupt
    monkeypatch.setattr(sink_module.AnalysisSink, "add", interrupted_add)
    traj = paper_trajectory(tmp_path / "new.csv")
    r = run("analyze", PAPER, traj, "--out", target, "--no-plots", *(["--force"] if force else []))
    assert r.exit_code == 130, (r.exit_code, r.stderr, r.exception)
    assert r.stderr.strip() == "interrupted; no results were written"
    assert "Traceback" not in r.stdout + r.stderr
    assert calls == [CHUNK, CHUNK]
    assert snapshot(out) == before
    assert not (tmp_path / "fresh").exists()
    assert leftovers(tmp_path) == []


def test_error_in_a_later_chunk_keeps_old_results(tmp_path, old_results, monkeypatch):
    """A bad row found after several chunks were written: the one-line error names its
    line, and the old results stay."""
    out, before = old_results
    _small_chunks(monkeypatch)
    traj = paper_trajectory(tmp_path / "new.csv")
    lines = traj.read_text().splitlines()
    lines[351] = lines[351].replace(",", ",x", 1)          # row 351 = line 352
    traj.write_text("\n".join(lines) + "\n")
    written = []
    original = sink_module.AnalysisSink.add
    monkeypatch.setattr(sink_module.AnalysisSink, "add",
                        lambda self, r: (written.append(r.samples), original(self, r)))
    line = error_line(run("analyze", PAPER, traj, "--out", out, "--no-plots", "--force"))
    assert line.startswith(f"error: {traj}:352: waist: "), line
    assert sum(written) >= 3 * CHUNK                      # chunks were written before it
    assert snapshot(out) == before
    assert leftovers(tmp_path) == []


def test_crash_mid_write_keeps_old_results(tmp_path, old_results, monkeypatch):
    """Even an internal error (a bug, shown as a traceback) never leaves half-written
    results or a temporary folder."""
    out, before = old_results
    _small_chunks(monkeypatch)
    original = sink_module.AnalysisSink.add

    def crashing_add(self, r):
        original(self, r)
        raise RuntimeError("simulated internal error")
    monkeypatch.setattr(sink_module.AnalysisSink, "add", crashing_add)
    traj = paper_trajectory(tmp_path / "new.csv")
    r = run("analyze", PAPER, traj, "--out", out, "--no-plots", "--force")
    assert r.exit_code != 0 and isinstance(r.exception, RuntimeError)
    assert snapshot(out) == before
    assert leftovers(tmp_path) == []


def test_ctrl_c_during_the_swap_keeps_old_results(tmp_path, old_results, monkeypatch):
    out, before = old_results
    renames = []
    real_rename = os.rename

    def rename(src, dst):
        renames.append((src, dst))
        if len(renames) == 2:                # target moved aside, the new folder not yet in
            raise KeyboardInterrupt
        return real_rename(src, dst)
    monkeypatch.setattr(output_module.os, "rename", rename)
    traj = paper_trajectory(tmp_path / "new.csv")
    r = run("analyze", PAPER, traj, "--out", out, "--no-plots", "--force")
    assert r.exit_code == 130
    assert out.exists() and snapshot(out) == before
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("marker", ["not-json", "json-list", "no-grmtool-key", "a-folder"])
def test_folder_that_only_looks_like_results_is_never_replaced(tmp_path, marker):
    """Only a summary.json (or report.json) holding a JSON object with a `grmtool` key
    makes a folder replaceable; anything else is refused even with --force."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "data.bin").write_bytes(b"\x00\x01")
    if marker == "a-folder":
        (out / "summary.json").mkdir()
    else:
        (out / "summary.json").write_text({"not-json": "{grmtool",
                                           "json-list": '["grmtool"]',
                                           "no-grmtool-key": '{"mechanism": "x"}'}[marker])
    before = snapshot(out)
    traj = paper_trajectory(tmp_path / "new.csv", rows=20)
    line = error_line(run("analyze", PAPER, traj, "--out", out, "--no-plots", "--force"))
    assert "not a grmtool result folder" in line
    assert snapshot(out) == before
    assert leftovers(tmp_path) == []


# ---------------------------------------------------------------- a real SIGKILL
LONG = 300_000


def _wait_for_partial_table(parent: Path, proc: subprocess.Popen, timeout: float = 120):
    """The staged folder, once its first table has data in it."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for p in parent.glob(".out.partial-*"):
            table = p / "actuators.csv"
            if table.exists() and table.stat().st_size > 0:
                return p
        if proc.poll() is not None:
            pytest.fail(f"the run ended (exit {proc.returncode}) before it could be killed:"
                        f" {proc.stderr.read()}")
        time.sleep(0.005)
    pytest.fail("no staged table appeared")


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL is POSIX")
def test_sigkill_mid_run_keeps_old_results(tmp_path, old_results):
    """`grmtool analyze --force` on a 3e5-sample trajectory, killed with SIGKILL while it
    writes: the old results are byte for byte what they were. The kill leaves the staged
    `.out.partial-…` folder behind (nothing can remove it); the next run is not disturbed
    by it and replaces the results normally."""
    out, before = old_results
    traj = paper_trajectory(tmp_path / "long.parquet", rows=LONG)
    proc = subprocess.Popen([console_script(), "analyze", str(PAPER), str(traj), "--out",
                             str(out), "--force", "--no-plots", "--format", "csv"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        partial = _wait_for_partial_table(tmp_path, proc)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert snapshot(out) == before
    stale = leftovers(tmp_path)
    assert stale == [partial.name]
    assert not (partial / "summary.json").exists()       # never mistaken for results
    # the next run: unaffected, complete, and it adds no leftovers of its own
    traj2 = paper_trajectory(tmp_path / "next.csv", rows=80)
    r = run("analyze", PAPER, traj2, "--out", out, "--no-plots", "--force")
    assert r.exit_code == 0, r.stderr
    assert json.loads((out / "summary.json").read_text())["samples"] == 80
    assert set(leftovers(tmp_path)) <= set(stale)
