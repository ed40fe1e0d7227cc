"""`grmtool sweep` over a duty-cycle file: metrics per motion (``<column>.<motion>``) and
over the mixture (peaks: the worst motion; RMS over the operating time by shares;
sizing by Miner's rule over the mixture, as `grmtool report` sizes it)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from grmtool.sweep.table import read_table

from sweep_helpers import ROOT, error_line, ok, run

SIZED = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
FAST = ["--workers", "0", "--engine", "numpy", "--format", "csv"]

SWEEP = """\
name: mix
mechanism: {mech}
trajectories: [{traj}]
parameters:
  - {{path: gears.g41.face_width, name: b41, values: [0.004, 0.02]}}
samples: {{method: grid}}
metrics: [peak_torque, rms_torque, peak_radial, sizing]
"""


@pytest.fixture(scope="module")
def duty(tmp_path_factory):
    d = tmp_path_factory.mktemp("mixsweep")
    ok("trajectory", SIZED, "--out", d / "pick.csv", "--via", "60,20,-30", "--return",
       "--duration", "0.4", "--rate", "500")
    ok("trajectory", SIZED, "--out", d / "tool.csv", "--via", "-90,40,10", "--dwell", "0.2",
       "--return", "--duration", "0.7", "--rate", "500")
    (d / "duty.yaml").write_text("mixture:\n  - name: pick\n    trajectory: pick.csv\n"
                                 "    share: 0.7\n  - name: tool\n    trajectory: tool.csv\n"
                                 "    share: 0.3\n")
    return d


def _sweep(d: Path, traj: str, out: str) -> dict:
    f = d / f"sweep-{out}.yaml"
    f.write_text(SWEEP.format(mech=SIZED.as_posix(), traj=traj))
    r = ok("sweep", f, "--out", d / out, *FAST)
    assert "2 of 2 variants: 2 ok, 0 invalid, 0 error" in r.stdout, r.stdout
    return {row["b41"]: row for row in read_table(d / out)}


def test_sweep_over_a_mixture(duty):
    d = duty
    mix = _sweep(d, "duty.yaml", "mix")
    alone = {"pick": _sweep(d, "pick.csv", "pick"), "tool": _sweep(d, "tool.csv", "tool")}
    shares = {"pick": 0.7, "tool": 0.3}
    overall = [c for c in alone["pick"][0.02] if c.split(".")[0] in
               ("peak_torque", "rms_torque", "peak_radial", "sizing")]
    assert len(overall) > 10
    for b41, row in mix.items():
        for c in overall:
            # per motion: what a sweep of that motion alone gives
            for m in ("pick", "tool"):
                assert row[f"{c}.{m}"] == alone[m][b41][c], (c, m)
            per = {m: alone[m][b41][c] for m in ("pick", "tool")}
            if c.startswith(("peak_torque.", "peak_radial.")):
                assert row[c] == max(per.values())
            elif c.startswith("rms_torque."):
                want = math.sqrt(sum(shares[m] * per[m] ** 2 for m in per))
                assert row[c] == pytest.approx(want, rel=1e-14)
    # sizing over the mixture is the report's (Miner's rule over the equivalent cycle)
    out = d / "report"
    run("report", SIZED, d / "duty.yaml", "--out", out, "--no-plots")
    rep = json.loads((out / "report.json").read_text())
    row = mix[0.02]                           # the shipped face width of g41
    assert row["sizing.pass"] == (1.0 if rep["status"] == "pass" else 0.0)
    for g, v in rep["gears"].items():
        for k in ("lewis", "bending", "contact"):
            want = (v.get("margins") or {}).get(k)
            if isinstance(want, (int, float)):
                assert row[f"sizing.{g}.{k}"] == pytest.approx(want, rel=1e-12), (g, k)
            else:
                assert row[f"sizing.{g}.{k}"] is None
    # the mixture's bending margin differs from both motions' (it is not a min or a max)
    m = "sizing.g41.bending"
    assert row[m] not in (row[f"{m}.pick"], row[f"{m}.tool"])


def test_sweep_names_a_bad_duty_cycle_file(duty, tmp_path):
    d = duty
    (d / "bad.yaml").write_text("mixture:\n  - name: pick\n    trajectory: pick.csv\n"
                                "    share: 0.5\n")
    f = d / "sweep-bad.yaml"
    f.write_text(SWEEP.format(mech=SIZED.as_posix(), traj="bad.yaml"))
    r = run("sweep", f, "--out", tmp_path / "o", *FAST)
    assert r.exit_code == 2
    line = error_line(r)
    assert "bad.yaml" in line and "mixture" in line and "add up to 1" in line


def test_a_mixture_plan_goes_to_the_workers(duty):
    """The plan's context (sent pickled to Dask workers) carries the motions; the
    fingerprint changes with a share (so --resume refuses a changed duty cycle)."""
    import pickle
    from grmtool.sweep.plan import MixtureInput, plan_sweep
    d = duty
    own = d / "duty-own.yaml"
    own.write_text((d / "duty.yaml").read_text())
    f = d / "sweep-pickle.yaml"
    f.write_text(SWEEP.format(mech=SIZED.as_posix(), traj="duty-own.yaml"))
    plan = plan_sweep(f)
    ctx = pickle.loads(pickle.dumps(plan.context))
    mix = ctx.trajectories[0][1]
    assert isinstance(mix, MixtureInput) and [m.name for m in mix.motions] == ["pick", "tool"]
    assert [m.share for m in mix.motions] == [0.7, 0.3]
    assert "peak_torque.M1.pick" in plan.metric_columns
    assert plan.info["samples"] == mix.samples
    assert mix.t.shape[0] == mix.samples       # counted as a trajectory's samples
    # the same files, other shares: another fingerprint
    own.write_text(own.read_text().replace("0.7", "0.6").replace("0.3", "0.4"))
    assert plan_sweep(f).fingerprint != plan.fingerprint
