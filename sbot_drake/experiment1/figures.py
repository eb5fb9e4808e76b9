"""Experiment 1's figures as PNGs: Fig. 6a (start placements), Fig. 9 (a), (b), (c), and
the prey's paths. matplotlib with the Agg backend (no display needed)."""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sbot_drake import params  # noqa: E402
from sbot_drake.experiment1.setup import start_points  # noqa: E402


# Fig. 9a of the paper, from its text (Sec. 4.3): six connected in every trial but 3, 12, 29
# (five) and 18 (four), trials numbered from 1.
PAPER_CONNECTED = [5 if k in (3, 12, 29) else 4 if k == 18 else 6 for k in range(1, 31)]


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def figure_6a(path: str | Path) -> Path:
    """The 16 start points and 4 orientations around the prey (our coordinates)."""
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.add_patch(plt.Circle((0, 0), params.PREY_RADIUS, color="tab:red", alpha=0.8, label="prey"))
    for k, (x, y) in enumerate(start_points()):
        ax.add_patch(plt.Circle((x, y), params.SBOT_RADIUS, fill=False, color="tab:blue"))
        for yaw in params.START_YAWS_DEG:
            dx, dy = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
            ax.arrow(x, y, 0.045 * dx, 0.045 * dy, head_width=0.012, color="tab:blue", length_includes_head=True)
        ax.annotate(str(k), (x * 1.25, y * 1.25), ha="center", va="center", fontsize=7)
    ax.annotate("", xy=(0.84, -0.62), xytext=(0.5, -0.62), arrowprops=dict(arrowstyle="->", color="goldenrod"))
    ax.text(0.5, -0.58, "beacon: 2.25 m along +x", fontsize=8, color="goldenrod")
    ax.set_xlim(-0.8, 0.85)
    ax.set_ylim(-0.8, 0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Fig. 6a: 16 start points x 4 orientations (64 placements)")
    return _save(fig, Path(path))


def _trial_axis(ax, rows, values, ylabel, title, colour, limit=None):
    trials = [int(r["trial"]) + 1 for r in rows]
    ax.bar(trials, values, color=colour)
    ax.set_xticks(trials)
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xlabel("trial")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if limit is not None:
        ax.set_ylim(0, limit)


def figure_9(rows: list[dict], out_dir: str | Path, label: str = "") -> list[Path]:
    """Fig. 9 (a) robots connected, (b) s-bot-to-s-bot connections, (c) assembly and
    transport time per trial, as fig9a.png, fig9b.png, fig9c.png."""
    out = Path(out_dir)
    suffix = f" ({label})" if label else ""
    paths = []
    robots = max(int(r["working_robots"]) for r in rows)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharey=True)
    _trial_axis(axes[0], rows, [r["connected"] for r in rows], "s-bots connected", f"Fig. 9a: s-bots connected, ours{suffix}",
                "tab:blue", robots + 0.5)
    paper_rows = [{"trial": k} for k in range(30)]
    _trial_axis(axes[1], paper_rows, PAPER_CONNECTED, "s-bots connected",
                "the paper (Sec. 4.3: trials 3, 12, 29 missed one s-bot, trial 18 two)", "tab:gray", 6.5)
    fig.tight_layout()
    paths.append(_save(fig, out / "fig9a.png"))
    fig, ax = plt.subplots(figsize=(8, 3))
    _trial_axis(ax, rows, [r["sbot_connections"] for r in rows], "s-bot to s-bot connections",
                f"Fig. 9b: s-bot to s-bot connections{suffix}", "tab:green", robots + 0.5)
    paths.append(_save(fig, out / "fig9b.png"))
    fig, ax = plt.subplots(figsize=(8, 3.5))
    trials = [int(r["trial"]) + 1 for r in rows]
    assembly = np.array([r["assembly_time"] for r in rows], dtype=float)
    transport = np.array([r["transport_time"] for r in rows], dtype=float)
    shown = np.isfinite(assembly)
    ax.bar(np.array(trials)[shown], assembly[shown], color="tab:blue", label="self-assembling")
    ax.bar(np.array(trials)[shown], np.nan_to_num(transport[shown]), bottom=assembly[shown], color="tab:orange",
           label="transporting")
    for t, a, tr in zip(np.array(trials)[shown], assembly[shown], transport[shown]):
        if not np.isfinite(tr):
            ax.annotate("x", (t, a), ha="center", va="bottom", color="tab:red")
    ax.set_xticks(trials)
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xlabel("trial (not shown: not every s-bot connected; x: transport failed)")
    ax.set_ylabel("time (s)")
    ax.set_ylim(0, params.LIFESPAN)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Fig. 9c: time spent self-assembling and transporting{suffix}")
    paths.append(_save(fig, out / "fig9c.png"))
    return paths


def prey_paths(paths: list[np.ndarray], successes: list[bool], path: str | Path, label: str = "") -> Path:
    """Every trial's prey path (x, y in m) in the arena, with the target zone."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.add_patch(plt.Circle((params.BEACON_DISTANCE, 0), params.TARGET_ZONE_RADIUS, color="gold", alpha=0.25,
                            label="target zone"))
    ax.plot([params.BEACON_DISTANCE], [0], marker="*", color="goldenrod", markersize=14, linestyle="none", label="beacon")
    for xy, ok in zip(paths, successes):
        ax.plot(xy[:, 1], xy[:, 2], color="tab:green" if ok else "tab:red", alpha=0.7, linewidth=1)
    ax.plot([], [], color="tab:green", label="success")
    ax.plot([], [], color="tab:red", label="failure")
    ax.set_aspect("equal")
    ax.set_xlim(-0.5, 3.4)
    ax.set_ylim(-1.2, 1.2)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="lower left", fontsize=7)
    ax.set_title("Prey paths" + (f" ({label})" if label else ""))
    return _save(fig, Path(path))
