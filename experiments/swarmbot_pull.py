"""Does a swarm-bot move alike in fast, planar, fast-wheels and 3d when its members drive alike? The
3d transfer gap of docs/EXPERIMENT2_NOTES.md, section 3: is it the running gear or the closed loop?

    .venv/bin/python experiments/swarmbot_pull.py [NETWORK] [--trials N]

First, scripted chains of three s-bots (sbot_drake/experiment2/swarmbot_mechanics.py:
the chain forms facing +x, the turrets are freed, each chassis turns on the spot to its
heading, then all drive; noise off), six patterns in each profile: the swarm-bot's mean
velocity from 5 to 12 s (m/s), the chassis' headings when the measurement starts and the
connections at the end. Patterns (headings front to back, deg; treel speeds):
- aligned: 0, 0, 0 at full speed (the swarm-bot's top speed; no load);
- fan: +30, 0, -30 at full speed (members pulling apart sideways); wide fan: +60, 0, -60;
- dragged: 0, 0, 0, the back s-bot's treels stopped (a drained s-bot, Eq. 3);
- dragged sideways: the same, the back s-bot heading +90 (dragged across its treels);
- tug: 0, 0, 180, all at full speed (two against one).
The turn on the spot overshoots a little, the same in every profile (the headings printed).

Then an evolved network (default: the version-1 network of docs/EXPERIMENT2_NOTES.md,
section 3) on its first N fresh trials (default 10) in `fast` (batched engine), `fast-wheels`
and `3d` (cluster): over the cycles in which the three s-bots are one swarm-bot, how fast it moves
and how the chassis lie against the corridor's axis (the light is along +x).
"""
from __future__ import annotations

import argparse

import numpy as np

from sbot_drake import params
from sbot_drake.experiment2.cluster import ClusterCorridor
from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
from sbot_drake.experiment2.genotype import load_network_or_exit
from sbot_drake.experiment2.postevaluate import fresh_seeds, swarmbot_motion
from sbot_drake.experiment2.swarmbot_mechanics import DURATION, MEASURE_FROM, PATTERNS, PROFILES, pull


def scripted_chains() -> None:
    print(f"swarm-bot of 3 s-bots in a chain (2 connections while it holds): its centre's mean velocity from "
          f"{MEASURE_FROM:.0f} to {DURATION:.0f} s (m/s) and the chassis' headings at {MEASURE_FROM:.0f} s (deg, front to "
          f"back); one s-bot's full speed {params.MAX_LINEAR_SPEED:.3f} m/s")
    for name, pattern in PATTERNS.items():
        print(f"{name}:")
        for profile in PROFILES:
            result = pull(pattern, profile)
            vx, vy = result.velocity
            print(f"  {profile} |v| {result.speed:.4f} (vx {vx:+.4f}, vy {vy:+.4f}; headings "
                  f"{np.round(result.headings).astype(int).tolist()}; {result.connections} connections)")


def evolved_swarmbots(network: str, parameters: np.ndarray, provenance: dict, trials: int) -> None:
    seeds = fresh_seeds(0, trials)
    print(f"\n{network} (generation {provenance.get('generation', '?')}), the first {trials} fresh trials; over the "
          "cycles in which the three s-bots are one swarm-bot: its speed (m/s) and each chassis' treel axis "
          "against the corridor's axis (deg, folded to [0, 90])")
    outcomes = {"fast": BatchedCorridor(min(trials, 16)).run([TrialTask(parameters, s, record=True) for s in seeds])}
    for profile in ("fast-wheels", "3d"):
        cluster = ClusterCorridor(profile)
        outcomes[profile] = [cluster.run(parameters, s) for s in seeds]
    for profile, runs in outcomes.items():
        motion = swarmbot_motion(runs)
        if not motion["cycles"]:
            print(f"  {profile}: no swarm-bot of three")
            continue
        low, high = motion["axis_quartiles_deg"]
        print(f"  {profile}: {motion['trials']} trials with one, {motion['cycles']} cycles; speed mean "
              f"{motion['mean_speed']:.4f}, over 1 cm/s in {motion['moving_share']:.0%} of the cycles; treel axis median "
              f"{motion['axis_median_deg']:.1f} deg (quartiles {low:.1f}, {high:.1f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("network", nargs="?", default="experiments/engine_v1/ctrnn/post/run1_gen184/network.json")
    parser.add_argument("--trials", type=int, default=10)
    args = parser.parse_args()
    parameters, provenance = load_network_or_exit(args.network, "swarmbot_pull")  # before minutes of runs
    scripted_chains()
    evolved_swarmbots(args.network, parameters, provenance, args.trials)


if __name__ == "__main__":
    main()
