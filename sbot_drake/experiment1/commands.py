"""Experiment 1's sub-commands of `sbot-drake`: evolve-assembly and transport.

    sbot-drake evolve-assembly [--seed N] [--generations G] [--population P] [--parents K]
                               [--trials T] [--duration S] [--workers W] [--out DIR]
                               [--resume] [--install] [--backend serial|process|ray] [--address A]
    sbot-drake transport [--trials 30] [--seed N] [--workers K] [--out DIR] [--html-trial I]
                         [--backend serial|process|ray] [--address HOST:PORT]
                         [--rule paper|collective] [--disabled] [--compare] [--duration S]
                         [--profile planar|fast|fast-wheels|3d] [--weights FILE] [--no-noise]

Exit status: 0 done; 1 a trial diverged (kept in the results, marked); 2 bad input (an
option value, a corrupt genotype/weights file or checkpoint, an existing run that
--resume would continue): the message names it and nothing is written or overwritten;
130 or 143 stopped by SIGINT (Ctrl-C) or SIGTERM (sbot_drake/stopping.py): it says so, and
evolve-assembly's checkpoint stays as the last finished generation left it.
Progress goes to stderr, results to the output folder.
"""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

from sbot_drake.parallel import default_workers
from sbot_drake.scenario import PROFILES
from sbot_drake.stopping import evolution_stopped, exit_status

DEFAULT_EVOLUTION_OUT = Path("experiments/assembly")


class OptionError(Exception):
    """A bad option value (exit status 2); the message names the option."""


def _positive(name: str, value, minimum=1):
    if value < minimum:
        raise OptionError(f"{name}: must be at least {minimum}, not {value}")
    return value


def _evolve(args) -> int:
    from sbot_drake.controllers.weights import SHIPPED_WEIGHTS
    from sbot_drake.experiment1.evolve import EvolutionSettings, evolve_assembly
    from sbot_drake.scenario import check_duration, check_seed

    check_seed(args.seed, "--seed")
    check_duration(args.duration, "--duration")
    for name in ("generations", "population", "parents", "trials", "robots", "workers"):
        _positive(f"--{name}", getattr(args, name))
    if args.population % args.parents:
        raise OptionError(f"--population ({args.population}) must be a multiple of --parents ({args.parents})")
    settings = EvolutionSettings(seed=args.seed, generations=args.generations, population=args.population,
                                 parents=args.parents, trials=args.trials, duration=args.duration,
                                 robots=args.robots, workers=args.workers)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise OptionError(f"--out: {out} exists and is not a folder")
    if args.install:
        # Only into a source checkout: an installed package's files are not ours to change.
        checkout = SHIPPED_WEIGHTS.parents[2]
        if not (checkout / ".git").exists() or not (checkout / "pyproject.toml").exists():
            raise OptionError(f"--install: would replace {SHIPPED_WEIGHTS}, which is not in a source checkout; "
                              f"run without it and pass --weights {out / 'assembly_weights.json'} to transport")
    if not args.resume and (out / "checkpoint.json").exists():
        raise OptionError(f"--out: {out / 'checkpoint.json'} exists: pass --resume to continue that run, or choose another folder")
    print(f"seed {args.seed}; {args.generations} generations of {args.population} genotypes x {args.trials} trials "
          f"({args.robots} s-bots, {args.duration:g} s, fast profile) on {args.workers} worker(s)", flush=True)
    try:
        provenance = evolve_assembly(settings, out, resume=args.resume, log=lambda line: print(line, file=sys.stderr, flush=True),
                                     backend=args.backend, address=args.address,
                                     command=args.command_line)
    except KeyboardInterrupt as stop:  # Ctrl-C, or SIGTERM through cli.main's stopping.sigterm_interrupts
        print(evolution_stopped(stop, out), flush=True)
        return exit_status(stop)
    print(f"chosen genotype: validation fitness {provenance['validation_fitness']:.3f}")
    if provenance["diverged_trials"]:
        print(f"warning: {provenance['diverged_trials']} evaluation trials diverged and scored 0", file=sys.stderr)
    for name in ("assembly_weights.json", "fitness.csv", "fitness.png", "run.json", "checkpoint.json"):
        print(out / name)
    if args.install:
        shutil.copyfile(out / "assembly_weights.json", SHIPPED_WEIGHTS)
        print(f"installed as {SHIPPED_WEIGHTS}")
    return 0


def _add_backend_options(parser) -> None:
    from sbot_drake.parallel import BACKENDS

    parser.add_argument("--backend", choices=BACKENDS, default="process",
                        help="where trials run: serial (this process), process (default: spawned workers) or ray")
    parser.add_argument("--address", metavar="HOST:PORT", help="Ray cluster address (--backend ray; default: a local Ray)")


def add_commands(commands) -> None:
    """Add Experiment 1's sub-commands to the `sbot-drake` parser's sub-parsers."""
    evolve = commands.add_parser(
        "evolve-assembly", help="evolve the assembly perceptron's 15 weights (Experiment 1)",
        description="Evolve the assembly module's perceptron weights with the generational GA; writes a "
        "checkpoint every generation (resumable), the fitness curve (CSV, PNG) and the chosen genotype "
        "with its provenance. Progress goes to stderr.")
    evolve.add_argument("--seed", type=int, default=1, metavar="N", help="run seed: initial population, mutations, trials (default 1)")
    evolve.add_argument("--generations", type=int, default=30, metavar="G", help="generations (default 30)")
    evolve.add_argument("--population", type=int, default=30, metavar="P", help="genotypes per generation (default 30)")
    evolve.add_argument("--parents", type=int, default=6, metavar="K",
                        help="best genotypes kept and mutated, P/K - 1 offspring each (default 6)")
    evolve.add_argument("--trials", type=int, default=3, metavar="T", help="trials per genotype (default 3)")
    evolve.add_argument("--duration", type=float, default=40.0, metavar="S", help="seconds per trial (default 40)")
    evolve.add_argument("--robots", type=int, default=4, metavar="N", help="s-bots per trial (default 4)")
    _add_backend_options(evolve)
    evolve.add_argument("--workers", type=int, default=default_workers(), metavar="W",
                        help=f"worker processes (default: the CPU count, {default_workers()})")
    evolve.add_argument("--out", default=str(DEFAULT_EVOLUTION_OUT), metavar="DIR", help=f"output folder (default {DEFAULT_EVOLUTION_OUT}/)")
    evolve.add_argument("--resume", action="store_true", help="continue the run whose checkpoint is in --out")
    evolve.add_argument("--install", action="store_true", help="copy the chosen genotype to sbot_drake/data/assembly_weights.json")
    evolve.set_defaults(handler=_evolve)
    add_transport_command(commands)


CONFIGURATIONS = {
    # name -> (start rule, disabled s-bots): the comparison of Sec. 4.4 (--compare)
    "paper": ("paper", ()),
    "collective": ("collective", ()),
    "paper_disabled": ("paper", (0,)),
    "collective_disabled": ("collective", (0,)),
}


def _trial_progress(label: str, started: float):
    import time

    def progress(done: int, total: int) -> None:
        if done:
            print(f"{label}: trial {done}/{total} done, {time.perf_counter() - started:.0f} s", file=sys.stderr, flush=True)

    return progress


def _transport(args) -> int:
    import dataclasses
    import time

    from sbot_drake.controllers.weights import load_weights_file
    from sbot_drake.experiment1 import figures, report
    from sbot_drake.experiment1.runner import TransportConfig, run_trials
    from sbot_drake.experiment1.setup import stop_in_target_zone
    from sbot_drake.scenario import check_duration, check_seed

    _positive("--trials", args.trials)
    _positive("--workers", args.workers)
    check_seed(args.seed, "--seed")
    check_duration(args.duration, "--duration")
    if args.html_trial is not None and not 0 <= args.html_trial < args.trials:
        raise OptionError(f"--html-trial: must be a trial index in [0, {args.trials - 1}], not {args.html_trial}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise OptionError(f"--out: {out} exists and is not a folder")
    weights = tuple(load_weights_file(args.weights)) if args.weights else ()
    base = TransportConfig(trials=args.trials, seed=args.seed, workers=args.workers, duration=args.duration,
                           profile=args.profile, weights=weights, noise=not args.no_noise)
    names = list(CONFIGURATIONS) if args.compare else [args.rule + ("_disabled" if args.disabled else "")]
    print(f"seed {args.seed}; {args.trials} trials of {args.duration:g} s ({args.profile}) per configuration "
          f"({', '.join(names)}) on {args.workers} worker(s)", flush=True)
    started = time.perf_counter()
    runs = {}
    command = args.command_line
    # name -> (configuration, output folder)
    plan = {name: (dataclasses.replace(base, start_rule=CONFIGURATIONS[name][0], disabled=CONFIGURATIONS[name][1]),
                   out / name if args.compare else out) for name in names}
    from sbot_drake.experiment1.calibration import model_properties

    properties = model_properties(args.profile)
    model = report.model_table(properties["star_speed"], properties["line6_speed"], properties["line3_displacement"],
                               args.profile)
    for name, (config, folder) in plan.items():
        results = run_trials(config, folder, progress=_trial_progress(name, started), command=command,
                             backend=args.backend, address=args.address)
        rows = [r.metrics.row() for r in results]
        runs[name] = rows
        label = config.describe()
        figures.figure_9(rows, folder, label)
        figures.prey_paths([r.prey_path for r in results], [r.metrics.success for r in results],
                           folder / "prey_paths.png", label)
        table, summary = report.paper_table(rows)
        (folder / "results.md").write_text(f"# Experiment 1, {label}: paper vs ours\n\nseed {args.seed}, "
                                           f"{args.trials} trials\n\n{table}\n{model}")
        (folder / "summary.json").write_text(json.dumps({**summary, "model_properties": properties}, indent=1) + "\n")
        print(f"{name}:\n{table}", flush=True)
    figures.figure_6a(out / "fig6a.png")
    if args.compare:
        table, summaries = report.rule_table(runs)
        (out / "comparison.md").write_text("# Experiment 1: start rules compared on the same start configurations\n\n"
                                           f"seed {args.seed}, {args.trials} trials each\n\n{table}")
        (out / "comparison.json").write_text(json.dumps(summaries, indent=1) + "\n")
        print(table)
    if args.html_trial is not None:
        from sbot_drake.replay import write_replay

        for config, folder in plan.values():  # one replay per configuration, in its folder
            seed = config.seeds()[args.html_trial]
            html = folder / f"replay_trial{args.html_trial:02d}.html"
            write_replay(config.scenario(), html, seed=seed,
                         title=f"Experiment 1, {config.describe()}, trial {args.html_trial} (seed {seed})",
                         stop=stop_in_target_zone)
            print(html)
    print(f"done in {time.perf_counter() - started:.0f} s; results in {out}")
    diverged = [(name, row["trial"], row["failure"]) for name, rows in runs.items() for row in rows if row["status"] != "ok"]
    for name, trial, failure in diverged:
        print(f"error: {name} trial {trial} diverged: {failure} (kept in the results, marked diverged)", file=sys.stderr)
    return 1 if diverged else 0


def add_transport_command(commands) -> None:
    transport = commands.add_parser(
        "transport", help="run Experiment 1: self-assembly and cooperative transport (Sec. 4)",
        description="Run Experiment 1's trials (6 s-bots, modular controller, 5 minutes each) in worker processes; "
        "write per-trial CSV/JSON, Fig. 9 (a, b, c) and prey-path PNGs, Fig. 6a, and the paper-vs-ours table. "
        "Progress goes to stderr.")
    transport.add_argument("--trials", type=int, default=30, metavar="N", help="trials per configuration (default 30)")
    transport.add_argument("--seed", type=int, default=1, metavar="N", help="run seed; trial k's seed derives from it (default 1)")
    _add_backend_options(transport)
    transport.add_argument("--workers", type=int, default=default_workers(), metavar="K",
                           help=f"worker processes (default: the CPU count, {default_workers()})")
    transport.add_argument("--out", default="out/transport", metavar="DIR", help="output folder (default out/transport/)")
    transport.add_argument("--html-trial", type=int, metavar="I",
                           help="also write an offline HTML replay of trial I (with --compare: one per configuration)")
    transport.add_argument("--rule", choices=("paper", "collective"), default="paper",
                           help="transport start rule: the paper's (wait until no blue s-bot is seen) or the collective decision")
    transport.add_argument("--disabled", action="store_true", help="s-bot 0 is broken: it never moves (Sec. 4.4 variant)")
    transport.add_argument("--compare", action="store_true",
                           help="run all four configurations (both rules, with and without a disabled s-bot) into sub-folders")
    transport.add_argument("--duration", type=float, default=300.0, metavar="S", help="trial length in s (default 300)")
    transport.add_argument("--profile", choices=PROFILES, default="planar",
                           help="physics profile: planar (default; the committed results), fast, fast-wheels or 3d "
                           "(transfer: the same controller and start configurations in other physics)")
    transport.add_argument("--weights", metavar="FILE", help="assembly genotype file (default: the shipped evolved weights)")
    transport.add_argument("--no-noise", action="store_true", help="switch sensor noise off")
    transport.set_defaults(handler=_transport)
