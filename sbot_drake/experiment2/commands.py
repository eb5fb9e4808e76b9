"""Experiment 2's sub-commands of `sbot-drake`.

    sbot-drake evolve-ctrnn --seed N [--generations 1000] [--backend serial|process|ray]
                            [--workers K] [--scenes S] [--address HOST:PORT] --out DIR
                            [--resume] [--runs R] [--population 100 --parents 20
                            --trials 5 --cycles 600] [--method ga|cmaes]
                            [--profile fast|fast-wheels] [--time-limit S]

    sbot-drake postevaluate-ctrnn GENOTYPE --out DIR [--trials 100] [--seed N] [--select N [--rank fitness|success]]
                                  [--profiles fast,planar,fast-wheels,3d] [--workers K] [--no-replays] [--no-figures] [--force]
    (--profiles: by default the profile the network was evolved in; --no-figures: the fresh
    trials only, for a transfer-only post-evaluation)

    sbot-drake report-ctrnn RUNS_DIR... [--post DIR] --out DIR

Exit status: 0 done; 2 bad input (an option value, a run folder that exists without
--resume, a corrupt or mismatched checkpoint): the message names it, nothing is written;
130 or 143 stopped by SIGINT (Ctrl-C) or SIGTERM (sbot_drake/stopping.py): it says so; an
evolution loses the generation in progress, and every checkpoint stays as the last finished
generation left it.
One progress line per generation goes to stderr.
"""
from __future__ import annotations

import sys
from pathlib import Path

from sbot_drake.experiment1.commands import OptionError, _positive
from sbot_drake.stopping import evolution_stopped, exit_status


def _best_fitness(result: dict) -> str:
    """A run's best network as the command's last lines give it (result: its provenance)."""
    return f"best fitness {result['fitness']:.4f} (generation {result['generation']})"


def _evolve_ctrnn(args) -> int:
    from sbot_drake.parallel import BACKENDS
    from sbot_drake.experiment2.corridor import EVOLUTION_PROFILES
    from sbot_drake.experiment2.evolve import METHODS, Deadline, EvolutionSettings, TimeLimitReached, evolve_many, evolve_one
    from sbot_drake.scenario import check_seed

    check_seed(args.seed, "--seed")
    for name in ("generations", "population", "parents", "trials", "cycles", "workers", "scenes", "runs"):
        _positive(f"--{name}", getattr(args, name))
    if args.backend not in BACKENDS:
        raise OptionError(f"--backend: unknown backend {args.backend!r}; choose one of {', '.join(BACKENDS)}")
    if args.method not in METHODS:
        raise OptionError(f"--method: unknown method {args.method!r}; choose one of {', '.join(METHODS)}")
    if args.profile not in EVOLUTION_PROFILES:
        raise OptionError(f"--profile: {args.profile!r} is not a profile evolution runs in; choose one of "
                          f"{', '.join(EVOLUTION_PROFILES)}")
    if args.method == "ga" and args.population % args.parents:
        raise OptionError(f"--population ({args.population}) must be a multiple of --parents ({args.parents})")
    if args.time_limit is not None and args.time_limit < 0:
        raise OptionError(f"--time-limit must be >= 0 seconds, not {args.time_limit:g}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise OptionError(f"--out: {out} exists and is not a folder")
    settings = EvolutionSettings(seed=args.seed, generations=args.generations, population=args.population,
                                 parents=args.parents if args.method == "ga" else 1, trials=args.trials, cycles=args.cycles,
                                 profile=args.profile)
    options = dict(backend=args.backend, workers=args.workers, scenes=args.scenes, address=args.address,
                   resume=args.resume, command=args.command_line, log=lambda line, **_: print(line, file=sys.stderr, flush=True),
                   method=args.method, deadline=Deadline(args.time_limit))
    print(f"Experiment 2 evolution ({args.method}): seed {args.seed}{f'..{args.seed + args.runs - 1}' if args.runs > 1 else ''}, "
          f"{args.generations} generations of {args.population} genotypes x {args.trials} trials x {args.cycles} cycles "
          f"in {args.profile}, "
          f"backend {args.backend} ({args.workers} worker(s), {args.scenes} scenes each)", flush=True)
    try:
        if args.runs > 1:
            for result in evolve_many(settings, args.runs, out, **options):
                print(f"run {result['run_seed']}: {_best_fitness(result)}")
            print(f"runs {args.seed}..{args.seed + args.runs - 1} have {args.generations} generations each; {out}")
        else:
            result = evolve_one(settings, out, **options)
            best = "best_genotype.json" if args.method == "ga" else "best_parameters.json"
            print(f"{_best_fitness(result)}; {out / best}")
    except TimeLimitReached as stop:
        print(stop, flush=True)
    except KeyboardInterrupt as stop:  # Ctrl-C, or SIGTERM through cli.main's stopping.sigterm_interrupts
        print(evolution_stopped(stop, out), flush=True)
        return exit_status(stop)
    return 0


def add_commands(commands) -> None:
    evolve = commands.add_parser(
        "evolve-ctrnn", help="evolve Experiment 2's CTRNN (Sec. 5.1.2)",
        description="Evolve the 14-neuron CTRNN of Experiment 2 with the paper's GA; checkpoints every generation.")
    evolve.add_argument("--seed", type=int, required=True, metavar="N", help="run seed (with --runs R: seeds N..N+R-1)")
    evolve.add_argument("--generations", type=int, default=1000, metavar="G")
    evolve.add_argument("--backend", default="process", metavar="NAME", help="serial, process (default) or ray")
    evolve.add_argument("--workers", type=int, default=2, metavar="K", help="worker processes or Ray actors (default 2)")
    evolve.add_argument("--scenes", type=int, default=16, metavar="S", help="scenes per engine (speed only; default 16)")
    evolve.add_argument("--address", metavar="HOST:PORT", help="Ray cluster address (--backend ray; default: a local Ray)")
    evolve.add_argument("--out", required=True, metavar="DIR", help="run folder (with --runs: one run{seed}/ per run)")
    evolve.add_argument("--resume", action="store_true", help="continue the run(s) in --out from the last checkpoint")
    evolve.add_argument("--runs", type=int, default=1, metavar="R", help="independent runs, one after another (default 1)")
    evolve.add_argument("--time-limit", type=float, metavar="S",
                        help="wall seconds this command may run: it stops cleanly after the last generation that "
                        "fits (checkpoint written; at least one), for sessions and batch jobs; continue with --resume")
    evolve.add_argument("--population", type=int, default=100, metavar="P")
    evolve.add_argument("--parents", type=int, default=20, metavar="M")
    evolve.add_argument("--trials", type=int, default=5, metavar="T")
    evolve.add_argument("--cycles", type=int, default=600, metavar="C", help="0.1 s cycles per trial (default 600)")
    evolve.add_argument("--method", default="ga", metavar="NAME",
                        help="ga (default: the paper's GA on 1800 bits) or cmaes (CMA-ES on the 225 real parameters, "
                        "same population, trials and seeds; --parents unused)")
    evolve.add_argument("--profile", default="fast", metavar="NAME",
                        help="the physics the run evolves in: fast (default; the paper reproduction's runs) or "
                        "fast-wheels (s-bots that grip sideways as treels do, at fast's step and about 1.4x its cost); "
                        "a run resumes only in its own profile")
    evolve.set_defaults(handler=_evolve_ctrnn)
    add_postevaluate_command(commands)


def _postevaluate(args) -> int:
    from sbot_drake.experiment2.postevaluate import corridor_disassembly_counts, disassembly_verdict, postevaluate
    from sbot_drake.scenario import PROFILES, check_seed

    check_seed(args.seed, "--seed")
    _positive("--trials", args.trials)
    _positive("--workers", args.workers)
    profiles = None if args.profiles is None else [p for p in args.profiles.split(",") if p]
    unknown = [p for p in profiles or () if p not in PROFILES]
    if unknown or profiles == []:
        raise OptionError(f"--profiles: unknown profile(s) {unknown}; choose from {', '.join(PROFILES)}")
    if not Path(args.genotype).exists():
        raise OptionError(f"GENOTYPE: {args.genotype} does not exist")
    if args.select < 0:
        raise OptionError(f"--select: {args.select} is negative; give a number of screening trials, or 0 for none")
    if args.select and not Path(args.genotype).is_dir():
        raise OptionError(f"--select: needs a run folder to take candidates from; {args.genotype} is a file")
    if args.rank != "fitness" and not args.select:
        raise OptionError(f"--rank {args.rank}: ranks the candidates of --select; give --select N as well")
    out = Path(args.out)
    if (out / "results.json").exists() and not args.force:
        raise OptionError(f"--out: {out / 'results.json'} exists; choose another folder or pass --force")
    results = postevaluate(args.genotype, out, trials=args.trials, seed=args.seed, profiles=profiles,
                           replays=not args.no_replays, log=lambda line: print(line, file=sys.stderr, flush=True),
                           command=args.command_line, workers=args.workers, select=args.select,
                           rank=args.rank, figures=not args.no_figures)
    for profile, summary in results["profiles"].items():
        print(f"{profile}: mean fitness {summary['mean_fitness']:.4f}, success {summary['success_rate']:.0%}, "
              f"phases " + ", ".join(f"{k} {v:.0%}" for k, v in summary["phases"].items()))
    if "fig15" not in results:  # --no-figures
        print(f"Fig. 13 and 15 not made (--no-figures); {out / 'results.json'}")
        return 0
    fig15 = results["fig15"]
    print(f"Fig. 15 trial: disassembles {disassembly_verdict(fig15)}; Fig. 14's corridor: "
          f"{corridor_disassembly_counts(fig15['trials'])}; {out / 'results.json'}")
    return 0


def add_postevaluate_command(commands) -> None:
    post = commands.add_parser(
        "postevaluate-ctrnn", help="post-evaluate an evolved CTRNN (Sec. 5.2: fresh trials, Fig. 13, 15, replays)",
        description="Fresh trials (mean fitness, success, phases), Fig. 13 and Fig. 15 and their HTML replays.")
    post.add_argument("genotype", metavar="GENOTYPE", help="a genotype file (best_genotype.json) or a run folder")
    post.add_argument("--out", required=True, metavar="DIR")
    post.add_argument("--trials", type=int, default=100, metavar="N", help="fresh trials per profile (default 100)")
    post.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the fresh trials (default 0)")
    post.add_argument("--profiles", default=None, metavar="LIST",
                      help="comma-separated profiles for the fresh trials: fast, planar, fast-wheels, 3d; default: "
                           "the one the network was evolved in (fast, or its run's --profile); the others are "
                           "transfer")
    post.add_argument("--workers", type=int, default=1, metavar="K",
                      help="processes for the trials on the cluster, in the profiles other than the network's "
                           "own (default 1; results do not depend on it)")
    post.add_argument("--select", type=int, default=0, metavar="N",
                      help="with a run folder: post-evaluate the best of its best-ever network and latest elites "
                      "on N fresh screening trials each (experiment2/selection.py; the table in selection.csv) "
                      "instead of its best-ever network; 0 (default): the best-ever network")
    post.add_argument("--rank", choices=("fitness", "success"), default="fitness",
                      help="with --select: choose the candidate with the highest screening mean fitness (default) or "
                      "success rate (ties: mean fitness)")
    post.add_argument("--no-replays", action="store_true", help="skip the HTML replays")
    post.add_argument("--no-figures", action="store_true",
                      help="the fresh trials (a) only: no Fig. 13, Fig. 15, fig15_trials.csv or replays (these are in "
                      "the network's own profile, so a transfer-only post-evaluation, e.g. --profiles 3d, would "
                      "repeat its own post-evaluation's)")
    post.add_argument("--force", action="store_true", help="overwrite an earlier post-evaluation in --out")
    post.set_defaults(handler=_postevaluate)
    add_report_command(commands)


def _report(args) -> int:
    from sbot_drake.experiment2.report import ReportError, write_report

    try:
        data = write_report(args.runs, args.out, post_dirs=args.post)
    except ReportError as error:
        raise OptionError(str(error)) from error
    for run in data["runs"]:
        print(f"{run['method']} run {run['seed']}: {run['generations_done']} generations, best {run['best_ever']:.4f} "
              f"(generation {run['best_ever_generation']}); {run['verdict']}")
    print(Path(args.out) / "report.md")
    return 0


def add_report_command(commands) -> None:
    report = commands.add_parser(
        "report-ctrnn", help="Experiment 2 across runs: paper vs ours, GA vs CMA-ES, every run's Fig. 12",
        description="Reads run folders and post-evaluations (nothing is simulated); writes report.md, "
                    "report.json and fig12_runs.png.")
    report.add_argument("runs", nargs="+", metavar="RUNS_DIR", help="folders holding run{seed}/ folders")
    report.add_argument("--post", action="append", default=[], metavar="DIR",
                        help="a folder of post-evaluation folders (repeatable)")
    report.add_argument("--out", required=True, metavar="DIR")
    report.set_defaults(handler=_report)
