"""Motor check per actuator: peak and RMS torque, peak speed and power against the
limits of the mechanism file (docs/sizing.md, section 4). Array code over samples."""
from __future__ import annotations

import numpy as np

from . import loads as ld

LIMITS = ("peak_torque", "continuous_torque", "max_speed", "max_power")
#: The limits without which a motor is not checked (``incomplete``): its peak torque, its
#: continuous (thermal) torque against the RMS torque, and its speed. ``max_power`` is
#: optional (many datasheets give none; the torque and speed limits bound it).
REQUIRED_LIMITS = ("peak_torque", "continuous_torque", "max_speed")


def envelope_torque(speed: np.ndarray, limits: dict) -> np.ndarray:
    """The torque the limits allow at each |speed| (N m): the peak torque, cut by the
    power limit P/|ω|; +inf where no limit applies, 0 beyond the speed limit."""
    speed = np.abs(np.asarray(speed, dtype=float))
    allowed = np.full(speed.shape, limits.get("peak_torque") or np.inf)
    if limits.get("max_power"):
        allowed = np.minimum(allowed, np.divide(limits["max_power"], speed,
                                                out=np.full(speed.shape, np.inf),
                                                where=speed > 0))
    if limits.get("max_speed"):
        allowed = np.where(speed > limits["max_speed"], 0.0, allowed)
    return allowed


def inertia_ratio(t: np.ndarray, torque: np.ndarray, reflected: np.ndarray,
                  rotor: float | None, rotor_source: str, limit: float | None) -> dict:
    """The inertia one motor sees over the motion. reflected (N,) kg m²: the diagonal of
    the mass matrix in actuator coordinates (rotor, its gears and the load, the other
    motors held); rotor: the rotor's own inertia (None: unknown); limit: the largest
    allowed (reflected − rotor) / rotor. Min, max and the value at the peak-torque sample."""
    k = int(np.argmax(np.abs(torque))) if torque.size else 0

    def stats(x):
        return {"min": float(np.min(x)), "max": float(np.max(x)),
                "at_peak_torque": float(x[k])}
    out = {"reflected": stats(reflected), "rotor_inertia": rotor,
           "rotor_source": rotor_source, "peak_torque_at": float(t[k]) if t.size else None,
           "load": None, "ratio": None, "limit": limit}
    if rotor is not None:
        load = reflected - rotor
        out["load"] = stats(load)
        out["ratio"] = stats(load / rotor)
    return out


def size_motor(t: np.ndarray, torque: np.ndarray, speed: np.ndarray, power: np.ndarray,
               limits: dict, inertia: dict | None = None) -> dict:
    """Duty of one actuator. t (N,) s; torque (N,) N m; speed (N,) rad/s; power (N,) W
    (torque x speed: positive = the motor drives); limits: the four keys of
    :data:`LIMITS`, each a number or None. Returns a JSON-ready dict
    (docs/formats.md, report.json ``motors.<actuator>``)."""
    tq_peak, tq_at = ld.peak(t, torque)
    sp_peak, sp_at = ld.peak(t, speed)
    pw_peak, pw_at = ld.peak(t, power)
    drive = max(float(np.max(power)), 0.0) if power.size else 0.0
    regen = max(float(-np.min(power)), 0.0) if power.size else 0.0
    values = {"peak_torque": tq_peak, "continuous_torque": ld.rms(t, torque),
              "max_speed": sp_peak, "max_power": pw_peak}
    checks = {}
    for key in LIMITS:
        lim = limits.get(key)
        checks[key] = {"value": values[key], "limit": lim,
                       "utilisation": values[key] / lim if lim else None,
                       "pass": None if lim is None else bool(values[key] <= lim)}
    outside = np.abs(torque) > envelope_torque(speed, limits) * (1 + 1e-12)
    failing = [k for k in LIMITS if checks[k]["pass"] is False]
    unchecked = [k for k in REQUIRED_LIMITS if limits.get(k) is None]
    not_checked = [f"{k} not checked: no limit given" for k in unchecked]
    if inertia is not None and inertia.get("limit") is not None:
        # the reflected inertia ratio (``inertia``: from :func:`inertia_ratio`)
        lim, ratio = inertia["limit"], inertia["ratio"]
        value = None if ratio is None else ratio["max"]
        checks["max_inertia_ratio"] = {"value": value, "limit": lim,
                                       "utilisation": None if value is None else value / lim,
                                       "pass": None if value is None else bool(value <= lim)}
        if value is None:
            unchecked.append("rotor_inertia")
            not_checked.append("max_inertia_ratio not checked: no rotor_inertia")
        elif value > lim:
            failing.append("max_inertia_ratio")
    status = "fail" if failing else ("incomplete" if unchecked else "pass")
    return {
        "torque": {"peak": tq_peak, "peak_at": tq_at, "rms": values["continuous_torque"]},
        "speed": {"peak": sp_peak, "peak_at": sp_at, "rms": ld.rms(t, speed)},
        "power": {"peak": pw_peak, "peak_at": pw_at, "peak_drive": drive, "peak_regen": regen},
        "limits": {k: limits.get(k) for k in LIMITS},
        "checks": checks,
        "samples_outside_envelope": int(outside.sum()),
        "required": dict(values),
        "status": status,
        "reasons": [f"{k} exceeded" for k in failing] + not_checked,
        "missing": unchecked,
        "warnings": ([f"{int(outside.sum())} sample(s) outside the torque-speed envelope"]
                     if outside.any() else []),
        **({"inertia": inertia} if inertia is not None else {}),
    }
