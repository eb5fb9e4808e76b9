"""The record of an evolutionary run: fitness per generation, best genotype, final population.

`write_fitness_csv` writes the fitness curve (columns generation,best,mean,worst) and
`plot_fitness` draws it to a PNG with matplotlib's Agg canvas (no display, no pyplot).
Fitness is in whatever units the evaluation function returns (for Exp. 2, F in [0, 1]).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class GenerationStats:
    """Fitness of one evaluated generation (0 = the random initial population)."""

    generation: int
    best: float
    mean: float
    worst: float
    best_ever: float  # best fitness found in generations 0..generation


@dataclass
class History:
    """The result of `GeneticAlgorithm.run`.

    ``generation[i]``, ``best[i]``, ``mean[i]``, ``worst[i]``: the fitness statistics of the
    i-th evaluated generation. ``best_genotype`` is the genotype with the highest fitness
    ever evaluated (the earliest one on ties), found in ``best_generation``, with fitness
    ``best_fitness`` and decoded parameters ``best_params``. ``final_population`` and
    ``final_fitness`` are the last evaluated generation, in population order.
    """

    generation: list[int] = field(default_factory=list)
    best: list[float] = field(default_factory=list)
    mean: list[float] = field(default_factory=list)
    worst: list[float] = field(default_factory=list)
    best_fitness: float = -math.inf
    best_generation: int = -1
    best_genotype: np.ndarray | None = None
    best_params: np.ndarray | None = None
    final_population: list[np.ndarray] = field(default_factory=list)
    final_fitness: list[float] = field(default_factory=list)

    @property
    def num_generations(self) -> int:
        """How many generations have been evaluated."""
        return len(self.generation)

    def stats(self, i: int = -1) -> GenerationStats:
        """The statistics of the i-th evaluated generation (default: the last)."""
        return GenerationStats(self.generation[i], self.best[i], self.mean[i], self.worst[i],
                               max(self.best[: (i % len(self.best)) + 1]))


def write_fitness_csv(history: History, path: str | Path) -> Path:
    """Write the fitness curve: header ``generation,best,mean,worst``, one row a generation."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["generation", "best", "mean", "worst"])
        for row in zip(history.generation, history.best, history.mean, history.worst):
            writer.writerow([row[0]] + [repr(float(v)) for v in row[1:]])
    return path


def read_fitness_csv(path: str | Path) -> History:
    """The fitness curve written by `write_fitness_csv` (only the four curves are filled)."""
    history = History()
    with Path(path).open(newline="") as handle:
        for row in csv.DictReader(handle):
            history.generation.append(int(row["generation"]))
            history.best.append(float(row["best"]))
            history.mean.append(float(row["mean"]))
            history.worst.append(float(row["worst"]))
    return history


def plot_fitness(history: History, path: str | Path, title: str = "Fitness") -> Path:
    """Plot best, mean and worst fitness against generation to a PNG at ``path``."""
    # A bare Figure draws with the Agg canvas and leaves pyplot's global backend alone.
    from matplotlib.figure import Figure

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure = Figure(figsize=(7, 4), dpi=100)
    axes = figure.add_subplot()
    axes.plot(history.generation, history.best, label="best", color="tab:green")
    axes.plot(history.generation, history.mean, label="mean", color="tab:blue")
    axes.plot(history.generation, history.worst, label="worst", color="tab:red", alpha=0.6)
    axes.set_xlabel("generation")
    axes.set_ylabel("fitness")
    axes.set_title(title)
    axes.grid(True, alpha=0.3)
    axes.legend(loc="best")
    figure.tight_layout()
    figure.savefig(path, format="png")
    return path
