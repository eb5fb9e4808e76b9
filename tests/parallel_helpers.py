"""Picklable, importable helpers for tests/test_parallel.py (spawned children import them)."""
from __future__ import annotations

import os

import numpy as np


class SeededWorker:
    """A worker whose result depends only on the task: (task seed) -> a few random draws.

    ``builds`` counts how many times this process built a worker (to check reuse)."""

    builds = 0

    def __init__(self, scale: float = 1.0) -> None:
        SeededWorker.builds += 1
        self.scale = scale
        self.calls = 0

    def __call__(self, task: dict) -> dict:
        if task.get("sleep"):
            import time

            time.sleep(task["sleep"])
        if task.get("fail"):
            raise ValueError(f"boom in task with seed {task['seed']}")
        self.calls += 1
        rng = np.random.default_rng(task["seed"])
        return {"seed": task["seed"], "value": float(self.scale * rng.random()),
                "pid": os.getpid(), "calls": self.calls, "builds": SeededWorker.builds}


def make_worker(scale: float = 1.0) -> SeededWorker:
    return SeededWorker(scale)


def failing_factory() -> SeededWorker:
    raise RuntimeError("factory cannot build the simulator")


class BatchWorker:
    """A worker of lists, as the batched engines are: [seed, ...] -> [(seed, draw, batch size), ...]."""

    def __call__(self, seeds: list) -> list:
        return [(s, float(np.random.default_rng(s).random()), len(seeds)) for s in seeds]
