"""Which network of a run to post-evaluate: the best of its latest elites on fresh
screening trials (`postevaluate-ctrnn RUN --select`).

A run's best-ever score is a poor guide to its best network: it is the highest 5-trial
mean in any generation, and the GA re-scores its elites on new trials every generation,
so that maximum is mostly luck (run 1 at generation 150: the elite that scored 0.342 on
its 5 trials scored 0.179 on 50 fresh ones and ended assembled beyond x_Gamma in 18% of
them; another that scored 0.167 got 0.257 and 36%). The paper post-evaluates "the best
evolved group" without saying how it was picked (docs/CHOICES.md, "Experiment 2").

Candidates (`candidates`):
- GA: the run's best-ever genotype and the distinct genotypes among the latest evaluated
  generation's best `parents` (the run's setting, the paper's 20; by their 5-trial
  scores): the elites the next generation copies;
- CMA-ES: the run's best-ever point and the distribution's current mean.
Screening (`select`): every candidate meets the same SCREEN_TRIALS (20) fresh trials of
600 cycles in the run's profile (`fast`, or the one it was evolved in), on seeds of their own (`screening_seeds`: a stream disjoint from the
GA's trial seeds and from the post-evaluation's fresh seeds); the candidate ranked first
by `rank` is chosen, ties to the earlier candidate:
- "fitness": the highest mean fitness F (Eq. 4, the objective evolution maximises);
- "success": the highest success rate (all three assembled beyond x_Gamma, the statistic
  a run's verdict counts), ties broken by mean F.
The verdict's 100 fresh trials are drawn independently of the screening trials, so
choosing on the screening does not bias the verdict, whichever ranking chose. Verdicts
rank by "fitness" (the default), in every stage: "success" was measured to pick networks
whose s-bots assemble just past x_Gamma and stay there (docs/EXPERIMENT2_NOTES.md, section 4;
docs/CHOICES.md).
"""
from __future__ import annotations

import csv
import io
import pickle
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sbot_drake.evolution.checkpoint import CheckpointError, atomic_write_text, load_checkpoint
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import decode_genotype, load_network

SCREEN_TRIALS = 20  # fresh trials per candidate
PARENTS = 20  # [paper] Sec. 5.1.2: the best 20 of a generation make the next (a run's default)
RANKINGS = {  # --rank: the key a candidate's screening row is ranked by (module docstring)
    "fitness": lambda row: (row["screen_mean"],),
    "success": lambda row: (row["screen_success"], row["screen_mean"]),
}
VERDICT_RANK = "fitness"  # the ranking a run's verdict is made with (module docstring; report-ctrnn)
RANK_NAMES = {"fitness": "mean F", "success": "success rate"}  # what each ranking ranks by, in words
_SCREEN_STREAM = 3  # SeedSequence spawn key (1: the GA's trials, 2: post-evaluation's fresh trials)


@dataclass
class Candidate:
    """A network a run offers: its 225 parameters, a label and where it comes from."""

    label: str
    parameters: np.ndarray
    provenance: dict = field(default_factory=dict)


def screening_seeds(seed: int, count: int) -> list[int]:
    """`count` trial seeds for screening (ints in [0, 2^32)); SeedSequence(seed, spawn_key=(3,))."""
    sequence = np.random.SeedSequence(seed, spawn_key=(_SCREEN_STREAM,))
    return [int(s) for s in sequence.generate_state(count, dtype=np.uint32)]


def candidates(run_folder) -> list[Candidate]:
    """The networks of a GA run (checkpoint.json; its own number of parents, the paper's
    20 by default) or a CMA-ES run (checkpoint.pkl) to screen (module docstring);
    CheckpointError naming the file if the run cannot be read."""
    folder = Path(run_folder)
    best, best_provenance = load_network(folder)
    try:
        profile = corridor.network_profile(best_provenance)
    except ValueError as error:
        raise CheckpointError(f"{folder}: {error}") from None
    found = [Candidate("best ever", best, dict(best_provenance, candidate="best ever"))]
    if (folder / "checkpoint.json").exists():
        state = load_checkpoint(folder / "checkpoint.json")
        fitness = np.asarray(state.fitness, dtype=float)
        parents = int(state.config.get("parents", PARENTS))
        for rank, index in enumerate(np.argsort(-fitness, kind="stable")[:parents]):
            parameters = decode_genotype(state.population[index]).flat()
            if any(np.array_equal(parameters, c.parameters) for c in found):
                continue
            label = f"elite {rank + 1} of generation {state.generation}"
            found.append(Candidate(label, parameters, {
                "run": str(folder), "generation": int(state.generation), "generations_run": int(state.generation) + 1,
                "candidate": label, "population_index": int(index), "fitness": float(fitness[index]),
                "profile": profile}))
        return found
    if (folder / "checkpoint.pkl").exists():
        from sbot_drake.experiment2.cmaes import to_network

        path = folder / "checkpoint.pkl"
        try:
            state = pickle.loads(path.read_bytes())
            mean, generation = np.asarray(state["es"].mean, dtype=float), int(state["generation"])
        except (OSError, pickle.UnpicklingError, EOFError, KeyError, AttributeError, ImportError, TypeError) as error:
            raise CheckpointError(f"{path}: cannot read the CMA-ES checkpoint ({error})") from None
        label = f"distribution mean after generation {generation}"
        found.append(Candidate(label, to_network(mean), {
            "run": str(folder), "method": "cmaes", "generation": generation, "generations_run": generation + 1,
            "candidate": label, "profile": profile}))
        return found
    raise CheckpointError(f"{folder}: no checkpoint.json (GA) or checkpoint.pkl (CMA-ES) to take candidates from")


def _check_rank(rank: str) -> None:
    if rank not in RANKINGS:
        raise ValueError(f"rank: {rank!r} is not one of {', '.join(RANKINGS)}")


def choose(rows: list[dict], rank: str = "fitness") -> int:
    """The index of the screening row ranked first by `rank` (a key of RANKINGS), ties to
    the earlier row; ValueError for an unknown ranking."""
    _check_rank(rank)
    return max(range(len(rows)), key=lambda i: (*RANKINGS[rank](rows[i]), -i))


def select(run_folder, trials: int = SCREEN_TRIALS, seed: int = 0, backend: str = "process", workers: int = 2,
           log=print, rank: str = "fitness") -> tuple[Candidate, list[dict]]:
    """(the chosen candidate, one row per candidate: label, generation, run score, screening
    mean F, its standard error, success rate), every candidate screened on the same
    `trials` fresh trials and ranked by `rank` (a key of RANKINGS; module docstring)."""
    _check_rank(rank)  # before the screening's compute
    from sbot_drake.experiment2.evaluation import EvaluationSettings, make_evaluator, make_tasks, outcome_table
    from sbot_drake.experiment2.postevaluate import success

    offered = candidates(run_folder)
    profile = corridor.network_profile(offered[0].provenance)  # the run's: its candidates share it
    seeds = screening_seeds(seed, trials)
    log(f"screening {len(offered)} candidates of {run_folder} on {trials} fresh trials each in {profile}")
    tasks = make_tasks([c.parameters for c in offered], seeds, corridor.CYCLES)
    with make_evaluator(backend, EvaluationSettings(trials=trials, profile=profile), workers) as evaluator:
        outcomes = evaluator.run_tasks(tasks)
    rows = []
    for candidate, row in zip(offered, outcome_table(outcomes, len(offered), trials)):
        fitness = np.array([o.fitness for o in row])
        rows.append({
            "candidate": candidate.label, "generation": candidate.provenance.get("generation"),
            "run_score": candidate.provenance.get("fitness"), "screen_mean": float(fitness.mean()),
            "screen_se": float(fitness.std(ddof=1) / np.sqrt(trials)) if trials > 1 else 0.0,
            "screen_success": float(np.mean([success(o) for o in row])),
            "diverged": sum(o.status != "ok" for o in row)})
    chosen = choose(rows, rank)
    rows[chosen]["chosen"] = True
    pick = offered[chosen]
    ties = " (ties: mean F)" if rank != "fitness" else ""
    where = "" if profile == corridor.PROFILE else f" in {profile}"  # fast's wording as before profiles
    pick.provenance = dict(pick.provenance, selected_by=f"highest {RANK_NAMES[rank]}{ties} on {trials} screening trials "
                           f"(seed {seed}) among {len(offered)} candidates{where}", rank=rank,
                           screen_mean=rows[chosen]["screen_mean"], screen_success=rows[chosen]["screen_success"])
    return pick, rows


def write_selection(rows: list[dict], path) -> Path:
    """The screening table as CSV (one row per candidate; `chosen` 1 for the pick)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["candidate", "generation", "run_score", "screen_mean", "screen_se", "screen_success", "diverged", "chosen"])
    for r in rows:
        score = "" if r["run_score"] is None else f"{r['run_score']:.6f}"
        writer.writerow([r["candidate"], r["generation"], score, f"{r['screen_mean']:.6f}", f"{r['screen_se']:.6f}",
                         f"{r['screen_success']:.3f}", r["diverged"], int(bool(r.get("chosen")))])
    return atomic_write_text(path, buffer.getvalue())
