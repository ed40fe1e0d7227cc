"""The 3-D view's geometry (no browser): gears at their pitch radius on their own axes,
meshing where the model says they mesh and turning by their ratio; links through their
joint frames; display thinning that keeps every peak; a figure that serialises."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.dynamics.kinematics import joint_axes, link_motion
from grmtool.view import view_scene
from grmtool.view.figure import view_figure
from grmtool.view.reports import thin_minmax
from grmtool.view.scene import build_scene, display_indices

ROOT = Path(__file__).resolve().parents[2]
MECHS = sorted(p for p in (ROOT / "mechanisms").glob("*.yaml") if not p.name.endswith("-sweep.yaml"))


def _line_distance(p, point, direction):
    """Distance of points p (P, 3) from the lines (P, 3) point + s direction."""
    return np.linalg.norm(np.cross(p - point, direction), axis=-1)


@pytest.mark.parametrize("path", MECHS, ids=[p.stem for p in MECHS])
def test_gears_sit_on_their_axes_at_their_pitch_radius(path):
    mech = grmtool.load_mechanism(path)
    theta = np.random.default_rng(3).uniform(-1.5, 1.5, (4, mech.n_primary))
    s = build_scene(mech, theta)
    gs = mech.gears
    for g, centre, rim in zip(s.gears, s.gear_centre, s.gear_rim):
        rows = gs.rotation_j if g.side == 0 else gs.rotation_k
        turning = np.nonzero(rows[g.pair])[0]
        assert turning.size, "a gear turns relative to its carrier"
        for j in turning:          # the centre is on the axis of every joint that turns it
            assert np.all(_line_distance(centre, s.axis_point[:, j], s.axis_dir[:, j]) < 1e-9)
            # the pitch circle lies in the plane normal to that axis
            radial = rim - centre[:, None, :]
            assert np.allclose(np.einsum("pki,pi->pk", radial, s.axis_dir[:, j]), 0, atol=1e-9)
        assert np.allclose(np.linalg.norm(rim - centre[:, None, :], axis=-1), g.radius)
        # the pitch point (placed by the dynamics) lies on the pitch circle
        assert np.allclose(np.linalg.norm(s.contact[:, g.pair] - centre, axis=-1), g.radius)
    for u in range(gs.count):
        cj, ck = s.gear_centre[2 * u], s.gear_centre[2 * u + 1]
        rj, rk = gs.radius_j[u], gs.radius_k[u]
        dist = np.linalg.norm(cj - ck, axis=-1)
        if gs.kind[u] == "external":
            assert np.allclose(dist, rj + rk)
        elif gs.kind[u] == "internal":
            assert np.allclose(dist, abs(rj - rk))
        else:                          # bevel: one apex on both axes, pitch cones meet
            apex = s.gears[2 * u].apex
            assert apex is not None
            assert np.allclose(np.linalg.norm(s.contact[:, u] - cj, axis=-1), rj)


def test_meshing_spokes_turn_by_the_ratio():
    """Turning the waist by a small angle turns g41's spokes by angles in the ratio e_jk
    (relative to the carrier): the gears roll on each other."""
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml")
    u = mech.gears.names.index("g41")
    s = build_scene(mech, np.array([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0]]))

    def turned(k):
        g = s.gears[k]
        a, b = s.gear_mark[k][0, 1] - s.gear_mark[k][0, 0], s.gear_mark[k][1, 1] - s.gear_mark[k][1, 0]
        ax = s.axis_dir[0, 0]   # g41's carrier is the base; both axes are vertical here
        sign = np.sign(np.dot(g.axis, ax))
        return sign * np.arctan2(np.dot(np.cross(a, b), ax), np.dot(a, b))
    wj, wk = turned(2 * u), turned(2 * u + 1)
    assert wk != 0
    # the column gear is fixed to the column: it turns with the waist (0.05 rad)
    assert wk == pytest.approx(0.05 * np.sign(np.dot(s.gears[2 * u + 1].axis, s.axis_dir[0, 0])), rel=1e-9)
    assert wk / wj == pytest.approx(mech.gears.ratio[u], rel=1e-9)


@pytest.mark.parametrize("path", MECHS, ids=[p.stem for p in MECHS])
def test_primary_links_run_through_their_joint_frames(path):
    mech = grmtool.load_mechanism(path)
    theta = np.random.default_rng(5).uniform(-1, 1, (3, mech.n_primary))
    s = build_scene(mech, theta)
    z0 = np.zeros_like(theta)
    motion = link_motion(mech, theta, z0, z0)
    direction, point = joint_axes(mech, motion)
    for i in range(1, mech.n_primary + 1):
        path3 = s.link_paths[i][:, :3]
        p = mech.parent[i]
        assert np.allclose(path3[:, 0], motion.origin[:, p])          # o_{i-1}
        assert np.allclose(path3[:, 2], motion.origin[:, i])          # o_i
        # the elbow is on joint i's axis (the D-H offset d runs along z_{i-1})
        assert np.all(_line_distance(path3[:, 1], point[:, i - 1], direction[:, i - 1]) < 1e-9)


def test_display_thinning_keeps_ends_and_peaks():
    assert list(display_indices(5, 120)) == [0, 1, 2, 3, 4]
    idx = display_indices(10_001, 120)
    assert idx[0] == 0 and idx[-1] == 10_000 and len(idx) <= 120
    t = np.linspace(0, 1, 100_003)
    y = np.sin(40 * t) + (t > 0.61234) * (t < 0.61236) * 5.0 - (np.abs(t - 0.3) < 1e-5) * 7
    k = thin_minmax(t, y, 1000)
    assert len(k) <= 2002 and k[0] == 0 and k[-1] == len(t) - 1
    assert y[k].max() == y.max() and y[k].min() == y.min()
    assert np.all(np.diff(k) > 0)


def test_figure_has_one_frame_per_shown_pose_and_serialises():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "bendix-wrist.yaml")
    t = np.linspace(0, 1, 500)
    theta = np.outer(t, np.ones(mech.n_primary))
    scene = view_scene(mech, t, theta, frames=40)
    fig = view_figure(mech, scene)
    assert len(fig["frames"]) == 40 == len(fig["layout"]["sliders"][0]["steps"])
    movers = fig["frames"][0]["traces"]
    assert all(f["traces"] == movers for f in fig["frames"])
    assert len(movers) == len(fig["data"])         # every trace moves with the mechanism
    json.dumps(fig, allow_nan=False)
    names = " ".join(str(tr.get("hovertext", "")) for tr in fig["data"])
    for g in mech.gears.names:
        assert g in names
    for a in mech.actuator_names:
        assert f"motor {a}" in names
    home = view_figure(mech, view_scene(mech))
    assert "frames" not in home and "sliders" not in home["layout"]
