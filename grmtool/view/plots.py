"""Plots: plot_*(…, ax=None) -> Axes; never show(); matplotlib imported lazily (Agg)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def preload_in_background():
    """Import matplotlib (Agg) and load its default font in a daemon thread, started
    while a long run streams (its compiled passes leave the interpreter free, and the
    import, ~0.35 s, is then off the path from the last chunk to the files); returns the
    thread, which must be joined before a fork (it holds import locks while it runs)."""
    import threading

    def load():
        try:
            _pyplot()
            from matplotlib import font_manager
            font_manager.get_font(font_manager.findfont(font_manager.FontProperties()))
        except Exception:           # drawing will import it again and say what is wrong
            pass
    thread = threading.Thread(target=load, name="grmtool-plots-import", daemon=True)
    thread.start()
    return thread


LINE_COLOURS = ["tab:red", "tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:brown",
                "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]


def graph_layout(data: dict) -> dict[str, tuple[float, float]]:
    """Primary links along a row (chain order); secondary links in a column under their
    (canonical) carrier."""
    pos: dict[str, tuple[float, float]] = {}
    chain = data["chain"]
    for i, name in enumerate(chain):
        pos[name] = (2.0 * i, 0.0)
    below: dict[str, int] = {}
    for name, link in data["links"].items():
        if link["role"] != "secondary":
            continue
        carrier = link["carrier"]
        k = below.get(carrier, 0) + 1
        below[carrier] = k
        x0, _ = pos[carrier]
        pos[name] = (x0 + 0.6 * (k % 2) - 0.3 * (k > 1), -1.2 * k)
    return pos


MOTOR_COLOUR = "#c2185b"
ROLE_FILL = {"base": "lightgray", "primary": "lightskyblue", "secondary": "wheat"}


def plot_canonical_graph(data: dict, ax=None):
    """The canonical graph: thin edges (joints, labelled by axis), heavy edges (gear
    pairs, coloured by transmission line, labelled with their ratio), the links that carry
    a motor ringed and named, a legend of the colours."""
    import networkx as nx
    from matplotlib.lines import Line2D
    plt = _pyplot()
    if ax is None:
        n = len(data["links"])
        _, ax = plt.subplots(figsize=(max(8.0, 1.3 * len(data["chain"]) + 4), 5.5 + 0.15 * n))
    g = nx.MultiGraph()
    g.add_nodes_from(data["links"])
    pos = graph_layout(data)
    thin = [(j["canonical_parent"], j["child"], j["axis_label"]) for j in data["joints"].values()]
    for a, b, _ in thin:
        g.add_edge(a, b)
    nx.draw_networkx_edges(g, pos, edgelist=[(a, b) for a, b, _ in thin], ax=ax, width=1.0,
                           edge_color="black")
    nx.draw_networkx_edge_labels(g, pos, edge_labels={(a, b): lab for a, b, lab in thin}, ax=ax,
                                 font_size=8, rotate=False,
                                 bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none"})
    colour_of_pair = {}
    for k, line in enumerate(data["transmission_lines"]):
        for p in line["gear_pairs"]:
            colour_of_pair.setdefault(p, LINE_COLOURS[k % len(LINE_COLOURS)])
    for name, pair in data["gear_pairs"].items():
        a, b = pair["links"]
        (x0, y0), (x1, y1) = pos[a], pos[b]
        colour = colour_of_pair.get(name, "gray")
        ax.plot([x0, x1], [y0, y1], color=colour, lw=5, alpha=0.55, zorder=0,
                solid_capstyle="round")
        # the label sits at 40 % of the edge (not the middle, where crossing edges meet)
        # on a white box, so that ratios stay legible over edges and nodes
        ax.text(x0 + 0.4 * (x1 - x0), y0 + 0.4 * (y1 - y0),
                f"{name}  e={pair['ratio']:+.3g}\n{pair['teeth'][0]}:{pair['teeth'][1]} {pair['kind']}",
                fontsize=7.5, ha="center", va="center", color="black", zorder=4,
                bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": colour, "lw": 1.2})
    roles = data["links"]
    nodes = list(g.nodes)
    nx.draw_networkx_nodes(g, pos, ax=ax, node_color=[ROLE_FILL[roles[n]["role"]] for n in nodes],
                           node_size=1200, edgecolors="black")
    motor_of = {j["child"]: j["actuator"] for j in data["joints"].values() if j.get("actuator")}
    motored = [n for n in nodes if n in motor_of]
    if motored:
        nx.draw_networkx_nodes(g, pos, nodelist=motored, ax=ax, node_color="none",
                               node_size=1900, edgecolors=MOTOR_COLOUR, linewidths=2.5)
        for n in motored:
            x, y = pos[n]
            ax.text(x - 0.36, y, motor_of[n], color=MOTOR_COLOUR, fontsize=9, weight="bold",
                    ha="right", va="center", zorder=5,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none"})
    nx.draw_networkx_labels(g, pos, ax=ax, font_size=8)
    handles = [Line2D([], [], marker="o", ls="", ms=11, mfc=ROLE_FILL[r], mec="black",
                      label=f"{r} link") for r in ("base", "primary", "secondary")]
    if motored:
        handles.append(Line2D([], [], marker="o", ls="", ms=13, mfc="none", mec=MOTOR_COLOUR,
                              mew=2.5, label="link driven by a motor (its rotor)"))
    handles.append(Line2D([], [], color="black", lw=1, label="joint (thin edge), axis label"))
    for k, line in enumerate(data["transmission_lines"]):
        handles.append(Line2D([], [], color=LINE_COLOURS[k % len(LINE_COLOURS)], lw=5, alpha=0.55,
                              label=f"gear pair of {line['actuator']}'s line (level {line['level']})"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8,
              title="legend", framealpha=0.9)
    ax.set_title(f"{data['name']}: canonical graph\nsolve order {data['solve_order']}", fontsize=9)
    ax.margins(0.12)
    ax.axis("off")
    return ax


def plot_histories(t: np.ndarray, series: dict[str, np.ndarray], ylabel: str, title: str, ax=None):
    """Several time histories on one axes."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4))
    for name, y in series.items():
        ax.plot(t, y, label=name, lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    if series:
        ax.legend(fontsize=8, ncol=min(4, len(series)))
    return ax


def save(ax, path: Path) -> None:
    fig = ax.figure
    if not getattr(fig, "grmtool_laid_out", False):
        fig.tight_layout()
    fig.savefig(path, dpi=SAVE_DPI)
    _pyplot().close(fig)


def _title_y(ax) -> float | None:
    """1.0 (the top of the axes: where matplotlib puts a title over an x axis with its
    labels at the bottom) unless the y axis shows an offset or a power of ten at its
    top, which the title must clear (None: matplotlib places it, measuring every tick
    label at each draw, a third of a figure's time)."""
    formatter = ax.yaxis.get_major_formatter()
    if not hasattr(formatter, "get_offset"):
        return None
    formatter.set_locs(ax.yaxis.get_majorticklocs())
    return None if formatter.get_offset() else 1.0


#: columns of an M4 reduction per pixel column of a panel (see m4_points)
M4_COLUMNS_PER_PIXEL = 2
SAVE_DPI = 110


def _pixel_columns(fig, ax) -> int:
    """The panel's width in pixels at SAVE_DPI, times M4_COLUMNS_PER_PIXEL."""
    width_px = ax.get_position().width * fig.get_figwidth() * SAVE_DPI
    return max(1, int(np.ceil(width_px * M4_COLUMNS_PER_PIXEL)))


def m4_points(t: np.ndarray, y: np.ndarray, columns: int):
    """The samples a line plot of ``y`` over ``t`` needs at ``columns`` columns across its
    width: in each column (an equal span of t) the first, the last, the smallest and the
    largest sample, in their order (M4, Jugel et al., "M4: a visualization-oriented time
    series data aggregation", VLDB 2014: the line drawn through them covers the same pixels
    as the line through every sample). A line of at most 4 points per column, or with a
    value that is not finite, is returned whole. Drawing a long run's 20 000-40 000
    points per panel cost matplotlib's rasteriser most of a figure's time, a dense
    oscillating line being a long path."""
    n = t.size
    if n <= 4 * columns or not (np.isfinite(y).all() and np.isfinite(t).all()) or t[-1] <= t[0]:
        return t, y
    edges = np.linspace(t[0], t[-1], columns + 1)[:-1]
    start = np.unique(np.searchsorted(t, edges, side="left"))
    start = start[start < n]
    start[0] = 0
    ends = np.append(start[1:], n)
    index = np.arange(n)
    seg = np.repeat(np.arange(start.size), ends - start)
    lo, hi = np.minimum.reduceat(y, start), np.maximum.reduceat(y, start)
    first_lo = np.minimum.reduceat(np.where(y == lo[seg], index, n), start)
    first_hi = np.minimum.reduceat(np.where(y == hi[seg], index, n), start)
    keep = np.unique(np.concatenate([start, ends - 1, first_lo, first_hi]))
    return t[keep], y[keep]


def plot_panels(t: np.ndarray, rows: list[tuple[str, list[tuple[str, np.ndarray]]]],
                title: str, ncols: int | None = None):
    """A grid of panels over one time axis, each with its own y axis (so that a small
    series is never flattened by a large one): ``rows`` = [(row name, [(y label, values)])]."""
    plt = _pyplot()
    nrows = max(len(rows), 1)
    ncols = ncols or max((len(r[1]) for r in rows), default=1)
    width, height = 4.2 * ncols + 1.5, 0.6 + 1.55 * nrows
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, height), sharex=True, squeeze=False)
    # fixed margins in inches (tight_layout measures every tick label: seconds per figure)
    fig.subplots_adjust(left=0.95 / width, right=1 - 0.25 / width, bottom=0.5 / height,
                        top=1 - 0.5 / height, wspace=0.42, hspace=0.42)
    fig.grmtool_laid_out = True
    for r, (name, cells) in enumerate(rows):
        for c in range(ncols):
            ax = axes[r][c]
            if c >= len(cells):
                ax.axis("off")
                continue
            label, y = cells[c]
            tk, yk = m4_points(t, y, _pixel_columns(fig, ax))
            ax.plot(tk, yk, lw=1, color=LINE_COLOURS[r % len(LINE_COLOURS)])
            ax.axhline(0.0, color="black", lw=0.4)
            ax.set_ylabel(label, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
            ax.set_title(f"{name}", fontsize=8, loc="left", pad=2, y=_title_y(ax))
            if r == nrows - 1:
                ax.set_xlabel("t [s]", fontsize=8)
    fig.suptitle(title, fontsize=10)
    return axes[0][0]


def analysis_figures(results) -> list[tuple[str, int, object]]:
    """The figures of an analysis folder, not drawn yet: [(file name, number of panels,
    a function that draws it and returns one of its axes)]."""
    t = results.t
    m = results.motor_torque.names
    figures = [
        ("motor_torques.png", len(m), lambda: plot_panels(
            t, [(f"motor {a}", [("torque [N m]", results.motor_torque[a])]) for a in m],
            "motor torques (one panel each, own scale)")),
        ("motor_speed_power.png", 2 * len(m), lambda: plot_panels(
            t, [(f"motor {a}", [("speed [rad/s]", results.motor_speed[a]),
                                ("power [W]", results.motor_power[a])]) for a in m],
            "motor speeds and powers"))]
    pairs = results.tangential.names
    if len(pairs):
        figures += [
            ("gear_forces.png", len(pairs), lambda: plot_panels(
                t, [(f"gear pair {g}", [("tangential [N]", results.tangential[g])])
                    for g in pairs],
                "gear tangential forces (force of k on j, mesh frame y)")),
            ("gear_radial_axial.png", 2 * len(pairs), lambda: plot_panels(
                t, [(f"gear pair {g}", [("radial [N]", results.radial[g]),
                                        ("axial [N]", results.axial[g])]) for g in pairs],
                "gear radial (mesh x) and axial (mesh z) forces"))]
    b = results.bearing
    figures.append(("bearing_loads.png", 3 * len(b), lambda: plot_panels(
        t, [(f"bearing {j}", [("radial [N]", v["radial"]), ("axial [N]", v["axial"]),
                              ("tilt [N m]", v["tilt"])]) for j, v in b.items()],
        "bearing loads (joint frame; moment about the bearing centre)")))
    return figures


#: a forked child that draws part of the figures must be done CHILD_PATIENCE times as
#: long after the parent drew its own part as that took (at least CHILD_MIN_WAIT s), else
#: it is ended and the parent draws its figures too
CHILD_PATIENCE = 10.0
CHILD_MIN_WAIT = 30.0


def analysis_plots(results, folder: Path, *, fork: bool = True) -> list[str]:
    """Motor torques, speeds and powers, gear tangential, radial and axial forces, bearing
    loads against time, one panel per part (own axes); returns the file names written.
    ``fork``: see :class:`AnalysisPlots`."""
    return AnalysisPlots(results, folder, fork=fork).wait()


class AnalysisPlots:
    """The figures of :func:`analysis_plots` being drawn: ``names`` (the files, known at
    once), :meth:`wait` (drawn and written). Between the two the caller may do other
    work (the HTML page) while a child draws.

    With ``fork`` (Linux), a forked child process draws about half of the panels (the
    largest figures) from the start, and this process the rest in :meth:`wait`:
    matplotlib draws under the GIL, so a second process is the way to a second core.
    The child only draws with Agg and writes its PNG files; if it cannot be forked,
    fails or hangs, this process draws its figures too (the same files)."""

    def __init__(self, results, folder: Path, *, fork: bool = True):
        self.folder = Path(folder)
        self.figures = analysis_figures(results)
        self.names = [name for name, _, _ in self.figures]
        _pyplot()                   # imported once, before a fork: the child has it
        self.mine, self.theirs = _split_figures(self.figures) if fork else (self.figures, [])
        self.child = _fork_drawing(self.theirs, self.folder) if self.theirs else None
        if self.child is None:
            self.mine, self.theirs = self.figures, []

    def wait(self) -> list[str]:
        import time
        tic = time.monotonic()
        for name, _, draw in self.mine:
            save(draw(), self.folder / name)
        if self.child is not None and not _child_done(
                self.child, max(CHILD_MIN_WAIT, CHILD_PATIENCE * (time.monotonic() - tic))):
            for name, _, draw in self.theirs:
                save(draw(), self.folder / name)
        self.child = None
        return self.names

    def cancel(self) -> None:
        """No figures after all (the caller failed): the child, if any, is ended."""
        if self.child is not None:
            _child_done(self.child, 0.0)
            self.child = None


def _split_figures(figures):
    """(this process's figures, the child's): about half of the drawing time each. Nothing for a child when there is one figure, no
    fork (not Linux), or another thread runs that is neither a daemon (a progress bar's
    refresh) nor one of grmtool's own (named "grmtool...": the kernels' threads, idle
    once the chunks are done): a caller's worker might hold a lock the child needs,
    e.g. matplotlib's."""
    import os
    import sys
    import threading
    if len(figures) < 2 or not hasattr(os, "fork") or not sys.platform.startswith("linux"):
        return figures, []
    me = threading.current_thread()
    if me is not threading.main_thread() or any(
            t is not me and t.is_alive() and not t.daemon and not t.name.startswith("grmtool")
            for t in threading.enumerate()):
        return figures, []
    # the longest first, each to the side with less to draw so far (a figure costs about
    # FIGURE_COST panels' time besides its panels; this process also writes the HTML page,
    # about HTML_COST panels): measured at 10⁷ samples of paper-3dof, 0.2 s for 3 panels,
    # 1.0 s for 21
    cost = {id(f): FIGURE_COST + f[1] for f in figures}
    mine_cost, theirs_cost, theirs = HTML_COST, 0.0, []
    for fig in sorted(figures, key=lambda f: -cost[id(f)]):
        if theirs_cost <= mine_cost:
            theirs.append(fig)
            theirs_cost += cost[id(fig)]
        else:
            mine_cost += cost[id(fig)]
    return [f for f in figures if f not in theirs], theirs


#: a figure's own drawing time, and the HTML page's, in panels' time (see _split_figures)
FIGURE_COST = 2.0
HTML_COST = 4.0


def _fork_drawing(figures, folder: Path) -> int | None:
    """Fork a child that draws ``figures`` into ``folder`` and exits (0: all written);
    its pid, or None when the fork failed. The child touches no lock another thread of
    this process may hold at the fork: it draws with matplotlib's Agg (no other thread
    draws), writes its own files, sends its output (a warning) to /dev/null instead of
    the shared sys.stdout/sys.stderr (whose locks a progress bar's thread may hold), and
    leaves by os._exit (no atexit handler, no finally block of the parent's stack)."""
    import os
    try:
        pid = os.fork()
    except OSError:
        return None
    if pid:
        return pid
    code = 1
    try:
        import sys
        sys.stdout = sys.stderr = open(os.devnull, "w")
        for name, _, draw in figures:
            save(draw(), folder / name)
        code = 0
    finally:
        os._exit(code)


def _child_done(pid: int, patience: float) -> bool:
    """Wait up to ``patience`` seconds for the drawing child: True if it wrote its figures;
    else (failed, or ended here after the wait) False."""
    import os
    import signal
    import time
    end = time.monotonic() + patience
    while True:
        try:
            done, status = os.waitpid(pid, os.WNOHANG)
        except ChildProcessError:
            return False
        if done:
            return os.waitstatus_to_exitcode(status) == 0
        if time.monotonic() > end:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            return False
        time.sleep(0.005)
