"""CMA-ES on the CTRNN's 225 real parameters: our attempt to beat the paper's GA (beyond the
paper), behind the same evaluation interface and with the same budget.

Search space: x in [0, 1]^225 (cma's box bounds), mapped onto the paper's ranges exactly as
the genotype's integers are (experiment2/genotype.py), without the 8-bit quantisation:
    w = -6 + 12 x,  tau = 10^(-1 + 2 x) s,  beta = -2 + 4 x,  g = 1 + 12 x.
Start: the centre of the box, step size SIGMA0 = 0.25 (a quarter of each range). Population
100 (the GA's), so each generation costs the same 100 x 5 trials, seeded as the GA's from
(run seed, generation), in the run's profile (`--profile`, as the GA's); 1000 generations.
cma minimises: it is told -F.

A run folder holds run.json, checkpoint.pkl (the cma state and numpy's global random state
cma samples from, pickled, written atomically after every generation), fitness.csv,
generations.csv (as the GA's: diverged trials, trials/s and the evaluation's wall s per
generation, which until 2026-12-18 also counted tell, checkpoint and plot, well under 1%;
runs resumed from checkpoints older than the file have rows only from the resume on),
fitness.png (Fig. 12) and best_parameters.json; a generation's diverged trials are also
named in the log. --resume continues bit-identically.
"""
from __future__ import annotations

import csv
import io
import json
import pickle
import time
from dataclasses import asdict
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from sbot_drake.evolution.checkpoint import CheckpointError, atomic_write_bytes, atomic_write_text
from sbot_drake.experiment2.engine import ENGINE_VERSION
from sbot_drake.experiment2.evaluation import make_evaluator
from sbot_drake.experiment2.evolve import (EvolutionSettings, append_generation_row, check_run_file, check_same_run,
                                           log_divergence, profile_note, start_generations_csv, write_run_file)
from sbot_drake.experiment2.figures import plot_fig12
from sbot_drake.kernels.ctrnn import BIAS, GAIN, NUM_PARAMETERS, TAU, WEIGHTS

SIGMA0 = 0.25
PARAMETERS_FORMAT = "sbot_drake.ctrnn_parameters"


def to_network(x) -> np.ndarray:
    """The 225 CTRNN parameters (kernels/ctrnn.py's layout) of a point x in [0, 1]^225."""
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    flat = np.empty(NUM_PARAMETERS)
    flat[WEIGHTS] = -6.0 + 12.0 * x[WEIGHTS]
    flat[TAU] = 10.0 ** (-1.0 + 2.0 * x[TAU])
    flat[BIAS] = -2.0 + 4.0 * x[BIAS]
    flat[GAIN] = 1.0 + 12.0 * x[GAIN]
    return flat


def save_parameters(path: Path, parameters, provenance: dict) -> None:
    data = {"format": PARAMETERS_FORMAT, "version": 1, "parameters": [float(v) for v in parameters], "provenance": provenance}
    atomic_write_text(path, json.dumps(data, indent=1) + "\n")


def load_parameters_file(path: Path) -> tuple[np.ndarray, dict]:
    """(225 parameters, provenance) of a best_parameters.json; CheckpointError naming it."""
    try:
        data = json.loads(Path(path).read_text())
        values = np.asarray(data["parameters"], dtype=float)
        if data.get("format") != PARAMETERS_FORMAT or values.shape != (NUM_PARAMETERS,) or not np.all(np.isfinite(values)):
            raise ValueError(f"not {NUM_PARAMETERS} finite CTRNN parameters of format {PARAMETERS_FORMAT}")
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise CheckpointError(f"{path}: not a CTRNN parameters file ({error})") from None
    return values, dict(data.get("provenance", {}), file=str(path))


def _load_state(path: Path, settings: EvolutionSettings) -> dict:
    try:
        state = pickle.loads(path.read_bytes())
        if not isinstance(state, dict) or state.get("format") != "sbot_drake.cmaes_checkpoint":
            raise ValueError("not a CMA-ES checkpoint")
    except (OSError, pickle.UnpicklingError, EOFError, ValueError, AttributeError, ImportError) as error:
        raise CheckpointError(f"{path}: cannot read the CMA-ES checkpoint ({error})") from None
    check_same_run(path, state["settings"], state.get("engine_version"), settings, "cmaes")
    return state


def evolve_cmaes(settings: EvolutionSettings, out_dir, backend: str = "process", workers: int = 2, scenes: int = 16,
                 address: str | None = None, resume: bool = False, log=print, command: str = "", deadline=None) -> dict:
    """Run (or resume) one CMA-ES run into `out_dir`; returns the best network's provenance.
    With a `deadline` (evolve.Deadline) it may stop after any generation (checkpoint written)."""
    import cma

    out = Path(out_dir)
    checkpoint = out / "checkpoint.pkl"
    check_run_file(out, settings, resume, "cmaes")  # also a run killed in its generation 0 (run.json, no checkpoint)
    out.mkdir(parents=True, exist_ok=True)
    resumed = resume and checkpoint.exists()  # else a new run (also when killed before generation 0 ended)
    if resumed:
        state = _load_state(checkpoint, settings)
        np.random.set_state(state["numpy_rng"])
    else:
        np.random.seed(settings.seed)
        options = {"seed": settings.seed + 1, "popsize": settings.population, "bounds": [0.0, 1.0], "verbose": -9}
        es = cma.CMAEvolutionStrategy(np.full(NUM_PARAMETERS, 0.5), SIGMA0, options)
        state = {"format": "sbot_drake.cmaes_checkpoint", "settings": asdict(settings), "engine_version": ENGINE_VERSION,
                 "generation": -1, "es": es, "history": {"generation": [], "best": [], "mean": [], "worst": []},
                 "best": {"fitness": -np.inf, "generation": -1, "x": None}}
    write_run_file(out, {"method": "cmaes", "settings": asdict(settings), "engine_version": ENGINE_VERSION,
                         "backend": backend, "workers": workers, "scenes": scenes}, command)
    rows_path = start_generations_csv(out, resumed)
    started = time.perf_counter()
    first = state["generation"] + 1
    es = state["es"]
    with make_evaluator(backend, settings.evaluation(scenes), workers, address) as evaluator:
        for generation in range(first, settings.generations):
            t0 = time.perf_counter()
            points = es.ask()
            evaluation = evaluator.evaluate_networks([to_network(x) for x in points], generation)
            wall = time.perf_counter() - t0  # the evaluation's wall s, as the GA's (not tell, checkpoint, plot)
            fitness = evaluation.fitness
            log_divergence(evaluation, generation, log)
            es.tell(points, list(-fitness))
            history = state["history"]
            for key, value in (("generation", generation), ("best", fitness.max()), ("mean", fitness.mean()), ("worst", fitness.min())):
                history[key].append(float(value))
            top = int(np.argmax(fitness))
            if fitness[top] > state["best"]["fitness"]:
                state["best"] = {"fitness": float(fitness[top]), "generation": generation, "x": np.asarray(points[top]).copy()}
            state["generation"] = generation
            state["numpy_rng"] = np.random.get_state()
            atomic_write_bytes(checkpoint, pickle.dumps(state))
            _write_outputs(out, state, settings, command)
            rate = len(points) * settings.trials / wall  # trials per second
            append_generation_row(rows_path, generation, (fitness.max(), fitness.mean(), fitness.min()), evaluation.diverged,
                                  rate, wall)
            done = generation - first + 1
            eta = (settings.generations - generation - 1) * (time.perf_counter() - started) / done
            log(f"cmaes run {settings.seed} generation {generation + 1}/{settings.generations}: best {fitness.max():.4f} "
                f"mean {fitness.mean():.4f} (best ever {state['best']['fitness']:.4f}), "
                f"{rate:.1f} trials/s, {wall:.1f} s, ETA {eta / 3600:.1f} h")
            if deadline is not None:
                deadline.check(wall, f"generation {generation + 1} of cmaes run {settings.seed}")
    if state["generation"] < 0:
        raise CheckpointError(f"{out}: no generation evaluated")
    return _write_outputs(out, state, settings, command)


def _write_outputs(out: Path, state: dict, settings: EvolutionSettings, command: str) -> dict:
    history = state["history"]
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["generation", "best", "mean", "worst"])
    for row in zip(history["generation"], history["best"], history["mean"], history["worst"]):
        writer.writerow([int(row[0])] + [f"{v:.6f}" for v in row[1:]])
    atomic_write_text(out / "fitness.csv", buffer.getvalue())
    plot_fig12(SimpleNamespace(generation=history["generation"], best=history["best"], mean=history["mean"]),
               out / "fitness.png", title=f"Experiment 2, CMA-ES run {settings.seed}{profile_note(settings)}")
    best = state["best"]
    provenance = {"method": "cmaes", "run_seed": settings.seed, "generation": best["generation"], "fitness": best["fitness"],
                  "generations_run": len(history["generation"]), **asdict(settings),
                  "engine_version": ENGINE_VERSION, "command": command}
    save_parameters(out / "best_parameters.json", to_network(best["x"]), provenance)
    return provenance
