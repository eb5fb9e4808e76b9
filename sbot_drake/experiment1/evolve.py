"""Evolution of the assembly perceptron's 15 weights (Sec. 4.2.1; Groß and Dorigo 2004).

The paper's weights are not published, so we evolve them with this simulator and the
project's generational GA (`sbot_drake.evolution`, the same one Experiment 2 uses).

Evaluation (our design, documented in docs/CHOICES.md): a genotype drives every s-bot of a
short trial of the Experiment 1 arena (`EVOLUTION_ROBOTS` s-bots at random start points
and orientations, prey at the centre, `fast` profile, noise on, `EVOLUTION_DURATION` s).
Connected s-bots hold still (start rule "hold"): the assembly module is evaluated on its
own, as in Groß and Dorigo 2004, and its evaluation does not depend on the transport module.
Each s-bot scores

    f_s = 1 + (T - t_c) / T                    if it connected at t_c (to a red object),
    f_s = 0.5 * clip(1 - g_end / g_0, 0, 1)    otherwise (g: gap to the prey's edge, m),
    minus the fraction of the trial it spent touching an unconnected (blue) s-bot,

which rewards approaching and gripping red objects, fast, and keeping clear of blue ones.
A trial scores the mean over its s-bots, a genotype the mean over its trials; all
genotypes of a generation meet the same trials (seeds from the run seed and the
generation). Diverged trials score 0 and are counted.

After the run, the best `VALIDATION_CANDIDATES` genotypes of the last generation are
re-evaluated on `VALIDATION_TRIALS` fresh trials and the best of them is shipped, so a
lucky evaluation does not pick the weights.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sbot_drake import params
from sbot_drake.actuators.gripper import GripperStatus
from sbot_drake.controllers.weights import ASSEMBLY_ENCODING
from sbot_drake.evolution import GAConfig, GeneticAlgorithm, plot_fitness, save_genotype, trial_seeds
from sbot_drake.evolution.history import write_fitness_csv
from sbot_drake.experiment1.setup import transport_scenario
from sbot_drake.parallel import WorkerPool

EVOLUTION_ROBOTS = 4  # [choice] s-bots per evaluation trial (blue neighbours to avoid, chains)
EVOLUTION_DURATION = 40.0  # s [choice] long enough to find, approach and grip the prey
EVOLUTION_PROFILE = "fast"  # dt 0.1 s: 10x cheaper; connections are checked in planar later
VALIDATION_CANDIDATES = 5
VALIDATION_TRIALS = 10
TOUCH_GAP = 0.005  # m: two s-bots closer than this (edge to edge) touch
EVALUATION_SCENES = 4  # scenes per batched engine (results do not depend on it)


@dataclass(frozen=True)
class EvolutionSettings:
    """One evolution run: GA sizes, trials per genotype, workers."""

    seed: int = 1
    generations: int = 30
    population: int = 30
    parents: int = 6
    trials: int = 3
    duration: float = EVOLUTION_DURATION
    robots: int = EVOLUTION_ROBOTS
    workers: int = 2

    def ga_config(self) -> GAConfig:
        return GAConfig.elitist(self.population, self.parents, self.generations, self.seed)


def trial_fitness(record, duration: float) -> float:
    """The fitness of one evaluation trial (module docstring), from its TrialRecord."""
    if not record.ok:
        return 0.0
    n = record.num_robots
    scores = np.zeros(n)
    connected = record.gripper[:, :, 0] == GripperStatus.CONNECTED  # (T, N)
    for i in range(n):
        steps = np.flatnonzero(connected[:, i])
        if len(steps):
            scores[i] = 1.0 + (duration - record.times[steps[0]]) / duration
        else:
            gap = np.linalg.norm(record.poses[:, i, :2] - record.prey[:, :2], axis=1) - params.PREY_RADIUS - params.SBOT_RADIUS
            scores[i] = 0.5 * float(np.clip(1.0 - gap[-1] / max(gap[0], 1e-6), 0.0, 1.0))
    xy = record.poses[:, :, :2]
    gaps = np.linalg.norm(xy[:, :, None, :] - xy[:, None, :, :], axis=-1) - 2 * params.SBOT_RADIUS  # (T, N, N)
    blue = ~connected
    touching_blue = (gaps < TOUCH_GAP) & blue[:, None, :] & blue[:, :, None]
    touching_blue[:, np.arange(n), np.arange(n)] = False
    scores -= touching_blue.any(axis=2).mean(axis=0)
    return float(scores.mean())


class AssemblyEvaluator:
    """A worker: one batched engine of the evaluation scenario (experiment1/engine.py,
    EVALUATION_SCENES scenes), built once per process. Task: a list of (weights (15,),
    seed) -> the list of their (fitness, diverged)."""

    def __init__(self, robots: int, duration: float):
        from sbot_drake.experiment1.engine import BatchedArena

        scenario = transport_scenario("hold", weights=np.zeros(15), profile=EVOLUTION_PROFILE, duration=duration,
                                      robots=robots)
        self.engine = BatchedArena(scenario, EVALUATION_SCENES)
        self.duration = duration

    def __call__(self, tasks) -> list[tuple[float, bool]]:
        from sbot_drake.experiment1.engine import ArenaTask

        outcomes = self.engine.run([ArenaTask(int(seed), tuple(np.asarray(weights, dtype=float))) for weights, seed in tasks])
        return [(trial_fitness(o.record, self.duration), not o.record.ok) for o in outcomes]


def evolve_assembly(settings: EvolutionSettings, out_dir: str | Path, resume: bool = False, log=print,
                    command: str = "", backend: str = "process", address: str | None = None) -> dict:
    """Run the evolution; write checkpoint.json, fitness.csv, fitness.png, the chosen
    genotype (assembly_weights.json) and run.json into `out_dir`, with `command` (the
    command line that ran it) in the provenance; trials run on `backend` (serial, process
    or ray at `address`: parallel.WorkerPool, the same results on each). Returns run.json's data."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    config = settings.ga_config()
    diverged = [0]
    started = time.perf_counter()
    with WorkerPool(AssemblyEvaluator, settings.workers, init_args=(settings.robots, settings.duration),
                    backend=backend, address=address) as pool:

        def evaluate_many(weight_rows, seeds):
            tasks = [(w, s) for w in weight_rows for s in seeds]
            results = pool.map_chunked(tasks)
            diverged[0] += sum(d for _, d in results)
            return np.array([f for f, _ in results]).reshape(len(weight_rows), len(seeds)).mean(axis=1)

        def evaluate(genotypes, generation):
            seeds = trial_seeds(settings.seed, generation, settings.trials)
            return list(evaluate_many([ASSEMBLY_ENCODING.decode(g) for g in genotypes], seeds))

        def progress(stats):
            elapsed = time.perf_counter() - started
            log(f"generation {stats.generation + 1}/{settings.generations}: best {stats.best:.3f} "
                f"mean {stats.mean:.3f} worst {stats.worst:.3f} (best ever {stats.best_ever:.3f}), {elapsed:.0f} s")

        ga = GeneticAlgorithm(ASSEMBLY_ENCODING, config, evaluate)
        history = ga.run(progress=progress, checkpoint_path=out / "checkpoint.json", resume=resume)
        # Validation: re-evaluate the best of the last generation on fresh trials.
        order = np.argsort(-np.asarray(history.final_fitness), kind="stable")[:VALIDATION_CANDIDATES]
        candidates = [history.final_population[k] for k in order]
        validation_seeds = trial_seeds(settings.seed + 1_000_003, 0, VALIDATION_TRIALS)
        scores = evaluate_many([ASSEMBLY_ENCODING.decode(g) for g in candidates], validation_seeds)
    best = int(np.argmax(scores))
    log(f"validation on {VALIDATION_TRIALS} fresh trials: {', '.join(f'{s:.3f}' for s in scores)}; chose candidate {best}")
    write_fitness_csv(history, out / "fitness.csv")
    plot_fitness(history, out / "fitness.png", title=f"Assembly module evolution (seed {settings.seed})")
    provenance = {
        "seed": settings.seed, "generations": settings.generations, "population": settings.population,
        "parents": settings.parents, "trials_per_genotype": settings.trials, "trial_duration_s": settings.duration,
        "robots_per_trial": settings.robots, "profile": EVOLUTION_PROFILE,
        "final_generation_fitness": float(history.final_fitness[order[best]]),
        "validation_fitness": float(scores[best]), "validation_trials": VALIDATION_TRIALS,
        "best_ever_fitness": float(history.best_fitness), "diverged_trials": int(diverged[0]),
        "command": command, "wall_s": round(time.perf_counter() - started, 1),
    }
    save_genotype(out / "assembly_weights.json", ASSEMBLY_ENCODING, candidates[best], provenance)
    (out / "run.json").write_text(json.dumps({"settings": settings.__dict__, **provenance}, indent=2) + "\n")
    return provenance
