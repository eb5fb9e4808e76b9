"""When an evolved network's s-bots get to the far end and join, per profile: why a network
passes or fails in `3d` (docs/EXPERIMENT2_NOTES.md, section 12). The same fresh seeds as a
post-evaluation, run for more cycles than the paper's 600 so that a trial's outcome at 600
can be told apart from what it would do with more time:

    .venv/bin/python experiments/arrival_times.py NETWORK [--trials 40] [--cycles 900] [--at 600]
                                                  [--profiles fast 3d] [--seed 0] [--workers 1]
                                                  [--check PROFILE=TRIALS_CSV...] [--time-step DT]

Printed per trial and profile, from the trace (cycles, 0.1 s each):
- cold: the cycle the last s-bot first enters the low-temperature area;
- end: the cycle the last s-bot first reaches x >= 3.6 m (the far wall stops a chassis'
  centre at 3.93 m);
- join: the first cycle with all three in one swarm-bot;
- wall: cycles (of cycles 0-600) in which some s-bot's centre is within 1.5 cm of
  where a side wall stops it (y <= r + 0.015 or y >= 1 - r - 0.015, r the chassis radius);
- s600 / sC: success (all three joined, every one beyond x_Gamma) at cycle 600 (--at) and
  at the last cycle, C.
Then per profile: the success rate at 600 and at C, how many trials bring all three to the
far end by 600, and the medians of the cycles. Cycles 0-600 of a longer trial are the
600-cycle trial's (checked, when --check names a post-evaluation's trials CSV: s600
against its `success` column; a mismatch is printed and the exit status is 1). `fast`
runs in the batched engine, the others on the per-s-bot cluster, as a transfer
post-evaluation does (postevaluate.fresh_trials).

--time-step DT runs the cluster's profiles (`planar`, `3d`) with their plants at DT seconds
instead of their own step (scenario.PROFILES; set in this process alone, so with one worker;
the 0.1 s control period stays): whether a profile's verdict depends on its step.
"""
import argparse
import contextlib
import csv
import sys

import numpy as np

from sbot_drake import params
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import load_network_or_exit
from sbot_drake.experiment2.phases import FAR_END, first_cycle, first_cycle_all, has_cycles, swarm_sizes
from sbot_drake.experiment2.postevaluate import fresh_seeds, fresh_trials
from sbot_drake.scenario import PROFILES

WALL_MARGIN = 0.015  # m: "at a side wall"


def timing(outcome, at: int = corridor.CYCLES) -> dict:
    """The cycles and flags of the module docstring for one trial's outcome (`at`: the
    cycle of the first success flag, and the end of the wall count). A trial that diverged
    succeeds at no cycle (as in the post-evaluation's `success`); one without a recorded
    cycle has no cycles either."""
    trace = outcome.trace
    if not has_cycles(trace):
        return {"cold": None, "end": None, "join": None, "wall": 0, "s600": False, "sC": False}
    ok = outcome.status == "ok"
    x, y, gamma = (np.asarray(trace[k]) for k in ("x", "y", "gamma"))
    last = len(x) - 1
    sizes = swarm_sizes(np.asarray(trace["grips"]))
    near = params.SBOT_RADIUS + WALL_MARGIN
    at_wall = ((y <= near) | (y >= params.CORRIDOR_WIDTH - near)).any(axis=1)

    def succeeded_at(k: int) -> bool:  # all in one swarm-bot, every one beyond x_Gamma
        return bool(ok and sizes[k] == x.shape[1] and np.all(x[k] > outcome.x_gamma))

    return {
        "cold": first_cycle_all(gamma < 0.5),
        "end": first_cycle_all(x >= FAR_END),
        "join": first_cycle(sizes == x.shape[1]),
        "wall": int(at_wall[: at + 1].sum()),
        "s600": succeeded_at(min(at, last)),
        "sC": succeeded_at(last),
    }


@contextlib.contextmanager
def plant_step(profile: str, time_step: float | None):
    """`profile`'s plants built at `time_step` (s) instead of its own step while inside
    (nothing changed for None or for the engine's profiles). Build and run inside: a
    scenario reads its step from PROFILES whenever asked."""
    original = PROFILES[profile]
    if time_step is not None and profile in ("planar", "3d"):
        PROFILES[profile] = (time_step, original[1])
    try:
        yield
    finally:
        PROFILES[profile] = original


def median(values) -> str:
    values = [v for v in values if v is not None]
    return f"{np.median(values):.0f}" if values else "-"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("network")
    parser.add_argument("--trials", type=int, default=40)
    parser.add_argument("--cycles", type=int, default=900)
    parser.add_argument("--at", type=int, default=corridor.CYCLES, help="the cycle of the first success column (default 600)")
    parser.add_argument("--profiles", nargs="+", default=["fast", "3d"], choices=("fast", "planar", "3d", "fast-wheels"))
    parser.add_argument("--seed", type=int, default=0, help="the post-evaluation's --seed (default 0)")
    parser.add_argument("--workers", type=int, default=1, help="processes for the cluster's trials")
    parser.add_argument("--check", nargs="*", default=[], metavar="PROFILE=CSV",
                        help="compare s600 with a post-evaluation's trials CSV, e.g. 3d=DIR/trials_3d.csv")
    parser.add_argument("--time-step", type=float, metavar="DT",
                        help="the plant step (s) of planar and 3d instead of their own (one worker)")
    args = parser.parse_args(argv)
    if args.trials < 1 or args.workers < 1 or not 1 <= args.at <= args.cycles:
        parser.error("--trials and --workers must be at least 1, and --at between 1 and --cycles")
    if args.time_step is not None and not (0 < args.time_step <= params.CONTROL_PERIOD and args.workers == 1):
        parser.error(f"--time-step must be in (0, {params.CONTROL_PERIOD}] s and needs --workers 1")
    checks = {}
    for item in args.check:
        profile, _, path = item.partition("=")
        if profile not in args.profiles or not path:
            parser.error(f"--check {item!r}: expected PROFILE=CSV with PROFILE one of --profiles")
        try:
            with open(path, newline="") as handle:
                checks[profile] = {int(row["seed"]): row["success"] == "1" for row in csv.DictReader(handle)}
        except (OSError, KeyError, ValueError) as error:
            print(f"arrival_times: --check {path}: not a trials CSV with seed and success columns ({error!r})", file=sys.stderr)
            return 2
    parameters, provenance = load_network_or_exit(args.network, "arrival_times")
    seeds = fresh_seeds(args.seed, args.trials)
    print(f"{args.network} (generation {provenance.get('generation', '?')}), {args.trials} fresh seeds "
          f"(--seed {args.seed}), {args.cycles} cycles"
          + ("" if args.time_step is None else f"; planar and 3d at a plant step of {args.time_step:g} s"))
    quiet = lambda *_: None  # noqa: E731
    mismatches = 0
    for profile in args.profiles:
        with plant_step(profile, args.time_step):
            outcomes = fresh_trials(parameters, seeds, profile, log=quiet, workers=args.workers, cycles=args.cycles)
        rows = [timing(o, args.at) for o in outcomes]
        print(f"\n{profile}: seed, cold, end, join, wall, s{args.at}, s{args.cycles}")
        for seed, o, r in zip(seeds, outcomes, rows):
            status = "" if o.status == "ok" else f"  {o.status}: {o.failure}"
            expected = checks.get(profile, {}).get(seed)
            if expected is not None and expected != r["s600"]:
                mismatches += 1
                status += f"  MISMATCH: the CSV says success {int(expected)}"
            print(f"{seed:>10}  {r['cold']} {r['end']} {r['join']} {r['wall']}  {int(r['s600'])} {int(r['sC'])}{status}")
        n = len(rows)
        arrived = sum(r["end"] is not None and r["end"] <= args.at for r in rows)
        print(f"{profile}: success {sum(r['s600'] for r in rows)}/{n} at {args.at} cycles, "
              f"{sum(r['sC'] for r in rows)}/{n} at {args.cycles}; all three at the far end by {args.at}: {arrived}/{n}; "
              f"medians: cold {median(r['cold'] for r in rows)}, end {median(r['end'] for r in rows)}, "
              f"join {median(r['join'] for r in rows)}, wall {median(r['wall'] for r in rows)}")
    if checks:
        print(f"\ns{args.at} against the CSVs: {mismatches} mismatches")
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
