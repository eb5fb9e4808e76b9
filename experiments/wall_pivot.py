"""What holds an s-bot pressed into a wall at an angle in `3d` (docs/EXPERIMENT2_NOTES.md,
section 9): one scripted s-bot at full speed into a wall, its heading over time, in fast,
fast-wheels and 3d, and in 3d with one of its parts changed at a time (its end wheels'
friction coefficient, the wall's). Also, each on request:
- --network: an evolved network's fresh trials in 3d as it is and with the end wheels'
  friction changed (--end-wheel-mu), or with --network-profile fast-wheels in fast-wheels
  as it is and with each --drive-inertia;
- --network and --trace SEED: that network's trial of SEED in fast-wheels, 3d and 3d with
  frictionless end wheels, each s-bot's x, y (m), heading (deg) and wheel commands (rad/s)
  every 20 cycles, instead of the fresh trials;
- --transport-seed: one Experiment 1 transport trial (`sbot-drake transport --profile 3d`'s
  trial of that seed) in 3d as it is, with frictionless end wheels and with frictionless
  body-to-body contacts (params.CONTACT_FRICTION 0);
- --swarmbots: the scripted swarm-bots of experiments/swarmbot_pull.py
  (swarmbot_mechanics.PATTERNS) in 3d as it is and with frictionless end wheels;
- --time-steps: the wall push in fast, fast-wheels, 3d and 3d with frictionless end wheels
  at other plant time steps (how much of the turn is SAP's friction creep, which grows
  with the step);
- --wheel-mass, --drive-inertia: the wall push in fast-wheels and 3d with heavier axle
  wheels or a drive train's reflected inertia (the creep's regularisation scales with the
  wheel's lightness).

    .venv/bin/python experiments/wall_pivot.py [--yaw DEG...] [--duration S]
                                               [--network FILE --trials N --end-wheel-mu MU...]
                                               [--network FILE --network-profile fast-wheels --drive-inertia KG...]
                                               [--time-steps DT...] [--wheel-mass KG...] [--drive-inertia KG...]
                                               [--transport-seed SEED] [--swarmbots]
                                               [--network FILE --trace SEED]

The changes are made for this script alone (a constant of sbot_drake.params set while a
case's plant is built: END_WHEEL_FRICTION_3D, CONTACT_FRICTION, WHEEL_MASS,
DRIVE_ROTOR_INERTIA); the profiles themselves are not changed.
"""
import argparse
import contextlib

import numpy as np

from sbot_drake import params
from sbot_drake.scenario import PROFILES


@contextlib.contextmanager
def setting(name: str, value):
    """params.<name> set to `value` (read by the model's functions when a plant is built)."""
    original = getattr(params, name)
    setattr(params, name, value)
    try:
        yield
    finally:
        setattr(params, name, original)


AS_IT_IS = contextlib.nullcontext  # the case's change: none


def end_wheel_friction(mu: float):
    """3d's end wheels with friction coefficient mu instead of END_WHEEL_FRICTION_3D."""
    return setting("END_WHEEL_FRICTION_3D", mu)


def no_end_wheel_friction():
    return end_wheel_friction(0.0)


def drive_inertia(rim_mass: float):
    """The wheel profiles' drive train with a reflected inertia worth `rim_mass` (kg) at each
    axle wheel's rim (params.DRIVE_ROTOR_INERTIA = rim_mass r^2) instead of none."""
    return setting("DRIVE_ROTOR_INERTIA", rim_mass * params.WHEEL_RADIUS**2)


def no_body_friction():
    """Body-to-body and body-to-wall contacts without friction (params.CONTACT_FRICTION 0)."""
    return setting("CONTACT_FRICTION", 0.0)


def wall_push(profile: str, yaw_deg: float, duration: float, time_step: float | None = None):
    """(times (s), chassis x, y, yaw (m, m, rad) per control step) of one s-bot driving at
    full speed from the origin, heading yaw_deg, into a wall along y = 0.3 m; with
    `time_step` (s), the profile's plant at that step instead of its own. RuntimeError if
    the trial diverged."""
    from sbot_drake.scenario import wall_push as scenario
    from sbot_drake.trial import TrialRunner

    record = TrialRunner(scenario(profile, yaw_deg, duration, time_step=time_step)).run()
    if not record.ok:
        raise RuntimeError(record.failure)
    return record.times, record.poses[:, 0, :3]


def wall_push_row(label: str, profile: str, change, yaw_deg: float, duration: float, marks: tuple,
                  time_step: float | None = None, width: int = 30) -> str:
    """One line of the wall-push table: the heading (deg) at each of `marks` (s), the speed
    along the wall (m/s) from 4 s on and the chassis' final y (m), the plant built under `change`."""
    try:
        with change():
            times, pose = wall_push(profile, yaw_deg, duration, time_step)
    except RuntimeError as failure:  # a diverged trial: reported, not kept
        return f"  {label:{width}s} diverged: {failure}"
    at = [min(int(np.searchsorted(times, t)), len(times) - 1) for t in marks]
    heading = [float(np.degrees(pose[k, 2])) for k in at]
    k4 = int(np.searchsorted(times, 4.0))
    slide = (pose[-1, 0] - pose[k4, 0]) / (times[-1] - times[k4])
    return (f"  {label:{width}s} " + " / ".join(f"{h:5.1f}" for h in heading)
            + f" deg; {slide:.4f} m/s; y {pose[-1, 1]:.3f} m")


def network_trials(parameters: np.ndarray, trials: int, profile: str, change) -> tuple[dict, list[float]]:
    """The post-evaluation's summary (postevaluate.summarise) of the first `trials` fresh
    trials (seed 0, as `postevaluate-ctrnn`'s) of the network `parameters` (225) on the
    cluster of `profile`, its plant built under `change`, and each trial's fitness."""
    from sbot_drake.experiment2.cluster import ClusterCorridor
    from sbot_drake.experiment2.postevaluate import fresh_seeds, summarise

    with change():
        cluster = ClusterCorridor(profile)  # the plant is built here, with the change
    outcomes = [cluster.run(parameters, seed) for seed in fresh_seeds(0, trials)]
    return summarise(outcomes), [round(o.fitness, 6) for o in outcomes]


def trace_trial(parameters: np.ndarray, seed: int, name: str, every: int = 20) -> None:
    """Print the trial of `seed` of the network `parameters` (225, read from the file `name`)
    in fast-wheels, 3d and 3d with frictionless end wheels, side by side: per s-bot, x, y,
    heading and the wheel commands every `every` cycles."""
    from sbot_drake.experiment2 import corridor
    from sbot_drake.experiment2.cluster import ClusterCorridor
    from sbot_drake.signals import Command

    setup = corridor.draw_trial(seed, corridor.ROBOTS)
    cases = {"fast-wheels": ("fast-wheels", AS_IT_IS), "3d": ("3d", AS_IT_IS),
             "3d, end wheels mu 0": ("3d", no_end_wheel_friction)}
    records = {}
    for label, (profile, change) in cases.items():
        with change():
            cluster = ClusterCorridor(profile)
        records[label] = cluster.record(parameters, seed)  # the whole record, for its commands
    print(f"\n{name}: trial seed {seed}, x_Gamma {setup.x_gamma:.3f} m; per case: x, y, heading, left, right")
    for i in range(corridor.ROBOTS):
        print(f"  s-bot {i}  cycle | " + " | ".join(f"{label:30s}" for label in cases))
        for k in range(0, corridor.CYCLES + 1, every):
            cells = []
            for record in records.values():
                kk = min(k, len(record.times) - 1)
                x, y, yaw = record.poses[kk, i, :3]
                left, right = record.commands[kk, i, Command.LEFT], record.commands[kk, i, Command.RIGHT]
                cells.append(f"{x:5.2f} {y:4.2f} {np.degrees(yaw):5.0f} {left:5.1f} {right:5.1f}    ")
            print(f"          {k:5d} | " + " | ".join(cells))
    for label, record in records.items():
        print(f"  {label}: final x {np.round(record.poses[-1, :, 0], 2).tolist()}")


def transport_trial(seed: int, change) -> dict:
    """Experiment 1's transport trial of `seed` in 3d (the paper's rule, its own worker as
    `sbot-drake transport` builds it), the plant built under `change`: its measures."""
    from sbot_drake.experiment1.runner import TransportConfig, TransportWorker

    with change():
        worker = TransportWorker(TransportConfig(profile="3d", workers=1))
    metrics = worker([(0, seed)])[0].metrics
    return {name: getattr(metrics, name) for name in ("connected", "success", "assembly_time", "transport_speed",
                                                       "blocked_waiting")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--yaw", type=float, nargs="+", default=[45.0, 80.0], metavar="DEG",
                        help="headings at the start, 90 facing the wall (default 45 80)")
    parser.add_argument("--duration", type=float, default=10.0, metavar="S", help="simulated seconds (default 10)")
    parser.add_argument("--network", default=None, metavar="FILE",
                        help="a network file (network.json, best_genotype.json): its fresh trials in 3d")
    parser.add_argument("--trials", type=int, default=20, metavar="N", help="with --network: fresh trials (default 20)")
    parser.add_argument("--end-wheel-mu", type=float, nargs="+", default=[0.0, 0.3], metavar="MU",
                        help="with --network: the end wheels' friction coefficients to try in 3d (default 0 0.3; "
                             "the model's is END_WHEEL_FRICTION_3D)")
    parser.add_argument("--network-profile", choices=("3d", "fast-wheels"), default="3d",
                        help="with --network: the profile of its fresh trials (default 3d, with each "
                             "--end-wheel-mu; fast-wheels: with each --drive-inertia, or as it is)")
    parser.add_argument("--transport-seed", type=int, default=None, metavar="SEED",
                        help="also Experiment 1's transport trial of this seed in 3d, as it is and changed")
    parser.add_argument("--trace", type=int, default=None, metavar="SEED",
                        help="with --network: trace its trial of SEED instead of the fresh trials")
    parser.add_argument("--time-steps", type=float, nargs="+", default=[], metavar="DT",
                        help="also the wall push in fast, fast-wheels, 3d and 3d with frictionless end "
                             "wheels at each of these plant time steps (s, at most the 0.1 s control period)")
    parser.add_argument("--wheel-mass", type=float, nargs="+", default=[], metavar="KG",
                        help="also the wall push in fast-wheels and 3d with each axle wheel this heavy "
                             "(at most 0.15 kg: the chassis keeps the total)")
    parser.add_argument("--drive-inertia", type=float, nargs="+", default=[], metavar="KG",
                        help="also the wall push in fast-wheels and 3d with the drive's reflected inertia "
                             "worth this mass at each axle wheel's rim")
    parser.add_argument("--swarmbots", action="store_true",
                        help="also the scripted swarm-bots in 3d, as it is and with frictionless end wheels")
    args = parser.parse_args()
    if args.duration <= 4 or not all(0 < yaw < 90 for yaw in args.yaw):
        parser.error("--duration must exceed 4 s and every --yaw lie strictly between 0 and 90 deg")
    if not all(0 < dt <= 0.1 for dt in args.time_steps):
        parser.error("every --time-steps value must lie in (0, 0.1] s")
    if not all(0 < m <= 0.15 for m in args.wheel_mass) or any(m < 0 for m in args.drive_inertia):
        parser.error("every --wheel-mass must lie in (0, 0.15] kg and every --drive-inertia be non-negative")
    if args.network is not None and (args.trials < 1 or any(mu < 0 for mu in args.end_wheel_mu)):
        parser.error("--trials must be at least 1 and every --end-wheel-mu non-negative")
    if args.network is not None:  # read before minutes of runs
        from sbot_drake.experiment2.genotype import load_network_or_exit

        network, _ = load_network_or_exit(args.network, "wall_pivot")
    cases = [  # (label, profile, the change: a context manager's factory)
        ("fast", "fast", AS_IT_IS),
        ("fast-wheels", "fast-wheels", AS_IT_IS),
        ("3d", "3d", AS_IT_IS),
        ("3d, end wheels mu 0", "3d", no_end_wheel_friction),
        ("3d, end wheels mu 0.3", "3d", lambda: end_wheel_friction(0.3)),
        ("3d, wall friction 0", "3d", no_body_friction),
        ("fast-wheels, wall friction 0", "fast-wheels", no_body_friction),
    ]
    marks = (2, 3, 4, 6, args.duration)
    for yaw in args.yaw:
        print(f"one s-bot at full speed from the origin into a wall at y = 0.3 m, heading {yaw:g} deg "
              f"(90: facing the wall); heading at {'/'.join(f'{t:g}' for t in marks)} s, speed along the wall "
              f"over the last {args.duration - 4:g} s, final y of the chassis")
        for label, profile, change in cases:
            print(wall_push_row(label, profile, change, yaw, args.duration, marks))
    for yaw in args.yaw if args.time_steps else ():
        print(f"the same at {yaw:g} deg with the plant's time step changed (fast's and fast-wheels' own: "
              f"{PROFILES['fast'][0]:g} s; 3d's: {PROFILES['3d'][0]:g} s)")
        for label, profile, change in cases[:4]:
            for time_step in args.time_steps:
                print(wall_push_row(f"{label}, dt {time_step:g} s", profile, change, yaw, args.duration, marks,
                                    time_step, width=32))
    for name, values, unit, change in (
            ("axle wheels' mass (params.WHEEL_MASS; the chassis keeps the total)", args.wheel_mass, "kg",
             lambda value: setting("WHEEL_MASS", value)),
            ("drive's reflected inertia, as a mass at the rim (params.DRIVE_ROTOR_INERTIA = M r^2)",
             args.drive_inertia, "kg", drive_inertia)):
        for yaw in args.yaw if values else ():
            print(f"the same at {yaw:g} deg with the {name} changed (the models': WHEEL_MASS "
                  f"{params.WHEEL_MASS:g} kg, DRIVE_ROTOR_INERTIA {params.DRIVE_ROTOR_INERTIA:g} kg m^2)")
            for profile in ("fast-wheels", "3d"):
                for value in values:
                    print(wall_push_row(f"{profile}, {value:g} {unit}", profile, lambda: change(value), yaw,
                                        args.duration, marks, width=32))
    if args.transport_seed is not None:
        print(f"\nExperiment 1's transport trial of seed {args.transport_seed} in 3d (paper's rule)")
        for label, change in (("as it is", AS_IT_IS), ("end wheels mu 0", no_end_wheel_friction),
                              ("body-to-body friction 0", no_body_friction)):
            measures = transport_trial(args.transport_seed, change)
            print(f"  {label:26s} " + ", ".join(f"{k} {v:.2f}" if isinstance(v, float) else f"{k} {v}"
                                                for k, v in measures.items()))
    if args.swarmbots:
        from sbot_drake.experiment2.swarmbot_mechanics import DURATION, MEASURE_FROM, PATTERNS, pull

        print(f"\nscripted swarm-bots of three in 3d (experiments/swarmbot_pull.py): the centre's speed from "
              f"{MEASURE_FROM:g} to {DURATION:g} s (m/s), the chassis' headings at {MEASURE_FROM:g} s (deg)")
        for name, pattern in PATTERNS.items():
            cells = []
            for label, change in (("as it is", AS_IT_IS), ("end wheels mu 0", no_end_wheel_friction)):
                with change():
                    result = pull(pattern, "3d")
                cells.append(f"{label} {result.speed:.4f} {np.round(result.headings).astype(int).tolist()}")
            print(f"  {name:18s} " + "; ".join(cells))
    if args.network is None:
        return
    if args.trace is not None:
        trace_trial(network, args.trace, args.network)
        return
    if args.network_profile == "3d":
        network_cases = [(f"end wheels mu {params.END_WHEEL_FRICTION_3D:g} (the model)", AS_IT_IS)] + [
            (f"end wheels mu {mu:g}", lambda mu=mu: end_wheel_friction(mu)) for mu in args.end_wheel_mu]
    else:
        network_cases = [(f"drive inertia {m:g} kg at the rim" + (" (the model)" if m == 0 else ""),
                          lambda m=m: drive_inertia(m)) for m in (args.drive_inertia or [0.0])]
    print(f"\n{args.network}: its first {args.trials} fresh trials (seed 0) in {args.network_profile}")
    for label, change in network_cases:
        summary, fitness = network_trials(network, args.trials, args.network_profile, change)
        motion = summary["swarmbot"]
        print(f"  {label:32s} mean F {summary['mean_fitness']:.3f} ({summary['fitness_se']:.3f}), success "
              f"{summary['success_rate']:.0%}, phases " + "/".join(f"{v:.0%}" for v in summary["phases"].values())
              + f", diverged {summary['diverged']}, swarm-bot of three in {motion['trials']} trials"
              + (f" at {motion['mean_speed']:.3f} m/s" if motion["cycles"] else ""))
        print(f"    per trial: {fitness}")


if __name__ == "__main__":
    main()
