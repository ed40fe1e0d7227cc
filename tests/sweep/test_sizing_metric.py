"""The sweep's "sizing" metric is the sizing report's verdict and gear margins."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import grmtool
from grmtool.sizing.report import build_report
from grmtool.sweep.metrics import DEFAULT_METRICS, resolve_metric
from grmtool.trajectory import read_trajectory_csv

ROOT = Path(__file__).resolve().parents[2]


def test_sizing_metric_matches_the_report(tmp_path):
    import re
    text = (ROOT / "mechanisms" / "paper-3dof-sized.yaml").read_text(encoding="utf-8")
    bending_only = tmp_path / "bending-only.yaml"    # the presets' data: no contact rating
    bending_only.write_text(re.sub(r", contact_allowable: [0-9.e+]+", "", text), encoding="utf-8")
    mech = grmtool.load_mechanism(bending_only)
    traj = read_trajectory_csv(ROOT / "mechanisms" / "paper-3dof-reach.csv", mech.primary_joint_names)
    r = grmtool.analyze(mech, traj)
    metric = resolve_metric("sizing")
    values = metric.compute(r)
    assert sorted(values) == sorted(metric.columns(mech))
    data = build_report(r).data
    assert values["sizing.pass"] == (1.0 if data["status"] == "pass" else 0.0)
    # the plastic wrist bevels rated on bending only: incomplete
    assert data["status"] == "incomplete"
    assert values["sizing.pass"] == 0.0 and values["sizing.checked"] == 0.0
    assert np.isnan(values["sizing.g67.contact"]) and np.isnan(values["sizing.g73.contact"])
    assert np.isclose(values["sizing.g41.bending"], data["gears"]["g41"]["margins"]["bending"])
    assert metric.worst == "min"
    assert "sizing" not in DEFAULT_METRICS        # opt-in: it costs a report per variant


SIZED_SWEEP = """\
name: sized
mechanism: {mech}
trajectories: [reach.csv]
parameters:
  - {path: gears.g41.face_width, name: b41, values: [0.004, 0.02]}
  - {path: gears.g67.material, name: g67_contact, values: [{preset: pom}, {preset: pom, contact_allowable: 6.0e7}]}
  - {path: gears.g73.material, values: [{preset: nylon, contact_allowable: 5.0e7}]}
samples: {method: grid}
metrics: [peak_torque, sizing]
constraints: ["col('sizing.pass') == 1"]
"""


def test_sizing_metric_through_the_sweep(tmp_path):
    """`grmtool sweep` with metrics [peak_torque, sizing] on the shipped sized example:
    no variant is an error (an unrated margin is an empty cell, not a non-finite metric);
    sizing.pass is 1 only when every part was checked and passes."""
    import sys
    sys.path.insert(0, str(Path(__file__).parent))
    from sweep_helpers import ok
    from grmtool.sweep.table import read_table
    lines = (ROOT / "mechanisms" / "paper-3dof-reach.csv").read_text().splitlines()
    (tmp_path / "reach.csv").write_text("\n".join(lines[:301]) + "\n")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(SIZED_SWEEP.replace("{mech}", (ROOT / "mechanisms" /
                                                   "paper-3dof-sized.yaml").as_posix()))
    out = tmp_path / "out"
    r = ok("sweep", sweep, "--out", out, "--workers", "0", "--engine", "numpy",
           "--format", "csv")
    assert "4 of 4 variants: 4 ok, 0 invalid, 0 error" in r.stdout, r.stdout
    rows = {(row["b41"], row["g67_contact"] is not None and "contact_allowable" in str(row["g67_contact"])): row
            for row in read_table(out)}
    assert all(row["status"] == "ok" and row["error"] is None for row in rows.values())
    # g67 in POM without a contact rating: its contact margin is empty, the report incomplete
    for b in (0.004, 0.02):
        row = rows[(b, False)]
        assert row["sizing.g67.contact"] is None and row["sizing.g67.bending"] > 0
        assert row["sizing.pass"] == 0.0 and row["sizing.checked"] == 0.0
        assert row["feasible"] is False
    # rated: a 4 mm g41 fails on contact (checked, not passing), 20 mm passes
    thin, wide = rows[(0.004, True)], rows[(0.02, True)]
    assert thin["sizing.g41.contact"] < 1 and thin["sizing.pass"] == 0.0 and thin["sizing.checked"] == 1.0
    assert wide["sizing.g67.contact"] > 0 and wide["sizing.pass"] == 1.0 and wide["feasible"] is True


def test_a_variant_the_sizing_check_refuses_names_the_file_key_and_line(tmp_path):
    """A variant whose module disagrees with its pitch radius and teeth is invalid, and
    its error (raised when the report is built from the compiled sizing part) names the
    mechanism file, the key and its line, like every other compile error of a variant."""
    import sys
    sys.path.insert(0, str(Path(__file__).parent))
    from sweep_helpers import ok
    from grmtool.sweep.table import read_table
    mech = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
    lines = (ROOT / "mechanisms" / "paper-3dof-reach.csv").read_text().splitlines()
    (tmp_path / "reach.csv").write_text("\n".join(lines[:101]) + "\n")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"name: modules\nmechanism: {mech.as_posix()}\ntrajectories: [reach.csv]\n"
                     "parameters:\n  - {path: gears.g41.module, name: m41, values: [0.002, 0.004]}\n"
                     "samples: {method: grid}\nmetrics: [sizing]\n")
    out = tmp_path / "out"
    r = ok("sweep", sweep, "--out", out, "--workers", "0", "--engine", "numpy",
           "--format", "csv")
    assert "2 of 2 variants: 1 ok, 1 invalid, 0 error" in r.stdout, r.stdout
    rows = {row["m41"]: row for row in read_table(out)}
    assert rows[0.002]["status"] == "ok"
    bad = rows[0.004]
    assert bad["status"] == "invalid"
    line = next(i for i, t in enumerate(mech.read_text().splitlines(), 1) if "module: 0.002" in t)
    assert bad["error"].startswith(f"{mech}:{line}: gears.g41.module: 0.004 m differs from the"), \
        bad["error"]
