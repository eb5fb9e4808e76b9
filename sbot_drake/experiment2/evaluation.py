"""Evaluating genotypes: one interface, three backends.

    evaluator.evaluate(genotypes, generation) -> Evaluation(fitness, outcomes)

Every genotype of a generation meets the same `trials` trials, seeded by
`evolution.trial_seeds(run_seed, generation, trials)`; a genotype's fitness is the mean of
its trials' F_theta (Eq. 4), a diverged trial counting 0. The trials run in the batched
engine (experiment2/engine.py) of the run's profile (`fast` or `fast-wheels`), where a trial's result does not depend on its batch or
slot, so every backend and any number of workers give the same numbers (tested):

- `serial`: one engine in this process: the reference.
- `process` (default): spawned worker processes, each building its engine once; the
  trials are dealt out in chunks. A worker that dies is replaced and its chunk rerun.
- `ray`: one Ray actor per worker, each building its engine once, on a local Ray instance
  or a cluster (`ray start --head` on one machine, `ray start --address=HEAD:6379` on the
  others, then `--backend ray --address HEAD:6379`); lost actors are restarted by Ray and
  their chunks retried. Needs the optional extra: pip install -e '.[ray]'.
All three are `sbot_drake.parallel.WorkerPool`'s backends, the pool Experiment 1 uses too.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sbot_drake.evolution import trial_seeds
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import decode_genotype
from sbot_drake.parallel import WorkerPool, check_backend

DEFAULT_SCENES = 16  # scenes per engine: the best K measured (README, "Evaluation at scale")
CHUNKS_PER_WORKER = 4


@dataclass(frozen=True)
class EvaluationSettings:
    """How a genotype is evaluated: `trials` trials of `cycles` cycles (0.1 s each), seeds
    from `run_seed` and the generation, in `profile` (corridor.EVOLUTION_PROFILES); `scenes`
    per engine (does not change results)."""

    run_seed: int = 0
    trials: int = 5
    cycles: int = corridor.CYCLES
    scenes: int = DEFAULT_SCENES
    profile: str = corridor.PROFILE


@dataclass
class Evaluation:
    """fitness (P,): each genotype's mean trial fitness; outcomes[p][t]: trial summaries."""

    fitness: np.ndarray
    outcomes: list

    @property
    def diverged(self) -> int:
        return sum(1 for row in self.outcomes for o in row if o["status"] != "ok")


def make_tasks(networks, seeds, cycles: int):
    """One TrialTask per (network, seed), network-major, labelled (p, t); `networks` are
    the 225 CTRNN parameters each."""
    from sbot_drake.experiment2.engine import TrialTask

    return [TrialTask(np.asarray(flat, dtype=float), int(seed), cycles, label=(p, t))
            for p, flat in enumerate(networks) for t, seed in enumerate(seeds)]


def outcome_table(outcomes, population: int, trials: int) -> list[list]:
    """The outcomes of `make_tasks`' trials as table[p][t] (network p, trial t), from their labels."""
    table = [[None] * trials for _ in range(population)]
    for outcome in outcomes:
        p, t = outcome.label
        table[p][t] = outcome
    return table


def _collect(outcomes, population: int, trials: int) -> Evaluation:
    table = [[outcome.summary() for outcome in row] for row in outcome_table(outcomes, population, trials)]
    fitness = np.array([[cell["fitness"] for cell in row] for row in table]).mean(axis=1) if trials else np.zeros(population)
    return Evaluation(fitness, table)


class Evaluator:
    """Base: settings, the trial list of a generation, and result collection."""

    def __init__(self, settings: EvaluationSettings):
        self.settings = settings

    def evaluate(self, genotypes, generation: int) -> Evaluation:
        """Fitness of bit-string genotypes (the GA's)."""
        return self.evaluate_networks([decode_genotype(bits).flat() for bits in genotypes], generation)

    def evaluate_networks(self, networks, generation: int) -> Evaluation:
        """Fitness of networks given as their 225 real parameters (CMA-ES's)."""
        s = self.settings
        seeds = trial_seeds(s.run_seed, generation, s.trials)
        tasks = make_tasks(networks, seeds, s.cycles)
        return _collect(self.run_tasks(tasks), len(networks), s.trials)

    def run_tasks(self, tasks):  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class BatchWorker:
    """A worker of the pool: one batched engine of `scenes` scenes in `profile`, built once;
    task: a list of TrialTasks."""

    def __init__(self, scenes: int, profile: str = corridor.PROFILE):
        from sbot_drake.experiment2.engine import BatchedCorridor

        self.engine = BatchedCorridor(scenes, profile=profile)

    def __call__(self, tasks):
        return self.engine.run(tasks)


class PoolEvaluator(Evaluator):
    """Trials dealt out in chunks to a `parallel.WorkerPool` of batched engines on any
    backend (module docstring)."""

    def __init__(self, settings: EvaluationSettings, backend: str = "process", workers: int = 2,
                 address: str | None = None):
        super().__init__(settings)
        self.pool = WorkerPool(BatchWorker, workers, (settings.scenes, settings.profile), backend=backend, address=address)

    @property
    def restarts(self) -> int:
        return self.pool.restarts

    def run_tasks(self, tasks):
        return self.pool.map_chunked(tasks, CHUNKS_PER_WORKER)

    def close(self) -> None:
        self.pool.close()


def make_evaluator(backend: str, settings: EvaluationSettings, workers: int = 2, address: str | None = None) -> Evaluator:
    """The evaluator of `backend` ('serial', 'process' or 'ray') with `workers` workers."""
    return PoolEvaluator(settings, check_backend(backend), workers, address)
