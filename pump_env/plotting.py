"""Figures: trajectories in the paper's four-panel layout, and the model's architecture.

Units are converted here, at the edge, and labelled: bar, mm, degrees, L/min.
"""

from __future__ import annotations

import math
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dynamics.bondgraph import Assembly, Domain  # noqa: E402
from dynamics.simulator import Trajectory  # noqa: E402

#: (signal, scale to display unit, axis label): the panels of the paper's figure 13.
PAPER_PANELS = (
    ("p_out", 1e-5, "discharge pressure [bar]"),
    ("p_control", 1e-5, "control pressure [bar]"),
    ("x_spool", 1e3, "spool position [mm]"),
    ("swash_angle", 180.0 / math.pi, "swash angle [deg]"),
)
#: Panels for load sweeps (the paper's figure 14): loading, delivered flow, pressure.
SWEEP_PANELS = (
    ("load_opening", 1.0, "loading valve opening [-]"),
    ("q_out", 6e4, "delivered flow [L/min]"),
    ("p_out", 1e-5, "discharge pressure [bar]"),
)
#: Panels for a varying inlet pressure: the suction port, the lost flow (pre-compression
#: and filling loss), the swash angle against its stop, the discharge pressure.
INLET_PANELS = (
    ("p_in", 1e-5, "inlet pressure [bar gauge]"),
    ("q_precompression", 6e4, "lost flow [L/min]"),
    ("swash_angle", 180.0 / math.pi, "swash angle [deg]"),
    ("p_out", 1e-5, "discharge pressure [bar]"),
)
DOMAIN_COLOURS = {Domain.HYDRAULIC: "tab:blue", Domain.ROTATION: "tab:green",
                  Domain.TRANSLATION: "tab:olive", Domain.SIGNAL: "tab:red"}


def plot_trajectory(traj: Trajectory, path, title: str = "", windows=(), panels=PAPER_PANELS,
                    xlim=None) -> None:
    """Save a stacked time plot of ``panels``, shading the fault ``windows`` [(t0, t1), ...]."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.0 * len(panels) + 0.6), sharex=True)
    for ax, (name, scale, label) in zip(np.atleast_1d(axes), panels):
        ax.plot(traj.t, traj[name] * scale, lw=1.0, color="tab:blue")
        for t0, t1 in windows:
            ax.axvspan(t0, t1, color="gold", alpha=0.3, lw=0)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    if xlim is not None:
        axes[-1].set_xlim(*xlim)
    if windows:
        axes[0].plot([], [], color="gold", alpha=0.5, lw=6, label="fault active")
        axes[0].legend(loc="upper right", fontsize=8)
    fig.suptitle("\n".join(textwrap.wrap(title, 100)), fontsize=9)  # a long description wraps
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_architecture(asm: Assembly, path) -> None:
    """Draw blocks (boxes), junctions (circles) and bonds coloured by domain."""
    fig, ax = plt.subplots(figsize=(11, 8))
    pos = asm.positions

    def where(end: str):
        head = end.split(".")[0]
        return pos[head]

    for bond in asm.bonds:
        (x0, y0), (x1, y1) = where(bond.source), where(bond.target)
        domain = asm._end_domain(bond.source)
        ax.plot([x0, x1], [y0, y1], color=DOMAIN_COLOURS[domain], lw=2.0,
                ls="--" if domain is Domain.SIGNAL else "-", zorder=1)
    for b in asm.blocks:
        if b.name not in pos:
            continue
        x, y = pos[b.name]
        ax.text(x, y, f"{b.name}\n({b.kind})", ha="center", va="center", fontsize=7, zorder=3,
                bbox=dict(boxstyle="round,pad=0.4", fc="white", ec="0.3"))
    for j in asm.junctions:
        x, y = pos[j.name]
        ax.scatter([x], [y], s=500, color=DOMAIN_COLOURS[j.domain], zorder=2)
        ax.text(x, y, j.kind, ha="center", va="center", color="white", fontsize=9, weight="bold", zorder=3)
        ax.text(x, y - 0.35, j.name, ha="center", va="top", fontsize=6, zorder=3)
    for domain, colour in DOMAIN_COLOURS.items():
        ax.plot([], [], color=colour, lw=2, label=domain.label)
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(f"{asm.name}: blocks, junctions and bonds by domain")
    ax.axis("off")
    ax.margins(0.08)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def render_window(obs: np.ndarray, t_end: float, rate: float, names, windows, title: str = "") -> np.ndarray:
    """An RGB image (H, W, 3) of the recent readings ``obs`` (T, C) ending at ``t_end`` [s],
    one panel per channel labelled ``names`` (with units), fault windows shaded."""
    t = t_end - (obs.shape[0] - 1 - np.arange(obs.shape[0])) / rate
    fig, axes = plt.subplots(obs.shape[1], 1, figsize=(6, 1.2 * obs.shape[1] + 0.4), sharex=True)
    for j, ax in enumerate(np.atleast_1d(axes)):
        ax.plot(t, obs[:, j], lw=0.8)
        for t0, t1 in windows:
            if t1 >= t[0] and t0 <= t[-1]:
                ax.axvspan(max(t0, t[0]), min(t1, t[-1]), color="gold", alpha=0.3, lw=0)
        ax.set_ylabel(names[j], fontsize=7)
        ax.tick_params(labelsize=6)
    np.atleast_1d(axes)[-1].set_xlabel("time [s]", fontsize=7)
    if title:
        fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    plt.close(fig)
    return image


def plot_confusion(matrices: dict[str, list[list[int]]], class_names, columns, path, title: str = "") -> None:
    """Confusion matrices side by side, one per agent (rows the episode's class named by
    ``class_names``, columns named by ``columns``, as the Diagnose result's
    ``confusion_columns``), each row as a share of its episodes."""
    fig, axes = plt.subplots(1, len(matrices), figsize=(4.6 * len(matrices), 4.9), squeeze=False)
    cols = list(columns)
    for ax, (agent, matrix) in zip(axes[0], matrices.items()):
        m = np.asarray(matrix, dtype=float)
        share = m / np.maximum(m.sum(axis=1, keepdims=True), 1.0)
        ax.imshow(share, vmin=0.0, vmax=1.0, cmap="Blues")
        for (r, c), n in np.ndenumerate(m):
            if n:
                ax.text(c, r, f"{int(n)}", ha="center", va="center", fontsize=7,
                        color="white" if share[r, c] > 0.6 else "black")
        ax.set_xticks(range(len(cols)), cols, rotation=60, ha="right", fontsize=7)
        ax.set_yticks(range(len(class_names)), class_names, fontsize=7)
        ax.set_xlabel("declared class")
        ax.set_title(agent, fontsize=9)
    axes[0][0].set_ylabel("class of the episode")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_operating_curves(rows: dict, path, title: str = "", limit: float = 1.0) -> None:
    """Detect operating curves: per row, ``(curve, point)`` with ``curve`` a result's
    ``operating_curve`` (or None: the point alone) and ``point`` its own (false alarms per
    flight hour, event detection rate). Two panels: the whole curve on a log axis of the
    false-alarm rate, and the low-false-alarm region 0 .. ``limit`` per flight hour that the
    partial AUC covers (detection in %)."""
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.6))
    for k, (name, (curve, point)) in enumerate(rows.items()):
        colour = f"C{k % 10}"
        auc = f", pAUC {curve['partial_auc']:.2f}" if curve else ""
        for ax in axes:
            if curve:
                fa = np.asarray(curve["false_alarms_per_flight_hour"], dtype=float)
                dr = 100 * np.asarray(curve["event_detection_rate"], dtype=float)
                order = np.argsort(fa, kind="stable")
                ax.step(fa[order], np.maximum.accumulate(dr[order]), where="post", color=colour, lw=1.3,
                        label=f"{name}{auc}" if ax is axes[0] else None)
            ax.plot(point[0], 100 * point[1], "o", color=colour, ms=5,
                    label=None if curve or ax is axes[1] else name)
    axes[0].set_xscale("symlog", linthresh=0.1)
    axes[0].set_xlabel("false alarms per flight hour (symlog)")
    axes[1].set_xlim(0.0, limit)
    axes[1].set_xlabel("false alarms per flight hour")
    for ax in axes:
        ax.set_ylabel("events detected within 5 s [%]")
        ax.set_ylim(0.0, 100.0)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower right")
    axes[0].set_title("whole curves; dots: each row's own operating point", fontsize=9)
    axes[1].set_title(f"the partial AUC's region, 0 .. {limit:g} per flight hour", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_probe_episodes(episodes: list[dict], path, title: str = "") -> None:
    """Ground tests side by side, one column each: ``episodes`` of ``{"t"``: sample times
    [s], ``"opening"``: the commanded valve opening [-], ``"p_out"``: outlet pressure [Pa],
    ``"title"``: the column's heading (the class and the verdict)}``; the valve's
    command above, the outlet pressure [bar] below."""
    fig, axes = plt.subplots(2, len(episodes), figsize=(3.4 * len(episodes), 4.8), sharex="col", squeeze=False)
    for k, ep in enumerate(episodes):
        top, bottom = axes[0, k], axes[1, k]
        top.step(ep["t"], ep["opening"], where="post", color="tab:green", lw=1.2)
        bottom.plot(ep["t"], np.asarray(ep["p_out"]) * 1e-5, color="tab:blue", lw=0.8)
        top.set_ylim(-0.05, 1.05)
        top.set_title("\n".join(textwrap.wrap(ep["title"], 34)), fontsize=8)
        bottom.set_xlabel("test time [s]")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("loading valve opening [-]")
    axes[1, 0].set_ylabel("outlet pressure [bar]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
