"""Report plots: each load history with its equivalent load drawn as a line, and each
motor's torque-speed duty with its limit envelope. plot_*(…, ax=None) -> Axes; matplotlib
imported lazily (Agg); never show()."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..view.plots import _pyplot, save


def safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def plot_gear(t, tangential, part: dict, name: str, ax=None):
    """Tangential force against time, with each flank's fatigue-equivalent loads."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.8))
    ax.plot(t, tangential, lw=1, color="tab:blue", label="tangential force Wt")
    for flank, sign, colour in (("positive", 1.0, "tab:red"), ("negative", -1.0, "tab:purple")):
        f = part["loads"]["flanks"][flank]
        if not f["samples"]:
            continue
        for key, style in (("equivalent_bending", "--"), ("equivalent_contact", ":")):
            v = f.get(key)
            if v:
                ax.axhline(sign * v, color=colour, ls=style, lw=1.2,
                           label=f"{flank} flank, eq. {key.split('_')[1]} {v:.4g} N")
    ax.axhline(0.0, color="black", lw=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.set_title(f"gear pair {name}: tangential load and fatigue-equivalent loads", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return ax


def plot_bearing(t, p_hist: dict, part: dict, name: str, ax=None):
    """Equivalent dynamic load P of each bearing against time, with its mean load; a pair
    of bearings (which may carry very different loads) gets one panel each."""
    plt = _pyplot()
    keys = list(p_hist)
    if ax is None:
        _, axes = plt.subplots(max(len(keys), 1), 1, figsize=(8, 1.2 + 2.6 * max(len(keys), 1)),
                               sharex=True, squeeze=False)
        axes = [a[0] for a in axes]
    else:
        axes = [ax] * max(len(keys), 1)
    colours = ["tab:blue", "tab:green", "tab:orange"]
    for i, key in enumerate(keys):
        a, p = axes[i], p_hist[key]
        c = colours[i % len(colours)]
        b = part["bearings"][key]
        a.plot(t, p, lw=1, color=c, label=f"{key}: P ({b['type']})")
        if b.get("P_mean"):
            a.axhline(b["P_mean"], color=c, ls="--", lw=1.2,
                      label=f"{key}: mean P {b['P_mean']:.4g} N (by revolutions)")
        a.set_ylabel("equivalent load [N]")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"bearings of {name}: equivalent dynamic load", fontsize=10)
    return axes[0]


def plot_motor(torque, speed, limits: dict, name: str, ax=None):
    """The duty cycle in the torque-speed plane with the limit envelope (peak torque, power
    hyperbola, speed limit) and the continuous torque."""
    from .motors import envelope_torque
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(speed, torque, lw=1, color="tab:blue", label="duty cycle")
    w_top = limits.get("max_speed") or max(float(np.abs(speed).max()) * 1.2, 1e-9)
    w = np.linspace(0.0, w_top, 400)
    env = envelope_torque(w, limits)
    if np.isfinite(env).any():
        env = np.where(np.isfinite(env), env, np.nan)
        ww = np.concatenate([-w[::-1], w])
        ee = np.concatenate([env[::-1], env])
        ax.plot(ww, ee, color="tab:red", lw=1.2, label="limit envelope")
        ax.plot(ww, -ee, color="tab:red", lw=1.2)
    if limits.get("max_speed"):
        for s in (-1, 1):
            ax.axvline(s * limits["max_speed"], color="tab:red", ls=":", lw=1)
    if limits.get("continuous_torque"):
        for s in (-1, 1):
            ax.axhline(s * limits["continuous_torque"], color="tab:orange", ls="--", lw=1,
                       label="continuous torque" if s > 0 else None)
    ax.set_xlabel("speed [rad/s]")
    ax.set_ylabel("torque [N m]")
    ax.set_title(f"motor {name}: torque-speed duty", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return ax


def report_plots(report, folder: Path) -> list[str]:
    """Write every report plot into ``folder``; return the file names."""
    h, data = report.histories, report.data
    t = h["t"]
    written = []
    for name, hist in h["gears"].items():
        f = f"report_gear_{safe_name(name)}.png"
        save(plot_gear(t, hist["tangential"], data["gears"][name], name), folder / f)
        written.append(f)
    for name, p_hist in h["bearings"].items():
        f = f"report_bearing_{safe_name(name)}.png"
        save(plot_bearing(t, p_hist, data["bearings"][name], name), folder / f)
        written.append(f)
    for name, hist in h["motors"].items():
        f = f"report_motor_{safe_name(name)}.png"
        save(plot_motor(hist["torque"], hist["speed"], hist["limits"], name), folder / f)
        written.append(f)
    return written
