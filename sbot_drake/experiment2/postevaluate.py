"""`sbot-drake postevaluate-ctrnn GENOTYPE --out DIR`: the post-evaluations of Sec. 5.2.

GENOTYPE is a genotype file (best_genotype.json), a CMA-ES parameters file
(best_parameters.json) or a run folder (its best). In DIR:
    results.json        (a) per profile: mean fitness over fresh trials, how often all
                        three end assembled beyond x_Gamma ("success"), how often each phase
                        appears (experiment2/phases.py); (b), (c) summaries
    trials_<profile>.csv  one row per fresh trial (a diverged one with its failure: the
                        solver's message or the divergence check that flagged it)
    fig13.png           (b) one 1000-cycle trial: covered distance and strength per s-bot,
                        entries into the low temperature area marked (empty circles)
    fig15.png           (c) the corridor of Fig. 14 (high, low, high, low areas), 1250
                        cycles: distance to the bulbs and strength per s-bot, entries into
                        low (empty) and high (filled) areas marked, and whether it disassembles
    fig15_trials.csv    (c) the same corridor on the first FIG15_TRIALS fresh seeds (the
                        network's own profile, batched engine): per trial, whether the s-bots reached the second
                        high area connected (else disassembly is not tested) and whether a
                        connection was released there, and whether all came apart after
                        that (wherever the gripper opened)
    replay_fig13.html, replay_fig15.html  (d) offline replays of (b) and (c)
    network.json        the 225 parameters evaluated (report-ctrnn compares it with the run's best;
                        the replays' scenarios read it)
The network's own profile is the one it was evolved in (its provenance's "profile":
`fast`, or `fast-wheels` for a run of `evolve-ctrnn --profile fast-wheels`;
corridor.network_profile). (a) runs in the batched engine for that profile, as the evolution
did, and by default only there; every other profile given (`--profiles`: transfer, Sec. 8 of
the issue) runs on the per-s-bot cluster. (b)-(d) and fig15_trials.csv are in the network's
own profile: (b), (c) and the replays on the cluster, fig15_trials.csv in the batched engine.
With `figures=False` (`--no-figures`) only (a) is made: for a transfer-only post-evaluation
(`--profiles 3d`), whose (b)-(d) would repeat the network's own post-evaluation's at the cost
of 2,250 cycles on the cluster (4,500 with the replays) and FIG15_TRIALS trials of 1250
cycles in the engine. results.json then has no "fig13" and "fig15"; report-ctrnn takes
those from the network's own post-evaluation.
Fresh trial seeds come from SeedSequence(seed, spawn_key=(2,)), disjoint from evolution's.
"""
from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import numpy as np

from sbot_drake import params
from sbot_drake.evolution import GenotypeError
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import load_network
from sbot_drake.experiment2.phases import PHASES, phases, transitions

FIG13_CYCLES = 1000  # [paper] Fig. 13
FIG15_CYCLES = 1250  # [paper] Fig. 15
# Fig. 14's corridor (our lengths; the paper does not give them): high up to 1.2 m, low
# 1.2-1.6 m, high 1.6-2.4 m, low from 2.4 m. The first low area is 0.4 m, a little more than
# a three-s-bot chain (about 0.35 m), so that a swarm-bot creeping at the collective speed
# measured in Fig. 13 (under 1 mm per cycle) reaches the second high area within 1250
# cycles; with 0.8 m (our first choice) it never left the first low area, and disassembly
# was not tested (docs/CHOICES.md, "Fig. 14 corridor").
FIG14_ZONES = ((1.2, 1.6, 0), (1.6, 2.4, 1), (2.4, params.CORRIDOR_LENGTH, 0))
FIG15_TRIALS = 20  # fresh seeds run in Fig. 14's corridor besides the plotted one (at most --trials)
SUCCESS_RATE = 0.25  # a genotype "displays self-assembly" if >= 25% of fresh trials succeed


def fresh_seeds(seed: int, count: int) -> list[int]:
    sequence = np.random.SeedSequence(seed, spawn_key=(2,))
    return [int(s) for s in sequence.generate_state(count, dtype=np.uint32)]


def success(outcome) -> bool:
    """All s-bots joined in one swarm-bot at the end, every one beyond x_Gamma."""
    return outcome.status == "ok" and outcome.c == len(outcome.x_f) and bool(np.all(outcome.x_f > outcome.x_gamma))


class ClusterTrials:
    """A worker (parallel.WorkerPool) running fresh trials on the per-s-bot cluster of
    `profile`: task (parameters, seed, cycles, zones) -> TrialOutcome with its trace."""

    def __init__(self, profile: str):
        from sbot_drake.experiment2.cluster import ClusterCorridor

        self.cluster = ClusterCorridor(profile)

    def __call__(self, task):
        parameters, seed, cycles, zones = task
        return self.cluster.run(parameters, seed, cycles=cycles, zones=zones)


def fresh_trials(parameters, seeds, profile: str, scenes: int = 16, log=print, workers: int = 1,
                 cycles: int = corridor.CYCLES, zones=None, engine: bool | None = None):
    """Outcomes (with traces) of fresh trials of `cycles` cycles in `profile` (zones: None for
    each seed's corridor, or [(x_from, x_to, T)]): with `engine`, in the batched engine (one
    process; `fast` or `fast-wheels`), else on the cluster, over `workers` processes (the
    outcomes do not depend on their number: each trial carries its seed). `engine` None:
    the engine for `fast`, the cluster for the others (a fast network's transfer trials)."""
    if engine is None:
        engine = profile == corridor.PROFILE
    if engine:
        from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask

        batched = BatchedCorridor(min(scenes, len(seeds)), profile=profile)
        return batched.run([TrialTask(parameters, s, cycles=cycles, zones=zones, record=True) for s in seeds])
    from sbot_drake.parallel import WorkerPool

    def progress(done, total):
        if done and (done % 10 == 0 or done == total):
            log(f"{profile}: {done}/{total} trials")

    with WorkerPool(ClusterTrials, workers, init_args=(profile,)) as pool:
        return pool.map([(np.asarray(parameters, dtype=float), int(s), cycles, zones) for s in seeds], progress=progress)


def summarise(outcomes) -> dict:
    found = [phases(o.trace) for o in outcomes]
    fitness = np.array([o.fitness for o in outcomes])
    return {
        "trials": len(outcomes),
        "mean_fitness": float(np.mean(fitness)),
        # standard error of the mean (sample standard deviation / sqrt(n)); 0 for one trial
        "fitness_se": float(np.std(fitness, ddof=1) / np.sqrt(len(fitness))) if len(fitness) > 1 else 0.0,
        "success_rate": float(np.mean([success(o) for o in outcomes])),
        "diverged": sum(o.status != "ok" for o in outcomes),
        "phases": {name: float(np.mean([f[name] for f in found])) for name in PHASES},
        "all_phases": float(np.mean([all(f.values()) for f in found])),  # the whole repertoire in one trial (Fig. 13)
        "swarmbot": swarmbot_motion(outcomes),
    }


def swarmbot_motion(outcomes) -> dict:
    """How the trials' swarm-bots of three move (experiment2/swarmbot_mechanics.py,
    assembled_motion): trials with one, cycles assembled, its mean speed (m/s), the share of
    those cycles in which it moves faster than 1 cm/s, and the median and quartiles of the
    chassis' treel axes against the corridor's axis (deg in [0, 90]). A network whose
    members pull far off the axis moves in `fast` and stalls on wheels (docs/EXPERIMENT2_NOTES.md,
    section 3)."""
    from sbot_drake.experiment2.swarmbot_mechanics import assembled_motion

    parts = [assembled_motion(o.trace) for o in outcomes]
    speed = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0)
    angle = np.concatenate([p[1] for p in parts]) if parts else np.zeros(0)
    summary = {"trials": sum(1 for p in parts if p[0].size), "cycles": int(speed.size)}
    if speed.size:
        summary.update(mean_speed=float(speed.mean()), moving_share=float(np.mean(speed > 0.01)),
                       axis_median_deg=float(np.median(angle)),
                       axis_quartiles_deg=[float(np.percentile(angle, 25)), float(np.percentile(angle, 75))])
    return summary


def _fmt(value) -> str:
    return "-" if value is None else f"{value:.4f}"


def _write_trials(outcomes, path: Path) -> None:
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["seed", "fitness", "success", "c", "x_gamma", "x_f", "e_final", "status"] + list(PHASES) + ["failure"])
        for o in outcomes:
            found = phases(o.trace)
            writer.writerow([o.seed, f"{o.fitness:.6f}", int(success(o)), o.c, f"{o.x_gamma:.3f}",
                             " ".join(f"{v:.3f}" for v in o.x_f), " ".join(f"{v:.3f}" for v in o.e), o.status]
                            + [int(found[name]) for name in PHASES] + [o.failure])


def _plot_traces(outcome, path: Path, title: str, distance_to_bulbs: bool) -> None:
    from matplotlib.figure import Figure

    trace = outcome.trace
    x, e = np.asarray(trace["x"]), np.asarray(trace["e"])
    marks = transitions(trace)
    n = x.shape[1]
    figure = Figure(figsize=(7, 2.2 * n), dpi=100)
    cycles = np.arange(len(x))
    for i in range(n):
        axes = figure.add_subplot(n, 1, i + 1)
        distance = corridor.X_M - x[:, i] if distance_to_bulbs else x[:, i] - x[0, i]
        axes.plot(cycles, distance, color="black", label="distance to the bulbs (m)" if distance_to_bulbs else "covered distance (m)")
        twin = axes.twinx()
        twin.plot(cycles, e[:, i], color="grey", linestyle="--", label="strength")
        twin.set_ylim(-0.05, 1.05)
        for k in marks["to_low"][i]:
            axes.plot(k, distance[k], "o", markerfacecolor="white", markeredgecolor="black")
        for k in marks["to_high"][i]:
            axes.plot(k, distance[k], "o", color="black")
        axes.set_ylabel(f"s-bot {i + 1}")
        twin.set_ylabel("strength")
        if i == 0:
            axes.set_title(title)
            axes.legend(loc="upper left", fontsize=8)
            twin.legend(loc="upper right", fontsize=8)
    figure.axes[-2].set_xlabel("cycle (0.1 s)")
    figure.tight_layout()
    figure.savefig(path, format="png")


def disassembly(trace, zones) -> dict:
    """Fig. 15's question for one trial in Fig. 14's corridor `zones` (low, high, low after the
    start area): "reached", whether an s-bot was in the second high area while connected
    (gripping or gripped; without it disassembly is not tested); "disassembles", whether a
    gripper there opened (its connection released, the gripping s-bot in that area);
    "first_release" the cycle of the first such release (None if none); and "all_free",
    whether at some cycle after the first s-bot reached that area connected no s-bot was
    connected any more (the swarm-bot wholly taken apart)."""
    grips = np.asarray(trace["grips"])  # (T, n): gripped robot or -1
    x = np.asarray(trace["x"])
    (_, _, _), (high_from, high_to, _), _ = zones
    holding = grips >= 0
    held = np.stack([(grips == i).any(axis=1) for i in range(grips.shape[1])], axis=1)
    in_high = (x >= high_from) & (x < high_to)
    releases = [int(k) for i in range(grips.shape[1])
                for k in np.flatnonzero(holding[:-1, i] & ~holding[1:, i]) + 1 if in_high[k, i]]
    arrived = np.flatnonzero((in_high & (holding | held)).any(axis=1))
    all_free = bool(arrived.size and (~holding[arrived[0]:].any(axis=1)).any())
    return {"reached": bool(arrived.size), "disassembles": bool(releases),
            "first_release": min(releases) if releases else None, "all_free": all_free}


def disassembly_verdict(fig15: dict) -> str:
    """'yes', 'no', or 'not tested' (the s-bots never reached the second high area connected)."""
    if not fig15.get("reached", True):
        return "not tested"
    return "yes" if fig15.get("disassembles") else "no"


def corridor_disassembly_counts(many: dict) -> str:
    """(c)'s many trials in words: of `many["n"]`, how many reached the second high area
    connected, released a connection there, and came wholly apart after reaching it
    ('all_free', wherever the gripper opened; '-' in results written before it existed)."""
    return (f"{many['reached']} of {many['n']} trials reached the second high area connected, a connection was "
            f"released there in {many['disassembled']}, the swarm-bot came wholly apart after reaching it "
            f"(wherever the gripper opened) in {many.get('all_free', '-')}")


def fig14_corridor_trials(parameters, seeds, home: str, path: Path, log=print) -> dict:
    """(c)'s many trials: `seeds` in Fig. 14's corridor (FIG14_ZONES, FIG15_CYCLES cycles) in
    the batched engine of the network's own profile `home`, one row per trial written to
    `path` (fig15_trials.csv); their summary for results.json's "fig15" "trials"."""
    many = fresh_trials(parameters, seeds, home, log=log, cycles=FIG15_CYCLES, zones=FIG14_ZONES, engine=True)
    many_events = [disassembly(o.trace, FIG14_ZONES) for o in many]
    _write_fig15_trials(many, many_events, path)
    return {"profile": home, "n": len(many),
            "reached": sum(e["reached"] for e in many_events),
            "disassembled": sum(e["disassembles"] for e in many_events),
            "all_free": sum(e["all_free"] for e in many_events),
            "diverged": sum(o.status != "ok" for o in many)}


def _write_fig15_trials(outcomes, events, path: Path) -> None:
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["seed", "reached_second_high_connected", "disassembles", "first_release_cycle", "all_free", "c",
                         "x_f", "status", "failure"])
        for o, ev in zip(outcomes, events):
            writer.writerow([o.seed, int(ev["reached"]), int(ev["disassembles"]),
                             "" if ev["first_release"] is None else ev["first_release"], int(ev["all_free"]), o.c,
                             " ".join(f"{v:.3f}" for v in o.x_f), o.status, o.failure])


def postevaluate(genotype, out_dir, trials: int = 100, seed: int = 0, profiles=None, replays: bool = True,
                 log=print, command: str = "", workers: int = 1, select: int = 0, rank: str = "fitness",
                 figures: bool = True) -> dict:
    """Post-evaluate `genotype` (a genotype or parameters file, or a run folder: its best
    ever) into `out_dir`. With `select` > 0 and a run folder, the network is the one
    experiment2/selection.py chooses on `select` screening trials per candidate (the table
    in selection.csv), ranked by `rank` (selection.RANKINGS); the fresh trials are drawn
    independently of those. `profiles`: those of the fresh trials (a); None, the network's
    own (module docstring). `figures` False: (a) only, no Fig. 13/15 and no replays."""
    out = Path(out_dir)
    started = time.perf_counter()
    selection = None
    if select:
        from sbot_drake.experiment2.selection import select as screen, write_selection

        backend = "process" if workers > 1 else "serial"
        pick, rows = screen(genotype, trials=select, seed=seed, backend=backend, workers=max(1, workers), log=log,
                           rank=rank)
        out.mkdir(parents=True, exist_ok=True)  # only once the network is read: a bad input leaves no folder
        write_selection(rows, out / "selection.csv")
        for row in rows:
            log(f"  {row['candidate']}: run score {_fmt(row['run_score'])}, screening F {row['screen_mean']:.4f} "
                f"({row['screen_se']:.4f}), success {row['screen_success']:.0%}{' <- chosen' if row.get('chosen') else ''}")
        parameters, provenance = pick.parameters, pick.provenance
        selection = {"trials": select, "candidates": len(rows), "chosen": pick.label, "rank": rank}
    else:
        parameters, provenance = load_network(genotype)
    try:
        home = corridor.network_profile(provenance)
    except ValueError as error:
        raise GenotypeError(f"{genotype}: {error}") from None
    out.mkdir(parents=True, exist_ok=True)  # only once the network is read: a bad input leaves no folder
    profiles = [home] if profiles is None else list(profiles)
    seeds = fresh_seeds(seed, trials)
    from sbot_drake.experiment2.engine import ENGINE_VERSION

    results = {"genotype": str(genotype), "provenance": provenance, "seed": seed, "command": command,
               "engine_version": ENGINE_VERSION, "profiles": {}}
    if home != corridor.PROFILE:
        results["evolved_in"] = home  # absent: fast (report-ctrnn reads it as such)
    if selection is not None:
        results["selection"] = selection
    if "3d" in profiles:
        from sbot_drake import params

        results["model_3d_version"] = params.MODEL_3D_VERSION
    for profile in profiles:
        log(f"(a) {trials} fresh trials in {profile}")
        outcomes = fresh_trials(parameters, seeds, profile, log=log, workers=workers, engine=profile == home)
        results["profiles"][profile] = summarise(outcomes)
        _write_trials(outcomes, out / f"trials_{profile}.csv")
    from sbot_drake.experiment2.cmaes import save_parameters

    genotype_file = out / "network.json"
    save_parameters(genotype_file, parameters, provenance)  # what was evaluated, figures or not
    if figures:
        _figures(parameters, provenance, home, seeds, genotype_file, out, results, replays, log)
    else:
        log("(b)-(d) skipped (--no-figures)")
    results["wall_s"] = round(time.perf_counter() - started, 1)
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    return results


def _figures(parameters, provenance, home: str, seeds, genotype_file: Path, out: Path, results: dict, replays: bool,
             log) -> None:
    """(b) Fig. 13, (c) Fig. 15 and Fig. 14's corridor on FIG15_TRIALS fresh seeds, (d) the
    replays, all in the network's own profile `home`; their summaries go into `results`."""
    from sbot_drake.experiment2.cluster import ClusterCorridor, cluster_scenario

    cluster = ClusterCorridor(home)
    log(f"(b) Fig. 13: {FIG13_CYCLES} cycles")
    fig13_seed = seeds[0]
    b = cluster.run(parameters, fig13_seed, cycles=FIG13_CYCLES)
    origin = f"generation {provenance['generation']}" if "generation" in provenance else "given network"
    if "generation" in str(provenance.get("candidate", "")):
        origin = provenance["candidate"]  # e.g. "elite 3 of generation 150"
    if home != corridor.PROFILE:
        origin += f", evolved and run in {home}"
    _plot_traces(b, out / "fig13.png", f"Fig. 13 ({origin}): trial seed {fig13_seed}, x_Gamma {b.x_gamma:.2f} m", False)
    results["fig13"] = {"seed": fig13_seed, "x_gamma": b.x_gamma, "phases": phases(b.trace), "c_end": b.c}
    log(f"(c) Fig. 15: {FIG15_CYCLES} cycles, zones {FIG14_ZONES}")
    c = cluster.run(parameters, fig13_seed, cycles=FIG15_CYCLES, zones=FIG14_ZONES)
    _plot_traces(c, out / "fig15.png", f"Fig. 15 ({origin}): high, low, high, low areas", True)
    events = disassembly(c.trace, FIG14_ZONES)
    fig15_seeds = seeds[:FIG15_TRIALS]
    log(f"(c) Fig. 14's corridor on {len(fig15_seeds)} fresh seeds ({home})")
    summary = fig14_corridor_trials(parameters, fig15_seeds, home, out / "fig15_trials.csv", log)
    results["fig15"] = {"seed": fig13_seed, "zones": FIG14_ZONES, **events, "c_end": c.c, "trials": summary}
    if replays:
        from sbot_drake.replay import write_replay

        log("(d) replays")
        for name, cycles, zones in (("fig13", FIG13_CYCLES, corridor.draw_trial(fig13_seed).zones()),
                                    ("fig15", FIG15_CYCLES, FIG14_ZONES)):
            scenario = cluster_scenario(home, str(genotype_file), zones, cycles, fig13_seed)
            write_replay(scenario, out / f"replay_{name}.html", seed=fig13_seed, title=f"Experiment 2, {name}")


__all__ = ["postevaluate", "load_network", "GenotypeError"]
