"""The inverse-dynamics engine of a sweep (:func:`sweep_engine`, chosen once for the run)
and of each of its variants (:func:`variant_engine`); a mechanism whose reducers have an
efficiency runs on numpy this round (the compiled kernels do not have it yet)."""
from __future__ import annotations

from dataclasses import replace

from .plan import Context


def sweep_engine(engine: str, samples: int, mech=None) -> str:
    """The engine a sweep runs: ``engine`` itself, or for "auto" the topology kernel
    ("compiled": one compile serves every variant of the base mechanism's topology, see
    grmtool.dynamics.fast) when the sweep's ``samples`` (variants to run x samples of the
    trajectories) pay its compile back or the base mechanism ``mech``'s is already
    cached, else the numpy reference (a small sweep waits on no compile)."""
    if engine != "auto":
        return engine
    from ..analysis import generic_worth_it
    from ..dynamics.fast import HAVE_NUMBA
    return "compiled" if HAVE_NUMBA and generic_worth_it(samples, mech) else "numpy"


def variant_engine(engine: str, mech=None) -> str:
    """The inverse-dynamics engine of a variant: "auto" is the topology kernel in a sweep,
    since every variant is a new mechanism, for which a generated kernel would first be
    compiled (seconds), while the variants of one topology share one kernel; a variant
    with a reducer efficiency runs on numpy (this round)."""
    if engine != "auto":
        return engine
    from ..analysis.engine import kernels_model
    if mech is not None and not kernels_model(mech):
        return "numpy"
    from ..dynamics.fast import HAVE_NUMBA
    return "compiled" if HAVE_NUMBA else "numpy"


def with_engine(ctx: Context, engine: str) -> Context:
    from ..dynamics import ENGINES
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; use {', '.join(ENGINES[:-1])} or {ENGINES[-1]}")
    return ctx if engine == ctx.engine else replace(ctx, engine=engine)
