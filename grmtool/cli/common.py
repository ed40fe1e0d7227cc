"""What the command modules share: the error mapping, the console, the choices.

app.py registers the command modules (``*_cmd.py``, each with a ``register(app)``); they
and app.py import this module, so no command module imports app.py back.
"""
from __future__ import annotations

from enum import Enum

import typer

from ..dynamics import ENGINES as _ENGINES

_state = {"debug": False}   # set by the app's --debug


def _user_errors(fn):
    """Map library errors to one line on stderr and exit code 2 (``--debug``: traceback)."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        import warnings
        from ..errors import GrmError
        try:
            with warnings.catch_warnings():
                # the summary's warning says it, once, on stderr and in summary.json
                warnings.filterwarnings("ignore", message="friction: the .*fixed point did not"
                                        " converge", category=RuntimeWarning)
                return fn(*args, **kwargs)
        except GrmError as exc:
            if _state["debug"]:
                raise
            _console(stderr=True).print(f"error: {exc}", soft_wrap=True, markup=False)
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            _console(stderr=True).print("interrupted; no results were written", markup=False)
            raise typer.Exit(130) from None
        except OSError as exc:                   # a full disk, a vanished folder, ...
            if _state["debug"]:
                raise
            where = f"{exc.filename}: " if exc.filename else ""
            _console(stderr=True).print(f"error: {where}{exc.strerror or exc}", soft_wrap=True,
                                        markup=False)
            raise typer.Exit(2) from None
    return wrapper


# inverse-dynamics engines, from the one list (grmtool.dynamics.ENGINES)
EngineChoice = Enum("EngineChoice", {e: e for e in _ENGINES}, type=str)


ENGINE_HELP = ("Engine of the two-step method: auto (the numpy reference for short runs, the"
               " mechanism's compiled kernel once it pays back or is cached), generated,"
               " compiled or numpy.")


class AngleUnit(str, Enum):
    rad = "rad"
    deg = "deg"


class MethodChoice(str, Enum):
    two_step = "two-step"
    simultaneous = "simultaneous"


class Space(str, Enum):
    joints = "joints"
    actuators = "actuators"


class TableFormat(str, Enum):
    csv = "csv"
    parquet = "parquet"


class Profile(str, Enum):
    quintic = "quintic"
    trapezoid = "trapezoid"


def _console(stderr: bool = False):
    from rich.console import Console
    return Console(stderr=stderr, highlight=False)
