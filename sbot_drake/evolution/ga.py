"""A generational genetic algorithm on bit strings: truncation selection, elitism, mutation.

The algorithm of Exp. 2 (Tuci et al. 2006, sec. 5.1.2; docs/PAPER.md, Experiment 2): a random
population of 100 genotypes; in every generation the best 20 are selected, each is copied
once unchanged (elitism) and generates 4 offspring mutated with a 5% probability of
flipping each bit; no recombination. Every genotype, elites included, is evaluated anew in
each generation (so with a noisy evaluation the best fitness need not rise monotonically).

Selection ranks by fitness, highest first; ties keep population order (stable sort), so a
run is fully determined by its seed and its evaluation function. The next population lists
the elites first (in rank order), then the offspring, parent by parent in rank order.

Random numbers: generation g's population is drawn from its own stream
``generation_rng(seed, g)`` (generation 0: the random initial population; g > 0: the
mutations producing g from g - 1). So resuming from a checkpoint after generation g gives
exactly the run that never stopped. Trials should be seeded with `trial_seeds`, whose
streams are disjoint from the GA's.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from sbot_drake.evolution.checkpoint import (
    CheckpointError,
    load_checkpoint,
    save_checkpoint,
)
from sbot_drake.evolution.genome import Encoding
from sbot_drake.evolution.history import GenerationStats, History

EvaluateFn = Callable[[list[np.ndarray], int], Sequence[float]]
"""evaluate(genotypes, generation) -> one fitness per genotype (higher is better)."""

ProgressFn = Callable[[GenerationStats], None]

# The first word of the SeedSequence spawn keys: separates the GA's own random numbers
# from the trial seeds handed to the evaluation.
_GA_STREAM = 0
_TRIAL_STREAM = 1


def _check_int(name: str, value: Any, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")


@dataclass(frozen=True)
class GAConfig:
    """Parameters of the GA (defaults: the paper's Exp. 2).

    population: genotypes per generation. parents: how many of the best reproduce.
    offspring_per_parent: mutated children of each parent. elitism: each parent is also
    copied once unchanged. mutation_rate: probability of flipping each bit of a child.
    generations: how many generations are evaluated (generation 0 is the random one).
    seed: the run's seed, from which every random number of the run derives.
    Requires population == parents * (offspring_per_parent + elitism).
    """

    population: int = 100
    parents: int = 20
    offspring_per_parent: int = 4
    elitism: bool = True
    mutation_rate: float = 0.05
    generations: int = 1000
    seed: int = 0

    def __post_init__(self) -> None:
        _check_int("population", self.population, 1)
        _check_int("parents", self.parents, 1)
        _check_int("offspring_per_parent", self.offspring_per_parent, 0)
        _check_int("generations", self.generations, 1)
        _check_int("seed", self.seed, 0)
        if not isinstance(self.elitism, bool):
            raise TypeError(f"elitism must be True or False, got {self.elitism!r}")
        rate = self.mutation_rate
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 <= rate <= 1:
            raise ValueError(f"mutation_rate must be a probability in [0, 1], got {rate!r}")
        per_parent = self.offspring_per_parent + int(self.elitism)
        if self.population != self.parents * per_parent:
            raise ValueError(
                f"population ({self.population}) must equal parents ({self.parents}) x "
                f"(offspring_per_parent ({self.offspring_per_parent}) + elitism "
                f"({int(self.elitism)})) = {self.parents * per_parent}"
            )

    @classmethod
    def elitist(cls, population: int, parents: int, generations: int, seed: int) -> GAConfig:
        """The paper's scheme at any size: the best `parents` are copied once and each makes
        population / parents - 1 mutants (5% bit flips). ValueError unless parents divides
        population."""
        if population % parents:
            raise ValueError(f"population ({population}) must be a multiple of parents ({parents})")
        return cls(population=population, parents=parents, offspring_per_parent=population // parents - 1,
                   elitism=True, mutation_rate=0.05, generations=generations, seed=seed)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GAConfig:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown GAConfig fields {unknown}")
        return cls(**data)


def generation_rng(seed: int, generation: int) -> np.random.Generator:
    """The GA's random generator for producing generation ``generation`` of run ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_GA_STREAM, generation)))


def trial_seeds(run_seed: int, generation: int, count: int) -> list[int]:
    """``count`` trial seeds (ints in [0, 2^32)) for ``generation`` of run ``run_seed``.

    Every genotype of a generation should meet the same trials (the paper's evaluation
    compares genotypes on equal terms); the trials change from generation to generation.
    Deterministic: numpy SeedSequence(run_seed, spawn_key=(1, generation)).
    """
    _check_int("count", count, 0)
    sequence = np.random.SeedSequence(run_seed, spawn_key=(_TRIAL_STREAM, generation))
    return [int(s) for s in sequence.generate_state(count, dtype=np.uint32)]


def select_ranking(fitness: Sequence[float]) -> np.ndarray:
    """Population indices from best to worst fitness (stable: ties keep their order)."""
    return np.argsort(-np.asarray(fitness, dtype=float), kind="stable")


def reproduce(
    population: Sequence[np.ndarray],
    fitness: Sequence[float],
    config: GAConfig,
    rng: np.random.Generator,
) -> list[np.ndarray]:
    """The next generation: elites of the best ``config.parents`` (if elitism), then each
    parent's ``offspring_per_parent`` children with independent bit flips."""
    ranking = select_ranking(fitness)[: config.parents]
    parents = [np.asarray(population[i], dtype=np.uint8) for i in ranking]
    children: list[np.ndarray] = [p.copy() for p in parents] if config.elitism else []
    for parent in parents:
        flips = rng.random((config.offspring_per_parent, parent.size)) < config.mutation_rate
        children.extend(np.where(flips, 1 - parent, parent).astype(np.uint8))
    return children


class GeneticAlgorithm:
    """Run the GA of the module docstring.

    ``evaluate(genotypes, generation)`` gets the whole population of a generation (a list
    of uint8 arrays, which it must not modify) and returns one finite-or-infinite,
    non-NaN fitness per genotype; it chooses its trials itself, e.g. with
    ``trial_seeds(config.seed, generation, 5)``, and may farm them out to a `WorkerPool`.
    """

    def __init__(self, encoding: Encoding, config: GAConfig, evaluate: EvaluateFn) -> None:
        self.encoding = encoding
        self.config = config
        self.evaluate = evaluate

    def initial_population(self) -> list[np.ndarray]:
        """Generation 0: ``population`` genotypes of fair random bits."""
        rng = generation_rng(self.config.seed, 0)
        return [self.encoding.random(rng) for _ in range(self.config.population)]

    def _evaluate(self, population: list[np.ndarray], generation: int) -> list[float]:
        values = self.evaluate([bits.copy() for bits in population], generation)
        fitness = [float(v) for v in values]
        if len(fitness) != len(population):
            raise ValueError(f"evaluate returned {len(fitness)} fitness values for "
                             f"{len(population)} genotypes (generation {generation})")
        bad = [i for i, f in enumerate(fitness) if math.isnan(f)]
        if bad:
            raise ValueError(f"evaluate returned NaN fitness for genotypes {bad[:10]} "
                             f"(generation {generation})")
        return fitness

    def _record(self, history: History, generation: int, population: list[np.ndarray],
                fitness: list[float]) -> None:
        values = np.asarray(fitness)
        history.generation.append(generation)
        history.best.append(float(values.max()))
        history.mean.append(float(values.mean()))
        history.worst.append(float(values.min()))
        top = int(select_ranking(values)[0])
        if history.best_genotype is None or values[top] > history.best_fitness:
            history.best_fitness = float(values[top])
            history.best_generation = generation
            history.best_genotype = population[top].copy()
            history.best_params = self.encoding.decode(population[top])
        history.final_population = [bits.copy() for bits in population]
        history.final_fitness = list(fitness)

    def run(
        self,
        progress: ProgressFn | None = None,
        checkpoint_path: str | Path | None = None,
        resume: bool = False,
    ) -> History:
        """Evaluate ``config.generations`` generations and return the `History`.

        With ``checkpoint_path`` the state is saved (atomically) after every generation. A
        fresh run (``resume=False``) refuses to overwrite an existing checkpoint
        (CheckpointError); ``resume=True`` continues from it (it must exist and match this
        run's config and encoding; ``generations`` may be larger than before, to extend a
        run). ``progress(stats)`` is called after each evaluated generation.
        """
        config = self.config
        path = Path(checkpoint_path) if checkpoint_path is not None else None
        if resume:
            if path is None:
                raise ValueError("resume=True needs a checkpoint_path")
            state = load_checkpoint(path, config, self.encoding)
            if state.generation >= config.generations:
                raise CheckpointError(
                    f"{path}: checkpoint is at generation {state.generation}, beyond the "
                    f"{config.generations} generations of this run")
            history = state.history
            population, fitness = state.population, state.fitness
            generation = state.generation
        else:
            if path is not None and path.exists():
                raise CheckpointError(f"{path}: checkpoint already exists; resume it or "
                                      f"remove it to start a new run")
            history = History()
            generation = 0
            population = self.initial_population()
            fitness = self._evaluate(population, generation)
            self._record(history, generation, population, fitness)
            self._after_generation(history, path, generation, population, fitness, progress)

        while generation + 1 < config.generations:
            generation += 1
            population = reproduce(population, fitness, config,
                                   generation_rng(config.seed, generation))
            fitness = self._evaluate(population, generation)
            self._record(history, generation, population, fitness)
            self._after_generation(history, path, generation, population, fitness, progress)
        return history

    def _after_generation(self, history: History, path: Path | None, generation: int,
                          population: list[np.ndarray], fitness: list[float],
                          progress: ProgressFn | None) -> None:
        if path is not None:
            save_checkpoint(path, self.config, self.encoding, generation, population,
                            fitness, history)
        if progress is not None:
            progress(history.stats())
