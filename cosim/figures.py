"""Figures of the study (Figs. 1-7 of the paper) and of the step study. matplotlib, Agg backend."""
from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armcore.controllers.catalog import CONTROLLERS  # noqa: E402
from cosim.study import LABELS  # noqa: E402

COLORS = {"proposed": "tab:red", "anftsmc16": "tab:blue", "fntsmc17": "tab:green", "sfsmc21": "tab:purple"}
DPI = 110


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return Path(path)


def _robust_limits(t, y, after=0.3, margin=0.1):
    """y-limits covering y on t >= after (so a large initial transient does not flatten the plot)."""
    sel = t >= min(after, t[-1] / 2)
    lo, hi = float(np.min(y[sel])), float(np.max(y[sel]))
    pad = margin * max(hi - lo, 1e-9)
    return lo - pad, hi + pad


#: diagnostics not shown in Fig. 5 (the sliding variables; Fig. 5 is about the adaptation)
SLIDING_VARIABLES = ("s1", "s2")


def fig5_signals(key):
    """([(name, unit)] of the law's adaptive estimates (its STATES), [(name, unit)] of its other diagnostic
    outputs (DIAGNOSTICS without the sliding variables: e.g. eta_hat, or FNTSMC [17]'s switching gain xi,
    which is computed from known bounds and is no estimate))."""
    law = CONTROLLERS[key]
    return ([(n, u) for n, u, _d in law.STATES],
            [(n, u) for n, u, _d in law.DIAGNOSTICS if n not in SLIDING_VARIABLES])


def display_unit(unit):
    """An FMI unit string for a plot label: N.m.s2/rad2 -> N·m·s²/rad²."""
    return re.sub(r"(?<=[A-Za-z])2", "²", unit.replace(".", "·"))


def single_controller_figures(key, data, out_dir, step):
    """Figs. 1-5 for controller ``key``: position and velocity tracking, errors, torques, estimates."""
    out = Path(out_dir)
    t = data["time"]
    name = f"{LABELS[key]} (h = {step:g} s)"
    paths = []

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for j, ax in zip((1, 2), axes):
        ax.plot(t, data[f"qd{j}"], "k--", lw=1.2, label=f"$q_{{d{j}}}$ (reference)")
        ax.plot(t, data[f"q{j}"], color=COLORS[key], lw=1.0, label=f"$q_{j}$")
        ax.set_ylabel(f"joint {j} position [rad]")
        ax.legend(loc="best")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"Fig. 1 - position tracking, {name}")
    paths.append(_save(fig, out / "fig1_position_tracking.png"))

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for j, ax in zip((1, 2), axes):
        ax.plot(t, data[f"dqd{j}"], "k--", lw=1.2, label=f"$\\dot q_{{d{j}}}$ (reference)")
        ax.plot(t, data[f"dq{j}"], color=COLORS[key], lw=1.0, label=f"$\\dot q_{j}$")
        ax.set_ylabel(f"joint {j} velocity [rad/s]")
        ax.legend(loc="best")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"Fig. 2 - velocity tracking, {name}")
    paths.append(_save(fig, out / "fig2_velocity_tracking.png"))

    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    for j in (1, 2):
        e = data[f"q{j}"] - data[f"qd{j}"]
        de = data[f"dq{j}"] - data[f"dqd{j}"]
        axes[0, j - 1].plot(t, e, color=COLORS[key], lw=1.0)
        axes[0, j - 1].set_ylabel(f"$e_{j}$ position error [rad]")
        axes[0, j - 1].axhspan(-1e-3, 1e-3, color="0.85", label="±0.001 rad band")
        axes[0, j - 1].legend(loc="best")
        axes[1, j - 1].plot(t, de, color=COLORS[key], lw=1.0)
        axes[1, j - 1].set_ylabel(f"$\\dot e_{j}$ velocity error [rad/s]")
        axes[0, j - 1].set_title(f"joint {j}")
        for i in (0, 1):
            axes[i, j - 1].grid(alpha=0.3)
        axes[1, j - 1].set_xlabel("time [s]")
    fig.suptitle(f"Fig. 3 - tracking errors of position and velocity, {name}")
    paths.append(_save(fig, out / "fig3_tracking_errors.png"))

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for j, ax in zip((1, 2), axes):
        tau = data[f"tau{j}"]
        ax.plot(t, tau, color=COLORS[key], lw=0.8)
        lo, hi = _robust_limits(t, tau)
        pk = float(np.max(np.abs(tau)))
        if pk > max(abs(lo), abs(hi)) * 1.05:
            ax.set_ylim(lo, hi)
            ax.text(0.99, 0.95, f"clipped: peak |τ{j}| = {pk:.4g} N·m in the initial transient",
                    transform=ax.transAxes, ha="right", va="top", fontsize=8)
        ax.set_ylabel(f"$\\tau_{j}$ [N·m]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"Fig. 4 - control torques, {name}")
    paths.append(_save(fig, out / "fig4_control_torques.png"))

    estimates, diagnostics = fig5_signals(key)
    estimates = [e for e in estimates if e[0] in data]
    diagnostics = [d for d in diagnostics if d[0] in data]
    panels = [(n, u, COLORS[key], "") for n, u in estimates] + [(n, u, "0.35", " (diagnostic)") for n, u in diagnostics]
    fig, axes = plt.subplots(max(1, len(panels)), 1, figsize=(8, 1.9 * max(1, len(panels)) + 0.8), sharex=True,
                             squeeze=False)
    for (n, unit, color, role), ax in zip(panels, axes[:, 0]):
        ax.plot(t, data[n], color=color, lw=1.0)
        ax.set_ylabel(f"{n} [{display_unit(unit)}]{role}", fontsize=8)
        ax.grid(alpha=0.3)
    if not estimates:
        axes[0, 0].text(0.5, 0.9, "this controller has no adaptive estimate", ha="center", va="top",
                        transform=axes[0, 0].transAxes)
    axes[-1, 0].set_xlabel("time [s]")
    axes[0, 0].set_title(f"Fig. 5 - adaptive estimates, {name}")
    paths.append(_save(fig, out / "fig5_adaptive_estimates.png"))
    return paths


def comparison_figures(runs, out_dir, step):
    """Figs. 6-7: joint positions and torques of every controller. ``runs``: {key: data}."""
    out = Path(out_dir)
    paths = []
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for j in (1, 2):
        first = next(iter(runs.values()))
        axes[0, j - 1].plot(first["time"], first[f"qd{j}"], "k--", lw=1.4, label="reference")
        for key, d in runs.items():
            axes[0, j - 1].plot(d["time"], d[f"q{j}"], color=COLORS[key], lw=1.0, label=LABELS[key])
            e = np.abs(d[f"q{j}"] - d[f"qd{j}"])
            axes[1, j - 1].semilogy(d["time"], np.maximum(e, 1e-9), color=COLORS[key], lw=0.8, label=LABELS[key])
        axes[1, j - 1].axhline(1e-3, color="k", lw=0.8, ls=":", label="0.001 rad band")
        axes[0, j - 1].set_ylabel(f"$q_{j}$ [rad]")
        axes[1, j - 1].set_ylabel(f"$|e_{j}|$ [rad] (log)")
        axes[1, j - 1].set_ylim(1e-7, 2)
        axes[1, j - 1].set_xlabel("time [s]")
        axes[0, j - 1].set_title(f"joint {j}")
        for i in (0, 1):
            axes[i, j - 1].grid(alpha=0.3)
            axes[i, j - 1].legend(loc="best", fontsize=8)
    fig.suptitle(f"Fig. 6 - joint positions of all controllers (h = {step:g} s)")
    paths.append(_save(fig, out / "fig6_positions_comparison.png"))

    fig, axes = plt.subplots(len(runs), 2, figsize=(12, 2.2 * len(runs) + 0.8), sharex=True, squeeze=False)
    for i, (key, d) in enumerate(runs.items()):
        for j in (1, 2):
            ax = axes[i, j - 1]
            tau = d[f"tau{j}"]
            ax.plot(d["time"], tau, color=COLORS[key], lw=0.6)
            lo, hi = _robust_limits(d["time"], tau)
            pk = float(np.max(np.abs(tau)))
            if pk > max(abs(lo), abs(hi)) * 1.05:
                ax.set_ylim(lo, hi)
                ax.text(0.99, 0.93, f"clipped, peak {pk:.4g}", transform=ax.transAxes, ha="right", va="top",
                        fontsize=7)
            ax.set_ylabel(f"{LABELS[key]}\n$\\tau_{j}$ [N·m]", fontsize=8)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(f"joint {j}")
    for j in (0, 1):
        axes[-1, j].set_xlabel("time [s]")
    fig.suptitle(f"Fig. 7 - control torques of all controllers (h = {step:g} s)")
    paths.append(_save(fig, out / "fig7_torques_comparison.png"))
    return paths


STEP_METRICS = (("iae", "IAE [rad·s]", False), ("t_adj", "adjustment time [s]", False),
                ("isv", "ISV = ∫τ² dt [N²·m²·s]", True), ("peak_torque", "peak |τ| [N·m]", True),
                ("chattering", "chattering: rms τ >20 Hz [N·m]", True),
                ("max_late_error", "max |e| over the last 1 s [rad]", True))


def step_study_figures(by_step, zooms, out_dir, zoom_window):
    """``by_step``: {step: {key: metrics}}; ``zooms``: {step: {key: data on zoom_window}}."""
    out = Path(out_dir)
    steps = sorted(by_step)
    keys = [k for k in LABELS if any(k in by_step[h] for h in steps)]
    paths = []
    fig, axes = plt.subplots(len(STEP_METRICS), 2, figsize=(11, 2.4 * len(STEP_METRICS)), sharex=True)
    for r, (name, label, logy) in enumerate(STEP_METRICS):
        for j in (0, 1):
            ax = axes[r, j]
            for k in keys:
                hs = [h for h in steps if k in by_step[h]]
                ax.plot(hs, [by_step[h][k][name][j] for h in hs], "o-", color=COLORS[k], label=LABELS[k])
            ax.set_xscale("log")
            if logy:
                ax.set_yscale("log")
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3, which="both")
            if r == 0:
                ax.set_title(f"joint {j + 1}")
                ax.legend(fontsize=7)
            if name == "max_late_error":
                ax.axhline(1e-3, color="k", ls=":", lw=0.8)
    for j in (0, 1):
        axes[-1, j].set_xlabel("macro step h [s] (controller rate 1/h)")
    fig.suptitle("How each metric moves with the communication step")
    paths.append(_save(fig, out / "steps_metrics.png"))

    fig, axes = plt.subplots(len(keys), len(steps), figsize=(3.6 * len(steps), 2.2 * len(keys) + 0.8),
                             sharex=True, squeeze=False)
    for i, k in enumerate(keys):
        for c, h in enumerate(steps):
            ax = axes[i, c]
            d = zooms.get(h, {}).get(k)
            if d is not None:
                ax.step(d["time"], d["tau1"], where="post", color=COLORS[k], lw=0.7, label="τ1")
                ax.step(d["time"], d["tau2"], where="post", color="0.4", lw=0.7, label="τ2")
            if i == 0:
                ax.set_title(f"h = {h:g} s ({1 / h:g} Hz)")
            if c == 0:
                ax.set_ylabel(f"{LABELS[k]}\nτ [N·m]", fontsize=8)
            ax.grid(alpha=0.3)
            if i == 0 and c == 0 and d is not None:       # a run that ends before the window draws nothing
                ax.legend(fontsize=7)
    for c in range(len(steps)):
        axes[-1, c].set_xlabel("time [s]")
    fig.suptitle(f"Control torques on {zoom_window[0]:g}-{zoom_window[1]:g} s at each step (zero-order hold)")
    paths.append(_save(fig, out / "steps_torques.png"))
    return paths
