"""`grmtool sweep`: the folder, the printed ranking, --resume/--force, and one-line
errors with exit code 2."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from grmtool.sweep import dask_run as dask_run_module
from grmtool.sweep import table as table_module
from grmtool.sweep.table import read_table

from sweep_helpers import N_VARIANTS, PAPER, ROOT, error_line, ok, run, write_sweep

FAST = ["--workers", "0", "--engine", "numpy"]      # in this process: no cluster, no JIT


@pytest.fixture
def sweep_file(tmp_path):
    return write_sweep(tmp_path)


def test_sweep_folder_and_ranking(sweep_file, tmp_path):
    out = tmp_path / "out"
    r = ok("sweep", sweep_file, "--out", out, *FAST)
    assert f"{N_VARIANTS} of {N_VARIANTS} variants: 24 ok, 24 invalid, 0 error" in r.stdout
    assert "first invalid variant (1):" in r.stdout and "22:40" in r.stdout
    assert "best 10 of" in r.stdout and "smallest rms_torque.M1 + rms_torque.M2" in r.stdout
    files = {p.name for p in out.iterdir()}
    assert {"sweep.json", "parts", "results.parquet", "pareto.png"} <= files
    assert (out / "pareto.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["grmtool"]["kind"] == "sweep" and manifest["variants"] == N_VARIANTS
    table = read_table(out)
    assert [row["variant"] for row in table] == list(range(N_VARIANTS))
    # printed best = the table's best feasible objective
    best = min((row for row in table if row["feasible"]), key=lambda row: row["objective"])
    first_row = r.stdout.split("┡")[1].splitlines()[1]
    assert first_row.split("│")[1].strip() == str(best["variant"])


def test_rerun_needs_resume_or_force(sweep_file, tmp_path):
    out = tmp_path / "out"
    ok("sweep", sweep_file, "--out", out, *FAST)
    assert "--resume to continue it or --force" in error_line(run("sweep", sweep_file, "--out",
                                                                   out, *FAST))
    r = ok("sweep", sweep_file, "--out", out, "--resume", *FAST)
    assert f"; {N_VARIANTS} from earlier runs" in r.stdout and "ran " not in r.stdout
    r = ok("sweep", sweep_file, "--out", out, "--force", *FAST)
    assert f"ran {N_VARIANTS} in" in r.stdout
    # ranking options only re-rank: --resume accepts them
    r = ok("sweep", sweep_file, "--out", out, "--resume", "--objective", "peak_torque.M1",
           "--maximize", "--top", "3", "--x", "n4", "--y", "peak_torque.M1", *FAST)
    assert "best 3 of" in r.stdout and "largest peak_torque.M1" in r.stdout


def test_resume_refuses_a_changed_sweep(sweep_file, tmp_path):
    out = tmp_path / "out"
    ok("sweep", sweep_file, "--out", out, *FAST)
    sweep_file.write_text(sweep_file.read_text().replace("[1.0, 2.0, 3.0]", "[1.0, 2.5, 3.0]"))
    line = error_line(run("sweep", sweep_file, "--out", out, "--resume", *FAST))
    assert line.startswith(f"error: {out}: holds a different sweep")


def test_csv_format_and_fallback(sweep_file, tmp_path, monkeypatch):
    ok("sweep", sweep_file, "--out", tmp_path / "a", "--format", "csv", "--no-plot", *FAST)
    assert {p.name for p in (tmp_path / "a").iterdir()} == {"sweep.json", "parts", "results.csv",
                                                             "best.csv", "best.json"}
    monkeypatch.setattr(table_module, "have_pyarrow", lambda: False)
    ok("sweep", sweep_file, "--out", tmp_path / "b", *FAST)              # falls back
    assert (tmp_path / "b" / "results.csv").exists()
    line = error_line(run("sweep", sweep_file, "--out", tmp_path / "c", "--format", "parquet",
                          *FAST))
    assert "Parquet output needs pyarrow" in line and "--format csv" in line
    assert not (tmp_path / "c").exists()


BAD = [
    ("parameters:\n  - {path: links.hand.mass, vals: [1]}\n",
     ":4: parameters[0].vals: unknown key 'vals'"),
    ("parameters:\n  - {path: links.hnad.mass, values: [1]}\n",
     ":4: parameters[0].path: {mech} has no link named 'hnad'"),
    ("parameters:\n  - {path: links.hand.mas, values: [1]}\n",
     ":4: parameters[0].path: links.hand.mas is no key of a mechanism file"),
    ("parameters:\n  - {path: links.hand.mass, uniform: {low: 1, high: 2}}\n",
     ":4: parameters[0].uniform: a uniform parameter is drawn at random"),
    ("parameters:\n  - {path: links.hand.mass, values: [1]}\nmetrics: [rms_torq]\n",
     ":5: metrics[0]: unknown metric 'rms_torq'"),
    ("parameters:\n  - {path: links.hand.mass, values: [1]}\nobjective: {minimize: rms_torque.M4}\n",
     ":5: objective: 'rms_torque.M4' is no column; did you mean 'rms_torque.M"),
    ("parameters:\n  - {path: links.hand.mass, values: [1]}\nconstraints: ['open(1) < 2']\n",
     ":5: constraints[0]: unknown function"),
    ("parameters:\n  - {path: links.hand.mass, values: [1]}\nsamples: {method: lhs, n: 5}\n",
     ":5: samples: method lhs needs n (how many variants) and seed"),
    ("parameters:\n  - {path: 'gears.g41.teeth[2]', values: [1]}\n",
     ":4: parameters[0].path: gears.g41.teeth has 2 items in {mech}"),
    ("parameters:\n  - {path: links.hand.mass, values: [1]}\n  - {path: links.upper.mass, expr: 'm + 1'}\n",
     ":5: parameters[1].expr: 'm + 1' names 'm', which is no earlier parameter"),
    ("parameters:\n  - {path: links.hand, values: [{}]}\n  - {path: links.hand.mass, name: m, values: [1]}\n",
     ":5: parameters[1]: path links.hand.mass overlaps parameters[0]"),
    ("parameters: []\n", ":3: parameters: List should have at least 1 item"),
    ("parameters:\n  - {path: links.hand.mass, values: [1], range: {start: 1, stop: 2, num: 2}}\n",
     ":4: parameters[0]: give exactly one of values, range"),
]


@pytest.mark.parametrize("body,expected", BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_bad_sweep_file(tmp_path, body, expected):
    path = write_sweep(tmp_path, "mechanism: {mech}\ntrajectories: [{traj}]\n" + body)
    line = error_line(run("sweep", path, "--out", tmp_path / "out", *FAST))
    assert line.startswith(f"error: {path}"), line
    assert expected.replace("{mech}", PAPER.as_posix()) in line, line
    assert not (tmp_path / "out").exists()


def test_command_line_errors(sweep_file, tmp_path):
    out = tmp_path / "out"
    assert error_line(run("sweep", tmp_path / "none.yaml", "--out", out)) == (
        f"error: {tmp_path / 'none.yaml'}: cannot read the file (No such file or directory)")
    assert "did you mean 'peak_speed.M1'" in error_line(
        run("sweep", sweep_file, "--out", out, "--x", "peak_sped.M1", "--y", "n4", *FAST))
    no_plot = tmp_path / "no-plot.yaml"
    no_plot.write_text("\n".join(line for line in sweep_file.read_text().splitlines()
                                 if not line.startswith("plot:")))
    assert "needs both axes" in error_line(run("sweep", no_plot, "--out", out, "--x", "n4",
                                               *FAST))
    assert "--workers sizes the local cluster" in error_line(
        run("sweep", sweep_file, "--out", out, "--scheduler", "tcp://127.0.0.1:9",
            "--workers", "2"))
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("mine")
    assert "is not a grmtool sweep folder" in error_line(
        run("sweep", sweep_file, "--out", tmp_path / "foreign", "--force", *FAST))
    assert (tmp_path / "foreign" / "notes.txt").read_text() == "mine"
    assert not out.exists()


def test_unreachable_scheduler(sweep_file, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(dask_run_module, "CONNECT_TIMEOUT", "0.5s")
    line = error_line(run("sweep", sweep_file, "--out", tmp_path / "out", "--scheduler",
                          "tcp://127.0.0.1:9"))
    assert line.startswith("error: cannot reach the Dask scheduler at tcp://127.0.0.1:9")
    assert not (tmp_path / "out").exists()


def test_help_does_not_import_dask():
    code = ("import sys; from grmtool.cli.app import app; "
            "bad = [m for m in ('dask', 'distributed', 'pyarrow') if m in sys.modules]; "
            "print(bad); sys.exit(bool(bad))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.slow
def test_default_local_cluster(sweep_file, tmp_path):
    """Without --workers 0: a LocalCluster of worker processes, started and closed by
    the command."""
    pytest.importorskip("distributed")
    r = ok("sweep", sweep_file, "--out", tmp_path / "out", "--workers", "2", "--engine",
           "numpy", "--no-plot")
    assert "2 worker threads at tcp://127.0.0.1:" in " ".join(r.stdout.split())
    assert len(read_table(tmp_path / "out")) == N_VARIANTS


def test_without_dask(sweep_file, tmp_path, monkeypatch):
    """Dask is an optional extra: a clear error, and --workers 0 still works."""
    monkeypatch.setitem(sys.modules, "distributed", None)           # import fails
    line = error_line(run("sweep", sweep_file, "--out", tmp_path / "out", "--engine", "numpy"))
    assert "runs on Dask, which is not installed: pip install 'grmtool[sweep]'" in line
    assert not (tmp_path / "out").exists()
    ok("sweep", sweep_file, "--out", tmp_path / "out", *FAST)


def test_best_variants_written_as_files(sweep_file, tmp_path):
    """best.csv and best.json: the best feasible variants by the objective, best first,
    as printed; replaced when --resume re-ranks."""
    out = tmp_path / "out"
    r = ok("sweep", sweep_file, "--out", out, "--format", "csv", "--no-plot", "--top", "4", *FAST)
    assert "results written to" in r.stdout and "best.csv/.json" in r.stdout
    table = read_table(out)
    feasible = sorted((row for row in table if row["feasible"]),
                      key=lambda row: (row["objective"], row["variant"]))
    best = json.loads((out / "best.json").read_text())
    assert best["objective"] == "rms_torque.M1 + rms_torque.M2" and best["sense"] == "min"
    assert best["constraints"] == ["peak_speed.M1 <= 8"]
    assert best["variants"] == N_VARIANTS and best["feasible"] == len(feasible)
    assert [b["variant"] for b in best["best"]] == [row["variant"] for row in feasible[:4]]
    assert [b["rank"] for b in best["best"]] == [1, 2, 3, 4]
    lines = (out / "best.csv").read_text().splitlines()
    assert lines[0].startswith("rank,variant,n4,")
    assert [int(l.split(",")[1]) for l in lines[1:]] == [row["variant"] for row in feasible[:4]]
    ok("sweep", sweep_file, "--out", out, "--resume", "--top", "2", "--objective",
       "peak_torque.M1", "--maximize", "--no-plot", *FAST)
    best = json.loads((out / "best.json").read_text())
    assert best["objective"] == "peak_torque.M1" and best["sense"] == "max"
    assert len(best["best"]) == 2 and len((out / "best.csv").read_text().splitlines()) == 3


def test_sigterm_ends_a_sweep_like_ctrl_c(tmp_path):
    """`timeout` and batch schedulers send SIGTERM: the sweep stops, keeps the batches
    done, says so, exits 143; --resume then finishes it."""
    import os
    import signal
    import time
    text = SWEEP_LONG
    sweep = write_sweep(tmp_path, text)
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-c", "from grmtool.cli.app import main; main()", "sweep",
           str(sweep), "--out", str(out), "--workers", "0", "--engine", "numpy",
           "--batch-size", "2", "--format", "csv", "--no-plot"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and p.poll() is None:
        if (out / "parts").is_dir() and len(list((out / "parts").iterdir())) >= 2:
            break
        time.sleep(0.05)
    assert p.poll() is None, p.communicate()
    p.send_signal(signal.SIGTERM)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 143, (stdout, stderr)
    assert stderr.strip() == (f"interrupted; the completed batches are in {out}/parts: rerun"
                              " with --resume to continue"), stderr
    assert "Traceback" not in stdout + stderr
    r = ok("sweep", sweep, "--out", out, "--resume", "--format", "csv", "--no-plot", *FAST)
    assert "from earlier runs" in r.stdout
    assert len(read_table(out)) == N_LONG


N_LONG = 60
SWEEP_LONG = """\
name: long-sweep
mechanism: {mech}
trajectories: [{traj}]
parameters:
  - {path: links.hand.mass, name: mh, range: {start: 1.0, stop: 3.0, num: 60}}
metrics: [rms_torque]
"""


def test_best_table_headers_carry_units(sweep_file, tmp_path):
    """The printed best table: parameters by their key (teeth [-], mass [kg]), metrics by
    the metric's unit, the objective by its column's when it is one."""
    from grmtool.cli.sweep_cmd import _header
    from grmtool.sweep.plan import plan_sweep
    plan = plan_sweep(sweep_file)
    assert _header("n4", plan) == "n4 [-]"
    assert _header("links.hand.mass", plan) == "links.hand.mass [kg]"
    assert _header("x41", plan) == "x41 [m]"
    assert _header("rms_torque.M1", plan) == "rms_torque.M1 [N m]"
    assert _header("peak_speed.M1", plan) == "peak_speed.M1 [rad/s]"
    assert _header("peak_tangential.g41", plan) == "peak_tangential.g41 [N]"
    r = ok("sweep", sweep_file, "--out", tmp_path / "o", "--objective", "peak_speed.M1",
           "--top", "2", "--no-plot", *FAST)
    assert "objective [rad/s]" in " ".join(r.stdout.split()) or "[rad/s]" in r.stdout


def test_a_trajectory_that_looks_like_degrees_warns(tmp_path):
    # a 1.8 s quintic move of paper-3dof written in degrees, read as radians
    import numpy as np
    from grmtool.sweep.plan import plan_sweep
    t = np.linspace(0.0, 1.8, 61)
    s = t / 1.8
    q = np.outer(10 * s**3 - 15 * s**4 + 6 * s**5, [90.0, 45.0, -30.0])
    rows = ["t,waist,shoulder,elbow"] + [",".join(f"{x:.17g}" for x in (a, *b))
                                         for a, b in zip(t, q)]
    (tmp_path / "deg.csv").write_text("\n".join(rows) + "\n")
    sweep = tmp_path / "sweep.yaml"
    body = (f"mechanism: {PAPER.as_posix()}\ntrajectories: [deg.csv]\n"
            "parameters:\n  - {path: links.hand.mass, values: [1.0, 2.0]}\n"
            "metrics: [peak_torque]\n")
    sweep.write_text(body)
    warnings = plan_sweep(sweep).info["warnings"]
    assert len(warnings) == 1 and warnings[0].startswith(f"{tmp_path / 'deg.csv'}: column")
    assert "--angle-unit deg" in warnings[0]
    sweep.write_text(body.replace("[deg.csv]", "[{path: deg.csv, angle_unit: deg}]"))
    assert plan_sweep(sweep).info["warnings"] == []
    r = run("sweep", sweep, "--out", tmp_path / "out", *FAST)
    assert r.exit_code == 0, r.stdout + r.stderr
    assert r.stderr == ""
    sweep.write_text(body)
    r = run("sweep", sweep, "--out", tmp_path / "out2", *FAST)
    assert r.exit_code == 0, r.stdout + r.stderr
    assert r.stderr.strip() == "warning: " + warnings[0]
