"""Where an evolved network's s-bots are, cycle by cycle, in fast, planar and 3d (the
README's note on why run 1's best genotype fails in 3d).

    .venv/bin/python experiments/transfer_trajectories.py [RUN_DIR_OR_GENOTYPE] [--seed N] [--cycles C]

Runs one trial of the network (default: experiments/ctrnn/run1's best genotype; seed:
the first fresh trial of its post-evaluation) in the batched engine (fast) and on the
cluster in planar and 3d, and prints each s-bot's x and y (m) every 25 cycles and its
final strength.
"""
import argparse

import numpy as np

from sbot_drake.experiment2.cluster import ClusterCorridor
from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
from sbot_drake.experiment2.genotype import load_network
from sbot_drake.experiment2.postevaluate import fresh_seeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("network", nargs="?", default="experiments/ctrnn/run1")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--cycles", type=int, default=200)
    args = parser.parse_args()
    parameters, provenance = load_network(args.network)
    seed = fresh_seeds(0, 1)[0] if args.seed is None else args.seed
    print(f"network {args.network} (generation {provenance.get('generation', '?')}), trial seed {seed}")
    outcomes = {"fast": BatchedCorridor(1).run([TrialTask(parameters, seed, cycles=args.cycles, record=True)])[0]}
    for profile in ("planar", "3d"):
        outcomes[profile] = ClusterCorridor(profile).run(parameters, seed, cycles=args.cycles)
    every = np.arange(0, args.cycles + 1, 25)
    for profile, outcome in outcomes.items():
        x, y = np.asarray(outcome.trace["x"]), np.asarray(outcome.trace["y"])
        print(f"\n{profile}: fitness {outcome.fitness:.4f}, final strength {np.round(outcome.e, 2).tolist()}")
        print("cycle  " + "  ".join(f"sbot{i} x, y (m)" for i in range(x.shape[1])))
        for k in every[every < len(x)]:
            print(f"{k:5d}  " + "  ".join(f"{x[k, i]:5.2f}, {y[k, i]:4.2f}   " for i in range(x.shape[1])))


if __name__ == "__main__":
    main()
