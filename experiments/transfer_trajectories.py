"""Where an evolved network's s-bots are, cycle by cycle, in fast, planar and 3d (the
note on why evolved networks fail in 3d: docs/EXPERIMENT2_NOTES.md, sections 2 and 3).

    .venv/bin/python experiments/transfer_trajectories.py [RUN_DIR_OR_GENOTYPE] [--seed N] [--cycles C]
                                                          [--every K] [--state] [--no-control]

Runs one trial of the network (default: the network of that note's section 3, GA run 1's
best-ever of generation 105 under engine version 1, experiments/engine_v1/ctrnn/post/run1;
seed: the first fresh trial of its post-evaluation) in the batched engine (fast) and on the
cluster in planar and 3d, and prints each s-bot's x and y (m) every K cycles (25) and its
final strength; with --state also its strength e, the s-bot its gripper holds (- for none)
and its loudspeaker (1 on) at those cycles, and whether it is in the high-temperature area
(H) or the low (L). Then, unless --no-control, as a control, one scripted s-bot driving at
full speed into a wall at 45 and 80 degrees in each profile: its speed along the wall (m/s)
from 3 to 6 s.
"""
import argparse

import numpy as np

from sbot_drake import params
from sbot_drake.experiment2.cluster import ClusterCorridor
from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
from sbot_drake.experiment2.genotype import load_network_or_exit
from sbot_drake.experiment2.postevaluate import fresh_seeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("network", nargs="?", default="experiments/engine_v1/ctrnn/post/run1/network.json")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--cycles", type=int, default=200)
    parser.add_argument("--every", type=int, default=25, metavar="K", help="print every K cycles (default 25)")
    parser.add_argument("--state", action="store_true", help="also strength, grip, loudspeaker and area per s-bot")
    parser.add_argument("--no-control", action="store_true", help="leave out the scripted wall-slide control")
    args = parser.parse_args()
    if args.cycles < 1 or args.every < 1:
        parser.error("--cycles and --every must be at least 1")
    parameters, provenance = load_network_or_exit(args.network, "transfer_trajectories")
    seed = fresh_seeds(0, 1)[0] if args.seed is None else args.seed
    print(f"network {args.network} (generation {provenance.get('generation', '?')}), trial seed {seed}")
    outcomes = {"fast": BatchedCorridor(1).run([TrialTask(parameters, seed, cycles=args.cycles, record=True)])[0]}
    for profile in ("planar", "3d"):
        outcomes[profile] = ClusterCorridor(profile).run(parameters, seed, cycles=args.cycles)
    every = np.arange(0, args.cycles + 1, args.every)
    for profile, outcome in outcomes.items():
        trace = outcome.trace
        x, y = np.asarray(trace["x"]), np.asarray(trace["y"])
        e, grips = np.asarray(trace["e"]), np.asarray(trace["grips"])
        speaker, hot = np.asarray(trace["speaker"]), np.asarray(trace["gamma"]) >= 0.5

        def cell(k: int, i: int) -> str:
            text = f"{x[k, i]:5.2f}, {y[k, i]:4.2f}   "
            if args.state:
                text += (f"{e[k, i]:4.2f} {grips[k, i] if grips[k, i] >= 0 else '-':>4} "
                         f"{int(speaker[k, i]):3d} {'H' if hot[k, i] else 'L':>4}")
            return text

        print(f"\n{profile}: fitness {outcome.fitness:.4f}, final strength {np.round(outcome.e, 2).tolist()}")
        header = "sbot{} x, y (m)" + ("  e    grip spk area" if args.state else "")
        print("cycle  " + "  ".join(header.format(i) for i in range(x.shape[1])))
        for k in every[every < len(x)]:
            print(f"{k:5d}  " + "  ".join(cell(k, i) for i in range(x.shape[1])))
    if args.no_control:
        return

    print("\ncontrol: one scripted s-bot at full speed into a wall (y = 0.3 m) from y = 0")
    for profile in ("fast", "planar", "3d"):
        for yaw in (45, 80):
            speed, heading, traction = wall_slide(profile, yaw)
            print(f"{profile:6s} {yaw} deg: along the wall {speed:.4f} m/s (full speed x cos: "
                  f"{V_MAX * np.cos(np.radians(yaw)):.4f}); heading after 6 s {heading:.1f} deg; "
                  f"N1-N4 (front, right, back, left) over the last second {np.round(traction, 3).tolist()}")


V_MAX = params.MAX_LINEAR_SPEED  # m/s, the s-bot's full speed


def wall_slide(profile: str, yaw_deg: float) -> tuple[float, float, np.ndarray]:
    """(speed along the wall from 3 to 6 s (m/s), final heading (deg), mean noise-free
    traction inputs N1-N4 over the last second) of one s-bot driving at full speed from the
    origin towards a wall at y = 0.3 m, heading yaw_deg."""
    from sbot_drake.scenario import wall_push
    from sbot_drake.trial import TrialRunner

    record = TrialRunner(wall_push(profile, yaw_deg, 6.0), record=("traction4",)).run()
    pose, times = record.poses[:, 0, :3], record.times
    k = int(np.searchsorted(times, 3.0))
    traction = np.asarray(record.signals["traction4"])[times >= times[-1] - 1.0, 0].mean(axis=0)
    return float((pose[-1, 0] - pose[k, 0]) / (times[-1] - times[k])), float(np.degrees(pose[-1, 2])), traction


if __name__ == "__main__":
    main()
