"""The Results of an analysis: named arrays with units and frames (the writers are in
output/tables.py and output/sink.py)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator

import numpy as np

from ..model.mechanism import Mechanism


class Named:
    """A (N, k) array whose columns have names: ``r.motor_torque["M1"]`` -> (N,)."""

    def __init__(self, names: tuple[str, ...], array: np.ndarray, unit: str, what: str):
        self.names = tuple(names)
        self.array = array
        self.unit = unit
        self.what = what

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.array[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no {self.what} named {name!r}; there are: {', '.join(self.names)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def items(self):
        return ((n, self[n]) for n in self.names)

    def __repr__(self) -> str:
        return f"Named({self.what}, {self.unit}, {list(self.names)}, shape={self.array.shape})"


@dataclass(frozen=True)
class Results:
    """Loads over a trajectory. Time is the leading axis of every array.

    motor_torque/speed/power: per actuator (N m, rad/s, W); the torque the stator (parent)
    exerts on the rotor (child) about the joint axis; speed = child relative to parent.
    tangential/radial/axial: per gear pair (N), the force of k's gear on j's gear in the
    mesh frame. joint_force (N, J, 3) N and joint_moment (N, J, 2) N m: the parent's
    reaction on the child in the joint frame, moment about the bearing centre (x, y).
    """

    mechanism: Mechanism
    t: np.ndarray
    method: str
    motor_torque: Named
    motor_speed: Named
    motor_power: Named
    tangential: Named
    radial: Named
    axial: Named
    joint_force: np.ndarray
    joint_moment: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray
    power_residual: np.ndarray
    axial_residual: np.ndarray
    joint_angle: np.ndarray | None = None   # (N, J) rad, every joint (q = G θ, no D-H offset)
    joint_rate: np.ndarray | None = None    # (N, J) rad/s
    inconsistent: np.ndarray | None = None
    rates_derived: bool = False
    timings: dict = field(default_factory=dict)
    reducer_torque: Named | None = None     # (N, r) N m, output torque per reducer (None: none)
    friction: object | None = None          # dynamics.friction.FrictionLoads, with friction

    @property
    def samples(self) -> int:
        return len(self.t)

    @property
    def bearing(self) -> dict[str, dict[str, np.ndarray]]:
        """Per joint: fx, fy, fz (N), mx, my (N m), radial, axial (N), tilt (N m)."""
        out = {}
        f, mo = self.joint_force, self.joint_moment
        for j, name in enumerate(self.mechanism.joint_names):
            out[name] = {
                "fx": f[:, j, 0], "fy": f[:, j, 1], "fz": f[:, j, 2],
                "mx": mo[:, j, 0], "my": mo[:, j, 1],
                "radial": np.hypot(f[:, j, 0], f[:, j, 1]), "axial": np.abs(f[:, j, 2]),
                "tilt": np.hypot(mo[:, j, 0], mo[:, j, 1]),
            }
        return out

    @property
    def mesh_force(self) -> dict[str, dict[str, np.ndarray]]:
        """Per gear pair: tangential, radial, axial (N)."""
        return {name: {"tangential": self.tangential[name], "radial": self.radial[name],
                       "axial": self.axial[name]} for name in self.tangential.names}


def concatenate(parts: list[Results]) -> Results:
    """Join Results of consecutive chunks of one trajectory."""
    if len(parts) == 1:
        return parts[0]
    first = parts[0]

    def cat_named(attr):
        ref = getattr(first, attr)
        return Named(ref.names, np.concatenate([getattr(p, attr).array for p in parts]), ref.unit,
                     ref.what)

    def cat(attr):
        vals = [getattr(p, attr) for p in parts]
        return None if vals[0] is None else np.concatenate(vals)

    timings: dict[str, float] = {}
    for p in parts:
        for k, v in p.timings.items():
            timings[k] = timings.get(k, 0.0) + v
    return Results(
        mechanism=first.mechanism, t=cat("t"), method=first.method,
        motor_torque=cat_named("motor_torque"), motor_speed=cat_named("motor_speed"),
        motor_power=cat_named("motor_power"), tangential=cat_named("tangential"),
        radial=cat_named("radial"), axial=cat_named("axial"), joint_force=cat("joint_force"),
        joint_moment=cat("joint_moment"), kinetic_energy=cat("kinetic_energy"),
        potential_energy=cat("potential_energy"), power_residual=cat("power_residual"),
        axial_residual=cat("axial_residual"), inconsistent=cat("inconsistent"),
        joint_angle=cat("joint_angle"), joint_rate=cat("joint_rate"),
        rates_derived=first.rates_derived, timings=timings,
        reducer_torque=None if first.reducer_torque is None else cat_named("reducer_torque"),
        friction=(None if first.friction is None else
                  first.friction.join([p.friction for p in parts])))


def output_arrays(r: Results) -> dict[str, np.ndarray]:
    """Every physical output as a 2-D array, keyed by group (for comparisons)."""
    return {
        "motor_torque": r.motor_torque.array,
        "tangential": r.tangential.array,
        "radial": r.radial.array,
        "axial": r.axial.array,
        "joint_force": r.joint_force.reshape(r.samples, -1),
        "joint_moment": r.joint_moment.reshape(r.samples, -1),
        **({"reducer_torque": r.reducer_torque.array} if r.reducer_torque is not None else {}),
    }


def disagreement(a: Results, b: Results, floor: float = 1e-6) -> dict[str, float]:
    """Largest relative difference per output group: max over columns of
    max|a - b| / scale, each column scaled by its own peak in ``b``, but never by less
    than ``floor`` times the peak of its group (a column that is zero by construction,
    such as an out-of-plane moment of a planar mechanism, is compared at the size of the
    loads around it, not against round-off)."""
    out = {}
    for key, x in output_arrays(a).items():
        y = output_arrays(b)[key]
        if x.size == 0:
            out[key] = 0.0
            continue
        peak = np.abs(y).max(axis=0)
        scale = np.maximum(peak, max(floor * float(peak.max()), 1e-300))
        out[key] = float((np.abs(x - y).max(axis=0) / scale).max())
    return out


def take(r: Results, idx: np.ndarray) -> Results:
    """The samples ``idx`` of ``r`` (a thinned or sliced copy)."""
    def named(x: Named) -> Named:
        return Named(x.names, x.array[idx], x.unit, x.what)

    def opt(a):
        return None if a is None else a[idx]

    return Results(
        mechanism=r.mechanism, t=r.t[idx], method=r.method,
        motor_torque=named(r.motor_torque), motor_speed=named(r.motor_speed),
        motor_power=named(r.motor_power), tangential=named(r.tangential),
        radial=named(r.radial), axial=named(r.axial), joint_force=r.joint_force[idx],
        joint_moment=r.joint_moment[idx], kinetic_energy=r.kinetic_energy[idx],
        potential_energy=r.potential_energy[idx], power_residual=r.power_residual[idx],
        axial_residual=r.axial_residual[idx], joint_angle=opt(r.joint_angle),
        joint_rate=opt(r.joint_rate), inconsistent=opt(r.inconsistent),
        rates_derived=r.rates_derived, timings=dict(r.timings),
        reducer_torque=None if r.reducer_torque is None else named(r.reducer_torque),
        friction=None if r.friction is None else r.friction.take(idx))
