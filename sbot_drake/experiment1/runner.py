"""Many Experiment 1 trials in worker processes, and the files they leave.

`run_trials(config, out_dir)` runs `config.trials` trials of one configuration (start
rule, disabled s-bots, profile) in `config.workers` processes (sbot_drake.parallel; each
process builds one batched engine once, experiment1/engine.py, whose records equal the
per-s-bot cluster's trial runner's). Trial k's seed is `trial_seeds(seed, 0, trials)[k]`
(SeedSequence), so trial k meets the same start configuration under every configuration
and the results do not depend on the number of workers. A trial ends when the prey
enters the target zone or after `duration` s.

Files (in out_dir): trials.csv and trials.json (one row per trial, metrics.TrialMetrics;
the JSON also holds the run's seed, command and configuration), and per trial
trials/NN/ prey_path.csv (t, x, y, yaw of the prey every 0.5 s) and events.csv.
"""
from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from sbot_drake import params
from sbot_drake.evolution import trial_seeds
from sbot_drake.experiment1.metrics import TrialMetrics, measure
from sbot_drake.experiment1.setup import prey_in_target_zone, transport_scenario
from sbot_drake.parallel import WorkerPool

PATH_EVERY = 5  # control steps between saved prey-path rows (0.5 s)
TRANSPORT_SCENES = 1  # scenes per batched engine: planar trials are plant-bound, and a parked scene (a chunk's tail) still steps its plant; results do not depend on it


@dataclass(frozen=True)
class TransportConfig:
    """One configuration of the experiment: `trials` trials from `seed`."""

    trials: int = 30
    seed: int = 1
    workers: int = 2
    start_rule: str = "paper"
    disabled: tuple[int, ...] = ()
    duration: float = params.LIFESPAN
    profile: str = "planar"
    weights: tuple[float, ...] = ()  # empty: the shipped evolved weights
    noise: bool = True

    def scenario(self):
        return transport_scenario(self.start_rule, self.disabled, self.weights, self.profile, self.duration, self.noise)

    def seeds(self) -> list[int]:
        return trial_seeds(self.seed, 0, self.trials)

    def describe(self) -> str:
        broken = f", s-bot {self.disabled[0]} disabled" if self.disabled else ""
        return f"rule {self.start_rule}{broken}"


@dataclass
class TrialResult:
    metrics: TrialMetrics
    prey_path: np.ndarray  # (K, 4): t (s), x, y (m), yaw (rad)
    events: list = field(default_factory=list)


class TransportWorker:
    """A worker process's batched engine (experiment1/engine.py, TRANSPORT_SCENES scenes),
    built once. Task: a list of (trial index, seed) -> the list of their TrialResults."""

    def __init__(self, config: TransportConfig):
        from sbot_drake.experiment1.engine import BatchedArena

        self.config = config
        self.engine = BatchedArena(config.scenario(), TRANSPORT_SCENES, stop=lambda scene: prey_in_target_zone(scene.prey_xy))

    def __call__(self, tasks) -> list[TrialResult]:
        from sbot_drake.experiment1.engine import ArenaTask

        outcomes = self.engine.run([ArenaTask(int(seed), label=int(trial)) for trial, seed in tasks])
        return [self._result(outcome) for outcome in outcomes]

    def _result(self, outcome) -> TrialResult:
        record = outcome.record
        blocked = sum(1 for s in outcome.modules if s.connected_at >= 0 and s.pulling_since < 0)
        metrics = measure(record, outcome.label, self.config.disabled, blocked)
        path = np.column_stack([record.times, record.prey])[::PATH_EVERY]
        if len(record.times) % PATH_EVERY != 1:
            path = np.vstack([path, np.append(record.times[-1], record.prey[-1])])
        return TrialResult(metrics, path, list(record.events))


def run_trials(config: TransportConfig, out_dir: str | Path | None = None, progress=None,
               command: str = "", backend: str = "process", address: str | None = None) -> list[TrialResult]:
    """Run the configuration's trials on `backend` (parallel.WorkerPool's: serial, process,
    ray at `address`); write the files when `out_dir` is given (with `command`, the command
    line that ran them). `progress(done, total)` as trials finish."""
    tasks = list(enumerate(config.seeds()))
    with WorkerPool(TransportWorker, config.workers, init_args=(config,), backend=backend, address=address) as pool:
        # Chunks as large as an engine's batch: with one scene, one trial per task, so
        # progress is reported per trial and no scene idles at a chunk's end.
        results = pool.map_chunked(tasks, progress=progress, chunk_size=TRANSPORT_SCENES)
    if out_dir is not None:
        write_trials(config, results, out_dir, command)
    return results


def write_trials(config: TransportConfig, results: list[TrialResult], out_dir: str | Path,
                 command: str = "") -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = [r.metrics.row() for r in results]
    with open(out / "trials.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    meta = {"config": asdict(config), "seeds": config.seeds(), "command": command,
            "written": time.strftime("%Y-%m-%d %H:%M:%S")}
    (out / "trials.json").write_text(json.dumps({**meta, "trials": [_json_row(r) for r in rows]}, indent=1) + "\n")
    for r in results:
        folder = out / "trials" / f"{r.metrics.trial:02d}"
        folder.mkdir(parents=True, exist_ok=True)
        with open(folder / "prey_path.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["t", "x", "y", "yaw"])
            writer.writerows([[f"{t:.1f}", f"{x:.4f}", f"{y:.4f}", f"{a:.4f}"] for t, x, y, a in r.prey_path])
        with open(folder / "events.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["t", "robot", "event", "target"])
            writer.writerows([[f"{t:.2f}", i, kind, target] for t, i, kind, target in r.events])
    return [out / "trials.csv", out / "trials.json"]


def _json_row(row: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()}


def load_trials(out_dir: str | Path) -> list[dict]:
    """The rows of a finished run's trials.json (nan for missing values)."""
    path = Path(out_dir) / "trials.json"
    try:
        data = json.loads(path.read_text())
        rows = data["trials"]
    except FileNotFoundError:
        raise ValueError(f"{path}: no such results file") from None
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a trials.json of `sbot-drake transport`: {error}") from None
    return [{k: (math.nan if v is None else v) for k, v in row.items()} for row in rows]
