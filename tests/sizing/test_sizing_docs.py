"""The numbers in docs/sizing.md are the code's: tables, defaults, preset allowables."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from grmtool.schema.sizing import MaterialSpec, SizingSpec
from grmtool.sizing import bearings as B
from grmtool.sizing import gears as G
from grmtool.sizing.materials import resolve

DOC = (Path(__file__).resolve().parents[2] / "docs" / "sizing.md").read_text(encoding="utf-8")


def _row(label: str) -> list[str]:
    """Cells of every table row whose first cell is ``label`` (joined across tables)."""
    cells = []
    for line in DOC.splitlines():
        parts = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and parts[0] == label:
            cells += parts[1:]
    return cells


def _numbers(cells):
    return [float(c.replace("°", "")) for c in cells if re.fullmatch(r"[0-9.]+°?", c)]


def test_lewis_table():
    teeth = _numbers(_row("teeth"))
    ys = _numbers(_row("Y")[:26])
    assert teeth == list(G.LEWIS_TEETH)
    assert ys == list(G.LEWIS_Y) + [G.RACK_Y]


def test_iso_tables():
    assert _numbers(_row("f₀F_a/C₀")) == list(B.DG_F0FA_C0)
    assert _numbers(_row("α")) == list(B.AC_ANGLE)
    es = _numbers(_row("e"))
    assert es == list(B.DG_E) + list(B.AC_E)
    assert _numbers(_row("X")) == list(B.AC_X)
    assert _numbers(_row("Y")[26:]) == list(B.DG_Y) + list(B.AC_Y)
    assert _numbers(_row("Y₀ (ISO 76)")) == list(B.AC_Y0)
    assert f"default **{B.DG_F0_DEFAULT:g}**" in DOC


def test_defaults():
    s = SizingSpec()
    for key, value in s.model_dump().items():
        cells = _row(f"`{key}`")
        assert cells, key
        if isinstance(value, str):
            assert cells[0] == value, key
        else:
            assert float(cells[0]) == value, key


@pytest.mark.parametrize("preset, hb, st, sc", [
    ("through-hardened", 300, "0.533 HB + 88.3", "2.22 HB + 200"),
    ("carburized", None, "380 MPa", "1240 MPa"),
    ("nitrided", 300, "0.568 HB + 83.8", "1034 MPa"),
    ("aluminium", None, "105 MPa", None), ("pom", None, "34.5 MPa", None),
    ("nylon", None, "41.4 MPa", None)])
def test_material_presets(preset, hb, st, sc):
    m = resolve(MaterialSpec(preset=preset, hardness=hb))
    row = " | ".join(next(r for r in (l for l in DOC.splitlines()) if r.startswith(f"| {preset}")).split("|"))
    assert st in row and (sc is None or sc in row)
    if "HB" in st:
        a, b = (float(x) for x in re.findall(r"[0-9.]+", st))
        assert m.bending_allowable == pytest.approx((a * hb + b) * 1e6)
    else:
        assert m.bending_allowable == pytest.approx(float(st.split()[0]) * 1e6)
    assert (m.contact_allowable is None) == (sc is None)


def test_barth_forms_and_ranges():
    for finish, (formula, fun, vmax) in G.BARTH.items():
        line = next(l for l in DOC.splitlines() if l.startswith(f"| {finish} |"))
        assert formula in line
        assert (f"{vmax:g} m/s" in line) if vmax else ("—" in line)
    assert G.barth_factor(1.0, "cut") == pytest.approx(7.1 / 6.1)


def test_moment_bearing_table():
    for kind, (e, x1, y1, x2, y2, x0, y0) in B.MOMENT.items():
        line = next(l for l in DOC.splitlines() if l.startswith(f"| {kind} |"))
        assert f"| {e:g} |" in line and f"Y = {y1:.2f}" in line and f"X = {x2:.2f}" in line
        assert f"+ {y0:.2f} F_a" in line
    assert np.isclose(B.life_exponent("crossed-roller"), 10 / 3)


def test_reducer_worked_example():
    """The worked example of docs/sizing.md "Reducers", computed by the code."""
    import math
    from grmtool.schema.sizing import ReducerCatalogueSpec
    from grmtool.sizing.reducers import size_reducer
    rpm = math.pi / 30
    cat = ReducerCatalogueSpec(rated_torque=40.0, rated_input_speed=2000 * rpm, rated_life=7000.0,
                               life_basis="L50", repeated_peak_torque=82.0,
                               momentary_peak_torque=147.0, max_input_speed_average=3500 * rpm,
                               max_input_speed_peak=6000 * rpm)
    t = np.linspace(0.0, 3.0, 30001)
    speed = np.where(t < 2.0, 1.5, 0.0)
    torque = np.where(t < 0.5, 45.0, np.where(t < 1.5, 20.0, np.where(t < 2.0, -30.0, 0.0)))
    p = size_reducer("hw20", "strain_wave", -80.0, cat, 20000.0, "sizing.life_hours", t, torque,
                     np.minimum(t, 2.0) * 1.5, speed, -80.0 * speed)
    section = DOC[DOC.index("**Worked example** (a hypothetical strain-wave"):]
    for value, text in ((p["torque"]["average"], "**32.25 N m**"),
                        (p["input_speed"]["average"] / rpm, "**763.9 rpm**"),
                        (p["input_speed"]["peak"] / rpm, "**1146 rpm**"),
                        (p["torque"]["peak"], "**45 N m**"),
                        (p["life_hours"], "**3.498e4 h**"),
                        (p["required_rated_torque"], "**33.20 N m**")):
        shown = float(text.strip("*").split()[0])
        assert text in section
        assert value == pytest.approx(shown, rel=5e-4), (text, value)
    assert p["status"] == "pass"
