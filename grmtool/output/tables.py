"""Writing an analysis folder (spec section 9) safely: everything goes to a temporary
folder beside the target and is moved into place only when complete."""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..errors import OutputError
from ..analysis.results import Results

MARKER = "summary.json"


def actuator_columns(r: Results) -> dict[str, np.ndarray]:
    out = {}
    for name in r.motor_torque:
        out[f"{name}.torque"] = r.motor_torque[name]
        out[f"{name}.speed"] = r.motor_speed[name]
        out[f"{name}.power"] = r.motor_power[name]
    return out


def gear_columns(r: Results) -> dict[str, np.ndarray]:
    out = {}
    for name in r.tangential:
        out[f"{name}.tangential"] = r.tangential[name]
        out[f"{name}.radial"] = r.radial[name]
        out[f"{name}.axial"] = r.axial[name]
    if r.friction is not None:          # friction: each pair's loss power (W)
        for u, name in enumerate(r.tangential.names):
            out[f"{name}.loss"] = r.friction.mesh_loss[:, u]
    return out


BEARING_FIELDS = ("fx", "fy", "fz", "mx", "my", "radial", "axial", "tilt")


def bearing_columns(r: Results) -> dict[str, np.ndarray]:
    out = {}
    for joint, values in r.bearing.items():
        for key in BEARING_FIELDS:
            out[f"{joint}.{key}"] = values[key]
    if r.friction is not None:          # friction: bearing friction torque (N m) and loss (W)
        for j, joint in enumerate(r.mechanism.joint_names):
            out[f"{joint}.friction_torque"] = r.friction.bearing_torque[:, j]
            out[f"{joint}.friction_loss"] = r.friction.bearing_loss[:, j]
    return out


def joint_columns(r: Results) -> dict[str, np.ndarray]:
    """Every joint's angle (rad, relative to its parent, without the D-H offset) and rate
    (rad/s); empty when the Results carry no joint angles."""
    out = {}
    if r.joint_angle is None:
        return out
    rate = r.joint_rate if r.joint_rate is not None else np.full_like(r.joint_angle, np.nan)
    for j, joint in enumerate(r.mechanism.joint_names):
        out[f"{joint}.angle"] = r.joint_angle[:, j]
        out[f"{joint}.rate"] = rate[:, j]
    return out


def reducer_columns(r: Results) -> dict[str, np.ndarray]:
    """reducers.csv: per reducer its output and input torque (N m), input and output speed
    relative to the housing (rad/s) and the housing reaction torque (N m); empty when the
    mechanism has no reducers (then no reducers.csv is written)."""
    if r.reducer_torque is None or not r.reducer_torque.names:
        return {}
    from ..dynamics.reducers import REDUCER_FIELDS, reducer_table
    rate = r.joint_rate if r.joint_rate is not None else np.full(
        (r.samples, r.mechanism.n_joints), np.nan)
    fr = r.friction
    couple = fr.reducer_couple if fr is not None else None    # friction: lossy reducers
    table = reducer_table(r.mechanism, r.reducer_torque.array, rate, couple)
    out = {}
    for k, name in enumerate(r.reducer_torque.names):
        for key in REDUCER_FIELDS:
            out[f"{name}.{key}"] = table[key][:, k]
        if couple is not None and r.mechanism.friction.reducer_efficiency[k] < 1.0:
            out[f"{name}.loss"] = table["loss"][:, k]     # W, a reducer with an efficiency
    return out


def check_columns(r: Results) -> dict[str, np.ndarray]:
    out = {"kinetic_energy": r.kinetic_energy, "potential_energy": r.potential_energy,
           "power_residual": r.power_residual, "axial_residual": r.axial_residual}
    if r.friction is not None:          # friction: the total loss power (W)
        out["power_loss"] = r.friction.power_loss
    return out


REPORT_MARKER = "report.json"


def is_result_folder(path: Path) -> bool:
    """True when ``path`` holds a summary.json (analysis) or report.json (sizing report)
    with a ``grmtool`` key."""
    for marker in (MARKER, REPORT_MARKER):
        try:
            data = json.loads((path / marker).read_text())
        except (OSError, ValueError):
            continue
        if isinstance(data, dict) and "grmtool" in data:
            return True
    return False


def check_target(target: Path, force: bool = False) -> None:
    """Raise :class:`OutputError` unless ``target`` may be written: it does not exist, is an
    empty folder, or (with ``force``) is a grmtool result folder."""
    target = Path(target)
    if target.exists():
        if not target.is_dir():
            raise OutputError("exists and is not a folder; choose another --out",
                              file=str(target))
        empty = not any(target.iterdir())
        if not empty:
            if not is_result_folder(target):
                raise OutputError("exists and is not a grmtool result folder; it is left as it is:"
                                  " choose another --out", file=str(target))
            if not force:
                raise OutputError("exists; pass --force to replace these results, or choose"
                                  " another --out", file=str(target))


LOCK_NAME = ".grmtool-lock"


def _lock(folder: Path):
    """An exclusive lock file held open for the life of a run (released by the OS on any
    death, SIGKILL included). Returns the open file, or None where locks are unavailable."""
    try:
        import fcntl
    except ImportError:                           # not POSIX: no cleaning of stale folders
        return None
    fh = open(folder / LOCK_NAME, "w")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        return None
    return fh


def _clean_stale(parent: Path, name: str) -> None:
    """Remove ``.{name}.partial-*`` folders of runs that died (their lock is free); refuse
    when another run is writing the same target now. Folders without a lock file are
    never touched."""
    try:
        import fcntl
    except ImportError:
        return
    for stale in parent.glob(f".{name}.partial-*"):
        lock = stale / LOCK_NAME
        if not lock.is_file():
            continue
        try:
            fh = open(lock, "r+")
        except OSError:
            continue
        try:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                raise OutputError(f"another grmtool run is writing these results now ({stale.name});"
                                  " wait for it, or choose another --out",
                                  file=str(parent / name)) from None
            shutil.rmtree(stale, ignore_errors=True)
        finally:
            fh.close()


@contextmanager
def staged_folder(target: Path, force: bool = False):
    """Yield a temporary folder beside ``target``; on success replace ``target`` by it.

    An existing ``target`` is replaced only with ``force`` and only if it is a grmtool
    result folder (or empty); on any error or interruption the temporary folder is
    removed and the old results stay as they were (also when interrupted between the two
    renames of the swap). Temporary folders left by runs that were killed are removed."""
    target = Path(target)
    check_target(target, force=force)
    parent = target.parent if str(target.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        _clean_stale(parent, target.name)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=parent))
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"cannot create the folder ({exc.strerror or exc})",
                          file=str(target)) from None
    lock = _lock(tmp)
    old = None
    try:
        yield tmp
        if lock is not None:
            lock.close()
            lock = None
            (tmp / LOCK_NAME).unlink(missing_ok=True)
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=parent))
            os.rename(target, old / "x")
        os.rename(tmp, target)
    except BaseException:
        if old is not None and (old / "x").exists() and not target.exists():
            os.rename(old / "x", target)          # interrupted mid-swap: old results back
        if old is not None and not (old / "x").exists():
            shutil.rmtree(old, ignore_errors=True)
        if lock is not None:
            lock.close()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


# ---------------------------------------------------------------- reading a folder back
ANALYSIS_TABLES = ("actuators", "gears", "bearings", "checks", "joints")


def _table_file(folder: Path, name: str) -> Path:
    """``<name>.csv``, or ``<name>.parquet`` when the folder was written with --format
    parquet; an :class:`OutputError` when neither exists."""
    for suffix in (".csv", ".parquet"):
        if (folder / f"{name}{suffix}").exists():
            return folder / f"{name}{suffix}"
    raise OutputError(f"has no {name}.csv; it was written by an older grmtool: re-run"
                      " grmtool analyze", file=str(folder))


def _read_table(path: Path, columns: list[str]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(t, {column: values}) of an analysis table (CSV or Parquet) that must hold
    ``columns`` (besides t)."""
    file = str(path)
    try:
        if path.suffix == ".parquet":
            try:
                import pyarrow.parquet as pq
            except ImportError:
                raise OutputError("is a Parquet table: reading it needs pyarrow"
                                  " (pip install pyarrow)", file=file) from None
            table = pq.read_table(path)
            header = list(table.column_names)
            data = np.column_stack([table.column(c).to_numpy().astype(float) for c in header]) \
                if header else np.zeros((0, 0))
        else:
            with open(path, encoding="utf-8") as f:
                header = f.readline().strip().split(",")
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except OSError as exc:
        raise OutputError(f"cannot read the file ({exc.strerror or exc})", file=file) from None
    except ValueError as exc:
        raise OutputError(f"not a grmtool analysis table ({exc})", file=file) from None
    if not header or header[0] != "t":
        raise OutputError("not a grmtool analysis table: the first column must be t", file=file)
    missing = [c for c in columns if c not in header]
    if missing:
        raise OutputError(f"has no column {missing[0]!r}: was it written for another mechanism?"
                          " Re-run grmtool analyze with this mechanism file", file=file,
                          key=missing[0])
    if data.ndim != 2 or data.shape[1] != len(header):
        raise OutputError(f"rows have {data.shape[-1]} values for {len(header)} columns",
                          file=file)
    if not np.all(np.isfinite(data)):
        row = int(np.nonzero(~np.all(np.isfinite(data), axis=1))[0][0])
        raise OutputError("contains NaN or infinity", file=file, line=row + 2)
    index = {name: k for k, name in enumerate(header)}
    return data[:, 0], {c: data[:, index[c]] for c in columns}


def read_analysis(folder: Path, mech) -> Results:
    """Read an analysis folder written by ``grmtool analyze`` (CSV or Parquet tables) back
    into :class:`~grmtool.analysis.results.Results` for ``mech`` (the mechanism it was computed
    for; CSV holds 10 significant digits). Raises :class:`OutputError` naming the file and
    column when the folder does not fit the mechanism."""
    from ..analysis.results import Named
    folder = Path(folder)
    if not folder.is_dir():
        raise OutputError("is not a folder; --results takes a folder written by grmtool"
                          " analyze", file=str(folder))
    try:
        summary_data = json.loads((folder / MARKER).read_text())
    except (OSError, ValueError):
        summary_data = None
    if not isinstance(summary_data, dict) or "grmtool" not in summary_data:
        raise OutputError("is not a grmtool analysis folder (no summary.json with a grmtool"
                          " key)", file=str(folder))
    written = summary_data.get("tables")
    if isinstance(written, dict) and written.get("complete") is False:
        raise OutputError("was written with --tables, --every, --precision single or"
                          " --summary-only; sizing needs every table at every sample in full"
                          " precision: re-run grmtool analyze without them", file=str(folder))
    files = {name: _table_file(folder, name) for name in ANALYSIS_TABLES}
    acts, pairs, joints = mech.actuator_names, mech.gears.names, mech.joint_names
    cols = {
        "actuators": [f"{a}.{q}" for a in acts for q in ("torque", "speed", "power")],
        "gears": [f"{g}.{q}" for g in pairs for q in ("tangential", "radial", "axial")],
        "bearings": [f"{j}.{q}" for j in joints for q in ("fx", "fy", "fz", "mx", "my")],
        "checks": ["kinetic_energy", "potential_energy", "power_residual", "axial_residual"],
        "joints": [f"{j}.{q}" for j in joints for q in ("angle", "rate")],
    }
    t = None
    tables = {}
    for name, columns in cols.items():
        tt, table = _read_table(files[name], columns)
        if t is None:
            t = tt
        elif tt.shape != t.shape or np.any(tt != t):
            raise OutputError(f"its t column differs from {files['actuators'].name}'s",
                              file=str(files[name]), key="t")
        tables[name] = table
    N = t.shape[0]
    J = len(joints)

    def stack(name, keys, shape):
        table = tables[name]
        return np.array([table[k] for k in keys]).reshape(len(keys), N).T.reshape(shape)

    def named(names, what, q, table, unit):
        return Named(names, stack(table, [f"{n}.{q}" for n in names], (N, len(names))), unit, what)

    c = tables["checks"]
    return Results(
        mechanism=mech, t=t, method=str(summary_data.get("method", "two-step")),
        motor_torque=named(acts, "actuator", "torque", "actuators", "N m"),
        motor_speed=named(acts, "actuator", "speed", "actuators", "rad/s"),
        motor_power=named(acts, "actuator", "power", "actuators", "W"),
        tangential=named(pairs, "gear pair", "tangential", "gears", "N"),
        radial=named(pairs, "gear pair", "radial", "gears", "N"),
        axial=named(pairs, "gear pair", "axial", "gears", "N"),
        joint_force=stack("bearings", [f"{j}.{q}" for j in joints for q in ("fx", "fy", "fz")],
                          (N, J, 3)),
        joint_moment=stack("bearings", [f"{j}.{q}" for j in joints for q in ("mx", "my")],
                           (N, J, 2)),
        kinetic_energy=c["kinetic_energy"], potential_energy=c["potential_energy"],
        power_residual=c["power_residual"], axial_residual=c["axial_residual"],
        joint_angle=stack("joints", [f"{j}.angle" for j in joints], (N, J)),
        joint_rate=stack("joints", [f"{j}.rate" for j in joints], (N, J)),
        rates_derived=bool(summary_data.get("rates_derived", False)),
        reducer_torque=_read_reducers(folder, mech, t))


def _read_reducers(folder: Path, mech, t: np.ndarray):
    """The reducers' output torques from reducers.csv (None without reducers)."""
    from ..analysis.results import Named
    names = mech.reducers.names
    if not names:
        return None
    path = _table_file(folder, "reducers")
    tt, table = _read_table(path, [f"{n}.output_torque" for n in names])
    if tt.shape != t.shape or np.any(tt != t):
        raise OutputError("its t column differs from actuators.csv's", file=str(path), key="t")
    return Named(names, np.column_stack([table[f"{n}.output_torque"] for n in names]), "N m",
                 "reducer")
