"""The PNG pictures: one panel per part with its own scale (a 0.1 N m motor beside a
60 N m one stays visible), motor speed and power and mesh radial/axial forces drawn, the
Pareto axes with units, the graph picture's legend and motor marks."""
from __future__ import annotations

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
