"""Gear ratings against hand calculations (docs/sizing.md section 2).

Every expected number is worked out in the docstring from the formulas and tables of
Shigley's Mechanical Engineering Design, 10th ed. (ANSI/AGMA 2001-D04), not from grmtool.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from grmtool.schema.sizing import MaterialSpec
from grmtool.sizing import gears as G
from grmtool.sizing.materials import resolve

PHI = math.radians(20.0)
STEEL_300 = resolve(MaterialSpec(preset="through-hardened", hardness=300))


def duty(omega_j: float, ratio: float, load, seconds: float = 1.0, n: int = 101):
    """Constant speed of gear j (rad/s), k turning at ratio * j; load: number or (n,)."""
    t = np.linspace(0.0, seconds, n)
    rot_j = omega_j * t
    tang = np.full(n, float(load)) if np.isscalar(load) else np.asarray(load, dtype=float)
    return t, tang, rot_j, np.full(n, omega_j), ratio * rot_j


def spur_20_80(**kw) -> G.PairGeometry:
    base = dict(kind="external", teeth=(20, 80), radius=(0.020, 0.080), cone=(0.0, 0.0),
                pressure_angle=PHI, module=0.002, face_width=0.020)
    base.update(kw)
    return G.PairGeometry(**base)


def test_lewis_form_factor_table():
    """Shigley Table 14-2 at its entries, linear between them (80 teeth: 0.435 + 0.012·5/25
    = 0.4374), and warnings outside 12…400 teeth."""
    assert G.lewis_form_factor(20) == (0.322, None)
    assert G.lewis_form_factor(80)[0] == pytest.approx(0.4374, abs=1e-12)
    y, warn = G.lewis_form_factor(10)
    assert y == 0.245 and "below the Lewis table" in warn
    y, warn = G.lewis_form_factor(800)
    assert 0.480 < y < 0.485 and "above the Lewis table" in warn


def test_spur_pair_lewis_barth_and_required_face_width():
    """Spur pair 20:80, m = 2 mm, b = 20 mm, 20°, W_t = 1000 N constant, pinion at
    50 rad/s: V = 50 · 0.020 = 1.0 m/s.

    Barth, cut teeth: K_v = (6.1 + 1.0)/6.1 = 1.163934.
    Lewis Y: pinion (20 t) 0.322; gear (80 t) 0.4374.
    σ_pinion = K_v W/(b m Y) = 1163.934/(0.020 · 0.002 · 0.322) = 90.368 MPa;
    σ_gear = 1163.934/(0.020 · 0.002 · 0.4374) = 66.526 MPa.
    Through-hardened 300 HB, grade 1: S_t = 0.533 · 300 + 88.3 = 248.2 MPa;
    n = 248.2/90.368 = 2.7466 (pinion), 248.2/66.526 = 3.7309 (gear).
    Required face width for n = 1.5 (Lewis, pinion):
    b = 1.5 K_v W/(m Y S_t) = 1745.90/(0.002 · 0.322 · 248.2e6) = 10.9228 mm."""
    r = G.size_pair(spur_20_80(), (STEEL_300, STEEL_300), G.GearSettings(), *duty(50.0, -0.25, 1000.0))
    rating = r["rating"]
    assert rating["Kv_barth"] == pytest.approx(1.163934, rel=1e-6)
    j, k = rating["gears"]["j"], rating["gears"]["k"]
    assert j["Y"] == 0.322 and k["Y"] == pytest.approx(0.4374)
    assert j["lewis_stress"] == pytest.approx(90.368e6, rel=1e-5)
    assert k["lewis_stress"] == pytest.approx(66.526e6, rel=1e-5)
    assert j["lewis_allowable"] == pytest.approx(248.2e6)
    assert j["lewis_safety"] == pytest.approx(2.7466, rel=1e-4)
    assert k["lewis_safety"] == pytest.approx(3.7309, rel=1e-4)
    assert r["required"]["face_width"]["lewis"] == pytest.approx(10.9228e-3, rel=1e-5)
    assert r["loads"]["pitch_line_speed_max"] == pytest.approx(1.0)
    assert r["margins"]["lewis"] == pytest.approx(2.7466 / 1.5, rel=1e-4)   # passes Lewis
    # no warning about the face width: 20 mm = 3.18 circular pitches of 2 mm
    assert r["geometry"]["face_width_pitches"] == pytest.approx(20 / (math.pi * 2))
    assert not any("circular pitches" in w for w in r["warnings"])


def test_spur_pair_agma_contact_and_bending():
    """The same pair by AGMA 2001-D04 (Shigley Eq. 14-15, 14-16), default factors.

    K_v, Q_v 8: B = 0.25 (12 − 8)^(2/3) = 0.629961, A = 50 + 56 (1 − B) = 70.72221,
    K_v = ((A + √(200 · 1.0))/A)^B = (84.86435/70.72221)^0.629961 = 1.121692.
    K_s = 0.8433 (b m √Y)^0.0535 (mm): pinion 0.8433 · (40 · √0.322)^0.0535 = 0.99662 → 1;
    gear 0.8433 · (40 · √0.4374)^0.0535 = 1.004814.
    K_H: F = 0.7874 in, d_P = 1.5748 in, F/(10 d) = 0.05 → C_pf = 0.05 − 0.025 = 0.025,
    C_pm = 1.1, C_ma (commercial) = 0.127 + 0.0158 F − 0.93e-4 F² = 0.139383,
    K_H = 1 + 0.025 · 1.1 + 0.139383 = 1.166883.
    Z_I = cos 20° sin 20°/2 · 4/5 = 0.128558; Z_E (steel, 206 GPa, 0.30) = 189.81 √MPa.
    σ_H (pinion) = Z_E √(W K_v K_s K_H/(d_P b Z_I))
                 = 189.81e3 √(1000 · 1.121692 · 1.166883/(0.040 · 0.020 · 0.128558))
                 = 677.14 MPa; gear (its K_s 1.004814): 678.77 MPa.
    Life: 50/(2π) = 7.95775 rev per 1 s duty, repeated 20000 h · 3600 s = 7.2e7 times:
    N_pinion = 5.72958e8, N_gear = 1.43239e8.
    Z_N = 1.4488 N^-0.023 = 0.911112 (pinion), 0.940630 (gear);
    S_c = 2.22 · 300 + 200 = 866 MPa; S_H = S_c Z_N / σ_H = 1.16522 (pinion), 1.20009 (gear).
    σ_F (pinion) = W K_v K_s K_H/(b m J), J = Y = 0.322: 101.621 MPa;
    Y_N = 1.3558 N^-0.0178 = 0.946893; S_F = 248.2 · 0.946893/101.621 = 2.31269."""
    r = G.size_pair(spur_20_80(), (STEEL_300, STEEL_300), G.GearSettings(), *duty(50.0, -0.25, 1000.0))
    rt = r["rating"]
    assert rt["Kv"] == pytest.approx(1.121692, rel=1e-6)
    assert rt["K_H"] == pytest.approx(1.166883, rel=1e-6)
    assert rt["Z_I"] == pytest.approx(0.128558, rel=1e-5)
    assert rt["Z_E"] == pytest.approx(189.81e3, rel=1e-5)
    j, k = rt["gears"]["j"], rt["gears"]["k"]
    assert j["K_s"] == 1.0 and k["K_s"] == pytest.approx(1.004814, rel=1e-6)
    fj, fk = j["flanks"]["positive"], k["flanks"]["positive"]
    assert fj["cycles"] == pytest.approx(5.72958e8, rel=1e-5)
    assert fk["cycles"] == pytest.approx(1.43239e8, rel=1e-5)
    assert fj["contact_stress"] == pytest.approx(677.14e6, rel=1e-5)
    assert fk["contact_stress"] == pytest.approx(678.77e6, rel=1e-5)
    assert fj["Z_N"] == pytest.approx(0.911112, rel=1e-5)
    assert fj["contact_safety"] == pytest.approx(1.16522, rel=1e-5)
    assert fk["contact_safety"] == pytest.approx(1.20009, rel=1e-5)
    assert fj["bending_stress"] == pytest.approx(101.621e6, rel=1e-5)
    assert fj["Y_N"] == pytest.approx(0.946893, rel=1e-5)
    assert fj["bending_safety"] == pytest.approx(2.31269, rel=1e-5)
    # S_H of the pinion 1.165 < 1.2 required: the pair fails on contact, and the
    # required face width meets S_H = 1.2 exactly
    assert r["status"] == "fail" and r["margins"]["contact"] < 1.0
    b_req = r["required"]["face_width"]["contact"]
    assert b_req > 0.020
    again = G.size_pair(spur_20_80(face_width=b_req), (STEEL_300, STEEL_300), G.GearSettings(),
                        *duty(50.0, -0.25, 1000.0))
    assert again["margins"]["contact"] == pytest.approx(1.0, rel=1e-6)
    m_req = r["required"]["module_governing"]
    bigger = G.size_pair(spur_20_80(module=m_req, face_width=0.020 * m_req / 0.002,
                                    radius=(0.020 * m_req / 0.002, 0.080 * m_req / 0.002)),
                         (STEEL_300, STEEL_300), G.GearSettings(),
                         *duty(50.0, -0.25, 1000.0 * 0.002 / m_req))
    assert min(bigger["margins"].values()) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("internal", [False, True], ids=["external", "internal"])
def test_agma_contact_with_unit_factors_equals_hertz(internal):
    """σ_H = Z_E √(W/(d_P b Z_I)) with every K = 1 is the Hertz stress of two cylinders of
    radii r sin φ under W/cos φ: Z_I = cos φ sin φ/2 · m_G/(m_G ± 1) and d_P = 2 r_P make
    the two expressions identical (docs/sizing.md). Different materials on each side."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        rp = rng.uniform(0.005, 0.1)
        mg = rng.uniform(1.2, 6.0)
        rg = mg * rp
        phi = math.radians(rng.uniform(14.5, 25.0))
        b = rng.uniform(0.002, 0.05)
        w = rng.uniform(1.0, 1e4)
        e1, e2, n1, n2 = 206e9, 71.7e9, 0.30, 0.33
        z_e = G.elastic_coefficient(e1, n1, e2, n2)
        z_i = G.pitting_geometry_factor(phi, mg, internal)
        agma = G.agma_contact_stress(w, b, 2 * rp, z_i, z_e)
        hertz = G.hertz_contact_stress(w, b, rp, rg, phi, e1, n1, e2, n2, internal=internal)
        assert agma == pytest.approx(hertz, rel=1e-12)


def test_straight_bevel_pair_as_virtual_spur():
    """Straight bevel 20:40, shaft angle 90°: ψ_j = atan(20/40) = 26.565°, ψ_k = 63.435°.
    Mean pitch radii 30 and 60 mm (the model's contact point is the mean point): mean
    module 2 · 30/20 = 3 mm. b = 15 mm; R_m = 30/sin ψ_j = 67.082 mm, R_e = R_m + b/2 =
    74.582 mm, b/R_e = 0.2011 ≤ 1/3; outer module 3 · 74.582/67.082 = 3.3354 mm.
    Virtual teeth z/cos ψ: 20/0.894427 = 22.3607, 40/0.447214 = 89.4427.
    Lewis Y (virtual): pinion 0.331 + 0.006 · 0.3607/2 = 0.332082; gear 0.435 + 0.012 ·
    14.4427/25 = 0.441932. W_t = 500 N, pinion at 20 rad/s: V = 0.6 m/s,
    K_v (cut) = 6.7/6.1 = 1.098361.
    σ_pinion = 1.098361 · 500/(0.015 · 0.003 · 0.332082) = 36.750 MPa;
    σ_gear = 549.180/(0.015 · 0.003 · 0.441932) = 27.615 MPa.
    Contact on the virtual pair: d_P = 2 · 30/cos ψ_j = 67.082 mm, m_G = 89.4427/22.3607 = 4."""
    psi_j = math.atan2(20, 40)
    geo = G.PairGeometry(kind="bevel", teeth=(20, 40), radius=(0.030, 0.060),
                         cone=(psi_j, math.pi / 2 - psi_j), pressure_angle=PHI, face_width=0.015)
    r = G.size_pair(geo, (STEEL_300, STEEL_300), G.GearSettings(), *duty(20.0, 0.5, 500.0))
    geom = r["geometry"]
    assert geom["mean_module_derived"] == pytest.approx(0.003)
    assert geom["module_used"] == pytest.approx(0.003)
    assert geom["mean_cone_distance"] == pytest.approx(0.067082, rel=1e-5)
    assert geom["outer_cone_distance"] == pytest.approx(0.074582, rel=1e-5)
    assert geom["outer_module_derived"] == pytest.approx(0.0033354, rel=1e-4)
    assert geom["virtual_teeth"] == pytest.approx([22.3607, 89.4427], rel=1e-5)
    rt = r["rating"]
    assert rt["Kv_barth"] == pytest.approx(1.098361, rel=1e-6)
    assert rt["gears"]["j"]["Y"] == pytest.approx(0.332082, rel=1e-5)
    assert rt["gears"]["k"]["Y"] == pytest.approx(0.441932, rel=1e-5)
    assert rt["gears"]["j"]["lewis_stress"] == pytest.approx(36.750e6, rel=1e-4)
    assert rt["gears"]["k"]["lewis_stress"] == pytest.approx(27.615e6, rel=1e-4)
    assert rt["pinion_diameter"] == pytest.approx(0.067082, rel=1e-5)
    assert rt["gear_ratio"] == pytest.approx(4.0)
    assert not any("cone distance" in w for w in r["warnings"])
    # b = 30 mm: R_e = 82.082 mm, R_e/3 = 27.36 mm < b: warned
    wide = G.size_pair(G.PairGeometry(**{**geo.__dict__, "face_width": 0.030}),
                       (STEEL_300, STEEL_300), G.GearSettings(), *duty(20.0, 0.5, 500.0))
    assert any("a third of the outer cone distance" in w for w in wide["warnings"])
    # outer module given (3.3354 mm): the mean module used is m_e R_m/R_e = 3 mm again
    given = G.size_pair(G.PairGeometry(**{**geo.__dict__, "module": 0.0033354}),
                        (STEEL_300, STEEL_300), G.GearSettings(), *duty(20.0, 0.5, 500.0))
    assert given["geometry"]["module_used"] == pytest.approx(0.003, rel=1e-4)
    assert abs(given["geometry"]["module_mismatch"]) < 1e-4


def test_reversing_load_flanks_kept_apart_and_reversed_bending():
    """A load that reverses (+800 N for the first half, −400 N after) loads both flanks:
    the flanks are reduced apart (peaks 800 and 400 N), and bending counts as reversed
    (400 > 10 % of 800): the bending allowable is 0.7 S_t = 173.74 MPa."""
    n = 200
    load = np.where(np.arange(n) < n // 2, 800.0, -400.0)
    r = G.size_pair(spur_20_80(), (STEEL_300, STEEL_300), G.GearSettings(),
                    *duty(50.0, -0.25, load, n=n))
    fl = r["loads"]["flanks"]
    assert fl["positive"]["peak"] == 800.0 and fl["negative"]["peak"] == 400.0
    assert fl["positive"]["equivalent_bending"] == pytest.approx(800.0)
    assert fl["negative"]["equivalent_contact"] == pytest.approx(400.0)
    assert r["loads"]["reversed_bending"] == {"j": True, "k": True}
    assert r["rating"]["gears"]["j"]["lewis_allowable"] == pytest.approx(0.7 * 248.2e6)
    assert "reversed bending (the motion reverses, so both flanks carry load): 70% of the" \
        " bending allowable is used" in r["warnings"]


def test_module_mismatch_and_pitch_warnings():
    """A module 5 % off the one the pitch radius implies is reported; 10 mm of face width
    on a 2 mm module is 1.6 circular pitches (outside 3-5); a cast-tooth pair at 12 m/s is
    beyond the Barth form's 10 m/s."""
    geo = spur_20_80(module=0.0021, face_width=0.010)
    r = G.size_pair(geo, (STEEL_300, STEEL_300), G.GearSettings(finish="cast"),
                    *duty(600.0, -0.25, 100.0))
    assert r["geometry"]["module_mismatch"] == pytest.approx(0.05)
    text = " ".join(r["warnings"])
    assert "+5.0%" in text and "circular pitches" in text and "Barth cast" in text


def test_no_material_or_face_width_is_incomplete():
    r = G.size_pair(spur_20_80(face_width=None), (STEEL_300, STEEL_300), G.GearSettings(),
                    *duty(50.0, -0.25, 1000.0))
    assert r["status"] == "incomplete" and "rating" not in r
    assert r["required"]["face_width_governing"] > 0
    r = G.size_pair(spur_20_80(), (None, None), G.GearSettings(), *duty(50.0, -0.25, 1000.0))
    assert r["status"] == "incomplete" and "required" not in r
    assert r["rating"]["gears"]["j"]["lewis_stress"] == pytest.approx(90.368e6, rel=1e-5)


def test_stress_cycle_and_reliability_factors():
    """Shigley Fig. 14-14/14-15 and Table 14-10 at a few points."""
    carb = resolve(MaterialSpec(preset="carburized"))
    assert G.bending_cycle_factor(1e8, STEEL_300) == pytest.approx(1.3558 * 1e8 ** -0.0178)
    assert G.bending_cycle_factor(1e5, carb) == pytest.approx(6.1514 * 1e5 ** -0.1192)
    assert G.contact_cycle_factor(1e6, STEEL_300) == pytest.approx(2.466 * 1e6 ** -0.056)
    assert G.contact_cycle_factor(1e7, STEEL_300) == pytest.approx(1.0, abs=1e-3)
    assert G.reliability_factor(0.99) == 1.0 and G.reliability_factor(0.999) == 1.25
    assert G.reliability_factor(0.95) == pytest.approx(0.658 - 0.0759 * math.log(0.05))


def test_report_carries_the_hertz_stress():
    """The Hertz stress of the pair 20:80 at 1000 N: ρ = r sin 20° = 6.8404 and 27.3616 mm,
    σ_H = √((1000/cos 20°)(1/ρ₁ + 1/ρ₂)/(π · 0.020 · 2 (1 − 0.3²)/206e9)) = 591.874 MPa."""
    r = G.size_pair(spur_20_80(), (STEEL_300, STEEL_300), G.GearSettings(), *duty(50.0, -0.25, 1000.0))
    assert r["rating"]["hertz_stress_peak"] == pytest.approx(591.874e6, rel=1e-6)
    assert r["rating"]["hertz_stress"]["positive"] == pytest.approx(591.874e6, rel=1e-6)
