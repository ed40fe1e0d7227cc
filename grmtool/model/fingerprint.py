"""Fingerprints of an analysis' inputs, so that a result folder is never reused for a
mechanism or trajectory it was not computed from (docs/formats.md, summary.json
``fingerprint``).

- mechanism: SHA-256 of the validated spec (every key after the schema's defaults and
  conversions) serialised canonically — sorted keys, every number as a float — so that
  formatting, comments, key order, ``2`` vs ``2.0`` and the free-text ``description`` do
  not matter, and any number, name or choice does;
- trajectory: SHA-256 of the file's bytes;
- the grmtool version that wrote the folder.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..errors import OutputError

#: Free text that changes no result.
IGNORED_KEYS = ("description",)
#: Keys added after fingerprints were first written: left out when absent, so that the
#: fingerprint of a file without them stays what it was.
OPTIONAL_KEYS = ("reducers",)


def _canonical(x):
    if isinstance(x, dict):
        return {str(k): _canonical(v) for k, v in sorted(x.items(), key=lambda kv: str(kv[0]))}
    if isinstance(x, (list, tuple)):
        return [_canonical(v) for v in x]
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, (int, float)):
        return float(x)
    return str(x)


def _drop_unset_friction(data: dict) -> None:
    """Leave out the friction keys (added later to the format) while they hold their
    defaults, so that a file without friction keeps the fingerprint it always had."""
    if data.get("friction_speed_scale") == 0.01:
        data.pop("friction_speed_scale")
    for g in (data.get("gears") or {}).values():
        for k in ("friction", "efficiency"):
            if g.get(k, 0) is None:
                g.pop(k)
    for j in (data.get("joints") or {}).values():
        b = j.get("bearing")
        if isinstance(b, dict) and b.get("friction", 0) is None:
            b.pop("friction")
    for a in (data.get("actuators") or {}).values():
        if a.get("friction", 0) is None:
            a.pop("friction")
    for r in (data.get("reducers") or {}).values():
        if r.get("efficiency", 0) is None:
            r.pop("efficiency")


def mechanism_fingerprint(spec) -> str:
    """``sha256:<hex>`` of a validated :class:`~grmtool.schema.mechanism.MechanismSpec`."""
    data = spec.model_dump(mode="json")
    for k in IGNORED_KEYS:
        data.pop(k, None)
    for k in OPTIONAL_KEYS:
        if data.get(k) is None:
            data.pop(k, None)
    _drop_unset_friction(data)
    text = json.dumps(_canonical(data), sort_keys=True, separators=(",", ":"), allow_nan=True)
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def file_fingerprint(path: Path) -> str:
    """``sha256:<hex>`` of a file's bytes (read in blocks)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return "sha256:" + h.hexdigest()


def file_fingerprint_or_none(path: Path) -> str | None:
    """:func:`file_fingerprint`, or None when the file cannot be read (the trajectory
    reader says what is wrong)."""
    try:
        return file_fingerprint(path)
    except OSError:
        return None


def analysis_fingerprint(mechanism: str, trajectory: Path, content=None) -> dict:
    """The ``fingerprint`` entry of summary.json for an analysis of ``trajectory`` with the
    mechanism whose :func:`mechanism_fingerprint` is ``mechanism`` (``Mechanism.fingerprint``).
    ``content``: the trajectory file's fingerprint if already taken (a future of
    :func:`file_fingerprint_or_none`, or its value)."""
    from .. import __version__
    if content is None:
        content = file_fingerprint_or_none(trajectory)
    elif hasattr(content, "result"):
        content = content.result()
    return {"mechanism": mechanism,
            "trajectory": content,
            "trajectory_file": str(Path(trajectory).resolve()),
            "grmtool": __version__}


def check_fresh(folder: Path, summary: dict, mechanism: str, mechanism_file: str) -> list[str]:
    """Refuse (:class:`OutputError`, exit 2) an analysis folder whose recorded mechanism
    (``mechanism``: the current one's fingerprint, ``Mechanism.fingerprint``),
    or whose trajectory file, differs from the current ones; return the warnings of what
    cannot be checked (a folder without fingerprint, a trajectory file that is gone, an
    other grmtool version)."""
    from .. import __version__
    summary_file = str(Path(folder) / "summary.json")
    fp = summary.get("fingerprint")
    if not isinstance(fp, dict):
        return [f"{summary_file} records no fingerprint of its inputs (written by an older"
                " grmtool): whether it was computed from this mechanism is not checked"]
    if fp.get("mechanism") != mechanism:
        raise OutputError(f"differs from the mechanism the analysis in {folder} was computed"
                          f" from (a number or name is not what {summary_file} records): re-run"
                          " grmtool analyze, or give the trajectory instead of --results",
                          file=mechanism_file)
    warnings = []
    traj = fp.get("trajectory_file")
    if traj and Path(traj).is_file():
        if file_fingerprint(Path(traj)) != fp.get("trajectory"):
            raise OutputError(f"has changed since the analysis in {folder} was computed from it"
                              f" ({summary_file} records another content): re-run grmtool"
                              " analyze, or give the trajectory instead of --results",
                              file=traj)
    else:
        warnings.append(f"the trajectory {traj or '(unknown)'} the analysis in {folder} was"
                        " computed from is gone: whether it changed is not checked")
    if fp.get("grmtool") != __version__:
        warnings.append(f"the analysis in {folder} was written by grmtool {fp.get('grmtool')},"
                        f" this is {__version__}")
    return warnings
