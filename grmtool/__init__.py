"""grmtool: design analysis of geared robotic mechanisms.

Public API (a notebook user needs nothing else)::

    import grmtool
    from grmtool.trajectory import read_trajectory_csv
    mech = grmtool.load_mechanism("mechanisms/paper-3dof.yaml")   # compiled once, immutable
    traj = read_trajectory_csv("mechanisms/paper-3dof-reach.csv", mech.primary_joint_names)
    res = grmtool.analyze(mech, traj)            # or grmtool.inverse_dynamics(mech, q, qd, qdd)
    res.motor_torque["M1"], res.mesh_force["g52"]["tangential"], res.bearing["waist"]["tilt"]

Names are imported lazily (PEP 562) so that the command line starts fast.
"""
from __future__ import annotations

from importlib import import_module
from pathlib import Path

__version__ = "0.1.0"

_EXPORTS = {
    "GrmError": "errors", "MechanismError": "errors", "TrajectoryError": "errors",
    "OutputError": "errors",
    "Mechanism": "model.mechanism", "compile_mechanism": "model.compile",
    "load_spec": "schema", "parse_spec": "schema",
    "inverse_dynamics": "analysis", "analyze": "analysis",
    "Results": "analysis.results", "Named": "analysis.results",
}

__all__ = sorted(_EXPORTS) + ["load_mechanism"]


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'grmtool' has no attribute {name!r}")


def load_mechanism(path: str | Path):
    """Read, validate and compile a mechanism file into a :class:`Mechanism`."""
    from .model.compile import compile_mechanism
    from .schema import load_spec
    spec, lines = load_spec(path)
    return compile_mechanism(spec, lines, str(path))
