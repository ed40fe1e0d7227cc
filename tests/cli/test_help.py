"""Every command and option is documented: in `--help`, and in docs/cli.md."""
from __future__ import annotations

import re

import pytest
import typer
from typer.core import TyperOption  # typer 0.29 vendors click: not click.Option

from cli_helpers import ROOT, ok, run
from grmtool.cli.app import app

COMMANDS = ["graph", "schema", "analyze", "trajectory", "sweep", "report", "simulate", "export",
            "import", "view", "cache"]
# the options each command documents (besides --help)
OPTIONS = {
    "graph": ["--json", "--png"],
    "schema": [],
    "analyze": ["--out", "--method", "--verify", "--no-plots", "--angle-unit", "--space",
                "--force", "--format", "--profile", "--engine", "--tables", "--every",
                "--precision", "--summary-only", "--no-spectra", "--threads", "--no-friction"],
    "trajectory": ["--out", "--end", "--start", "--duration", "--rate", "--profile",
                   "--angle-unit", "--via", "--motion", "--dwell", "--return", "--repeat",
                   "--max-speed", "--max-accel"],
    "report": ["--results", "--out", "--no-plots", "--angle-unit", "--space", "--force",
               "--engine", "--no-friction"],
    "cache": [],
    "sweep": ["--out", "--scheduler", "--workers", "--batch-size", "--format", "--resume",
              "--force", "--x", "--y", "--objective", "--maximize", "--top", "--no-plot",
              "--engine", "--max-variants", "--no-friction"],
    "simulate": ["--out", "--torques", "--track", "--kp", "--kd", "--no-limits", "--start",
                 "--start-rates", "--angle-unit", "--method", "--rtol", "--atol", "--force"],
    "export": ["--format", "--out"],
    "import": [],
    "view": ["--out", "--png", "--angle-unit", "--space", "--frames"],
}
DOCS = ROOT / "docs" / "cli.md"


def _flat(text: str) -> str:
    """Help output without the box drawing and with the wrapping undone."""
    return " ".join(re.sub(r"[│╭╮╰╯─]", " ", text).split())


def _command(name: str):
    return typer.main.get_command(app).commands[name]


def test_root_help_lists_commands():
    r = ok("--help")
    out = _flat(r.stdout)
    for name in COMMANDS:
        assert re.search(rf"\b{name}\b", out), name
        first = _command(name).help.strip().split("\n")[0]
        assert first.split()[0] in out          # with its one-line description
    assert "--debug" in out


def test_no_args_shows_help():
    r = run()
    assert "Usage" in r.stdout + r.stderr
    for name in COMMANDS:
        assert name in r.stdout + r.stderr


def test_commands_are_the_documented_ones():
    assert sorted(typer.main.get_command(app).commands) == sorted(COMMANDS)


@pytest.mark.parametrize("name", COMMANDS)
def test_command_help(name):
    cmd = _command(name)
    assert cmd.help and len(cmd.help.split()) >= 5, name
    r = ok(name, "--help")
    out = _flat(r.stdout)
    assert f"Usage: grmtool {name}" in out
    assert " ".join(cmd.help.split()) in out     # the docstring, shown whole
    options = [p for p in cmd.params if isinstance(p, TyperOption) and p.name != "help"]
    documented = sorted(o for p in options for o in p.opts)
    assert documented == sorted(OPTIONS[name])
    for p in cmd.params:
        if p.name == "help":
            continue
        assert getattr(p, "help", None), f"{name}: {p.name} has no help text"
        for opt in getattr(p, "opts", []) if isinstance(p, TyperOption) else []:
            assert opt in out, f"{name}: {opt} missing from --help"
        # the help text is shown whole (nothing eaten as rich markup, e.g. "[s]")
        assert " ".join(p.help.split()) in out, f"{name}: help of {p.name} mangled"


def test_docs_cli_md_mentions_every_command():
    assert DOCS.exists(), f"{DOCS} is missing"
    text = DOCS.read_text(encoding="utf-8")
    for name in COMMANDS:
        assert re.search(rf"\bgrmtool {name}\b", text) or re.search(rf"`{name}`|#+ .*\b{name}\b",
                                                                      text), name


def test_version():
    import grmtool
    r = ok("--version")
    assert r.stdout == f"grmtool {grmtool.__version__}\n"
    assert "--version" in _flat(ok("--help").stdout)


@pytest.mark.parametrize("name", COMMANDS)
def test_boolean_options_are_flags_in_help(name):
    """A flag takes no value: --help shows `--force`, `--maximize --minimize`, never a
    type after it."""
    r = ok(name, "--help")
    assert "<bool>" not in r.stdout
    for p in _command(name).params:
        if isinstance(p, TyperOption) and p.is_flag:
            line = next(l for l in r.stdout.splitlines() if p.opts[0] in l)
            assert "<" not in line.split(p.opts[0], 1)[1].split("  ")[0], line
