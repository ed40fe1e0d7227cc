"""Which shipped mechanisms the default run compiles kernels for.

A compiled kernel costs seconds to compile (each mechanism's generated kernel, each
topology, each set of friction coefficients or end-effector loads is its own), so the
default run (the README's test command, under 5 minutes) checks every kernel feature on
:data:`DEFAULT`: the paper's arm, a bevel wrist, an idler chain, the reducer arm, an
internal (ring) gear and a spur pair. The same checks on every other shipped mechanism,
and the property tests' larger random draws, carry the ``exhaustive`` marker:
``python -m pytest -m exhaustive`` runs them (docs/performance.md, "Tests").
"""
from __future__ import annotations

import pytest

DEFAULT = ("paper-3dof", "bendix-wrist", "planar-2dof-idler", "reducer-arm-sized",
           "ring-1dof", "spur-1dof")


def tier(stem: str, default=DEFAULT) -> tuple:
    """The marks of a compiled-kernel case on the mechanism ``stem``: none when it is in
    ``default``, else ``exhaustive``."""
    return () if stem in default else (pytest.mark.exhaustive,)
