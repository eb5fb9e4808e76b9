"""`sbot-drake evolve-ctrnn`: the evolution of Experiment 2 (Sec. 5.1.2).

The project's generational GA (sbot_drake.evolution.ga) with the paper's settings by
default: 100 random genotypes of 1800 bits; each generation the best 20 are copied once
(elitism) and each makes 4 mutants with 5% bit flips; no recombination; 1000 generations;
each genotype's clones drive the three s-bots of 5 trials of 600 cycles whose seeds derive
from (run seed, generation), in the profile the run is given (`--profile`: `fast`, the
default and the paper reproduction's, or `fast-wheels`, s-bots that grip sideways as treels
do; corridor.EVOLUTION_PROFILES). A run lives in one folder:

    run.json          the settings (checked on --resume) and every command line that worked on it
    checkpoint.json   the GA's state after the last finished generation (atomic writes)
    fitness.csv       best, mean, worst per generation       fitness.png  Fig. 12
    generations.csv   per generation: diverged trials, evaluations/s, the evaluation's wall s (both methods)
    best_genotype.json  the best genotype so far, with its provenance
(fitness.csv, fitness.png and best_genotype.json are rewritten after every generation.)

Killed at any moment, a run loses at most the generation in progress; `--resume` continues
it and ends bit-identical to a run that never stopped.
"""
from __future__ import annotations

import csv
import json
import time
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path

from sbot_drake.evolution import GAConfig, GeneticAlgorithm, save_genotype
from sbot_drake.evolution.checkpoint import CheckpointError, atomic_write_text, load_checkpoint
from sbot_drake.evolution.history import read_fitness_csv, write_fitness_csv
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.engine import ENGINE_VERSION
from sbot_drake.experiment2.evaluation import EvaluationSettings, make_evaluator
from sbot_drake.experiment2.figures import plot_fig12
from sbot_drake.experiment2.genotype import ENCODING


class TimeLimitReached(Exception):
    """An evolution stopped cleanly at its time limit, after a checkpointed generation."""


class Deadline:
    """A wall-clock budget (s) for an evolution command (`--time-limit`): `check(last)` after
    each checkpointed generation raises TimeLimitReached when another generation as long as
    the last one (`last`, s) would not end within it. At least one generation always runs."""

    def __init__(self, seconds: float | None):
        self.end = None if seconds is None else time.monotonic() + float(seconds)

    def check(self, last_generation_s: float, where: str) -> None:
        if self.end is not None and time.monotonic() + last_generation_s > self.end:
            raise TimeLimitReached(f"stopped at the time limit after {where}; continue with --resume")


@dataclass(frozen=True)
class EvolutionSettings:
    """One run: the GA (paper's defaults) and the evaluation."""

    seed: int = 0
    generations: int = 1000
    population: int = 100
    parents: int = 20
    trials: int = 5
    cycles: int = 600
    profile: str = corridor.PROFILE  # the physics the run evolves in (corridor.EVOLUTION_PROFILES)

    def ga_config(self) -> GAConfig:
        return GAConfig.elitist(self.population, self.parents, self.generations, self.seed)

    def evaluation(self, scenes: int) -> EvaluationSettings:
        return EvaluationSettings(run_seed=self.seed, trials=self.trials, cycles=self.cycles, scenes=scenes,
                                  profile=self.profile)


# Settings that define a run's results, per method; `generations` may grow on --resume (an
# extension). CMA-ES has no parents (its run files hold parents=1).
DEFINING = {"ga": ("seed", "population", "parents", "trials", "cycles", "profile"),
            "cmaes": ("seed", "population", "trials", "cycles", "profile")}


def saved_setting(saved: dict, key: str):
    """A defining setting as a run's file holds it; a run file written before runs had a
    profile (until 2026-12-18) is a `fast` run."""
    return saved.get(key, corridor.PROFILE if key == "profile" else None)


def run_profile(run_folder) -> str:
    """The profile the run in `run_folder` evolves in (its run.json; `fast` for a run file
    written before runs had one); CheckpointError naming the file if it cannot be read."""
    path = Path(run_folder) / "run.json"
    try:
        return corridor.network_profile(json.loads(path.read_text())["settings"])
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise CheckpointError(f"{path}: cannot read the run's profile ({error})") from None


def check_run_file(out: Path, settings: EvolutionSettings, resume: bool, method: str = "ga") -> None:
    """Before a run of `method` writes anything into `out`: without `resume`, refuse a folder
    that holds a run; with it, refuse one without run.json, or whose run.json has other
    defining settings (DEFINING) or another engine version. CheckpointError naming the file."""
    path = out / "run.json"
    checkpoint = out / ("checkpoint.json" if method == "ga" else "checkpoint.pkl")
    if not resume:
        if checkpoint.exists() or path.exists():
            raise CheckpointError(f"{out}: a run already exists here; pass --resume to continue it, or choose another --out")
        return
    if not path.exists():
        raise CheckpointError(f"{path}: no run to resume (missing run.json)")
    try:
        data = json.loads(path.read_text())
        saved = data["settings"]
    except (ValueError, KeyError, TypeError) as error:
        raise CheckpointError(f"{path}: not a run file ({error})") from None
    check_same_run(path, saved, data.get("engine_version"), settings, method)


def check_same_run(path: Path, saved: dict, engine_version, settings: EvolutionSettings, method: str) -> None:
    """CheckpointError naming `path` unless a run's `saved` settings (a run.json's or a
    checkpoint's) and `engine_version` are those of `settings` under this code: every
    defining setting of `method` (DEFINING) and the engine version, each difference named."""
    different = [f"{k}: run has {saved_setting(saved, k)!r}, asked {getattr(settings, k)!r}" for k in DEFINING[method]
                 if saved_setting(saved, k) != getattr(settings, k)]
    if engine_version != ENGINE_VERSION:
        different.append(f"engine_version: run made with {engine_version!r}, this code is {ENGINE_VERSION} "
                         "(results would differ)")
    if different:
        raise CheckpointError(f"{path}: cannot resume with other settings ({'; '.join(different)})")


def evolve_ctrnn(settings: EvolutionSettings, out_dir, backend: str = "process", workers: int = 2, scenes: int = 16,
                 address: str | None = None, resume: bool = False, log=print, command: str = "",
                 deadline: Deadline | None = None) -> dict:
    """Run (or resume) one evolution into `out_dir`; returns the run's summary. With a
    `deadline`, it may stop after any generation with TimeLimitReached (checkpoint written)."""
    out = Path(out_dir)
    config = settings.ga_config()
    check_run_file(out, settings, resume)
    out.mkdir(parents=True, exist_ok=True)
    checkpoint = out / "checkpoint.json"
    if resume and not checkpoint.exists():
        resume = False  # run.json written, killed before generation 0 finished: start over
    write_run_file(out, {"settings": asdict(settings), "engine_version": ENGINE_VERSION, "backend": backend,
                         "workers": workers, "scenes": scenes}, command)
    rows_path = start_generations_csv(out, resume)
    started = time.perf_counter()
    first_generation = [None]
    last = {}

    with make_evaluator(backend, settings.evaluation(scenes), workers, address) as evaluator:

        def evaluate(genotypes, generation):
            t0 = time.perf_counter()
            evaluation = evaluator.evaluate(genotypes, generation)
            last.update(diverged=evaluation.diverged, wall=time.perf_counter() - t0, count=len(genotypes) * settings.trials)
            log_divergence(evaluation, generation, log)
            return list(evaluation.fitness)

        def progress(stats):
            if first_generation[0] is None:
                first_generation[0] = stats.generation
            rate = last["count"] / last["wall"]
            done = stats.generation - first_generation[0] + 1
            elapsed = time.perf_counter() - started
            remaining = (settings.generations - stats.generation - 1) * elapsed / done
            append_generation_row(rows_path, stats.generation, (stats.best, stats.mean, stats.worst), last["diverged"], rate, last["wall"])
            _save_best(out, settings, command)
            log(f"run {settings.seed} generation {stats.generation + 1}/{settings.generations}: best {stats.best:.4f} "
                f"mean {stats.mean:.4f} (best ever {stats.best_ever:.4f}), {rate:.1f} trials/s, "
                f"{last['wall']:.1f} s, ETA {remaining / 3600:.1f} h", flush=True)
            if deadline is not None:
                deadline.check(last["wall"], f"generation {stats.generation + 1} of run {settings.seed}")

        ga = GeneticAlgorithm(ENCODING, config, evaluate)
        ga.run(progress=progress, checkpoint_path=checkpoint, resume=resume)
    return _save_best(out, settings, command)


def write_run_file(out: Path, data: dict, command: str) -> None:
    """run.json (either method): the run's `data` (settings, engine version, backend), the
    latest `command`, and `invocations`, every command that has worked on the run, oldest
    first, each with its start in UTC. A resumed run's earlier invocations are kept; a file
    written before the list existed (until 2026-12-18) held only its latest command, which
    becomes the first entry, marked as such. An unreadable run.json is an error, left as it is."""
    path = out / "run.json"
    invocations = []
    if path.exists():
        try:
            previous = json.loads(path.read_text())
            invocations = list(previous.get("invocations") or
                               [{"command": previous["command"], "started_utc": None,
                                 "note": "the latest command before run.json listed every invocation"}])
        except (ValueError, KeyError, TypeError, AttributeError) as error:
            raise CheckpointError(f"{path}: not a run file ({error}); left unchanged") from None
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    invocations.append({"command": command, "started_utc": started})
    atomic_write_text(path, json.dumps({**data, "command": command, "invocations": invocations}, indent=2) + "\n")


GENERATIONS_HEADER = "generation,best,mean,worst,diverged_trials,evaluations_per_s,wall_s\n"


def start_generations_csv(out: Path, resume: bool) -> Path:
    """The run's generations.csv (either method): a new one with its header unless a resumed
    run already has one, whose rows are kept."""
    path = out / "generations.csv"
    if not resume or not path.exists():
        atomic_write_text(path, GENERATIONS_HEADER)
    return path


def append_generation_row(path: Path, generation: int, scores, diverged: int, trials_per_s: float, wall_s: float) -> None:
    """One generation's row: best, mean, worst F, trials that diverged, trials/s, wall s."""
    with open(path, "a", newline="") as stream:
        csv.writer(stream).writerow([generation, *(f"{v:.6f}" for v in scores), diverged, f"{trials_per_s:.2f}", f"{wall_s:.2f}"])


def log_divergence(evaluation, generation: int, log) -> None:
    """A generation's diverged trials (scored 0) reported in the run's log: for each, the
    genotype's index in the generation, the trial seed and the first line of the failure."""
    if evaluation.diverged:
        failures = [f"genotype {p}, trial seed {o['seed']}: {(o['failure'] or 'no reason given').splitlines()[0]}"
                    for p, row in enumerate(evaluation.outcomes) for o in row if o["status"] != "ok"]
        log(f"generation {generation}: {evaluation.diverged} trial(s) diverged (fitness 0): " + "; ".join(failures)[:1000])


def _save_best(out: Path, settings: EvolutionSettings, command: str) -> dict:
    """After a generation: fitness.csv, Fig. 12 and best_genotype.json from the checkpoint."""
    history = load_checkpoint(out / "checkpoint.json", settings.ga_config(), ENCODING).history
    write_fitness_csv(history, out / "fitness.csv")
    plot_fig12(history, out / "fitness.png", title=f"Experiment 2, run {settings.seed}{profile_note(settings)}")
    provenance = {"run_seed": settings.seed, "generation": history.best_generation, "fitness": history.best_fitness,
                  "generations_run": history.num_generations, **asdict(settings),
                  "engine_version": ENGINE_VERSION, "command": command}
    save_genotype(out / "best_genotype.json", ENCODING, history.best_genotype, provenance)
    return provenance


def profile_note(settings: EvolutionSettings) -> str:
    """' (in PROFILE)' for a run outside fast, for titles; '' for fast's."""
    return "" if settings.profile == corridor.PROFILE else f" (in {settings.profile})"


METHODS = ("ga", "cmaes")


def evolve_one(settings: EvolutionSettings, out_dir, method: str = "ga", **options) -> dict:
    """One run with the paper's GA or with CMA-ES (experiment2/cmaes.py), same budget."""
    if method == "ga":
        return evolve_ctrnn(settings, out_dir, **options)
    from sbot_drake.experiment2.cmaes import evolve_cmaes  # here: cmaes imports this module

    return evolve_cmaes(settings, out_dir, **options)


def evolve_many(settings: EvolutionSettings, runs: int, out_dir, log=print, method: str = "ga", **options) -> list[dict]:
    """`runs` runs with seeds seed..seed+runs-1 in out_dir/run{seed}, one after another;
    with resume=True, finished runs are skipped and unfinished ones continued."""
    results = []
    for k in range(runs):
        seed = settings.seed + k
        run_dir = Path(out_dir) / f"run{seed}"
        one = EvolutionSettings(**{**asdict(settings), "seed": seed})
        resume = options.get("resume", False) and (run_dir / "run.json").exists()
        if resume:
            check_run_file(run_dir, one, True, method)  # a finished run is skipped only if it is this one
        if resume and finished_generations(run_dir) >= one.generations:
            log(f"run {seed}: finished, skipped")
            continue
        results.append(evolve_one(one, run_dir, method=method, log=log, **{**options, "resume": resume}))
    return results


def finished_generations(run_dir: Path) -> int:
    """How many generations the run in `run_dir` has finished (either method; 0 if none)."""
    try:
        return len(read_fitness_csv(Path(run_dir) / "fitness.csv").generation)
    except (OSError, ValueError, KeyError):
        return 0
