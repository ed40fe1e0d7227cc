"""Unit tests of grmtool.trajectory: Trajectory, spline rates, CSV I/O, generators."""
from __future__ import annotations

import re

import numpy as np
import pytest

from grmtool.errors import TrajectoryError
from grmtool.trajectory import (LOAD_COLUMNS, Trajectory, derive_rates, quintic,
                                read_trajectory_csv, trajectory_from_arrays, trapezoid,
                                write_trajectory_csv)

JOINTS = ["waist", "shoulder"]


def write(tmp_path, text: str | bytes, name: str = "traj.csv"):
    path = tmp_path / name
    if isinstance(text, str):
        path.write_bytes(text.encode("utf-8"))
    else:
        path.write_bytes(text)
    return path


def rows(t: np.ndarray, *cols: np.ndarray) -> str:
    return "".join(",".join(repr(float(v)) for v in r) + "\n" for r in zip(t, *cols))


def raises(path, joints=JOINTS, **kwargs) -> TrajectoryError:
    with pytest.raises(TrajectoryError) as info:
        read_trajectory_csv(path, joints, **kwargs)
    err = info.value
    assert err.file == str(path)
    return err


# ---------------------------------------------------------------- spline rates

def test_spline_rates_of_sin_match_analytic():
    # f = sin(w t + p), uniform spacing h, |f''''| <= w^4. Away from the ends a cubic
    # spline's second derivative at the knots is f'' - h^2 f''''/12 + O(h^4) (from the
    # moment equations (M[i-1] + 4 M[i] + M[i+1]) / 6 = second difference / h^2), and its
    # first derivative is within the Hall & Meyer bound h^3 |f''''| / 24 (in fact O(h^4)
    # at knots). Near the ends the not-a-knot condition has no data beyond, and costs a
    # constant factor: measured 0.18 h^3 w^4 and 0.70 h^2 w^4 (independent of w and h),
    # so we allow h^3 w^4 / 4 and h^2 w^4 there.
    w, h = 3.0, 0.01
    t = np.arange(0.0, 2.0 + h / 2, h)
    phase = np.linspace(0.0, 3.0, 7)
    theta = np.sin(w * t[:, None] + phase)
    vel, acc = derive_rates(t, theta)
    assert vel.shape == acc.shape == theta.shape
    vel_err = np.abs(vel - w * np.cos(w * t[:, None] + phase))
    acc_err = np.abs(acc + w ** 2 * theta)
    assert vel_err.max() < h ** 3 * w ** 4 / 4
    assert acc_err.max() < h ** 2 * w ** 4
    assert vel_err[5:-5].max() < h ** 3 * w ** 4 / 24
    assert acc_err[5:-5].max() < 1.1 * h ** 2 * w ** 4 / 12


def test_spline_rates_nonuniform_and_exact_for_cubics():
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.005, 0.015, 200))
    theta = (2 * t ** 3 - t ** 2 + 0.5 * t + 1)[:, None]
    vel, acc = derive_rates(t, theta)
    # not-a-knot reproduces a cubic exactly, for any spacing
    np.testing.assert_allclose(vel[:, 0], 6 * t ** 2 - 2 * t + 0.5, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(acc[:, 0], 12 * t - 2, rtol=1e-8, atol=1e-8)


def test_derive_rates_needs_four_samples():
    with pytest.raises(TrajectoryError, match="at least 4 samples, got 3"):
        derive_rates([0.0, 1.0, 2.0], np.zeros((3, 1)))


# ---------------------------------------------------------------- arrays

def test_from_arrays_derives_only_missing_rates_and_copies():
    t = np.linspace(0, 1, 101)
    theta = np.column_stack([np.sin(t), t ** 3])
    vel_given = np.column_stack([np.cos(t), 3 * t ** 2])
    traj = trajectory_from_arrays(t, theta, vel_given)
    np.testing.assert_array_equal(traj.theta_d, vel_given)  # given data kept
    np.testing.assert_allclose(traj.theta_dd[:, 1], 6 * t, atol=1e-9)  # from vel spline
    assert traj.rates_derived and traj.derived == ("theta_dd",)
    assert traj.n_samples == 101 and traj.n_joints == 2
    theta[0, 0] = 99.0
    assert traj.theta[0, 0] == 0.0
    with pytest.raises(ValueError):
        traj.theta[0, 0] = 1.0


def test_from_arrays_single_sample_needs_rates():
    one = np.zeros((1, 2))
    traj = trajectory_from_arrays([0.0], one, one, one)
    assert traj.theta.shape == (1, 2) and not traj.rates_derived
    with pytest.raises(TrajectoryError, match="at least 4 samples; got 1") as info:
        trajectory_from_arrays([0.0], one)
    assert info.value.key == "theta_d"


@pytest.mark.parametrize("kwargs, key, match", [
    ({"theta": np.zeros(5)}, "theta", "reshape"),
    ({"theta": np.zeros((4, 2))}, "theta", r"\(5, n\)"),
    ({"theta_d": np.zeros((5, 3))}, "theta_d", "like theta"),
    ({"t": [0, 1, 1, 2, 3]}, "t", "repeats"),
    ({"t": [0, 1, 3, 2, 4]}, "t", "not greater"),
    ({"load_force": np.zeros((5, 2))}, "load_force", r"\(5, 3\)"),
    ({"theta": np.array([[0.0, 0], [1, np.nan], [0, 0], [0, 0], [0, 0]])}, "theta", "sample 1"),
])
def test_from_arrays_errors(kwargs, key, match):
    args = {"t": np.arange(5.0), "theta": np.zeros((5, 2))} | kwargs
    with pytest.raises(TrajectoryError, match=match) as info:
        trajectory_from_arrays(**args)
    assert info.value.key == key and info.value.line is None


# ---------------------------------------------------------------- CSV reading

def test_csv_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(2)
    t = np.cumsum(rng.uniform(0.1, 1.0, 7))
    theta, vel, acc = (rng.standard_normal((7, 2)) for _ in range(3))
    traj = trajectory_from_arrays(t, theta, vel, acc, load_force=rng.standard_normal((7, 3)))
    path = tmp_path / "out.csv"
    write_trajectory_csv(traj, path, JOINTS)
    assert path.read_text().splitlines()[0] == ("t,waist,waist_d,waist_dd,shoulder,shoulder_d,"
                                                "shoulder_dd,load_fx,load_fy,load_fz")
    back = read_trajectory_csv(path, JOINTS)
    for name in ("t", "theta", "theta_d", "theta_dd", "load_force"):
        np.testing.assert_array_equal(getattr(back, name), getattr(traj, name))
    assert back.load_moment is None and not back.rates_derived and back.source == str(path)


def test_bom_crlf_whitespace_and_trailing_blank_lines(tmp_path):
    text = (" t , shoulder ,waist\r\n0,1,2\r\n0.5, 1.5 ,\"2.5\"\r\n1,2,3\r\n2,3,4\r\n"
            "\r\n  \r\n,,,\r\n")
    path = write(tmp_path, b"\xef\xbb\xbf" + text.encode())
    traj = read_trajectory_csv(path, JOINTS)
    np.testing.assert_array_equal(traj.t, [0, 0.5, 1, 2])
    np.testing.assert_array_equal(traj.theta, [[2, 1], [2.5, 1.5], [3, 2], [4, 3]])
    np.testing.assert_allclose(traj.theta_d, 1.0)  # linear motion: exact spline
    np.testing.assert_allclose(traj.theta_dd, 0.0, atol=1e-12)
    assert traj.rates_derived and traj.load_force is None and traj.load_moment is None
    assert set(traj.derived) == {"waist_d", "waist_dd", "shoulder_d", "shoulder_dd"}


def test_utf16_with_bom(tmp_path):
    path = write(tmp_path, "t,waist,waist_d,waist_dd,shoulder,shoulder_d,shoulder_dd\n"
                 "0,1,2,3,4,5,6\n".encode("utf-16"))
    traj = read_trajectory_csv(path, JOINTS)
    np.testing.assert_array_equal(traj.theta_dd, [[3, 6]])


def test_partial_rates_per_joint(tmp_path):
    t = np.linspace(0.0, 1.0, 21)
    path = write(tmp_path, "t,waist,waist_d,shoulder,shoulder_dd\n"
                 + rows(t, t ** 3, 3 * t ** 2 + 0.25, np.sin(t), np.full_like(t, 7.0)))
    traj = read_trajectory_csv(path, JOINTS)
    np.testing.assert_array_equal(traj.theta_d[:, 0], 3 * t ** 2 + 0.25)  # given, kept
    np.testing.assert_allclose(traj.theta_dd[:, 0], 6 * t, atol=1e-9)   # spline of waist_d
    np.testing.assert_array_equal(traj.theta_dd[:, 1], 7.0)              # given, kept
    np.testing.assert_allclose(traj.theta_d[:, 1], np.cos(t), atol=0.05 ** 3 / 4)  # spline
    assert traj.derived == ("waist_dd", "shoulder_d")


def test_degrees_convert_every_angle_column_but_not_t_or_loads(tmp_path):
    text = ("t,waist,waist_d,waist_dd,shoulder,shoulder_d,shoulder_dd,load_fz,load_mx\n"
            "0,180,90,-45,360,0,30,5,6\n1,90,180,45,-90,1,2,5,6\n")
    path = write(tmp_path, text)
    deg = read_trajectory_csv(path, JOINTS, angle_unit="deg")
    np.testing.assert_array_equal(deg.t, [0, 1])
    np.testing.assert_allclose(deg.theta, np.deg2rad([[180, 360], [90, -90]]), rtol=1e-15)
    np.testing.assert_allclose(deg.theta_d, np.deg2rad([[90, 0], [180, 1]]), rtol=1e-15)
    np.testing.assert_allclose(deg.theta_dd, np.deg2rad([[-45, 30], [45, 2]]), rtol=1e-15)
    np.testing.assert_array_equal(deg.load_force, [[0, 0, 5], [0, 0, 5]])
    np.testing.assert_array_equal(deg.load_moment, [[6, 0, 0], [6, 0, 0]])


def test_actuator_space_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    n, m = 3, 30
    joints = ["j1", "j2", "j3"]
    actuators = ["M1", "M2", "M3"]
    a = rng.standard_normal((n, n)) + 3 * np.eye(n)  # rows joints, columns actuators
    assert abs(np.linalg.det(a)) > 0.1
    t = np.linspace(0, 2, m)
    theta = np.column_stack([np.sin(t), t ** 2, np.cos(2 * t)])
    vel = np.column_stack([np.cos(t), 2 * t, -2 * np.sin(2 * t)])
    acc = np.column_stack([-np.sin(t), 2 + 0 * t, -4 * np.cos(2 * t)])
    q, q_d, q_dd = theta @ a, vel @ a, acc @ a  # Q = A^T Theta, row-wise
    header = "t," + ",".join(f"{x},{x}_d,{x}_dd" for x in actuators) + "\n"
    cells = [t]
    for k in range(n):
        cells += [q[:, k], q_d[:, k], q_dd[:, k]]
    path = write(tmp_path, header + rows(*cells))
    traj = read_trajectory_csv(path, joints, space="actuators", actuator_names=actuators,
                               structure_matrix=a)
    np.testing.assert_allclose(traj.theta, theta, atol=1e-12)
    np.testing.assert_allclose(traj.theta_d, vel, atol=1e-12)
    np.testing.assert_allclose(traj.theta_dd, acc, atol=1e-12)
    # without rates, derived in Q then converted: equals deriving in Theta
    path2 = write(tmp_path, "t," + ",".join(actuators) + "\n" + rows(t, *q.T), "q.csv")
    traj2 = read_trajectory_csv(path2, joints, space="actuators", actuator_names=actuators,
                                structure_matrix=a)
    vel_theta, acc_theta = derive_rates(t, theta)
    np.testing.assert_allclose(traj2.theta_d, vel_theta, atol=1e-10)
    np.testing.assert_allclose(traj2.theta_dd, acc_theta, atol=1e-8)
    # joint names in an actuator-space file are a clear error
    err = raises(write(tmp_path, "t,j1,j2,j3\n0,0,0,0\n", "bad.csv"), joints,
                 space="actuators", actuator_names=actuators, structure_matrix=a)
    assert (err.key, err.line) == ("j1", 1) and "actuator space" in err.message


def test_loads_subset_and_single_sample(tmp_path):
    path = write(tmp_path, "t,waist,waist_d,waist_dd,shoulder,shoulder_d,shoulder_dd,load_my\n"
                 "0.5,1,0,0,2,0,0,-3\n")
    traj = read_trajectory_csv(path, JOINTS)
    assert traj.load_force is None
    np.testing.assert_array_equal(traj.load_moment, [[0, -3, 0]])
    assert traj.t.shape == (1,) and traj.theta.shape == (1, 2)


HEADER = "t,waist,shoulder\n"
GOOD = "0,0,0\n1,1,1\n2,2,2\n3,3,3\n"


@pytest.mark.parametrize("text, key, line, match", [
    ("", None, 1, "empty"),
    ("\ufeff\n\n  \n", None, 1, "empty"),
    (HEADER, None, 2, "no data rows"),
    ("t,waist\n" + "0,0\n" * 4, "shoulder", 1, "required column 'shoulder' is missing"),
    ("waist,shoulder\n" + "0,0\n" * 4, "t", 1, "required column 't'"),
    ("t,waist,shoulder,waist\n" + "0,0,0,0\n" * 4, "waist", 1, "duplicate column"),
    ("t,waist,shoulder,wiast_dd\n" + "0,0,0,0\n" * 4, "wiast_dd", 1,
     r"unknown column 'wiast_dd' \(did you mean 'waist_dd'\?\); valid columns are: t, waist, "
     r"waist_d, waist_dd, shoulder, shoulder_d, shoulder_dd, load_fx"),
    ("t,waist,,shoulder\n" + "0,0,0,0\n" * 4, None, 1, "column 3 of the header has no name"),
    ("0,1,2\n" + GOOD, None, 1, "numbers, not a header"),
    ("t;waist;shoulder\n0;0;0\n", "t;waist;shoulder", 1, "semicolons"),
    (HEADER + "0,0,0\n1,1,1\n2,abc,2\n3,3,3\n", "waist", 4, "'abc' is not a number"),
    (HEADER + "0,0,0\n1,1,1\n2,2,\n3,3,3\n", "shoulder", 4, "empty cell"),
    (HEADER + "0,0,0\n1,\"1,5\",1\n2,2,2\n3,3,3\n", "waist", 3, "decimal separator"),
    (HEADER + "0,0,0\n1,1\n2,2,2\n3,3,3\n", "shoulder", 3, "2 cells but the header has 3"),
    (HEADER + "0,0,0\n1,1,1,1\n2,2,2\n3,3,3\n", None, 3, "4 cells"),
    (HEADER + "0,0,0\n1,1,1\n\n2,2,2\n3,3,3\n", None, 4, "blank line between data rows"),
    (HEADER + "0,0,0\n1,1,1\n  \n2,2,2\n3,3,3\n", None, 4, "blank line between data rows"),
    (HEADER + "0,0,0\n1,1,1\n2,nan,2\n3,3,3\n", "waist", 4, "nan is not a finite"),
    (HEADER + "0,0,0\n1,1,1\n2,2,2\n3,3,-inf\n", "shoulder", 5, "-inf is not a finite"),
    # (the one reader's wording, as `grmtool analyze` and docs/errors.md say it)
    (HEADER + "0,0,0\n1,1,1\n1,2,2\n3,3,3\n", "t", 4, "t = 1.0 repeats the previous t = 1.0;"),
    (HEADER + "0,0,0\n1,1,1\n2,2,2\n1.5,3,3\n", "t", 5, "not greater than the previous t = 2.0;"),
    (HEADER + "0,0,0\n1,1,1\n2,2,2\n", "waist_d", 4,
     "deriving it by spline needs at least 4 rows; the file has 3"),
    ("t,waist,waist_d,shoulder,shoulder_d\n0,0,0,0,0\n", "waist_dd", 2, "at least 4 rows"),
])
def test_csv_errors_name_column_and_line(tmp_path, text, key, line, match):
    err = raises(write(tmp_path, text))
    assert (err.key, err.line) == (key, line)
    assert re.search(match, err.message), err.message
    assert str(err).startswith(f"{err.file}:{line}: ")


def test_csv_error_line_counts_leading_blank_lines_and_crlf(tmp_path):
    err = raises(write(tmp_path, "\r\n\r\nt,waist,shoulder\r\n0,0,0\r\n1,x,1\r\n"))
    assert (err.key, err.line) == ("waist", 5)


def test_csv_error_in_a_later_block_has_the_right_line(tmp_path):
    n = 70_000  # more than one parse block of 65536 rows
    t = np.arange(n, dtype=float)
    body = [f"{i:d},{i:d},0" for i in range(n)]
    body[68_000] = "68000,68000,oops"
    err = raises(write(tmp_path, HEADER + "\n".join(body) + "\n"))
    assert (err.key, err.line) == ("shoulder", 68_002)
    ok = read_trajectory_csv(write(tmp_path, HEADER + rows(t, t, 0 * t), "ok.csv"), JOINTS)
    np.testing.assert_allclose(ok.theta_d[:, 0], 1.0)


def test_not_utf8_and_bad_options(tmp_path):
    err = raises(write(tmp_path, b"t,waist,shoulder\n0,0,0\n1,\xe9,1\n"))
    assert err.line == 3 and "UTF-8" in err.message
    path = write(tmp_path, HEADER + GOOD, "ok.csv")
    assert raises(path, angle_unit="grad").key == "angle_unit"
    assert raises(path, space="motors").key == "space"
    assert raises(tmp_path / "missing.csv").line is None


def test_joint_names_colliding_with_columns(tmp_path):
    err = raises(write(tmp_path, "t,a,a_d\n0,0,0\n"), ["a", "a_d"])
    assert err.key == "a_d" and "rename" in err.message


# ---------------------------------------------------------------- generators

def _check_generator(traj: Trajectory, start, end, vel_tol, acc_tol, skip=()):
    np.testing.assert_array_equal(traj.theta[0], start)
    np.testing.assert_array_equal(traj.theta[-1], end)
    np.testing.assert_array_equal(traj.theta_d[[0, -1]], 0.0)
    assert traj.t[0] == 0.0 and not traj.rates_derived
    h = np.diff(traj.t)
    np.testing.assert_allclose(h, h[0], rtol=1e-9)
    h = h[0]
    fd_vel = (traj.theta[2:] - traj.theta[:-2]) / (2 * h)
    fd_acc = (traj.theta_d[2:] - traj.theta_d[:-2]) / (2 * h)
    np.testing.assert_allclose(fd_vel, traj.theta_d[1:-1], rtol=0, atol=vel_tol)
    keep = np.ones(len(fd_acc), dtype=bool)
    keep[list(skip)] = False
    np.testing.assert_allclose(fd_acc[keep], traj.theta_dd[1:-1][keep], rtol=0, atol=acc_tol)


def test_quintic():
    start, end = [0.1, -0.5, 2.0], [1.3, 0.7, 2.0]
    traj = quintic(2.0, start, end, rate_hz=500)
    assert traj.n_samples == 1001 and traj.t[-1] == 2.0
    np.testing.assert_array_equal(traj.theta_dd[[0, -1]], 0.0)
    # central differences err by h^2 |f'''| / 6 for velocity and h^2 |f''''| / 6 for
    # acceleration: |f'''| <= 60 |D| / T^3 = 9, |f''''| <= 360 |D| / T^4 = 27, h = 2e-3
    _check_generator(traj, start, end, vel_tol=1.1 * 4e-6 * 9 / 6,
                     acc_tol=1.1 * 4e-6 * 27 / 6)
    peak = np.abs(traj.theta_d).max(axis=0)
    np.testing.assert_allclose(peak, 1.875 * np.abs(np.subtract(end, start)) / 2.0, rtol=1e-6)


def test_trapezoid():
    start, end = [0.0, 1.0], [2.0, -1.0]
    traj = trapezoid(1.0, start, end, rate_hz=1000, accel_fraction=0.2)
    # velocity is piecewise linear, so central differences of the piecewise quadratic
    # position are exact except next to a switch; acceleration jumps at t = 0.2 and 0.8
    _check_generator(traj, start, end, vel_tol=1e-9 + 2.0 / 0.8 / 0.2 * 1e-3,
                     acc_tol=1e-6, skip=(198, 199, 798, 799))
    np.testing.assert_allclose(np.abs(traj.theta_d).max(axis=0), 2.0 / 0.8, rtol=1e-12)
    assert traj.theta_dd[0, 0] > 0 and traj.theta_dd[-1, 0] < 0
    tri = trapezoid(0.3, [0.0], [1.0], rate_hz=100, accel_fraction=0.5)
    np.testing.assert_allclose(tri.theta_d.max(), 2.0 / 0.3, rtol=1e-12)


@pytest.mark.parametrize("call, key", [
    (lambda: quintic(0.0, [0], [1]), "t_total"),
    (lambda: quintic(1.0, [0], [1], rate_hz=-1), "rate_hz"),
    (lambda: quintic(1.0, [0, 1], [1]), "end"),
    (lambda: quintic(1.0, [], []), "start"),
    (lambda: trapezoid(1.0, [0], [1], accel_fraction=0.6), "accel_fraction"),
])
def test_generator_errors(call, key):
    with pytest.raises(TrajectoryError) as info:
        call()
    assert info.value.key == key


def test_load_columns_constant():
    assert LOAD_COLUMNS == ("load_fx", "load_fy", "load_fz", "load_mx", "load_my", "load_mz")


def test_range_check_and_largest_magnitudes_match_their_direct_forms():
    """The one-pass-per-column forms of the value checks (values.within_range,
    values.largest_magnitudes) agree with the whole-array ones on every kind of cell."""
    from grmtool.trajectory.values import MAX_VALUE, largest_magnitudes, within_range
    rng = np.random.default_rng(7)
    specials = [np.nan, np.inf, -np.inf, MAX_VALUE, -MAX_VALUE, 1.0000001 * MAX_VALUE,
                -1.0000001 * MAX_VALUE, 0.0, -0.0]
    for trial in range(200):
        rows, cols = int(rng.integers(1, 40)), int(rng.integers(1, 8))
        table = rng.normal(size=(rows, cols)) * 10.0 ** rng.integers(-3, 9)
        for _ in range(int(rng.integers(0, 3))):
            table[rng.integers(rows), rng.integers(cols)] = specials[rng.integers(len(specials))]
        for t in (table, np.asfortranarray(table)):
            direct = bool(np.isfinite(t).all() and not (np.abs(t) > MAX_VALUE).any())
            assert within_range(t) == direct
            if np.isfinite(t).all():
                assert np.array_equal(largest_magnitudes(t), np.abs(t).max(axis=0))
    assert within_range(np.empty((0, 3)))
