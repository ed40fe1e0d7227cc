"""Golden outputs of every shipped mechanism: run the commands, fingerprint what they write.

``python tests/golden/make_golden.py`` (from the repository root, with ``PYTHONPATH=.``)
rewrites ``tests/golden/golden.json``; ``tests/golden/test_golden.py`` recomputes the
fingerprints and compares them. Run it again only when an output is meant to change, and
say in the commit message which and why.

What is run, for every ``mechanisms/*.yaml`` (a sweep file excepted) with its shipped
trajectory (``<stem>-*.csv``; the ``-sized`` variants share their base's; the tutorial
wrist has none shipped, so ``grmtool trajectory`` makes one and its bytes are
fingerprinted too):

* ``graph --json`` (stdout);
* ``analyze --no-plots --engine numpy``: every table, the spectra, rainflow, summary.json;
* ``report --no-plots --engine numpy`` for the sized ones (``*-sized.yaml``): report.json,
  report.md, the tables and summary.json it writes, and the exit code;
* a small sweep: ``mechanisms/paper-3dof-sweep.yaml`` cut to 2 x 2 variants, ``--workers 0
  --engine numpy --format csv --no-plot``.

The numpy reference engine is used so that the result does not depend on which kernel is
in the cache (the compiled kernels are checked against it elsewhere). Plots (PNG, HTML)
are left out: their bytes carry library versions and font rendering.

A fingerprint is compact (no copies of outputs in git):

* every file: the SHA-256 of its bytes (JSON: of its canonical form with the excluded
  keys removed);
* a CSV: its row count, and per column a short SHA-256 of the column's text and the
  largest absolute value (so a change can be located and its size judged: a legitimately
  reordered floating-point operation changes a ``max_abs`` in the 15th or 16th digit);
* a JSON: per top-level key a short SHA-256 of its canonical form, and one of it with every
  number rounded to 12 significant digits (equal ``r12`` and different ``sha``: the change
  is below 1e-12 relative).

Excluded, because they change from run to run or machine to machine, not with the physics:
``summary.json`` ``timings`` (seconds), ``fingerprint.trajectory_file`` (an absolute path)
and ``fingerprint.grmtool`` (the version); ``sweep.json`` ``fingerprint``, ``mechanism``,
``trajectories``, ``sweep_file`` (the cut sweep file lives in a temporary folder, so these
are paths or hashes of paths); the ``seconds`` column of the sweep's tables and the
``seconds`` of every variant in best.json (each variant's run time; a table without that
column is hashed as re-written by ``csv.writer``); the sweep's part files' random name suffixes (a part is
named by its index); the temporary folder's name wherever it appears in a file (the made
trajectory's path in the tutorial wrist's summary.json and report.md) reads ``<work>``.
A table ``report`` writes that is byte-identical to ``analyze``'s is stored by its SHA-256
alone (``same_as``).
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).resolve().parent / "golden.json"

# keys removed before fingerprinting, per file name: paths into the dict
EXCLUDED = {
    "summary.json": [("timings",), ("fingerprint", "trajectory_file"), ("fingerprint", "grmtool")],
    "sweep.json": [("fingerprint",), ("mechanism",), ("trajectories",), ("sweep_file",)],
    "best.json": [("best", "*", "seconds")],
}
# columns removed from the sweep's tables before fingerprinting: a variant's run time
SWEEP_EXCLUDED_COLUMNS = ("seconds",)
SWEEP_CUT = {"num: 15": "num: 2", "num: 8": "num: 2", "best: 8": "best: 2"}
TUTORIAL_TRAJECTORY = ["--end", "60,90", "--duration", "1"]


def _sha(data: bytes, n: int | None = None) -> str:
    h = hashlib.sha256(data).hexdigest()
    return h[:n] if n else h


def _canonical(obj) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True).encode()


def _rounded(obj, digits: int = 12):
    if isinstance(obj, float):
        return obj if not math.isfinite(obj) or obj == 0 else float(f"{obj:.{digits - 1}e}")
    if isinstance(obj, dict):
        return {k: _rounded(v, digits) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_rounded(v, digits) for v in obj]
    return obj


def _drop_path(node, path: tuple) -> None:
    if len(path) == 1:
        if isinstance(node, dict):
            node.pop(path[0], None)
        return
    key, rest = path[0], path[1:]
    if key == "*":
        children = node if isinstance(node, list) else (
            node.values() if isinstance(node, dict) else [])
        for child in children:
            _drop_path(child, rest)
    elif isinstance(node, dict) and key in node:
        _drop_path(node[key], rest)


def _drop(obj: dict, name: str) -> dict:
    for path in EXCLUDED.get(name, []):
        _drop_path(obj, path)
    return obj


def fingerprint_json(data: bytes, name: str) -> dict:
    obj = _drop(json.loads(data), name)
    keys = obj.items() if isinstance(obj, dict) else [("", obj)]
    return {"sha256": _sha(_canonical(obj)),
            "keys": {k: {"sha": _sha(_canonical(v), 16), "r12": _sha(_canonical(_rounded(v)), 16)}
                     for k, v in keys}}


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def fingerprint_csv(data: bytes, drop_columns: tuple[str, ...] = ()) -> dict:
    rows = list(csv.reader(io.StringIO(data.decode())))
    if drop_columns and rows and any(c in rows[0] for c in drop_columns):
        keep = [j for j, c in enumerate(rows[0]) if c not in drop_columns]
        rows = [[r[j] for j in keep if j < len(r)] for r in rows]
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows(rows)
        data = buf.getvalue().encode()
    header, body = rows[0], rows[1:]
    columns = {}
    for j, name in enumerate(header):
        cells = [r[j] if j < len(r) else "" for r in body]
        values = [v for v in map(_number, cells) if v is not None]
        entry = {"sha": _sha("\n".join(cells).encode(), 16)}
        if values and len(values) == len(cells):
            finite = [abs(v) for v in values if math.isfinite(v)]
            entry["max_abs"] = max(finite) if finite else None
        columns[name] = entry
    return {"sha256": _sha(data), "rows": len(body), "columns": columns}


def fingerprint_file(path: Path, work: Path | None = None,
                     drop_columns: tuple[str, ...] = ()) -> dict:
    data = path.read_bytes()
    if work is not None:  # the temporary folder's name (in a made trajectory's path)
        data = data.replace(str(work).encode(), b"<work>")
    if path.suffix == ".json":
        return fingerprint_json(data, path.name)
    if path.suffix == ".csv":
        return fingerprint_csv(data, drop_columns)
    return {"sha256": _sha(data)}


def fingerprint_folder(folder: Path, work: Path | None = None,
                       drop_columns: tuple[str, ...] = ()) -> dict:
    out = {}
    for path in sorted(folder.rglob("*")):
        if not path.is_file() or path.suffix in (".png", ".html"):
            continue
        rel = path.relative_to(folder).as_posix()
        rel = re.sub(r"^(parts/part-\d+)-[0-9a-f]+", r"\1", rel)  # random suffix of a part
        out[rel] = fingerprint_file(path, work, drop_columns)
    return out


def _run(args: list[str]) -> tuple[int, str]:
    from typer.testing import CliRunner

    from grmtool.cli.app import app
    res = CliRunner().invoke(app, args, catch_exceptions=False)
    return res.exit_code, res.stdout


def cases() -> list[tuple[str, str | None]]:
    """(mechanism file, trajectory file or None: made by ``grmtool trajectory``)."""
    out = []
    for yaml in sorted((ROOT / "mechanisms").glob("*.yaml")):
        if yaml.stem.endswith("-sweep"):
            continue
        base = yaml.stem.removesuffix("-sized")
        trajs = sorted((ROOT / "mechanisms").glob(f"{base}-*.csv"))
        out.append((f"mechanisms/{yaml.name}", f"mechanisms/{trajs[0].name}" if trajs else None))
    return out


def compute(work: Path) -> dict:
    """Every fingerprint, running the commands with outputs under ``work``."""
    old = os.getcwd()
    os.chdir(ROOT)  # the inputs are named relative to the repository, as the outputs record
    try:
        golden: dict = {"mechanisms": {}, "sweep": {}}
        for mech, traj in cases():
            name = Path(mech).stem
            entry: dict = {}
            code, stdout = _run(["graph", mech, "--json"])
            entry["graph"] = {"exit": code, **fingerprint_json(stdout.encode(), "graph.json")}
            if traj is None:
                traj_path = work / f"{name}-trajectory.csv"
                code, _ = _run(["trajectory", mech, *TUTORIAL_TRAJECTORY, "--out", str(traj_path)])
                entry["trajectory"] = {"exit": code, "args": TUTORIAL_TRAJECTORY,
                                       **fingerprint_file(traj_path)}
                traj = str(traj_path)
            out = work / f"{name}-analyze"
            code, _ = _run(["analyze", mech, traj, "--out", str(out), "--no-plots",
                            "--engine", "numpy"])
            entry["analyze"] = {"exit": code, "files": fingerprint_folder(out, work)}
            if name.endswith("-sized"):
                out = work / f"{name}-report"
                code, _ = _run(["report", mech, traj, "--out", str(out), "--no-plots",
                                "--engine", "numpy"])
                files = fingerprint_folder(out, work)
                for key, fp in files.items():  # the tables it shares with analyze: by name
                    if entry["analyze"]["files"].get(key, {}).get("sha256") == fp["sha256"]:
                        files[key] = {"sha256": fp["sha256"], "same_as": "analyze"}
                entry["report"] = {"exit": code, "files": files}
            golden["mechanisms"][name] = entry
        text = (ROOT / "mechanisms" / "paper-3dof-sweep.yaml").read_text()
        for a, b in SWEEP_CUT.items():
            text = text.replace(a, b)
        text = text.replace("mechanism: paper-3dof.yaml",
                            f"mechanism: {ROOT / 'mechanisms' / 'paper-3dof.yaml'}")
        text = text.replace("[paper-3dof-reach.csv]",
                            f"[{ROOT / 'mechanisms' / 'paper-3dof-reach.csv'}]")
        sweep_file = work / "sweep.yaml"
        sweep_file.write_text(text)
        out = work / "sweep-out"
        code, _ = _run(["sweep", str(sweep_file), "--out", str(out), "--workers", "0",
                        "--engine", "numpy", "--format", "csv", "--no-plot"])
        golden["sweep"] = {"exit": code, "cut": SWEEP_CUT, "files": fingerprint_folder(
            out, work, SWEEP_EXCLUDED_COLUMNS)}
        return golden
    finally:
        os.chdir(old)


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="grmtool-golden-") as tmp:
        golden = compute(Path(tmp))
    GOLDEN.write_text(json.dumps(golden, indent=1, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN.relative_to(ROOT)} ({GOLDEN.stat().st_size} bytes)")


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
