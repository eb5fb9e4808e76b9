"""The `sbot-drake` command: simulate a scenario, export diagrams, benchmark, rewrite models.

    sbot-drake simulate SCENARIO.yaml [--duration S] [--seed N] [--out DIR] [--html FILE]
                                      [--record traction,torques,...] [--no-noise]
    sbot-drake diagram [SCENARIO] [--out DIR] [--engines]
    sbot-drake bench [--quick] [--json FILE] [--suite all|core|transport|evaluation|evaluation-experiment1|evaluation-experiment2]
    sbot-drake models [--out DIR]
    sbot-drake evolve-assembly [...]; sbot-drake transport [...]  (sbot_drake/experiment1/commands.py)
    sbot-drake evolve-ctrnn [...]  (sbot_drake/experiment2/commands.py)

Exit status: 0 done, 1 the trial diverged (its log is saved all the same), 2 bad input
(scenario, option values): then the message names the field or robot and nothing is written;
130 or 143 stopped by SIGINT (Ctrl-C) or SIGTERM, for every command (sbot_drake/stopping.py):
it says so on stderr, and whatever the command had begun to write is incomplete.
"""
from __future__ import annotations

import argparse
import dataclasses
import shlex
import shutil
import sys
import time
from pathlib import Path

from sbot_drake.controllers.weights import WeightsError
from sbot_drake.evolution import CheckpointError, GenotypeError
from sbot_drake.experiment1.commands import OptionError
from sbot_drake.scenario import ScenarioError, check_duration, check_seed, load_scenario
from sbot_drake.stopping import exit_status, sigterm_interrupts, signal_name
from sbot_drake.trial import RECORDABLE, TrialRunner

DEFAULT_SCENARIO = Path("experiments/scenarios/demo.yaml")
DEFAULT_DIAGRAMS = Path("diagrams")
PROGRESS_INTERVAL = 2.0  # s of wall time between progress lines (short runs print none)


class UsageError(Exception):
    """Bad input found before anything is run or written; exit status 2."""


def _parse_record(text: str) -> tuple[str, ...]:
    names = tuple(name.strip() for name in text.split(",") if name.strip())
    unknown = [name for name in names if name not in RECORDABLE]
    if unknown:
        raise UsageError(f"--record: unknown signal {', '.join(map(repr, unknown))}; choose from {', '.join(RECORDABLE)}")
    return names


def _progress_printer():
    """`progress(t, duration)` for TrialRunner.run: a line at most every PROGRESS_INTERVAL s."""
    last = time.monotonic()

    def progress(t: float, duration: float) -> None:
        nonlocal last
        now = time.monotonic()
        if now - last >= PROGRESS_INTERVAL:
            print(f"t = {t:.1f} / {duration:.1f} s", file=sys.stderr, flush=True)
            last = now

    return progress


def _simulate(args) -> int:
    scenario = load_scenario(args.scenario)
    if args.duration is not None:
        check_duration(args.duration, "--duration")
    if args.seed is not None:
        check_seed(args.seed, "--seed")
    record = _parse_record(args.record)
    if args.no_noise:
        scenario = dataclasses.replace(scenario, noise=False)
    seed = scenario.seed if args.seed is None else args.seed
    duration = scenario.duration if args.duration is None else args.duration
    out = Path(args.out) if args.out else Path("out") / Path(args.scenario).stem
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out: {out} exists and is not a folder")
    print(f"seed {seed}")
    progress = _progress_printer()
    if args.html:
        from sbot_drake.replay import write_replay

        trial = write_replay(scenario, args.html, seed=seed, duration=duration, record=record,
                             title=f"{Path(args.scenario).name}, seed {seed}", progress=progress)
    else:
        trial = TrialRunner(scenario, record=record).run(seed=seed, duration=duration, progress=progress)
    trial.extra.update(scenario=str(args.scenario), duration=duration, noise=scenario.noise)
    written = trial.save(out)
    copy = out / "scenario.yaml"
    if not (copy.exists() and copy.samefile(args.scenario)):  # re-running a saved copy in place
        shutil.copyfile(args.scenario, copy)
    (out / "seed.txt").write_text(f"{seed}\n")
    written += [copy, out / "seed.txt"]
    n = trial.num_robots
    edges = ", ".join(f"sbot{a} -> {'prey' if b == n else f'sbot{b}'}" for a, b in trial.final_edges)
    print(f"{trial.status}: {trial.times[-1]:.1f} s simulated in {trial.wall_s:.1f} s, "
          f"{len(trial.events)} gripper events; connected at the end: {edges or 'none'}")
    for path in written + ([Path(args.html)] if args.html else []):
        print(path)
    if not trial.ok:
        print(f"error: the trial diverged: {trial.failure} (log saved in {out}, marked diverged)", file=sys.stderr)
        return 1
    return 0


def _diagram(args) -> int:
    from sbot_drake.graphviz import export_diagrams, export_engine_diagrams

    if args.engines:
        if args.scenario is not None:
            raise UsageError("--engines draws the batched engines of both experiments; give no SCENARIO with it")
        for path in export_engine_diagrams(args.out if args.out != str(DEFAULT_DIAGRAMS) else DEFAULT_DIAGRAMS / "engines"):
            print(path)
        return 0
    if args.scenario is None:
        if not DEFAULT_SCENARIO.exists():
            raise UsageError(f"no SCENARIO given, and the default {DEFAULT_SCENARIO} is not in this folder "
                             "(run from the repository, or name a scenario file)")
        args.scenario = str(DEFAULT_SCENARIO)
    scenario = load_scenario(args.scenario)
    for path in export_diagrams(scenario, args.out):
        print(path)
    return 0


def _bench(args) -> int:
    from sbot_drake import bench  # lazily: the other commands work even if bench does not

    argv = (["--quick"] if args.quick else []) + (["--json", args.json] if args.json else []) + ["--suite", args.suite]
    return bench.main(argv)


def _models(args) -> int:
    from sbot_drake import models

    return models.main([] if args.out is None else ["--out", str(args.out)])


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sbot-drake",
        description="Physically grounded simulator of SWARM-BOTS s-bots on Drake (Tuci et al. 2006).",
        epilog="Exit status: 0 done; 1 the trial diverged (its log is saved, marked diverged); "
        "2 bad input (the message names the field or robot; nothing is written); "
        "130 or 143 stopped by Ctrl-C or SIGTERM (it says so).",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    simulate = commands.add_parser("simulate", help="run one trial of a scenario and save its log",
                                   description="Run one trial of a scenario; save trial.npz, poses.csv, events.csv, "
                                   "summary.json, a copy of the scenario and the seed in the output folder.")
    simulate.add_argument("scenario", metavar="SCENARIO.yaml", help="scenario file (see experiments/scenarios/)")
    simulate.add_argument("--duration", type=float, metavar="S", help="simulated seconds (default: the scenario's)")
    simulate.add_argument("--seed", type=int, metavar="N", help="trial seed: placement and noise (default: the scenario's)")
    simulate.add_argument("--out", metavar="DIR", help="output folder (default: out/<scenario name>/)")
    simulate.add_argument("--html", metavar="FILE", help="also write an offline HTML replay of the same run")
    simulate.add_argument("--record", default="", metavar="NAMES",
                          help=f"comma-separated sensor outputs to record every control step, from: {', '.join(RECORDABLE)}")
    simulate.add_argument("--no-noise", action="store_true", help="switch sensor noise off")
    simulate.set_defaults(handler=_simulate)

    diagram = commands.add_parser("diagram", help="export the Graphviz diagrams of a scenario",
                                  description="Write world.dot and sbot0.dot (and .svg when Graphviz's dot exists).")
    diagram.add_argument("scenario", nargs="?", default=None, metavar="SCENARIO",
                         help=f"scenario file (default: {DEFAULT_SCENARIO}, in a checkout of the repository)")
    diagram.add_argument("--out", default=str(DEFAULT_DIAGRAMS), metavar="DIR", help=f"output folder (default: {DEFAULT_DIAGRAMS}/)")
    diagram.add_argument("--engines", action="store_true",
                         help=f"draw the batched evaluation engines of both experiments instead (default --out {DEFAULT_DIAGRAMS}/engines/)")
    diagram.set_defaults(handler=_diagram)

    bench = commands.add_parser("bench", help="speed and memory benchmark (sbot_drake.bench)",
                                description="Speed, overhead over the bare plant and memory of realistic trials.")
    bench.add_argument("--quick", action="store_true", help="short version (under a minute)")
    bench.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    from sbot_drake.bench import SUITES

    bench.add_argument("--suite", choices=SUITES, default="all",
                       help="core: simulator cases and memory; transport: Experiment 1 trials; all (default); "
                       "evaluation: the batched engines against the cluster; evaluation-experiment1 / -experiment2: "
                       "one experiment's cases only")
    bench.set_defaults(handler=_bench)

    models = commands.add_parser("models", help="rewrite models/sdf/ from sbot_drake/params.py",
                                 description="Rewrite the SDF models from sbot_drake/params.py.")
    models.add_argument("--out", type=Path, metavar="DIR", help="output folder (default: models/sdf/)")
    models.set_defaults(handler=_models)

    from sbot_drake.experiment1.commands import add_commands

    add_commands(commands)
    from sbot_drake.experiment2.commands import add_commands as add_experiment2_commands

    add_experiment2_commands(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help (0) or a usage error (2), already printed
        return int(exit_.code or 0)
    # the provenance of results: the command as typed, also when called as python -m or from Python
    args.command_line = "sbot-drake " + shlex.join(sys.argv[1:] if argv is None else argv)
    try:
        with sigterm_interrupts():
            return args.handler(args)
    except (ScenarioError, UsageError, OptionError, CheckpointError, GenotypeError, WeightsError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as stop:  # the evolutions catch their own, with what to resume
        print(f"stopped by {signal_name(stop)}: sbot-drake {args.command} did not finish; "
              "whatever it had begun to write is incomplete", file=sys.stderr)
        return exit_status(stop)


if __name__ == "__main__":
    raise SystemExit(main())
