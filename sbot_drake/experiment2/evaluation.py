"""Evaluating genotypes: one interface, three backends.

    evaluator.evaluate(genotypes, generation) -> Evaluation(fitness, outcomes)

Every genotype of a generation meets the same `trials` trials, seeded by
`evolution.trial_seeds(run_seed, generation, trials)`; a genotype's fitness is the mean of
its trials' F_theta (Eq. 4), a diverged trial counting 0. The trials run in the batched
engine (experiment2/engine.py), where a trial's result does not depend on its batch or
slot, so every backend and any number of workers give the same numbers (tested):

- `serial`: one engine in this process: the reference.
- `process` (default): spawned worker processes, each building its engine once; the
  trials are dealt out in chunks. A worker that dies is replaced and its chunk rerun (up to
  MAX_RESTARTS times per generation).
- `ray`: one Ray actor per worker, each building its engine once, on a local Ray instance
  or a cluster (`ray start --head` on one machine, `ray start --address=HEAD:6379` on the
  others, then `--backend ray --address HEAD:6379`); lost actors are restarted by Ray and
  their chunks retried. Needs the optional extra: pip install -e '.[ray]'.
"""
from __future__ import annotations

import concurrent.futures
import multiprocessing
from dataclasses import dataclass

import numpy as np

from sbot_drake.evolution import trial_seeds
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import decode_genotype

BACKENDS = ("serial", "process", "ray")
DEFAULT_SCENES = 16  # scenes per engine: the best K measured (README, "Evaluation at scale")
MAX_RESTARTS = 3
CHUNKS_PER_WORKER = 4


@dataclass(frozen=True)
class EvaluationSettings:
    """How a genotype is evaluated: `trials` trials of `cycles` cycles (0.1 s each), seeds
    from `run_seed` and the generation; `scenes` per engine (does not change results)."""

    run_seed: int = 0
    trials: int = 5
    cycles: int = corridor.CYCLES
    scenes: int = DEFAULT_SCENES


@dataclass
class Evaluation:
    """fitness (P,): each genotype's mean trial fitness; outcomes[p][t]: trial summaries."""

    fitness: np.ndarray
    outcomes: list

    @property
    def diverged(self) -> int:
        return sum(1 for row in self.outcomes for o in row if o["status"] != "ok")


def make_tasks(genotypes, seeds, cycles: int):
    """One TrialTask per (genotype, seed), genotype-major, labelled (p, t)."""
    from sbot_drake.experiment2.engine import TrialTask

    flats = [decode_genotype(bits).flat() for bits in genotypes]
    return [TrialTask(flat, int(seed), cycles, label=(p, t)) for p, flat in enumerate(flats) for t, seed in enumerate(seeds)]


def _collect(outcomes, population: int, trials: int) -> Evaluation:
    table = [[None] * trials for _ in range(population)]
    for outcome in outcomes:
        p, t = outcome.label
        table[p][t] = outcome.summary()
    fitness = np.array([[cell["fitness"] for cell in row] for row in table]).mean(axis=1) if trials else np.zeros(population)
    return Evaluation(fitness, table)


def _chunks(items: list, count: int) -> list[list]:
    """`items` in `count` contiguous chunks of near-equal size (none empty)."""
    count = max(1, min(count, len(items)))
    bounds = np.linspace(0, len(items), count + 1).round().astype(int)
    return [items[a:b] for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


class Evaluator:
    """Base: settings, the trial list of a generation, and result collection."""

    def __init__(self, settings: EvaluationSettings):
        self.settings = settings

    def evaluate(self, genotypes, generation: int) -> Evaluation:
        s = self.settings
        seeds = trial_seeds(s.run_seed, generation, s.trials)
        tasks = make_tasks(genotypes, seeds, s.cycles)
        return _collect(self.run_tasks(tasks), len(genotypes), s.trials)

    def run_tasks(self, tasks):  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SerialEvaluator(Evaluator):
    """The reference: one engine in this process."""

    def __init__(self, settings: EvaluationSettings):
        super().__init__(settings)
        self._engine = None

    def run_tasks(self, tasks):
        if self._engine is None:
            from sbot_drake.experiment2.engine import BatchedCorridor

            self._engine = BatchedCorridor(self.settings.scenes)
        return self._engine.run(tasks)


_WORKER_ENGINE = None


def _init_worker(scenes: int) -> None:
    global _WORKER_ENGINE
    from sbot_drake.experiment2.engine import BatchedCorridor

    _WORKER_ENGINE = BatchedCorridor(scenes)


def _run_chunk(tasks):
    return _WORKER_ENGINE.run(tasks)


class ProcessEvaluator(Evaluator):
    """Spawned worker processes, each with its own engine built once (module docstring)."""

    def __init__(self, settings: EvaluationSettings, workers: int = 2):
        super().__init__(settings)
        if workers < 1:
            raise ValueError(f"workers must be >= 1, not {workers}")
        self.workers = workers
        self._executor = None
        self.restarts = 0

    def _pool(self):
        if self._executor is None:
            self._executor = concurrent.futures.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"),
                initializer=_init_worker, initargs=(self.settings.scenes,))
        return self._executor

    def run_tasks(self, tasks):
        chunks = _chunks(list(tasks), self.workers * CHUNKS_PER_WORKER)
        results = [None] * len(chunks)
        for attempt in range(MAX_RESTARTS + 1):
            pool = self._pool()
            futures = {pool.submit(_run_chunk, chunks[k]): k for k in range(len(chunks)) if results[k] is None}
            broken = False
            for future in concurrent.futures.as_completed(futures):
                try:
                    results[futures[future]] = future.result()
                except concurrent.futures.process.BrokenProcessPool:
                    broken = True
            if not broken:
                return [outcome for chunk in results for outcome in chunk]
            # A worker died (killed, out of memory): start fresh workers, rerun what is missing.
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None
            self.restarts += 1
        raise RuntimeError(f"worker processes died {MAX_RESTARTS + 1} times in one generation; giving up")

    def close(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None


class RayEvaluator(Evaluator):
    """Ray actors, each with its own engine built once (module docstring)."""

    def __init__(self, settings: EvaluationSettings, workers: int = 2, address: str | None = None):
        super().__init__(settings)
        try:
            import ray
        except ImportError:
            raise RuntimeError("the ray backend needs Ray: pip install -e '.[ray]'") from None
        self._ray = ray
        if not ray.is_initialized():
            ray.init(address=address, include_dashboard=False, log_to_driver=False,
                     runtime_env={"env_vars": {"PYTHONHASHSEED": "0"}})
        actor = ray.remote(max_restarts=MAX_RESTARTS, max_task_retries=MAX_RESTARTS)(_RayWorker)
        self._actors = [actor.remote(settings.scenes) for _ in range(workers)]
        self.workers = workers

    def run_tasks(self, tasks):
        from ray.util import ActorPool

        chunks = _chunks(list(tasks), self.workers * CHUNKS_PER_WORKER)
        pool = ActorPool(self._actors)
        results = list(pool.map(lambda actor, chunk: actor.run.remote(chunk), chunks))
        return [outcome for chunk in results for outcome in chunk]

    def close(self) -> None:
        for actor in self._actors:
            self._ray.kill(actor)
        self._actors = []


class _RayWorker:
    def __init__(self, scenes: int):
        from sbot_drake.experiment2.engine import BatchedCorridor

        self.engine = BatchedCorridor(scenes)

    def run(self, tasks):
        return self.engine.run(tasks)


def make_evaluator(backend: str, settings: EvaluationSettings, workers: int = 2, address: str | None = None) -> Evaluator:
    """The evaluator of `backend` ('serial', 'process' or 'ray')."""
    if backend == "serial":
        return SerialEvaluator(settings)
    if backend == "process":
        return ProcessEvaluator(settings, workers)
    if backend == "ray":
        return RayEvaluator(settings, workers, address)
    raise ValueError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
