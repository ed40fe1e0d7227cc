"""The formulas of a gear pair's rating (docs/sizing.md, section 2), each a plain
function testable by hand:

- the Lewis form factor (Shigley 10th ed., Table 14-2, 20° full-depth teeth) and the Barth
  velocity factors (Eq. 14-4);
- the AGMA 2001-D04 factors: dynamic K_v, size K_s, load distribution K_H, geometry Z_I,
  elastic Z_E, reliability K_R, stress-cycle Y_N and Z_N, hardness ratio Z_W (Shigley
  Eq. 14-23 … 14-38 in SI form);
- the stresses: Lewis, AGMA bending and contact, Hertz line contact at the pitch point.

:mod:`.gears` applies them to a pair over a duty cycle.
"""
from __future__ import annotations

import math

import numpy as np

from .materials import Material

MM = 1e-3
INCH = 0.0254

# --------------------------------------------------------------- Lewis form factor
LEWIS_TEETH = np.array([12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 24, 26, 28, 30, 34, 38,
                        43, 50, 60, 75, 100, 150, 300, 400], dtype=float)
LEWIS_Y = np.array([0.245, 0.261, 0.277, 0.290, 0.296, 0.303, 0.309, 0.314, 0.322, 0.328,
                    0.331, 0.337, 0.346, 0.353, 0.359, 0.371, 0.384, 0.397, 0.409, 0.422,
                    0.435, 0.447, 0.460, 0.472, 0.480])
RACK_Y = 0.485


def lewis_form_factor(teeth: float) -> tuple[float, str | None]:
    """Y of Shigley Table 14-2 (20° full depth), linear in the teeth between entries;
    (Y, warning) — outside 12…400 teeth the nearest entry (below) or a blend towards the
    rack value 0.485 in 1/z (above) is used, with a warning."""
    z = float(teeth)
    if z < LEWIS_TEETH[0]:
        return float(LEWIS_Y[0]), (f"{z:.4g} teeth is below the Lewis table (12 teeth); Y of 12"
                                   " teeth used, and 20° full-depth teeth this few are undercut")
    if z > LEWIS_TEETH[-1]:
        y = RACK_Y - (RACK_Y - LEWIS_Y[-1]) * LEWIS_TEETH[-1] / z
        return float(y), (f"{z:.4g} teeth is above the Lewis table (400 teeth); Y blended"
                          " towards the rack value 0.485")
    return float(np.interp(z, LEWIS_TEETH, LEWIS_Y)), None


# --------------------------------------------------------------- velocity factors
BARTH = {   # finish: (formula, function of V in m/s, highest V the form is used for)
    "cast": ("(3.05 + V)/3.05", lambda v: (3.05 + v) / 3.05, 10.0),
    "cut": ("(6.1 + V)/6.1", lambda v: (6.1 + v) / 6.1, 20.0),
    "hobbed": ("(3.56 + √V)/3.56", lambda v: (3.56 + math.sqrt(v)) / 3.56, 20.0),
    "ground": ("(5.56 + √V)/5.56", lambda v: (5.56 + math.sqrt(v)) / 5.56, None),
}


def barth_factor(v: float, finish: str) -> float:
    """Barth velocity factor K_v (≥ 1) at pitch-line speed v (m/s), Shigley Eq. 14-4."""
    return float(BARTH[finish][1](abs(v)))


def agma_dynamic_factor(v: float, quality: int) -> tuple[float, float]:
    """AGMA K_v = ((A + √(200 V))/A)^B, B = 0.25 (12 − Q_v)^(2/3), A = 50 + 56 (1 − B)
    (Shigley Eq. 14-27, V in m/s); returns (K_v, highest V of the formula
    (A + Q_v − 3)²/200, Eq. 14-28)."""
    B = 0.25 * (12.0 - quality) ** (2.0 / 3.0)
    A = 50.0 + 56.0 * (1.0 - B)
    return float(((A + math.sqrt(200.0 * abs(v))) / A) ** B), float((A + quality - 3.0) ** 2 / 200.0)


def size_factor(face_width: float, module: float, lewis_y: float) -> float:
    """K_s = 0.8433 (b m √Y)^0.0535 with b, m in mm (Shigley Eq. 14-29 in SI), at least 1."""
    return max(1.0, 0.8433 * (face_width / MM * module / MM * math.sqrt(lewis_y)) ** 0.0535)


C_MA = {"open": (0.247, 0.0167, -0.765e-4), "commercial": (0.127, 0.0158, -0.930e-4),
        "precision": (0.0675, 0.0128, -0.926e-4),
        "extra-precision": (0.00360, 0.0102, -0.822e-4)}


def load_distribution_factor(face_width: float, pinion_diameter: float, mounting: str,
                             crowned: bool = False, centred: bool = False) -> float:
    """K_H = 1 + C_mc (C_pf C_pm + C_ma C_e) (Shigley Eq. 14-30 … 14-35, F in inches),
    C_e = 1."""
    F = min(face_width / INCH, 40.0)      # the fits hold up to 40 in
    d = pinion_diameter / INCH
    ratio = max(F / (10.0 * d), 0.05)
    if F <= 1.0:
        c_pf = ratio - 0.025
    elif F <= 17.0:
        c_pf = ratio - 0.0375 + 0.0125 * F
    else:
        c_pf = ratio - 0.1109 + 0.0207 * F - 0.000228 * F * F
    a, b, c = C_MA[mounting]
    c_ma = a + b * F + c * F * F
    c_mc = 0.8 if crowned else 1.0
    c_pm = 1.0 if centred else 1.1
    return float(1.0 + c_mc * (c_pf * c_pm + c_ma * 1.0))


def pitting_geometry_factor(pressure_angle: float, gear_ratio: float, internal: bool) -> float:
    """Z_I = cos φ sin φ / 2 · m_G/(m_G ± 1) (Shigley Eq. 14-23, m_N = 1 for spur gears)."""
    c = gear_ratio / (gear_ratio - 1.0) if internal else gear_ratio / (gear_ratio + 1.0)
    return float(math.cos(pressure_angle) * math.sin(pressure_angle) / 2.0 * c)


def elastic_coefficient(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """Z_E = √(1 / (π ((1 − ν₁²)/E₁ + (1 − ν₂²)/E₂))) in √Pa (Shigley Eq. 14-13)."""
    return float(math.sqrt(1.0 / (math.pi * ((1 - nu1 ** 2) / e1 + (1 - nu2 ** 2) / e2))))


RELIABILITY_TABLE = {0.5: 0.70, 0.9: 0.85, 0.99: 1.00, 0.999: 1.25, 0.9999: 1.50}


def reliability_factor(r: float) -> float:
    """K_R (Y_Z): Shigley Table 14-10 at its entries, else Eq. 14-38."""
    for key, value in RELIABILITY_TABLE.items():
        if abs(r - key) < 1e-12:
            return value
    if r < 0.99:
        return float(0.658 - 0.0759 * math.log(1.0 - r))
    return float(0.50 - 0.109 * math.log(1.0 - r))


def bending_cycle_factor(cycles: float, material: Material) -> float:
    """Y_N of Shigley Fig. 14-14: 1.3558 N^-0.0178 above 3·10⁶ cycles; below, the curve of
    the material (through-hardened 160/250/400 HB, interpolated in HB; carburized; nitrided),
    N ≥ 10³. Materials without an AGMA curve: 1."""
    if material.curve == "none":
        return 1.0
    n = max(float(cycles), 1e3)
    if n > 3e6:
        return float(1.3558 * n ** -0.0178)
    if material.curve == "carburized":
        return float(6.1514 * n ** -0.1192)
    if material.curve == "nitrided":
        return float(3.517 * n ** -0.0817)
    curves = [(160.0, 2.3194, 0.0538), (250.0, 4.9404, 0.1045), (400.0, 9.4518, 0.148)]
    logs = [math.log(a * n ** -b) for _, a, b in curves]
    hb = min(max(material.hardness or 250.0, 160.0), 400.0)
    return float(math.exp(np.interp(hb, [c[0] for c in curves], logs)))


def contact_cycle_factor(cycles: float, material: Material) -> float:
    """Z_N of Shigley Fig. 14-15: 2.466 N^-0.056 below 10⁷ cycles (nitrided
    1.249 N^-0.0138), 1.4488 N^-0.023 above; N ≥ 10⁴. Materials without a curve: 1."""
    if material.curve == "none":
        return 1.0
    n = max(float(cycles), 1e4)
    if n >= 1e7:
        return float(1.4488 * n ** -0.023)
    if material.curve == "nitrided":
        return float(1.249 * n ** -0.0138)
    return float(2.466 * n ** -0.056)


def hardness_ratio_factor(hb_pinion: float | None, hb_gear: float | None,
                          gear_ratio: float) -> float:
    """Z_W (C_H) of the gear (not the pinion) for two through-hardened gears:
    1 + A'(m_G − 1), A' = 8.98e-3 (HB_P/HB_G) − 8.29e-3 for 1.2 ≤ HB_P/HB_G ≤ 1.7
    (0 below, 0.00698 above; Shigley Eq. 14-36)."""
    if not hb_pinion or not hb_gear:
        return 1.0
    q = hb_pinion / hb_gear
    a = 0.0 if q < 1.2 else 0.00698 if q > 1.7 else 8.98e-3 * q - 8.29e-3
    return float(1.0 + a * (gear_ratio - 1.0))


# --------------------------------------------------------------- stresses
def lewis_stress(w_t, face_width, module, lewis_y, kv=1.0):
    """σ = K_v W_t / (b m Y) (Pa), Shigley Eq. 14-8 in SI."""
    return kv * np.asarray(w_t) / (face_width * module * lewis_y)


def agma_bending_stress(w_t, face_width, module, j_factor, k_total=1.0):
    """σ_F = W_t K_o K_v K_s K_H K_B / (b m J) (Pa); ``k_total`` = K_o K_v K_s K_H K_B."""
    return k_total * np.asarray(w_t) / (face_width * module * j_factor)


def agma_contact_stress(w_t, face_width, pinion_diameter, z_i, z_e, k_total=1.0, z_r=1.0):
    """σ_H = Z_E √(W_t K_o K_v K_s K_H Z_R / (d_P b Z_I)) (Pa); ``k_total`` = K_o K_v K_s K_H."""
    return z_e * np.sqrt(k_total * z_r * np.asarray(w_t) / (pinion_diameter * face_width * z_i))


def hertz_contact_stress(w_t, face_width, r1, r2, pressure_angle, e1, nu1, e2, nu2,
                         internal=False):
    """Hertz line contact of the two involutes at the pitch point: radii of curvature
    ρ = r sin φ, normal load W_t / cos φ (Shigley ch. 3 and §14-5); for an internal pair
    the ring's curvature is concave (1/ρ₁ − 1/ρ₂, r1 the pinion)."""
    rho1, rho2 = r1 * math.sin(pressure_angle), r2 * math.sin(pressure_angle)
    curv = 1.0 / rho1 - 1.0 / rho2 if internal else 1.0 / rho1 + 1.0 / rho2
    compliance = (1 - nu1 ** 2) / e1 + (1 - nu2 ** 2) / e2
    w_n = np.asarray(w_t) / math.cos(pressure_angle)
    return np.sqrt(w_n * curv / (math.pi * face_width * compliance))
