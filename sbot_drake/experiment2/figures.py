"""Figures of Experiment 2 (PNG, matplotlib's Agg canvas; pyplot's state is left alone)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _figure(width=7.0, height=4.0):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100)


def plot_fig12(history, path, title: str = "Experiment 2") -> Path:
    """Fig. 12: best fitness and mean fitness of the population per generation. The paper
    plots a "normalized" mean without saying how it normalised; ours is the plain mean, on
    F's own scale (at most 1; below 0 only for s-bots that end behind their start, Eq. 5),
    the same axis as the best (docs/CHOICES.md, "Fig. 12")."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure = _figure()
    axes = figure.add_subplot()
    axes.plot(history.generation, history.best, label="best", color="black")
    axes.plot(history.generation, history.mean, label="mean", color="grey", linestyle="--")
    axes.set_xlabel("generation")
    axes.set_ylabel("fitness F")
    axes.set_ylim(0, max(1e-3, float(np.max(history.best)) * 1.1) if history.best else 1)
    axes.set_title(title)
    axes.grid(True, alpha=0.3)
    axes.legend(loc="best")
    figure.tight_layout()
    figure.savefig(path, format="png")
    return path
