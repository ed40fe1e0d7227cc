"""Writing a report folder: report.json (every number), report.md (the tables, the
methods, the inputs echoed, the plots linked) and the PNG plots, staged like an analysis
folder (:func:`grmtool.output.tables.staged_folder`)."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

from ..output.tables import REPORT_MARKER, staged_folder
from .report import Report, bearing_details, gear_details, motor_details, tables
from .reducers import reducer_details

REPORT_FILES = ("report.md", REPORT_MARKER, "report.html")
PLOT_PREFIX = "report_"

METHODS = """\
Every formula, factor and default is in docs/sizing.md, with its source. In short:

- **Load reduction**: peak |load| and its time; RMS over time; the fatigue-equivalent
  load F_eq = (Σ w_i |F_i|^p / Σ w_i)^(1/p), w_i the revolutions of the sample counted
  from the angle history (gears: of each gear relative to the carrier; bearings: of the
  joint). Gear flanks (sign of the tangential force) are reduced apart.
- **Gears** (Shigley's Mechanical Engineering Design, 10th ed.; ANSI/AGMA 2001-D04):
  Lewis σ = K_v W_t/(b m Y) at the peak load with the Barth factor of the tooth finish,
  against S_t; AGMA σ_F = W_t K_o K_v K_s K_H K_B/(b m J) and
  σ_H = Z_E √(W_t K_o K_v K_s K_H Z_R/(d_P b Z_I)) at the fatigue-equivalent loads,
  S_F = S_t Y_N/(K_T K_R)/σ_F, S_H = S_c Z_N Z_W/(K_T K_R)/σ_H with the stress-cycle factors
  at the cycles of the whole life; reversed bending at 70 % of S_t; bevel pairs as their
  virtual spur pair (z/cos ψ, mean module).
- **Bearings** (ISO 281:2007, ISO 76:2006): P = X F_r + Y F_a per sample (a moment bearing
  with F_r + 2M/d_p), the mean load weighted by revolutions with p = 3 (ball) or 10/3
  (roller), L10 = (C/P_m)^p 10⁶ rev, L10h over the repeated duty cycle, s0 = C0/P0,max;
  a pair of bearings resolves the force and moment over its spacing, the axial load goes
  to the locating bearing.
- **Motors**: peak |torque|, time-weighted RMS torque, peak |speed|, peak |power| against
  the limits; the torque-speed plot shows the envelope (peak torque, power hyperbola,
  speed limit).
- **Size that would pass**: gears the face width at the module and the module at the
  face width/module ratio; bearings C = P_m L_req^(1/p) and C0 = s0 P0,max; motors the
  duty's own peak and RMS values.
"""


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _md_table(columns: list[str], rows: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(_cell(c) for c in columns) + " |",
           "|" + "---|" * len(columns)]
    out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return out


def markdown(report: Report, plots: list[str]) -> str:
    d = report.data
    s = d["summary"]
    lines = [f"# Sizing report: {d['mechanism']}", ""]
    counts = "; ".join(f"{g}: " + ", ".join(f"{v} {k}" for k, v in s[g].items() if v)
                       for g in ("gears", "bearings", "motors", "reducers") if g in s)
    lines += [f"Status: **{d['status']}** ({counts or 'nothing to size'})"
              + (f"; failing: {', '.join(s['failing'])}" if s["failing"] else ""), ""]
    if d.get("incomplete"):
        lines += ["Not checked (the report passes only when every part was checked):", ""]
        lines += [f"- {x['part']}: " + "; ".join(x["reasons"])
                  + (f" (lacks `{'`, `'.join(x['missing'])}`)" if x["missing"] else "")
                  for x in d["incomplete"]]
        lines.append("")
    lines += ["## Inputs", ""]
    for k, v in d["inputs"].items():
        lines.append(f"- {k}: `{v}`")
    dc = d["duty_cycle"]
    lines.append(f"- duty cycle: {dc['samples']} samples over {dc['duration']:.6g} s"
                 f" ({dc['method']}{', rates derived by spline' if dc['rates_derived'] else ''}),"
                 " repeated " + (f"{dc['repeats_over_life']:.6g} times over the life"
                                 if dc["repeats_over_life"] else "— (no duration)"))
    lines += ["", "Settings (`sizing` of the mechanism file, or defaults):", ""]
    lines += _md_table(["key", "value", "source"],
                       [[k, str(v["value"]), v["source"]] for k, v in d["settings"].items()])
    if d["warnings"]:
        lines += ["", "Warnings:", ""] + [f"- {w}" for w in d["warnings"]]
    plot_of = {p: p for p in plots}
    sections = {"gears": ("Gear pairs", gear_details, "report_gear_"),
                "bearings": ("Bearings", bearing_details, "report_bearing_"),
                "motors": ("Motors", motor_details, "report_motor_"),
                "reducers": ("Reducers", reducer_details, "report_reducer_")}
    from .plots import safe_name
    for table in tables(d):
        title, details, prefix = sections[table["key"]]
        lines += ["", f"## {title}", "", f"{table['title']}.", ""]
        if table["rows"]:
            lines += _md_table(table["columns"], table["rows"])
        else:
            lines.append("(none)")
        if table["notes"]:
            lines += [""] + [f"- {n}" for n in table["notes"]]
        for name, part in d[table["key"]].items():
            lines += ["", f"### {title[:-1] if title.endswith('s') else title}: {name}", "",
                      f"Status: **{part['status']}**", ""]
            lines += _md_table(["quantity", "value", "note"], details(name, part))
            f = f"{prefix}{safe_name(name)}.png"
            if f in plot_of:
                lines += ["", f"![{name}]({f})"]
    lines += ["", "## Methods", "", METHODS]
    return "\n".join(lines) + "\n"


def _write(report: Report, folder: Path, plots: bool, results=None) -> list[str]:
    written = []
    if plots:
        from .plots import report_plots
        written = report_plots(report, folder)
        from ..view.report_page import write_report_html
        write_report_html(report, folder, results, METHODS)
    data = dict(report.data)
    data["plots"] = written
    (folder / REPORT_MARKER).write_text(json.dumps(data, indent=2, allow_nan=False))
    (folder / "report.md").write_text(markdown(report, written), encoding="utf-8")
    return written


def write_report(report: Report, target: Path, *, plots: bool = True, force: bool = False,
                 analysis=None, analysis_extra: dict | None = None,
                 keep_from: Path | None = None, results=None) -> Path:
    """Write the report into ``target`` (staged; replaced whole or not at all).

    analysis: Results to write beside the report (the analysis folder files);
    keep_from: an analysis folder whose files are carried over (``target`` may be that
    folder itself: its analysis files are kept, an older report is replaced);
    results: the Results of the duty cycle for report.html (default ``analysis``)."""
    target = Path(target)
    with staged_folder(target, force=force) as tmp:
        if keep_from is not None:
            for item in Path(keep_from).iterdir():
                if item.name in REPORT_FILES or (item.name.startswith(PLOT_PREFIX)
                                                 and item.suffix == ".png"):
                    continue
                if item.is_dir():
                    shutil.copytree(item, tmp / item.name)
                else:
                    shutil.copy2(item, tmp / item.name)
        if analysis is not None:
            from ..output.sink import write_analysis_files
            write_analysis_files(analysis, tmp, plots=plots, extra_summary=analysis_extra)
        _write(report, tmp, plots, results if results is not None else analysis)
    return target
