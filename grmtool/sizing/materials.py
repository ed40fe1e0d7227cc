"""Gear material presets: allowable stress numbers and elastic constants, each with its
source and a confidence note (docs/sizing.md, section "Materials").

Allowable stress numbers follow AGMA 2001-D04 as tabulated in Shigley's Mechanical
Engineering Design, 10th ed. (Budynas & Nisbett, 2015), Figs. 14-2, 14-3, 14-5 and
Tables 14-3, 14-6 (SI fits): repeated bending S_t and contact S_c at 10^7 cycles, 99 %
reliability, unidirectional loading. Non-steel presets are indicative only.
"""
from __future__ import annotations

from dataclasses import dataclass

MPA = 1e6
GPA = 1e9

STEEL_E = 206 * GPA
STEEL_NU = 0.30


@dataclass(frozen=True)
class Material:
    """A resolved gear material (SI)."""

    name: str                    # preset name or "explicit"
    curve: str                   # stress-cycle curve: "through-hardened" | "carburized" |
                                 # "nitrided" | "none" (Y_N = Z_N = 1)
    bending_allowable: float     # Pa, S_t
    contact_allowable: float | None  # Pa, S_c (None: not rated for contact)
    elastic_modulus: float       # Pa
    poisson: float
    hardness: float | None       # HB (through-hardened / nitrided core)
    source: str
    confidence: str

    def as_dict(self) -> dict:
        return {"name": self.name, "stress_cycle_curve": self.curve,
                "bending_allowable": self.bending_allowable,
                "contact_allowable": self.contact_allowable,
                "elastic_modulus": self.elastic_modulus, "poisson": self.poisson,
                "hardness_HB": self.hardness, "source": self.source,
                "confidence": self.confidence}


SHIGLEY = "Shigley 10th ed. (AGMA 2001-D04)"


def _through_hardened(hb: float, grade: int) -> tuple[float, float]:
    """S_t, S_c (Pa) of through-hardened steel: Fig. 14-2 and Fig. 14-5 (SI fits)."""
    if grade == 1:
        return (0.533 * hb + 88.3) * MPA, (2.22 * hb + 200.0) * MPA
    return (0.703 * hb + 113.0) * MPA, (2.41 * hb + 237.0) * MPA


def _nitrided(hb: float, grade: int) -> tuple[float, float]:
    """S_t (Fig. 14-3, nitrided through-hardened steel, core HB) and S_c (Table 14-6,
    83.5 HR15N case), Pa."""
    if grade == 1:
        return (0.568 * hb + 83.8) * MPA, 1034.0 * MPA
    return (0.749 * hb + 110.0) * MPA, 1125.0 * MPA


PRESET_NOTES = {
    "through-hardened": (
        f"{SHIGLEY} Fig. 14-2 (S_t = 0.533 HB + 88.3 MPa grade 1, 0.703 HB + 113 MPa grade 2)"
        " and Fig. 14-5 (S_c = 2.22 HB + 200 MPa, 2.41 HB + 237 MPa); E 206 GPa, nu 0.30",
        "high: AGMA fits, valid for 150-400 HB"),
    "carburized": (
        f"{SHIGLEY} Table 14-3 (S_t 380 MPa grade 1, 450 MPa grade 2) and Table 14-6"
        " (S_c 1240 MPa, 1550 MPa), case 55-64 HRC; E 206 GPa, nu 0.30",
        "high: AGMA table values for a correct case depth and core hardness"),
    "nitrided": (
        f"{SHIGLEY} Fig. 14-3 (nitrided through-hardened steel, S_t = 0.568 HB + 83.8 MPa"
        " grade 1, 0.749 HB + 110 MPa grade 2, HB of the core) and Table 14-6 (83.5 HR15N:"
        " S_c 1034 MPa, 1125 MPa); E 206 GPa, nu 0.30",
        "medium: read from the AGMA charts; the case must reach 83.5 HR15N"),
    "aluminium": (
        "7075-T6, hard-anodised: S_t = 105 MPa = rotating-bending fatigue strength 159 MPa at"
        " 5e8 cycles (ASM Handbook vol. 2) / 1.5 for the root notch; no contact rating;"
        " E 71.7 GPa, nu 0.33",
        "low: aluminium is outside AGMA 2001; indicative for lightly loaded gears, give"
        " contact_allowable to check the flanks"),
    "pom": (
        "acetal (POM), unfilled: safe bending stress 5000 psi = 34.5 MPa (Machinery's"
        " Handbook, 29th ed., plastics gearing); no contact rating; E 2.9 GPa, nu 0.35",
        "low: plastics lose strength with temperature, speed and moisture; rate to VDI 2736"
        " or the resin maker's data"),
    "nylon": (
        "nylon 6/6, unfilled: safe bending stress 6000 psi = 41.4 MPa (Machinery's Handbook,"
        " 29th ed., plastics gearing); no contact rating; E 2.8 GPa (dry), nu 0.39",
        "low: as POM, and nylon's modulus halves when it absorbs water"),
}


def resolve(given) -> Material:
    """A :class:`~grmtool.model.sizing_part.MaterialPart` (or anything with its fields)
    -> :class:`Material`; explicit
    values override the preset's."""
    preset = given.preset
    hb = given.hardness
    if preset is None:
        base = Material("explicit", "none", 0.0, None, 0.0, 0.0, hb,
                        "explicit values from the mechanism file", "as given")
    elif preset == "through-hardened":
        st, sc = _through_hardened(hb, given.grade) if hb is not None else (0.0, 0.0)
        base = Material(preset, preset, st, sc, STEEL_E, STEEL_NU, hb, *PRESET_NOTES[preset])
    elif preset == "carburized":
        st, sc = (380.0 * MPA, 1240.0 * MPA) if given.grade == 1 else (450.0 * MPA, 1550.0 * MPA)
        base = Material(preset, preset, st, sc, STEEL_E, STEEL_NU, hb, *PRESET_NOTES[preset])
    elif preset == "nitrided":
        st, sc = _nitrided(hb, given.grade) if hb is not None else (0.0, 0.0)
        base = Material(preset, preset, st, sc, STEEL_E, STEEL_NU, hb, *PRESET_NOTES[preset])
    elif preset == "aluminium":
        base = Material(preset, "none", 105.0 * MPA, None, 71.7 * GPA, 0.33, hb,
                        *PRESET_NOTES[preset])
    elif preset == "pom":
        base = Material(preset, "none", 34.5 * MPA, None, 2.9 * GPA, 0.35, hb,
                        *PRESET_NOTES[preset])
    elif preset == "nylon":
        base = Material(preset, "none", 41.4 * MPA, None, 2.8 * GPA, 0.39, hb,
                        *PRESET_NOTES[preset])
    else:                                   # the file admits no other name
        raise ValueError(f"unknown material preset {preset!r}")
    overrides = {k: getattr(given, k) for k in ("bending_allowable", "contact_allowable",
                                               "elastic_modulus", "poisson")
                 if getattr(given, k) is not None}
    if not overrides:
        return base
    fields = base.__dict__ | overrides
    fields["source"] = base.source + ("; " if preset else "") + (
        "overridden in the file: " + ", ".join(overrides) if preset else "")
    if preset is None:
        fields["source"] = "explicit values from the mechanism file"
    return Material(**fields)
