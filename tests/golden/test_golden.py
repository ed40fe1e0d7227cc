"""The outputs of every shipped mechanism are unchanged: byte for byte, against
``tests/golden/golden.json`` (made by ``tests/golden/make_golden.py``, whose docstring says
exactly what is run and fingerprinted).

Left out of the comparison, because they change from run to run or machine to machine and
not with the physics: the timings in summary.json (seconds), the absolute trajectory path
and the grmtool version in its ``fingerprint``; sweep.json's paths and its hash of the
sweep file (which holds paths); the sweep's ``seconds`` column (a variant's run time); the random name suffixes of the sweep's part files; the
temporary folder's name (replaced by ``<work>``); plots (PNG/HTML: library versions,
fonts). Everything else is compared exactly. A refactor that legitimately reorders
floating-point operations fails this test; the message then names each changed file and
column with the relative change of its largest value, so it can be judged (about 1e-15:
reordering) before the golden file is rewritten, saying where, in the commit message.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import make_golden  # noqa: E402

pytestmark = pytest.mark.slow


def _differences(old, new, where: str = "") -> list[str]:
    if isinstance(old, dict) and isinstance(new, dict):
        if "sha256" in old and old.get("sha256") == new.get("sha256"):
            return []
        out = []
        for key in sorted(set(old) | set(new)):
            if key not in new:
                out.append(f"{where}/{key}: missing now")
            elif key not in old:
                out.append(f"{where}/{key}: new")
            else:
                out += _differences(old[key], new[key], f"{where}/{key}")
        return out
    if old == new:
        return []
    if isinstance(old, float) and isinstance(new, float) and old:
        return [f"{where}: {old!r} -> {new!r} (relative {abs(new - old) / abs(old):.2e})"]
    return [f"{where}: {old!r} -> {new!r}"]


def test_golden_outputs_unchanged(tmp_path):
    golden = json.loads(make_golden.GOLDEN.read_text())
    now = make_golden.compute(tmp_path)
    diffs = _differences(golden, now)
    assert not diffs, ("outputs changed against tests/golden/golden.json:\n  "
                       + "\n  ".join(diffs[:60]) + ("\n  ..." if len(diffs) > 60 else ""))


def test_golden_covers_every_shipped_mechanism():
    golden = json.loads(make_golden.GOLDEN.read_text())
    shipped = {p.stem for p in (make_golden.ROOT / "mechanisms").glob("*.yaml")
               if not p.stem.endswith("-sweep")}
    assert set(golden["mechanisms"]) == shipped
    for name, entry in golden["mechanisms"].items():
        assert entry["graph"]["exit"] == 0 and entry["analyze"]["exit"] == 0, name
        assert "summary.json" in entry["analyze"]["files"], name
        if name.endswith("-sized"):
            assert "report.json" in entry["report"]["files"], name
    assert golden["sweep"]["exit"] == 0 and "results.csv" in golden["sweep"]["files"]


def test_fingerprint_sees_a_last_digit_change():
    """The comparison can fail: one changed digit in one cell changes the column's hash
    and its file's, and the JSON rounding says the change is small."""
    a = b"t,x\n0,1.000000001\n1,2\n"
    b = b"t,x\n0,1.000000002\n1,2\n"
    fa, fb = make_golden.fingerprint_csv(a), make_golden.fingerprint_csv(b)
    assert fa["columns"]["t"] == fb["columns"]["t"]
    assert fa["columns"]["x"]["sha"] != fb["columns"]["x"]["sha"]
    diffs = _differences(fa, fb)
    assert diffs and all("/columns/x" in d or d.startswith("/sha256") for d in diffs)
    ja = make_golden.fingerprint_json(b'{"v": 1.0, "timings": {"s": 1}}', "summary.json")
    jb = make_golden.fingerprint_json(b'{"v": 1.0000000000000002, "timings": {"s": 2}}',
                                      "summary.json")
    assert ja["sha256"] != jb["sha256"] and "timings" not in ja["keys"]
    assert ja["keys"]["v"]["r12"] == jb["keys"]["v"]["r12"]
