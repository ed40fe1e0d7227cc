"""Sweep files, variants (grid, random, LHS, derived values), key paths, expressions,
metrics and the table on disk -- all in this process."""
from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

import grmtool
from grmtool.errors import SweepError
from grmtool.sweep import plan_sweep, run_in_process, run_sweep
from grmtool.sweep.expr import Expr, ExprError
from grmtool.sweep.select import pareto_front
from grmtool.sweep.table import read_rows, read_table
from grmtool.sweep.variants import latin_hypercube, parse_path, set_path
from grmtool.trajectory import read_trajectory_csv

from sweep_helpers import MECH_DIR, PAPER, comparable, write_sweep

HEAD = """\
mechanism: {mech}
trajectories: [{traj}]
"""


def plan_of(tmp_path, body: str):
    return plan_sweep(write_sweep(tmp_path, HEAD + body))


def test_grid_order_ranges_and_exprs(tmp_path):
    plan = plan_of(tmp_path, """\
parameters:
  - {path: "gears.g41.teeth[0]", name: n4, range: {start: 16, stop: 24, num: 3}}
  - {path: "gears.g41.teeth[1]", expr: "100 - n4"}
  - {path: links.hand.mass, range: {start: 1, stop: 2, num: 3}}
""")
    vals = [v.values for v in plan.variants]
    assert [v["n4"] for v in vals] == [16] * 3 + [20] * 3 + [24] * 3      # first slowest
    assert [v["links.hand.mass"] for v in vals[:3]] == [1.0, 1.5, 2.0]
    assert all(v["gears.g41.teeth[1]"] == 100 - v["n4"] for v in vals)
    assert all(type(v["n4"]) is int for v in vals)
    kinds = dict(zip(plan.columns.names, plan.columns.kinds))
    assert kinds["n4"] == "int" and kinds["links.hand.mass"] == "float"


def test_random_and_lhs_are_seeded(tmp_path):
    body = """\
parameters:
  - {path: links.hand.mass, uniform: {low: 1, high: 2}}
  - {path: links.upper.mass, normal: {mean: 4, std: 0.1}}
  - {path: "gears.g41.teeth[0]", integer: {low: 19, high: 21}}
  - {path: links.column.mass, values: [5.0, 6.0]}
samples: {method: %s, n: 40, seed: 7}
"""
    for method in ("random", "lhs"):
        a = plan_of(tmp_path, body % method).variants
        b = plan_of(tmp_path, body % method).variants
        assert [v.values for v in a] == [v.values for v in b]
        masses = [v.values["links.hand.mass"] for v in a]
        assert all(1 <= m < 2 for m in masses)
        assert set(v.values["gears.g41.teeth[0]"] for v in a) <= {19, 20, 21}
        assert set(v.values["links.column.mass"] for v in a) == {5.0, 6.0}
        if method == "lhs":                        # one sample per tenth of [1, 2)
            assert sorted(int((m - 1) * 40) for m in masses) == list(range(40))
    c = plan_of(tmp_path, (body % "random").replace("seed: 7", "seed: 8")).variants
    assert [v.values for v in c] != [v.values for v in a]


def test_latin_hypercube_strata():
    u = latin_hypercube(20, 3, np.random.default_rng(0))
    for j in range(3):
        assert sorted(np.floor(u[:, j] * 20).astype(int)) == list(range(20))


def test_variant_equals_edited_mechanism_file(tmp_path):
    """A variant's row is the analysis of the mechanism file edited by hand."""
    plan = plan_of(tmp_path, """\
parameters:
  - {path: links.hand.mass, values: [2.5]}
  - {path: payload.mass, values: [0.7]}
metrics: [rms_torque, peak_tilt]
""")
    row, = run_in_process(plan, engine="numpy")
    text = PAPER.read_text().replace(
        "hand:   {mass: 1.5,", "hand:   {mass: 2.5,") + "\npayload: {mass: 0.7}\n"
    edited = tmp_path / "edited.yaml"
    edited.write_text(text)
    mech = grmtool.load_mechanism(edited)
    traj = read_trajectory_csv(tmp_path / "reach-short.csv", mech.primary_joint_names)
    res = grmtool.inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd,
                                   engine="numpy")
    tau = res.motor_torque["M2"]
    assert row["status"] == "ok"
    assert math.isclose(row["rms_torque.M2"], float(np.sqrt(np.mean(tau ** 2))), rel_tol=1e-12)
    m = res.joint_moment[:, mech.joint_names.index("shoulder")]
    assert math.isclose(row["peak_tilt.shoulder"], float(np.hypot(m[:, 0], m[:, 1]).max()),
                        rel_tol=1e-12)


def test_worst_case_over_trajectories(tmp_path):
    """With two trajectories each metric keeps its worst (largest) value."""
    lines = (MECH_DIR / "paper-3dof-reach.csv").read_text().splitlines()
    (tmp_path / "late.csv").write_text("\n".join([lines[0]] + lines[1500:1600]) + "\n")
    one = plan_of(tmp_path, "parameters:\n  - {path: links.hand.mass, values: [1.5]}\n")
    both = plan_sweep(write_sweep(tmp_path, HEAD.replace("[{traj}]", "[{traj}, late.csv]")
                                  + "parameters:\n  - {path: links.hand.mass, values: [1.5]}\n"))
    late = plan_sweep(write_sweep(tmp_path, HEAD.replace("[{traj}]", "[late.csv]")
                                  + "parameters:\n  - {path: links.hand.mass, values: [1.5]}\n"))
    r1, = run_in_process(one, engine="numpy")
    r2, = run_in_process(late, engine="numpy")
    rb, = run_in_process(both, engine="numpy")
    for col in both.metric_columns:
        assert rb[col] == max(r1[col], r2[col]), col


def test_set_path_copies_only_the_path():
    base = {"gears": {"g41": {"teeth": [20, 80], "contact": [1, 2, 3]}}, "links": {"a": {}}}
    new = set_path(base, parse_path("gears.g41.teeth[0]"), 24)
    assert new["gears"]["g41"]["teeth"] == [24, 80]
    assert base["gears"]["g41"]["teeth"] == [20, 80]                  # base untouched
    assert new["links"] is base["links"]                               # shared
    assert new["gears"]["g41"]["contact"] is base["gears"]["g41"]["contact"]
    assert set_path(base, ("payload", "mass"), 1.0)["payload"] == {"mass": 1.0}


@pytest.mark.parametrize("text,expected", [
    ("gears.g41.teeth[0]", ("gears", "g41", "teeth", 0)),
    ("payload.mass", ("payload", "mass")),
    ("gears.g-1.teeth", ("gears", "g-1", "teeth")),
])
def test_parse_path(text, expected):
    assert parse_path(text) == expected


def test_expressions():
    row = {"n4": 20, "rms_torque.M1": 2.0, "gears.g41.teeth[0]": 18, "odd name": 3.0}
    assert Expr("100 - n4").evaluate(row) == 80
    assert Expr("max(rms_torque.M1, 1) * 2").evaluate(row) == 4.0
    assert Expr("gears.g41.teeth[0] + 1").evaluate(row) == 19
    assert Expr('col("odd name") ** 2').evaluate(row) == 9.0
    assert Expr("rms_torque.M1 <= 3 and n4 > 10").evaluate(row) is True
    assert Expr("1 < n4 < 10").evaluate(row) is False
    assert Expr("sqrt(n4) if n4 > 0 else 0").evaluate(row) == math.sqrt(20)
    assert Expr("rms_torque.M1 + n4").names == {"rms_torque.M1", "n4"}
    for bad in ("__import__('os').system('true')", "n4.__class__.__bases__[0]()",
                "(lambda: 1)()", "[x for x in ()]", "open('f')", "n4[n4]", "'text'"):
        with pytest.raises(ExprError):
            Expr(bad).evaluate(row)
    with pytest.raises(ExprError, match="did you mean 'rms_torque.M1'"):
        Expr("rms_torque.M2").check_names(row)
    with pytest.raises(ExprError, match="failed"):
        Expr("n4 / 0").evaluate(row)


def test_pareto_front():
    pts = [(1, 5), (2, 2), (3, 1), (2, 3), (4, 4), None, (2, 2)]
    assert pareto_front(pts) == [True, True, True, False, False, False, True]
    assert pareto_front(pts, ("max", "max")) == [True, False, False, False, True, False, False]


def test_csv_and_parquet_tables_agree(tmp_path):
    plan = plan_sweep(write_sweep(tmp_path))
    sub = plan.variants[:6]
    rows = {}
    for fmt in ("csv", "parquet"):
        pytest.importorskip("pyarrow") if fmt == "parquet" else None
        o = run_sweep(plan, tmp_path / fmt, workers=0, fmt=fmt, engine="numpy", batch_size=4)
        rows[fmt] = comparable(o.rows)
        assert len(o.rows) == plan.n
        parts = sorted((tmp_path / fmt / "parts").iterdir())
        assert all(p.suffix == f".{fmt}" for p in parts) and len(parts) == 12
        assert [r["variant"] for r in read_rows(parts[0], plan.columns)] == [0, 1, 2, 3]
    assert rows["csv"] == rows["parquet"]
    assert rows["csv"][:6] == comparable(run_in_process(plan, sub, engine="numpy"))
    assert rows["csv"][1]["gears.g67.teeth"] == [22, 40]              # a list, round trip


def test_merged_table_has_ranking_columns(tmp_path):
    from grmtool.sweep.finish import choose_view, finish_sweep
    plan = plan_sweep(write_sweep(tmp_path))
    o = run_sweep(plan, tmp_path / "out", workers=0, engine="numpy")
    fin = finish_sweep(plan, o, choose_view(plan))
    table = read_table(tmp_path / "out")
    assert len(table) == plan.n and (tmp_path / "out" / "pareto.png").exists()
    assert Counter(r["feasible"] for r in table)[True] == sum(fin.ranking.feasible)
    for r in table:
        if r["status"] != "ok":
            assert r["feasible"] is False and r["objective"] is None
        else:
            assert r["objective"] == pytest.approx(r["rms_torque.M1"] + r["rms_torque.M2"])
            assert r["feasible"] == (r["peak_speed.M1"] <= 8)
    best = [table[i] for i in fin.ranking.best]
    assert [b["objective"] for b in best] == sorted(b["objective"] for b in best)
    assert any(r["pareto"] for r in table)


def test_invalid_line_only_where_the_key_is(tmp_path):
    """A variant's error names a line of the base file only when the key is there."""
    plan = plan_of(tmp_path, """\
parameters:
  - {path: payload.mass, values: [-1.0]}
  - {path: "gears.g52.teeth[0]", values: [44]}
""")
    row, = run_in_process(plan, engine="numpy")
    assert row["status"] == "invalid"
    assert "payload.mass: Input should be greater than or equal to 0" in row["error"]
    assert f"{PAPER.as_posix()}: payload.mass" in row["error"]        # no misleading line


def test_shipped_sweep_plans():
    plan = plan_sweep(MECH_DIR / "paper-3dof-sweep.yaml")
    assert plan.n == 120 and plan.spec.objective is not None and plan.spec.plot is not None
    v = plan.variants[0].values
    assert v["n4"] + v["n_column"] == 100 and v["x41"] == pytest.approx(-0.088)


def test_sweep_error_names_file_key_line(tmp_path):
    with pytest.raises(SweepError) as e:
        plan_of(tmp_path, "parameters:\n  - {path: links.hand.mass, vals: [1]}\n")
    assert e.value.line == 4 and e.value.key == "parameters[0].vals"
    assert "unknown key 'vals'" in str(e.value)


@pytest.mark.slow
@pytest.mark.parametrize("engines", [("numpy", "auto", "compiled"), pytest.param(
    ("numpy", "generated"), marks=pytest.mark.exhaustive, id="generated")])
def test_every_engine_gives_the_same_row(tmp_path, engines):
    """``--engine auto|generated|compiled|numpy``: one variant, the same metrics (auto is
    the generic compiled kernel in a sweep; generated compiles this variant's kernel)."""
    from grmtool.dynamics.fast import HAVE_NUMBA
    if not HAVE_NUMBA:
        pytest.skip("numba not installed")
    plan = plan_of(tmp_path, """\
parameters:
  - {path: links.hand.mass, values: [2.25]}
metrics: [rms_torque, peak_tilt]
""")
    rows = {e: run_in_process(plan, engine=e)[0] for e in engines}
    ref = rows.pop("numpy")
    assert ref["status"] == "ok"
    keys = [k for k in ref if k.startswith(("rms_torque.", "peak_tilt."))]
    assert keys
    for engine, row in rows.items():
        assert row["status"] == "ok", (engine, row["error"])
        for k in keys:
            assert math.isclose(row[k], ref[k], rel_tol=1e-9), (engine, k)


def test_unknown_engine(tmp_path):
    from grmtool.sweep.run import with_engine
    plan = plan_of(tmp_path, "parameters:\n  - {path: links.hand.mass, values: [2.0]}\n")
    with pytest.raises(ValueError, match="unknown engine 'fortran'; use auto, generated,"
                                         " compiled or numpy"):
        with_engine(plan.context, "fortran")


def test_auto_engine_of_a_sweep_waits_on_no_compile_it_cannot_pay_back(monkeypatch, tmp_path):
    """A small sweep runs on the reference; one whose samples pay the topology kernel's
    compile back (or whose base mechanism's kernel is already cached) runs compiled; a
    named engine stays."""
    from grmtool import analysis
    from grmtool.dynamics import kernelcache
    from grmtool.sweep.run import sweep_engine
    plan = plan_of(tmp_path, "parameters:\n  - {path: links.hand.mass, values: [2.0]}\n")
    monkeypatch.setattr(kernelcache, "is_cached", lambda source: False)
    assert sweep_engine("auto", 4 * 2001) == "numpy"
    assert sweep_engine("auto", analysis.GENERIC_MIN_SAMPLES) == "compiled"
    assert sweep_engine("auto", 10, plan.mechanism) == "numpy"
    monkeypatch.setattr(kernelcache, "is_cached", lambda source: True)
    assert sweep_engine("auto", 10, plan.mechanism) == "compiled"
    for e in ("numpy", "compiled", "generated"):
        assert sweep_engine(e, 10) == e
