"""docs/tutorial.md cannot rot: its YAML is the shipped mechanism files, its commands run
(in a temporary folder, through the console entry point) with the exit codes it states,
and the output it shows is what they print.

The tutorial's conventions, read here:
- ``<!-- file: NAME -->`` before a ```yaml block: the block is appended to NAME in the
  tutorial's working folder (``wrist/``);
- ```bash blocks: one command a line (``grmtool …``, ``mkdir``, ``cd``), run in order;
  ``<!-- exit: A, B -->`` before a block gives each line's exit code (default 0);
- a ```text block right after a bash block: each of its lines is in what the block's
  commands printed (an excerpt; tables at a terminal width of ``COLUMNS``).
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow      # runs every command of the tutorial, plots included

ROOT = Path(__file__).resolve().parents[2]
TUTORIAL = ROOT / "docs" / "tutorial.md"
SHIPPED = {"wrist.yaml": ROOT / "mechanisms" / "tutorial-wrist.yaml",
           "wrist-sized.yaml": ROOT / "mechanisms" / "tutorial-wrist-sized.yaml"}
WORKDIR = "wrist"           # the tutorial's folder: its files are written there
COLUMNS = "150"             # the terminal width the shown tables were printed at

FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n", re.S | re.M)
MARK = re.compile(r"<!--\s*(file|exit):\s*(.*?)\s*-->\s*\Z", re.S)


@dataclass
class Block:
    lang: str
    body: str
    mark: tuple[str, str] | None = None
    shown: str | None = None          # the text block that follows a bash block


@dataclass
class Tutorial:
    blocks: list[Block] = field(default_factory=list)

    def files(self) -> dict[str, str]:
        out: dict[str, str] = {}
        for b in self.blocks:
            if b.lang == "yaml" and b.mark and b.mark[0] == "file":
                out[b.mark[1]] = out.get(b.mark[1], "") + b.body
        return out

    def commands(self) -> list[Block]:
        return [b for b in self.blocks if b.lang == "bash"]


def parse(text: str) -> Tutorial:
    t = Tutorial()
    pos = 0
    for m in FENCE.finditer(text):
        before = text[pos:m.start()]
        mark = MARK.search(before.rstrip())
        b = Block(m.group(1), m.group(2), (mark.group(1), mark.group(2)) if mark else None)
        if (b.lang == "text" and t.blocks and t.blocks[-1].lang == "bash"
                and t.blocks[-1].shown is None and not before.strip()):
            t.blocks[-1].shown = b.body
        t.blocks.append(b)
        pos = m.end()
    return t


TUT = parse(TUTORIAL.read_text(encoding="utf-8"))


def test_the_tutorial_is_parsed():
    """The parser sees what the tutorial is made of (else the tests below test nothing)."""
    assert set(TUT.files()) == set(SHIPPED)
    lines = [l for b in TUT.commands() for l in b.body.splitlines() if l.strip()]
    verbs = {shlex.split(l)[1] for l in lines if l.startswith("grmtool ")}
    assert {"graph", "view", "trajectory", "analyze", "report"} <= verbs
    assert sum(b.shown is not None for b in TUT.commands()) >= 6
    codes = [c for b in TUT.commands() if b.mark and b.mark[0] == "exit"
             for c in b.mark[1].split(",")]
    assert {"1", "3"} <= {c.strip() for c in codes}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_the_yaml_shown_is_the_shipped_file(name):
    assert TUT.files()[name] == SHIPPED[name].read_text(encoding="utf-8"), (
        f"docs/tutorial.md builds another {name} than {SHIPPED[name].relative_to(ROOT)}")


def test_the_sized_file_adds_sizing_data_only():
    """wrist-sized.yaml is wrist.yaml plus sizing keys: the same dynamics."""
    from grmtool.model.compile import compile_mechanism
    from grmtool.schema import load_spec
    import numpy as np
    a = compile_mechanism(*load_spec(SHIPPED["wrist.yaml"]), str(SHIPPED["wrist.yaml"]))
    b = compile_mechanism(*load_spec(SHIPPED["wrist-sized.yaml"]),
                          str(SHIPPED["wrist-sized.yaml"]))
    assert np.array_equal(a.A, b.A)


def test_links_stay_inside_the_repository():
    text = TUTORIAL.read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    assert targets
    for target in targets:
        assert "://" not in target, target
        path = (TUTORIAL.parent / target).resolve()
        assert path.is_relative_to(ROOT), target
        assert path.exists(), target
    assert (ROOT / "docs" / "tutorial-wrist.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _grmtool(args: list[str], cwd: Path, cache: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), COLUMNS=COLUMNS, GRMTOOL_CACHE_DIR=cache,
               NO_COLOR="1")
    env.pop("FORCE_COLOR", None)
    return subprocess.run([sys.executable, "-c", "from grmtool.cli.app import main; main()",
                           *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=540)


def test_the_tutorial_runs(tmp_path):
    """Every command of the tutorial, in order, in an empty folder: its exit code as
    stated, its shown output printed, nothing on stderr but what the tutorial expects."""
    cache = os.environ.get("GRMTOOL_CACHE_DIR") or str(tmp_path / "cache")
    cwd = tmp_path
    for block in TUT.blocks:
        if block.lang == "yaml" and block.mark and block.mark[0] == "file":
            target = tmp_path / WORKDIR / block.mark[1]
            with target.open("a", encoding="utf-8") as f:
                f.write(block.body)
            continue
        if block.lang != "bash":
            continue
        lines = [l for l in block.body.splitlines() if l.strip()]
        codes = ([int(c) for c in block.mark[1].split(",")]
                 if block.mark and block.mark[0] == "exit" else [0] * len(lines))
        assert len(codes) == len(lines), block.body
        printed = ""
        for line, code in zip(lines, codes):
            argv = shlex.split(line)
            if argv[0] == "mkdir":
                (cwd / argv[1]).mkdir()
                continue
            if argv[0] == "cd":
                cwd = cwd / argv[1]
                continue
            assert argv[0] == "grmtool", f"the tutorial may only run grmtool, mkdir, cd: {line}"
            r = _grmtool(argv[1:], cwd, cache)
            assert "Traceback" not in r.stderr, r.stderr
            assert r.returncode == code, (line, r.returncode, r.stdout[-3000:], r.stderr)
            printed += r.stdout + r.stderr
        for want in (block.shown or "").splitlines():
            if want.strip():
                assert want.strip() in printed, (block.body, want, printed[-4000:])
    assert (tmp_path / WORKDIR / "wrist-frames.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / WORKDIR / "report" / "report.json").exists()


def test_the_mistake_the_tutorial_names(tmp_path):
    """Step 6: gB's contact point on gA's side makes A singular; the message names the pairs
    and the usual cause, as the tutorial says."""
    text = SHIPPED["wrist.yaml"].read_text(encoding="utf-8")
    assert text.count("contact: [0, 0.024, 0.018]") == 1
    (tmp_path / "wrong.yaml").write_text(text.replace("contact: [0, 0.024, 0.018]",
                                                      "contact: [0, -0.024, 0.018]"))
    cache = os.environ.get("GRMTOOL_CACHE_DIR") or str(tmp_path / "cache")
    r = _grmtool(["graph", "wrong.yaml"], tmp_path, cache)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "structure matrix is singular" in r.stderr
    assert "gear pairs gAo, gBo are dependent" in r.stderr
    assert "contact point on the wrong side" in r.stderr


def test_docs_point_to_nothing_outside_the_repository():
    """No page of docs/ (nor the README) links to or names a file outside the repository."""
    pages = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
    for page in pages:
        text = page.read_text(encoding="utf-8")
        assert not re.search(r"(?<![\w.])(\.\./)+shared|/work/|`shared/", text), page.name
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
            if "://" in target:
                continue
            path = (page.parent / target).resolve()
            assert path.is_relative_to(ROOT) and path.exists(), (page.name, target)


def test_report_status_column_is_never_cut_on_a_narrow_terminal():
    """At 80 columns (a plain terminal) the tutorial's first report showed `incom…`: the
    status column keeps its whole word however narrow the terminal."""
    from rich.console import Console
    from grmtool.cli.report_render import report_tables
    data = {"warnings": [], "status": "pass", "incomplete": [], "summary": {"failing": []}}
    rows = [["MA", "0.2561", "0.1668", "1.963", "18.75", "0.3526", "incomplete"],
            ["MB", "0.2581", "0.1677", "5.89", "56.25", "1.065", "pass"]]
    table = {"key": "motors", "title": "motors (value / limit)", "notes": [], "rows": rows,
             "columns": ["actuator", "peak torque [N m]", "RMS torque [N m]",
                         "peak speed [rad/s]", "peak speed [rpm]", "peak power [W]", "status"]}
    import grmtool.sizing.report_text as rep
    real = rep.tables
    try:
        rep.tables = lambda d: [table]
        for width in (60, 80):
            con = Console(width=width, record=True)
            report_tables(data, con)
            text = con.export_text()
            rows = [l for l in text.splitlines() if l.startswith("│ M")]
            assert rows[0].endswith(" incomplete │") and rows[1].endswith(" pass │"), text
    finally:
        rep.tables = real
