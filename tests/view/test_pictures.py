"""The PNG pictures: one panel per part with its own scale (a 0.1 N m motor beside a
60 N m one stays visible), motor speed and power and mesh radial/axial forces drawn, the
Pareto axes with units, the graph picture's legend and motor marks."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.analysis import inverse_dynamics
from grmtool.view.graphview import graph_data
from grmtool.view.plots import analysis_plots, plot_canonical_graph, plot_panels
from grmtool.sweep.plot import axis_label, expression_unit

ROOT = Path(__file__).resolve().parents[2]


def test_each_part_gets_its_own_axes_and_scale():
    t = np.linspace(0, 1, 50)
    ax = plot_panels(t, [("big", [("torque [N m]", 60 * np.sin(6 * t))]),
                         ("small", [("torque [N m]", 0.1 * np.sin(6 * t))])], "x")
    axes = ax.figure.axes
    assert len(axes) == 2
    lo, hi = axes[1].get_ylim()
    assert hi - lo < 1.0            # the small series fills its own panel
    import matplotlib.pyplot as plt
    plt.close(ax.figure)


def test_analysis_plots_draw_speed_power_and_radial_axial(tmp_path):
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml")
    t = np.linspace(0, 1, 40)
    th = np.outer(np.sin(t), [0.3, 0.2, -0.4])
    r = inverse_dynamics(mech, th, np.outer(np.cos(t), [0.3, 0.2, -0.4]),
                         np.outer(-np.sin(t), [0.3, 0.2, -0.4]), t=t)
    written = analysis_plots(r, tmp_path)
    assert {"motor_torques.png", "motor_speed_power.png", "gear_forces.png",
            "gear_radial_axial.png", "bearing_loads.png"} == set(written)
    for f in written:
        assert (tmp_path / f).read_bytes()[:4] == b"\x89PNG"


def test_graph_picture_marks_motor_links_and_explains_colours():
    data = graph_data(grmtool.load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml"))
    ax = plot_canonical_graph(data)
    texts = [t.get_text() for t in ax.texts]
    assert {"M1", "M2", "M3"} <= set(texts)
    assert any("e=-0.25" in t for t in texts)           # g41's ratio
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "primary link" in labels and "secondary link" in labels
    assert any("driven by a motor" in l for l in labels)
    assert any("M2's line" in l for l in labels)
    import matplotlib.pyplot as plt
    plt.close(ax.figure)


@pytest.mark.parametrize("text, unit", [
    ("rms_torque.M1 + rms_torque.M2", "N m"),
    ("max(peak_speed.M1, peak_speed.M2)", "rad/s"),
    ("2 * peak_tilt.waist", "N m"),
    ("peak_tangential.g41 / 1000", "N"),
    ("peak_torque.M1 * peak_speed.M1", None),          # a product: no unit claimed
    ("peak_torque.M1 + peak_speed.M1", None),          # mixed units: none claimed
    ("n4", None),                                      # a parameter
])
def test_pareto_axis_units(text, unit):
    assert expression_unit(text) == unit
    assert axis_label(text) == (f"{text} [{unit}]" if unit else text)


def _small_results():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml")
    t = np.linspace(0, 1, 40)
    th = np.outer(np.sin(t), [0.3, 0.2, -0.4])
    return inverse_dynamics(mech, th, np.outer(np.cos(t), [0.3, 0.2, -0.4]),
                            np.outer(-np.sin(t), [0.3, 0.2, -0.4]), t=t)


def _tiny_results():
    """A short analysis of the spur pair: five figures of a few panels (the fork tests
    draw every figure several times)."""
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "spur-1dof.yaml")
    t = np.linspace(0, 1, 40)
    a = 0.3 * np.ones(mech.n_primary)
    return inverse_dynamics(mech, np.outer(np.sin(t), a), np.outer(np.cos(t), a),
                            np.outer(-np.sin(t), a), t=t)


def _pictures(folder):
    return {p.name: p.read_bytes() for p in sorted(Path(folder).glob("*.png"))}


@pytest.mark.slow                   # forks a drawing child
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the child is forked on Linux")
def test_forked_child_draws_the_same_files_as_one_process(tmp_path):
    from grmtool.view import plots
    r = _tiny_results()
    (tmp_path / "one").mkdir()
    one = analysis_plots(r, tmp_path / "one", fork=False)
    (tmp_path / "two").mkdir()
    drawing = plots.AnalysisPlots(r, tmp_path / "two")
    assert drawing.child is not None and drawing.theirs      # a child draws some of them
    assert drawing.wait() == one
    assert _pictures(tmp_path / "two") == _pictures(tmp_path / "one")


@pytest.mark.slow                   # forks a drawing child
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the child is forked on Linux")
@pytest.mark.parametrize("how", ["no fork", "child fails", "child hangs"])
def test_parent_draws_what_the_child_did_not(tmp_path, monkeypatch, how):
    import os
    import time
    from grmtool.view import plots
    r = _tiny_results()
    (tmp_path / "ref").mkdir()
    analysis_plots(r, tmp_path / "ref", fork=False)
    parent = os.getpid()
    if how == "no fork":
        def no_fork():
            raise OSError("no more processes")
        monkeypatch.setattr(os, "fork", no_fork)
    else:
        save = plots.save

        def child_trouble(ax, path):
            if os.getpid() != parent:
                if how == "child fails":
                    raise RuntimeError("the child fails")
                time.sleep(60)
            save(ax, path)
        monkeypatch.setattr(plots, "save", child_trouble)
        monkeypatch.setattr(plots, "CHILD_MIN_WAIT", 0.5)
        monkeypatch.setattr(plots, "CHILD_PATIENCE", 0.0)
    (tmp_path / "out").mkdir()
    tic = time.monotonic()
    written = analysis_plots(r, tmp_path / "out")
    assert time.monotonic() - tic < 30
    assert set(written) == set(_pictures(tmp_path / "ref"))
    assert _pictures(tmp_path / "out") == _pictures(tmp_path / "ref")


def test_panel_titles_clear_an_offset_text():
    """A panel whose y axis shows a power of ten at its top leaves its title to
    matplotlib, which lifts it over that text; the others sit at the top (no offset:
    every panel's axis holds 0, its line y = 0)."""
    from grmtool.view.plots import _title_y
    t = np.linspace(0, 1, 50)
    ax = plot_panels(t, [("tiny", [("torque [N m]", 1e-7 * np.sin(6 * t))]),
                         ("plain", [("torque [N m]", 3 * np.sin(6 * t))]),
                         ("huge", [("force [N]", 1e7 * np.sin(6 * t))])], "x")
    tiny, plain, huge = ax.figure.axes
    assert _title_y(tiny) is None and _title_y(huge) is None
    assert _title_y(plain) == 1.0
    ax.figure.canvas.draw()
    for a in (tiny, huge):             # drawn above the power of ten
        assert a._left_title.get_window_extent().y0 >= \
            a.yaxis.offsetText.get_window_extent().y1 - 1
    import matplotlib.pyplot as plt
    plt.close(ax.figure)


@pytest.mark.slow                   # forks a drawing child
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the child is forked on Linux")
def test_no_fork_while_another_worker_thread_runs(tmp_path):
    """A caller's (non-daemon) thread might hold a lock the child needs: no child then,
    this process draws every figure."""
    import threading
    from grmtool.view import plots
    r = _tiny_results()
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        drawing = plots.AnalysisPlots(r, tmp_path)
        assert drawing.child is None and drawing.theirs == []
        assert set(drawing.wait()) == set(_pictures(tmp_path))
    finally:
        stop.set()
        worker.join()


def test_m4_points_keep_each_columns_first_last_smallest_and_largest():
    """m4_points keeps, in every column of equal t span, the first, last, smallest and
    largest sample, in order (so the drawn line covers the same pixels), and returns a
    short or non-finite line whole."""
    from grmtool.view.plots import m4_points
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 10.0, 20_000))
    y = np.sin(40 * t) + rng.normal(0, 0.3, t.size)
    tk, yk = m4_points(t, y, 100)
    assert 100 < tk.size <= 400 and np.all(np.diff(tk) >= 0)
    assert yk.max() == y.max() and yk.min() == y.min()
    assert tk[0] == t[0] and tk[-1] == t[-1]
    edges = np.linspace(t[0], t[-1], 101)[:-1]
    col = np.searchsorted(edges, t, side="right") - 1
    colk = np.searchsorted(edges, tk, side="right") - 1
    for c in (0, 37, 99):
        sel, selk = col == c, colk == c
        assert yk[selk].max() == y[sel].max() and yk[selk].min() == y[sel].min()
        assert tk[selk][0] == t[sel][0] and tk[selk][-1] == t[sel][-1]
    short = np.arange(300.0)
    assert m4_points(short, short, 100)[0] is short
    y[5] = np.nan
    assert m4_points(t, y, 100)[1] is y
