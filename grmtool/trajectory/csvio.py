"""Reading and writing trajectory CSV files (model.md section 8).

File format
-----------
A header row, then one row per sample, comma separated:

- ``t`` (s, strictly increasing), required;
- one column per primary joint named after the joint (rad), required: the joint
  variable, so the D–H angle is the mechanism file's ``theta`` offset plus this value;
- ``<joint>_d`` (rad/s) and ``<joint>_dd`` (rad/s²), optional, per joint and per rate;
- ``load_fx, load_fy, load_fz`` (N) and ``load_mx, load_my, load_mz`` (N m), optional,
  in the end-effector frame.

Columns may come in any order. Line numbers in errors are 1-based lines of the file
(the header is line 1); ``key`` is the column name.

Decisions
---------
- **Strict header.** Names are compared exactly (case-sensitive) after stripping
  surrounding whitespace. A column that is not one of the valid names is an error that
  lists the valid names (a typo such as ``waist_dd`` written ``wasit_dd`` must not be
  ignored), with a "did you mean" hint. Duplicate and unnamed columns are errors. A
  first line that is all numbers is reported as a missing header. A one-column header
  containing ``;`` or a tab is reported as a wrong separator.
- **Tolerated:** a UTF-8 byte-order mark (and UTF-16 with a BOM, as some spreadsheets
  save "Unicode text"), Windows (CRLF) and old Mac (CR) line endings, blank lines before
  the header, blank trailing lines (also trailing lines of only commas, which
  spreadsheets write for formatted empty rows), spaces around numbers, and quoted cells.
- **Not tolerated:** a blank line *between* data rows (a sign of two files pasted
  together), comment lines, empty cells, decimal commas, non-finite numbers (``nan``,
  ``inf``), values beyond ``MAX_VALUE`` (1e9) in size, and rates derived by spline beyond
  it. Each is an error naming the line and, where there is one, the column.
- **Rates** missing from the file are derived per joint by the spline rules of
  :mod:`grmtool.trajectory.trajectory` (at least 4 rows needed; otherwise the error names
  the first missing rate column and the last row). The trajectory records which columns
  were derived in ``Trajectory.derived``.
- **Loads.** Missing load components are zero. ``load_force`` is None when none of
  ``load_fx/fy/fz`` is present, ``load_moment`` is None when none of
  ``load_mx/my/mz`` is present (so a file without load columns has both None).
- **Degrees** (``angle_unit="deg"``) apply to every angle column (positions, rates,
  accelerations; in actuator space the actuated joint angles), never to ``t`` or loads;
  they are converted to rad once, here.
- **Units in the header.** A column may name its unit in brackets: ``waist[deg]``,
  ``waist_d[deg/s]``, ``waist_dd[deg/s^2]`` (or ``rad``, ``rad/s``, ``rad/s^2``);
  ``t[s]``, ``load_fx[N]``, ``load_mx[N m]``. A declared angle unit wins over
  ``angle_unit`` for its column; any other unit is an error naming the column.
- **Degrees never guessed silently.** When a joint's angle column declares no unit and
  is read in radians, a joint angle beyond ±4π (two turns, ``MAX_PLAUSIBLE_ANGLE``) or a
  joint speed beyond 50 rad/s (``MAX_PLAUSIBLE_SPEED``, about 2900 deg/s: faster than the
  fastest robot joints) makes ``Trajectory.warnings`` say that the column looks like
  degrees and name ``--angle-unit deg``. The file is still read as told.
- **Actuator space** (``space="actuators"``): the angle columns are named after the
  actuators and hold actuated joint angles Q (rad) with optional ``_d``/``_dd``. Missing
  rates are derived in Q (the spline is linear in its data and A is constant, so this
  equals deriving in Theta when nothing is given, and keeps given Q rates exact), then
  Theta = A^{-T} Q for positions, velocities and accelerations alike (Q = A^T Theta,
  model.md Eq. 9; A is n x n, rows primary joints, columns actuators).
- **Speed.** After the header is checked, numbers are parsed by :func:`numpy.loadtxt`
  in blocks of 65 536 rows (about 1 s per million rows of ten columns); only a block
  that fails is re-scanned row by row with the :mod:`csv` module to locate the bad cell.
- **One reader.** :func:`read_trajectory_csv` is the chunked reader
  (:func:`grmtool.trajectory.stream.iter_trajectory`) in one chunk, so a file read whole
  and a file streamed give the same errors, lines and numbers; the pieces are
  :mod:`~grmtool.trajectory.columns` (header), :mod:`~grmtool.trajectory.csvtext` (text,
  numbers) and :mod:`~grmtool.trajectory.values` (checks of the values).
- **Writing** uses ``%.17g`` (exact float64 round trip), ``\\n`` line endings, UTF-8
  without BOM, columns ``t`` then per joint ``<j>, <j>_d, <j>_dd``, then the load
  columns of the loads that are not None.
"""
from __future__ import annotations

import csv
import os
from collections.abc import Sequence

import numpy as np

from grmtool.errors import OutputError
from grmtool.trajectory.columns import LOAD_COLUMNS, valid_columns
from grmtool.trajectory.csvtext import BLOCK
from grmtool.trajectory.trajectory import Trajectory

__all__ = ["LOAD_COLUMNS", "read_trajectory_csv", "write_trajectory_csv", "valid_columns"]


def read_trajectory_csv(path: str | os.PathLike[str], joint_names: Sequence[str], *,
                        angle_unit: str = "rad", space: str = "joints",
                        actuator_names: Sequence[str] | None = None,
                        structure_matrix: np.ndarray | None = None) -> Trajectory:
    """Read a trajectory CSV file.

    Parameters
    ----------
    path : the CSV file.
    joint_names : the n primary joints in chain order (columns of ``theta``).
    angle_unit : ``"rad"`` or ``"deg"`` for all angle columns (not t, not loads).
    space : ``"joints"`` (columns named after the primary joints, Theta) or
        ``"actuators"`` (columns named after the actuators, actuated joint angles Q).
    actuator_names : the n actuators in the order of the columns of A (actuator space).
    structure_matrix : A, (n, n), Q = A^T Theta (actuator space).

    Returns
    -------
    Trajectory with t (N,), theta/theta_d/theta_dd (N, n) in rad, rad/s, rad/s²,
    ``source`` = the path.

    Raises
    ------
    TrajectoryError : with ``file``, ``key`` (column) and ``line`` (1-based, header = 1)
        wherever they apply; see the module docstring.
    ValueError : inconsistent arguments (a programming error, not a user error).
    """
    from grmtool.trajectory.stream import read_trajectory
    return read_trajectory(path, joint_names, fmt="csv", angle_unit=angle_unit, space=space,
                           actuator_names=actuator_names, structure_matrix=structure_matrix,
                           chunk_rows=None)


def write_trajectory_csv(traj: Trajectory, path: str | os.PathLike[str],
                         joint_names: Sequence[str]) -> None:
    """Write ``traj`` as a trajectory CSV file (rad, rad/s, rad/s², N, N m; ``%.17g``).

    Columns: ``t``, then per joint ``<j>, <j>_d, <j>_dd``, then ``load_fx..fz`` if
    ``load_force`` is not None and ``load_mx..mz`` if ``load_moment`` is not None.
    Reading the file back gives the same numbers bit for bit.
    """
    joint_names = list(joint_names)
    if len(joint_names) != traj.n_joints:
        raise ValueError(f"{len(joint_names)} joint names for a trajectory of "
                         f"{traj.n_joints} joints")
    header = ["t"]
    columns = [traj.t[:, None]]
    for j, name in enumerate(joint_names):
        header += [name, f"{name}_d", f"{name}_dd"]
        columns += [traj.theta[:, j:j + 1], traj.theta_d[:, j:j + 1], traj.theta_dd[:, j:j + 1]]
    if traj.load_force is not None:
        header += LOAD_COLUMNS[:3]
        columns.append(traj.load_force)
    if traj.load_moment is not None:
        header += LOAD_COLUMNS[3:]
        columns.append(traj.load_moment)
    table = np.hstack(columns)
    row = ",".join(["%.17g"] * table.shape[1]) + "\n"
    try:
        with open(path, "w", encoding="utf-8", newline="") as fh:
            csv.writer(fh, lineterminator="\n").writerow(header)
            for start in range(0, table.shape[0], BLOCK):
                block = table[start:start + BLOCK]
                fh.write((row * block.shape[0]) % tuple(block.ravel().tolist()))
    except OSError as exc:
        raise OutputError(f"cannot write the trajectory file: {exc.strerror or exc}",
                          file=str(path)) from None
