"""Rich rendering of the API's data for the terminal. No physics here."""
from __future__ import annotations

import math

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table


def graph_tables(data: dict, console: Console) -> None:
    # names, descriptions and the solve order are the user's text: escaped, so that e.g.
    # "[roll2, pitch]" is not taken for rich markup
    console.print(f"[bold]{escape(data['name'])}[/bold]  {escape(data['description'] or '')}")
    t = Table(title="links", title_justify="left")
    for col in ("link", "role", "carrier", "pivoted on", "joint", "axis", "mass [kg]"):
        _column(t, col, names=col in ("link", "carrier", "pivoted on", "joint"))
    for name, l in data["links"].items():
        _row(t, name, l["role"], l["carrier"] or "", l["parent"] or "", l["joint"] or "",
             l["axis_label"] or "", f"{l['mass']:g}")
    _print_table(console, t)
    t = Table(title="joints (thin edges; canonical graph re-attaches coaxial secondary joints)",
              title_justify="left")
    for col in ("joint", "kind", "parent", "child", "canonical parent", "axis", "actuator"):
        _column(t, col, names=col not in ("kind", "axis"))
    for name, j in data["joints"].items():
        _row(t, name, j["kind"], j["parent"], j["child"], j["canonical_parent"],
             j["axis_label"], j["actuator"] or "")
    _print_table(console, t)
    if data["gear_pairs"]:
        t = Table(title="gear pairs (heavy edges) \\[j, k]: e_jk = rotation of k / rotation of j,"
                  " both relative to the carrier", title_justify="left")
        for col in ("pair", "j → k", "carrier", "kind", "teeth", "e_jk", "radii [mm]",
                    "cones [°]"):
            _column(t, col, names=col in ("pair", "carrier"))
        for name, g in data["gear_pairs"].items():
            _row(t, name, " → ".join(g["links"]), g["carrier"], g["kind"],
                 f"{g['teeth'][0]}:{g['teeth'][1]}", f"{g['ratio']:+.6g}",
                 f"{g['radii'][0] * 1e3:.4g}, {g['radii'][1] * 1e3:.4g}",
                 f"{g['cone_angles'][0]:.4g}, {g['cone_angles'][1]:.4g}")
        _print_table(console, t)
        t = Table(title="gear pair geometry: exact pitch point (carrier frame) and the joints of"
                  " each fundamental circuit", title_justify="left")
        for col in ("pair", "pitch point [m]", "moved from typed [µm]", "fundamental circuit"):
            _column(t, col, names=col == "pair")
        for name, g in data["gear_pairs"].items():
            moved = g["contact_moved"] * 1e6
            _row(t, name, "[" + ", ".join(f"{_clean(x):.6g}" for x in g["contact"]) + "]",
                 f"{moved:.3g}" if moved > 1e-6 else "0", " – ".join(g["fundamental_circuit"]))
        _print_table(console, t)
    if data.get("reducers"):
        t = Table(title="reducers (heavy edges): rotation of input = N × rotation of output,"
                  " both relative to the housing (e_<reducer> = N)", title_justify="left")
        for col in ("reducer", "input → output", "housing", "kind", "N", "fundamental circuit"):
            _column(t, col, names=col in ("reducer", "housing"))
        for name, r in data["reducers"].items():
            _row(t, name, f"{r['input']} → {r['output']}", r["housing"], r["kind"] or "",
                 f"{r['ratio']:+.6g}", " – ".join(r["fundamental_circuit"]))
        _print_table(console, t)
    t = Table(title="structure matrix A (Q = Aᵀ Θ): rows primary joints, columns actuators",
              title_justify="left")
    t.add_column("", **_NAMES)
    for a, j in zip(data["actuators"], data["actuated_joints"]):
        t.add_column(escape(f"{a} ({j})"), justify="right")    # wraps between names
    for i, row in enumerate(data["structure_matrix"]):
        t.add_row(escape(data["primary_joints"][i]),
                  *["0" if _clean(x) == 0 else f"{x:+.6g}  [dim]{escape(s)}[/dim]"
                    for x, s in zip(row, data["structure_symbolic"][i])])
    _print_table(console, t)
    t = Table(title="transmission lines", title_justify="left")
    for col in ("actuator", "heavy-edged path", "gear pairs", "level", "drives"):
        _column(t, col, names=col == "actuator")
    for l in data["transmission_lines"]:
        _row(t, l["actuator"], " → ".join(l["links"]), ", ".join(l["gear_pairs"]),
             str(l["level"]), ", ".join(l["drives"]))
    _print_table(console, t)
    console.print(f"pseudo-triangular: [bold]{'yes' if data['pseudo_triangular'] else 'no'}[/bold]")
    console.print(f"two-step solve order: [bold]{escape(data['solve_order'])}[/bold]")
    for w in data["warnings"]:
        console.print(f"[yellow]warning:[/yellow] {escape(w)}")


#: a column of single names: never shrunk or cut (the other columns wrap instead, lists
#: of names between the names)
_NAMES = {"no_wrap": True, "overflow": "fold"}


def _column(table: Table, header: str, names: bool = False) -> None:
    """A column whose header is plain text: its unit, ``[mm]``, is not taken for markup.
    ``names``: its cells are names, kept whole (see :func:`_print_table`)."""
    table.add_column(escape(header), **(_NAMES if names else {}))


def _print_table(console: Console, table: Table) -> None:
    """Print ``table`` so that no name in it is cut. When it does not fit the console's
    width as it is, its columns get fixed widths: a name column (no_wrap) its widest
    cell, every other column at least its longest word and of what is left, up to its
    widest cell, the column that needs least first. When even that is wider than the
    console, the table is printed that much wider (lines longer than the terminal) rather
    than a name shortened to "…". (Uses rich's Table._measure_column, _extra_width and
    _get_padding_width: the widths rich itself lays a table out with.)"""
    wide = console.options.update_width(10 ** 6)
    ranges = [table._measure_column(console, wide, c) for c in table.columns]
    extra = table._extra_width
    if sum(r.maximum for r in ranges) + extra <= console.width:
        console.print(table)
        return
    widths = [r.maximum if c.no_wrap else r.minimum for r, c in zip(ranges, table.columns)]
    slack = console.width - extra - sum(widths)
    room = [0 if c.no_wrap else r.maximum - w for r, c, w in zip(ranges, table.columns, widths)]
    for i in sorted(range(len(room)), key=room.__getitem__):   # fewest lines wrapped
        give = min(room[i], max(slack, 0))
        widths[i] += give
        slack -= give
    for i, (c, w) in enumerate(zip(table.columns, widths)):
        c.width = max(1, w - table._get_padding_width(i))
    need = sum(widths) + extra
    width = console.width
    console.width = max(width, need)
    try:
        console.print(table)
    finally:
        console.width = width


def _row(table: Table, *cells: str) -> None:
    """Add a row of plain text (no rich markup in the cells)."""
    table.add_row(*(escape(c) for c in cells))


def _clean(x: float) -> float:
    """Round-off (|x| < 1e-12) and -0 shown as 0."""
    return 0.0 if abs(x) < 1e-12 else x


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def analysis_summary(summary: dict, console: Console, verify: dict | None = None) -> None:
    acts = summary["actuators"]
    names = list(dict.fromkeys(k.rsplit(".", 1)[0] for k in acts))
    t = Table(title=f"motors ({summary['method']}, {summary['samples']} samples)",
              title_justify="left")
    for col in ("actuator", "peak torque [N m]", "RMS torque [N m]", "peak speed [rad/s]",
                "peak speed [rpm]", "peak power [W]"):
        t.add_column(escape(col), justify="right")
    for a in names:
        t.add_row(escape(a), _fmt(acts[f"{a}.torque"]["peak"]),
                  _fmt(acts[f"{a}.torque"]["rms"]), _fmt(acts[f"{a}.speed"]["peak"]),
                  _fmt(acts[f"{a}.speed"]["peak"] * 30.0 / math.pi),
                  _fmt(acts[f"{a}.power"]["peak"]))
    console.print(t)
    gears = summary["gears"]
    if gears:
        t = Table(title="gear meshes (peak |force| [N])", title_justify="left")
        for col in ("pair", "tangential [N]", "radial [N]", "axial [N]"):
            t.add_column(escape(col), justify="right")
        for p in list(dict.fromkeys(k.rsplit(".", 1)[0] for k in gears)):
            t.add_row(escape(p), *(_fmt(gears[f"{p}.{c}"]["peak"]) for c in ("tangential", "radial", "axial")))
        console.print(t)
    red = summary.get("reducers")
    if red:
        t = Table(title="reducers (peak |value|)", title_justify="left")
        for col in ("reducer", "output torque [N m]", "input torque [N m]",
                    "input speed [rad/s]", "housing torque [N m]"):
            t.add_column(escape(col), justify="right")
        for p in list(dict.fromkeys(k.rsplit(".", 1)[0] for k in red)):
            t.add_row(escape(p), *(_fmt(red[f"{p}.{c}"]["peak"]) for c in
                                   ("output_torque", "input_torque", "input_speed",
                                    "housing_torque")))
        console.print(t)
    b = summary["bearings"]
    t = Table(title="bearings (peak)", title_justify="left")
    for col in ("joint", "radial [N]", "axial [N]", "tilt [N m]"):
        t.add_column(escape(col), justify="right")
    for j in list(dict.fromkeys(k.rsplit(".", 1)[0] for k in b)):
        t.add_row(escape(j), *(_fmt(b[f"{j}.{c}"]["peak"]) for c in ("radial", "axial", "tilt")))
    console.print(t)
    r = summary["residuals"]
    console.print(f"largest residuals: power {r['power_residual']:.3g} W"
                  f" ({r['power_residual_relative']:.2g} of peak motor power),"
                  f" axial moment {r['axial_residual']:.3g} N m")
    bad = r.get("sign_inconsistent_samples")
    if bad:
        console.print(f"[red]warning:[/red] {bad} of {summary['samples']} samples have no"
                      " sign-consistent solution (simultaneous method): their mesh and"
                      " bearing loads are not reliable")
    if summary.get("rates_derived"):
        console.print("[yellow]note:[/yellow] velocities/accelerations were derived by a cubic"
                      " spline of the positions")
    if verify:
        worst = max(verify["disagreement"].values())
        console.print(f"verify ({verify['other_method']}): largest relative disagreement"
                      f" {worst:.3g} ({', '.join(f'{k} {v:.2g}' for k, v in verify['disagreement'].items())})")


def profile_table(prof: dict, samples: int, wall: float, console: Console) -> None:
    """Where the time went, per stage, with throughput."""
    t = Table(title=f"profile ({samples:,} samples, {wall:.3g} s wall)", title_justify="left")
    for col in ("stage", "time [s]", "share [%]"):
        t.add_column(escape(col), justify="right")
    total = sum(prof.values())
    for k, v in prof.items():
        t.add_row(k, f"{v:.3f}", f"{100 * v / max(total, 1e-12):.0f}")
    console.print(t)
    console.print(f"throughput: {samples / max(wall, 1e-12):,.0f} samples/s end to end")
