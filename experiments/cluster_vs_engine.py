"""How far Experiment 2's two adapters agree: the same network on the same fresh seeds in
the batched engine (what evolution and a post-evaluation's trials (a) run) and on the
per-s-bot cluster (what Fig. 13 and 15, the replays and `simulate` run), in one profile.

    .venv/bin/python experiments/cluster_vs_engine.py NETWORK [--trials 20] [--cycles 600] [--profile fast] [--seed 0]

NETWORK: a genotype or parameters file, a run folder or a post-evaluation's network.json.
The seeds are the post-evaluation's fresh seeds (`postevaluate.fresh_seeds(seed, trials)`),
so row k is row k of that post-evaluation's trials_<profile>.csv. The two adapters share
every sensor and controller kernel but differ in two documented ways
(controllers/ctrnn.py's docstring): the cluster reads the plant's reaction forces
unsampled (the coming step's contact solve, where the engine reads the step that ended),
and its turret mode follows the gripper state at the cycle's start (the engine's, the
state after the cycle's gripper decision). Printed per trial: fitness, success and c of
Eq. 4 in each, and the first cycle at which an s-bot's x differs by more than 1 mm and
1 cm; then both success rates and how many trials agree on success. Noise is on, as in
evolution. One process, the cores shared with whatever else runs.
"""
import argparse
import sys

import numpy as np

from sbot_drake.experiment2.genotype import load_network_or_exit
from sbot_drake.experiment2.phases import first_cycle
from sbot_drake.experiment2.postevaluate import fresh_seeds, fresh_trials, success


def first_cycle_apart(a, b, tolerance: float):
    """The first cycle at which some s-bot's x (m) differs by more than `tolerance` (m), or None."""
    k = min(len(a.trace["x"]), len(b.trace["x"]))  # a trial that stopped early has a shorter trace
    apart = np.abs(a.trace["x"][:k] - b.trace["x"][:k]).max(axis=1) > tolerance
    return first_cycle(apart)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("network")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--cycles", type=int, default=600)
    parser.add_argument("--profile", default="fast", choices=("fast", "fast-wheels"))
    parser.add_argument("--seed", type=int, default=0, help="the post-evaluation's --seed (default 0)")
    args = parser.parse_args(argv)
    if args.trials < 1 or args.cycles < 1:
        parser.error("--trials and --cycles must be at least 1")
    parameters, provenance = load_network_or_exit(args.network, "cluster_vs_engine")
    seeds = fresh_seeds(args.seed, args.trials)
    print(f"{args.network} ({provenance.get('candidate', provenance.get('generation', 'given network'))}), "
          f"{args.trials} fresh seeds (--seed {args.seed}), {args.cycles} cycles, {args.profile}")
    quiet = lambda *_: None  # noqa: E731
    engine = fresh_trials(parameters, seeds, args.profile, log=quiet, cycles=args.cycles, engine=True)
    cluster = fresh_trials(parameters, seeds, args.profile, log=quiet, cycles=args.cycles, engine=False)
    print("seed, engine F / success / c, cluster F / success / c, first cycle apart by 1 mm, by 1 cm")
    agree = 0
    for seed, e, c in zip(seeds, engine, cluster):
        agree += success(e) == success(c)
        status = "" if e.status == c.status == "ok" else f"   engine {e.status}, cluster {c.status}: {e.failure or c.failure}"
        print(f"{seed:>10}  {e.fitness:.3f} {int(success(e))} {e.c}   {c.fitness:.3f} {int(success(c))} {c.c}   "
              f"{first_cycle_apart(e, c, 1e-3)} {first_cycle_apart(e, c, 1e-2)}{status}")
    n = len(seeds)
    print(f"engine: mean F {np.mean([o.fitness for o in engine]):.3f}, success {sum(map(success, engine))}/{n}")
    print(f"cluster: mean F {np.mean([o.fitness for o in cluster]):.3f}, success {sum(map(success, cluster))}/{n}")
    print(f"success agrees in {agree}/{n} trials")
    return 0


if __name__ == "__main__":
    sys.exit(main())
