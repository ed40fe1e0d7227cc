"""Duty cycles (grmtool.trajectory.cycle, .motion) and `grmtool trajectory` with waypoints."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from grmtool.errors import TrajectoryError
from grmtool.trajectory.cycle import Dwell, Move, duty_cycle, shortest_duration
from grmtool.trajectory.motion import motion_trajectory, read_motion_file

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "cli"))
from cli_helpers import PAPER, error_line, ok, run  # noqa: E402

NAMES = ["waist", "shoulder", "elbow"]


@pytest.mark.parametrize("profile", ["quintic", "trapezoid"])
def test_shortest_move_meets_its_limits_with_equality(profile):
    speed, accel = np.array([2.0, 1.0, 3.0]), np.array([5.0, 4.0, 1.0])
    tr = duty_cycle([0, 0, 0], [Move([1.0, -0.5, 0.2], None, profile)], speed_limit=speed,
                    accel_limit=accel, rate_hz=20000)
    v = np.abs(tr.theta_d).max(axis=0)
    a = np.abs(tr.theta_dd).max(axis=0)
    assert np.all(v <= speed * (1 + 1e-9)) and np.all(a <= accel * (1 + 1e-9))
    # shortest: some joint's speed or acceleration is at its limit (sampling: 1e-4 of it)
    ratio = np.maximum(v / speed, a / accel)
    assert ratio.max() > 1 - 1e-4
    np.testing.assert_allclose(tr.theta[-1], [1.0, -0.5, 0.2], rtol=0, atol=0)


def test_trapezoid_shortest_is_the_classic_single_joint_time():
    # one joint: T = d/v + v/a when d > v²/a, else 2 sqrt(d/a)
    T, f = shortest_duration(np.array([2.0]), "trapezoid", np.array([1.0]), np.array([2.0]))
    assert T == pytest.approx(2.0 / 1.0 + 1.0 / 2.0) and f == pytest.approx(0.5 / 2.5)
    T, f = shortest_duration(np.array([0.1]), "trapezoid", np.array([1.0]), np.array([2.0]))
    assert T == pytest.approx(2 * np.sqrt(0.1 / 2.0)) and f == 0.5
    # and no f gives a shorter synchronised move (brute force)
    d, v, a = np.array([1.0, 0.3]), np.array([2.0, 0.2]), np.array([5.0, 9.0])
    T, _ = shortest_duration(d, "trapezoid", v, a)
    fs = np.linspace(1e-3, 0.5, 500_001)
    Tf = np.maximum((d[:, None] / v[:, None] / (1 - fs)).max(0),
                    np.sqrt(d[:, None] / a[:, None] / (fs * (1 - fs))).max(0))
    assert T <= Tf.min() * (1 + 1e-12) and T == pytest.approx(Tf.min(), rel=1e-5)


def test_out_dwell_back_repeat_is_continuous_and_closed():
    tr = duty_cycle([0.1, 0, 0], [Move([1, 0.5, -0.2], 1.0), Dwell(0.5)], return_to_start=True,
                    return_duration=0.8, repeat=3, rate_hz=100)
    assert tr.duration == pytest.approx(3 * 2.3)
    assert np.all(np.diff(tr.t) > 0) and np.diff(tr.t).max() <= 0.01 + 1e-12
    np.testing.assert_array_equal(tr.theta[-1], [0.1, 0, 0])
    # dwell: held still
    hold = (tr.t > 1.0 + 1e-9) & (tr.t < 1.5 - 1e-9)
    assert np.all(tr.theta_d[hold] == 0) and np.ptp(tr.theta[hold], axis=0).max() == 0
    # position and velocity continuous (no jumps beyond what the rate allows)
    dv = np.abs(np.diff(tr.theta, axis=0)).max()
    assert dv < 0.05
    assert tr.rates_derived is False
    # every cycle equal
    k = tr.t.size // 3
    np.testing.assert_allclose(tr.theta[1:k + 1], tr.theta[k + 1:2 * k + 1], atol=1e-15)


def test_given_duration_over_the_limit_is_refused():
    with pytest.raises(TrajectoryError, match="segment 1.*speed.*at least"):
        duty_cycle([0], [Move([1.0], 0.1)], speed_limit=1.0)
    with pytest.raises(TrajectoryError, match="needs a speed or acceleration limit"):
        duty_cycle([0], [Move([1.0], None)])


def test_motion_file(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text("angle_unit: deg\nprofile: trapezoid\nlimits: {speed: 90, acceleration: 360}\n"
                 "segments:\n  - move: {waist: 90}\n  - dwell: 0.5\nreturn: true\nrepeat: 2\n")
    tr = motion_trajectory(read_motion_file(f, NAMES))
    # 90° at 90°/s, 360°/s²: T = 1 + 0.25 s per move, two moves and a dwell, twice
    assert tr.duration == pytest.approx(2 * (1.25 + 0.5 + 1.25), rel=1e-9)
    assert np.abs(tr.theta_d[:, 0]).max() == pytest.approx(np.pi / 2, rel=1e-6)
    assert np.all(tr.theta[:, 1:] == 0)


@pytest.mark.parametrize("text, key", [
    ("segments: []\n", "segments"),
    ("segments:\n  - move: [1, 2]\n", "segments[0].move"),
    ("segments:\n  - move: {wrist: 1}\n", "segments[0].move.wrist"),
    ("segments:\n  - dwell: -1\n", "segments[0].dwell"),
    ("segments:\n  - move: [1, 2, 3]\nrepeat: 0\n", "repeat"),
    ("segments:\n  - move: [1, 2, 3]\nlimit: {}\n", "limit"),
])
def test_motion_file_errors_name_the_key(tmp_path, text, key):
    f = tmp_path / "m.yaml"
    f.write_text(text)
    with pytest.raises(TrajectoryError) as e:
        motion_trajectory(read_motion_file(f, NAMES))
    assert e.value.key == key and str(f) in str(e.value)


def test_cli_via_dwell_return_parquet(tmp_path):
    out = tmp_path / "c.parquet"
    r = ok("trajectory", PAPER, "--out", out, "--via", "90,30,-20", "--end", "0,45,0",
           "--dwell", "0.3", "--return", "--max-speed", "90", "--max-accel", "360",
           "--rate", "200")
    assert "duty cycle" in r.stdout
    import pyarrow.parquet as pq
    t = pq.read_table(out).to_pydict()
    assert np.abs(np.array(t["waist_d"])).max() <= np.deg2rad(90) * (1 + 1e-9)
    assert t["waist"][-1] == 0 and t["shoulder"][-1] == 0
    ok("analyze", PAPER, out, "--out", tmp_path / "a", "--no-plots")


def test_cli_motion_file_and_errors(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text("segments:\n  - move: [10, 0, 0]\n    duration: 0.2\n")
    ok("trajectory", PAPER, "--out", tmp_path / "m.csv", "--motion", f)
    line = error_line(run("trajectory", PAPER, "--out", tmp_path / "x.csv", "--motion", f,
                          "--end", "1,2,3"))
    assert "--motion" in line
    line = error_line(run("trajectory", PAPER, "--out", tmp_path / "x.csv", "--end", "90,0,0",
                          "--duration", "0.1", "--max-speed", "90"))
    assert "--duration" in line and "at least" in line
    line = error_line(run("trajectory", PAPER, "--out", tmp_path / "x.csv"))
    assert "--end" in line
    assert not (tmp_path / "x.csv").exists()


def test_the_documented_motion_file_is_an_out_dwell_back_cycle(tmp_path):
    doc = (Path(__file__).resolve().parents[2] / "docs" / "formats.md").read_text()
    block = doc.split("## Motion file", 1)[1].split("```yaml\n", 1)[1].split("```", 1)[0]
    f = tmp_path / "m.yaml"
    f.write_text(block)
    tr = motion_trajectory(read_motion_file(f, NAMES))
    np.testing.assert_array_equal(tr.theta[-1], tr.theta[0])        # back at the start
    k = tr.t.size // 2
    np.testing.assert_allclose(tr.theta[:k + 1], tr.theta[k:2 * k + 1], atol=1e-15)  # twice
    assert np.any(np.all(tr.theta_d == 0, axis=1)[10:-10])           # the dwell
