"""grmtool's command line: the typer app, its root options, and the commands registered
from their modules (``*_cmd.py``, one per command; each opens its input, calls one API
function, renders).

Library errors (:class:`grmtool.errors.GrmError`) become one line on stderr and exit code
2, in one place (:func:`.common._user_errors`); ``--debug`` shows the traceback instead.
"""
from __future__ import annotations

import sys
from typing import Annotated

import typer


def _flags_without_type() -> None:
    """Show a boolean flag in --help as the flag it is (``--force``, ``--maximize /
    --minimize``), not followed by ``<bool>`` as typer 0.2x prints it: the flag takes no
    value."""
    option = getattr(typer.core, "TyperOption", None)
    shown = getattr(option, "display_type_rich", None)
    if shown is None or getattr(shown, "_grmtool", False):
        return

    def display_type_rich(self, ctx):
        if getattr(self, "is_flag", False) and not getattr(self, "count", False):
            return None
        return shown(self, ctx)
    display_type_rich._grmtool = True
    option.display_type_rich = display_type_rich


_flags_without_type()


class _OneLineErrors(typer.core.TyperGroup):
    """Usage errors (a bad option, a missing argument) as one line on stderr, exit 2."""

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        # click's usage errors, by typer's public names only (typer >= 0.2x ships its own
        # click, older ones use the click package): the ClickException base of
        # typer.BadParameter; "no arguments, so help" is the click error of that name.
        ClickException = next(c for c in typer.BadParameter.__mro__
                              if c.__name__ == "ClickException")
        Abort = typer.Abort
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except ClickException as exc:
            if any(c.__name__ == "NoArgsIsHelpError" for c in type(exc).__mro__):
                exc.show()
                sys.exit(exc.exit_code)
            ctx = getattr(exc, "ctx", None)
            hint = f" (see: {ctx.command_path} --help)" if ctx is not None else ""
            print(f"error: {exc.format_message()}{hint}", file=sys.stderr)
            sys.exit(exc.exit_code)
        except Abort:
            print("interrupted; no results were written", file=sys.stderr)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(cls=_OneLineErrors, add_completion=False, no_args_is_help=True,
                  pretty_exceptions_enable=False, help="Design analysis of geared robotic mechanisms: structure, two-step"
                       " inverse dynamics, gear, bearing and motor loads.")
from .common import EngineChoice, _state  # noqa: E402,F401  (EngineChoice: the one list of engines)


def _print_version(value: bool) -> None:
    if value:
        from .. import __version__
        typer.echo(f"grmtool {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(debug: Annotated[bool, typer.Option("--debug", help="Show the traceback of an error.")] = False,
          version: Annotated[bool, typer.Option("--version", is_eager=True, callback=_print_version,
                                                help="Print grmtool's version and exit.")] = False):
    _state["debug"] = debug


def main() -> None:
    """Console entry point."""
    app()


# the commands, in the order --help lists them
from . import (analyze_cmd, cache_cmd, graph_cmd, interop_cmd, report_cmd,  # noqa: E402
               schema_cmd, simulate_cmd, sweep_cmd, trajectory_cmd, view_cmd)

for _module in (graph_cmd, schema_cmd, analyze_cmd, report_cmd, trajectory_cmd, view_cmd,
                cache_cmd, sweep_cmd, simulate_cmd, interop_cmd):
    _module.register(app)
