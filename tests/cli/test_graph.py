"""`grmtool graph` and `grmtool schema`."""
from __future__ import annotations

import json

import pytest
import yaml

from cli_helpers import MECH_DIR, MECH_IDS, MECHANISMS, PAPER, ROOT, error_line, graph_json, ok, run

UR5 = MECH_DIR / "ur5-bevel-wrist.yaml"   # long names

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
GRAPH_KEYS = {"links", "gear_pairs", "structure_matrix", "actuators", "primary_joints",
              "transmission_lines", "pseudo_triangular", "solve_order"}


def test_mechanisms_are_shipped():
    assert PAPER in MECHANISMS and len(MECHANISMS) >= 2


@pytest.mark.parametrize("mech", MECHANISMS, ids=MECH_IDS)
def test_graph_tables(mech):
    r = ok("graph", mech)
    assert r.stderr == ""
    data = graph_json(mech)
    out = r.stdout
    # the terminal tables name every link, gear pair and actuator, and the solve order
    # is printed literally (names in brackets must not be eaten as rich markup)
    for name in [*data["links"], *data["gear_pairs"], *data["actuators"]]:
        assert name in out, name
    assert f"two-step solve order: {data['solve_order']}" in " ".join(out.split())


def test_graph_tables_keep_long_names():
    """At 80 columns (the runner's width) the tables of a mechanism with long names
    (shoulder_pan_motor, shoulder_lift_joint, ...) cut none of them to "…": name columns
    keep their width, the other columns wrap, and a table that cannot fit is printed
    wider."""
    mech = UR5
    r = ok("graph", mech)
    data = graph_json(mech)
    assert "…" not in r.stdout
    rows = [line.split("│")[1].strip() for line in r.stdout.splitlines()
            if line.startswith("│")]
    for name in [*data["links"], *data["joints"], *data["actuators"], *data["gear_pairs"]]:
        assert name in rows, name        # the whole name, in one cell of a first column
    # the tables that fit keep to 80 columns
    assert any(len(line) <= 80 and line.startswith("┏") for line in r.stdout.splitlines())


@pytest.mark.parametrize("mech", MECHANISMS, ids=MECH_IDS)
def test_graph_json(mech):
    r = ok("graph", mech, "--json")
    data = json.loads(r.stdout)            # exactly one JSON object, nothing else on stdout
    assert isinstance(data, dict)
    assert GRAPH_KEYS <= set(data), GRAPH_KEYS - set(data)

    spec = yaml.safe_load(mech.read_text())
    assert set(data["links"]) == set(spec["links"])
    for name, link in data["links"].items():
        assert link["role"], name
        assert "carrier" in link
        assert link["carrier"] is None or link["carrier"] in data["links"]
    assert set(data["gear_pairs"]) == set(spec.get("gears") or {})
    for name, g in data["gear_pairs"].items():
        assert {"ratio", "radii", "cone_angles", "kind"} <= set(g), name
        assert isinstance(g["ratio"], float) and g["ratio"] != 0
        assert len(g["radii"]) == 2 and all(r > 0 for r in g["radii"])
        assert len(g["cone_angles"]) == 2
        assert isinstance(g["kind"], str) and g["kind"]
    assert data["actuators"] == list(spec["actuators"])
    n = len(data["primary_joints"])
    assert n == len(data["actuators"]) >= 1
    assert len(data["structure_matrix"]) == n
    assert all(len(row) == n for row in data["structure_matrix"])
    assert len(data["transmission_lines"]) == n
    assert isinstance(data["pseudo_triangular"], bool)
    assert isinstance(data["solve_order"], str) and data["solve_order"]


def test_graph_paper_solve_order():
    data = graph_json(PAPER)
    assert data["solve_order"] == "(hand → shaft7 → m6), (upper → m5), (column → m4)"
    assert data["primary_joints"] == ["waist", "shoulder", "elbow"]


@pytest.mark.parametrize("json_out", [False, True], ids=["tables", "json"])
def test_graph_png(tmp_path, json_out):
    png = tmp_path / "canonical.png"
    args = ["graph", PAPER, "--png", png] + (["--json"] if json_out else [])
    r = ok(*args)
    assert png.read_bytes()[:8] == PNG_SIGNATURE
    assert png.stat().st_size > 1000
    if json_out:
        json.loads(r.stdout)               # the PNG note must not spoil the JSON


def test_graph_missing_file(tmp_path):
    line = error_line(run("graph", tmp_path / "nope.yaml"))
    assert "nope.yaml" in line


def _bad_mechanism(tmp_path, old, new):
    text = PAPER.read_text()
    assert text.count(old) == 1
    text = text.replace(old, new)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    lineno = next(i for i, l in enumerate(text.splitlines(), 1) if new in l)
    return path, lineno


@pytest.mark.parametrize("old,new,key", [
    ("teeth: [20, 80]", "teeth: [20, eighty]", "gears.g41.teeth"),
    ("column: {mass: 6.0,", "column: {mas: 6.0,", "links.column.mas"),
    ("waist:    {parent: base,", "waist:    {parent: bse,", "joints.waist.parent"),
], ids=["bad-number", "unknown-key", "unknown-link"])
@pytest.mark.parametrize("cmd", ["graph", "analyze"])
def test_bad_mechanism_file(tmp_path, paper_traj, old, new, key, cmd):
    path, lineno = _bad_mechanism(tmp_path, old, new)
    out = tmp_path / "out"
    args = ["graph", path] if cmd == "graph" else ["analyze", path, paper_traj, "--out", out]
    line = error_line(run(*args))
    assert f"bad.yaml:{lineno}:" in line, line
    assert key in line, line
    assert not out.exists()


def test_schema():
    r = ok("schema")
    schema = json.loads(r.stdout)
    assert isinstance(schema, dict)
    assert "$schema" in schema and "json-schema.org" in schema["$schema"]
    props = schema["properties"]
    for key in ("links", "joints", "gears", "actuators"):
        assert key in props, key
    # every top-level key of every shipped mechanism is a property of the schema
    for mech in MECHANISMS:
        assert set(yaml.safe_load(mech.read_text())) <= set(props), mech.name


def test_graph_tables_print_units():
    # the units in the headers ("radii [mm]") must not be eaten as rich markup
    out = " ".join(ok("graph", PAPER).stdout.split())
    for header in ("mass [kg]", "[mm]", "cones [°]", "pitch point [m]", "moved from typed [µm]"):
        assert header in out, header
    data = graph_json(PAPER)
    assert data["units"]["radii"] == "m" and data["units"]["cone_angles"] == "deg"
