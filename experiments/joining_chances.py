"""Why an evolved network's s-bots take longer to join in one profile than in another once
all three are at the far end (docs/EXPERIMENT2_NOTES.md, section 13): how often a free
gripper has a ring in its acceptance zone (a chance), how often it then tries to connect,
how often connections come apart, and how much the s-bots move and sweep their grippers
while they wait. The same fresh seeds as a post-evaluation:

    .venv/bin/python experiments/joining_chances.py NETWORK [--trials 40] [--cycles 900]
                                                    [--profiles fast planar 3d] [--seed 0] [--workers 1]
                                                    [--contact-friction MU] [--end-wheel-mu MU] [--trace SEED]

The waiting window of a trial runs from `end` (the first cycle all three are at x >= 3.6 m,
arrival_times.py) to `join` (the first cycle all three are one swarm-bot), or to the last
cycle if they never join; trials whose three s-bots never all get there are left out.
In the window, per s-bot and cycle whose gripper holds nothing (a "free gripper"):
- on: its gripper neuron asks to connect (rate above 0.5);
- chance: another s-bot's ring is in its acceptance zone (kernels/gripper.grasp_target at
  the recorded poses, the test both adapters apply) and that one does not grip it (no
  mutual grip), so that asking now would connect it;
- taken: a chance while on (it connects at the next cycle).
Also, per trial: releases (a held ring let go) in the window, and the medians over the
window of the s-bots' speed (cm/s) and of how fast free grippers sweep round (deg/s of the
gripper's heading in the world). Printed per trial and then per profile (sums and medians).

--contact-friction MU (params.CONTACT_FRICTION: body to body and body to wall) and
--end-wheel-mu MU (params.END_WHEEL_FRICTION_3D) change the model for this script alone,
in this process (so with one worker), for every profile that builds its plant here: which
contact holds waiting s-bots where they are.

--trace SEED runs that one seed instead and prints its waiting window every 50 cycles: each
s-bot's position (m), chassis and gripper headings (deg), wheel commands (rad/s) and grip,
and the gaps between the three bodies (mm).
"""
import argparse
import contextlib
import sys
from unittest import mock

import numpy as np

from sbot_drake import params
from sbot_drake.experiment2.genotype import load_network_or_exit
from sbot_drake.experiment2.phases import FAR_END, first_cycle, first_cycle_all, has_cycles, swarm_sizes
from sbot_drake.experiment2.postevaluate import fresh_seeds, fresh_trials
from sbot_drake.kernels.gripper import NO_TARGET, grasp_target


def window(trace) -> tuple[int, int] | None:
    """The waiting window [end, stop) in cycles (module docstring), or None if the three
    are never all at the far end."""
    x = np.asarray(trace["x"])
    end = first_cycle_all(x >= FAR_END)  # the last s-bot's first cycle there
    if end is None:
        return None
    joined = first_cycle(swarm_sizes(np.asarray(trace["grips"]))[end:] == x.shape[1])
    return end, (len(x) if joined is None else end + joined)


def chances(trace, start: int, stop: int) -> dict:
    """The counts and medians of the module docstring over cycles [start, stop)."""
    x, y, yaw, turret = (np.asarray(trace[k], dtype=float) for k in ("x", "y", "yaw", "turret"))
    grips, on = np.asarray(trace["grips"]), np.asarray(trace["gripper_on"], dtype=bool)
    heading = yaw + turret  # the gripper's axis in the world (rad)
    n = x.shape[1]
    free = chance = taken = asked = releases = 0
    for k in range(start, stop):
        xy = np.column_stack([x[k], y[k]])
        for r in range(n):
            if k + 1 < len(x) and grips[k, r] != NO_TARGET and grips[k + 1, r] == NO_TARGET:
                releases += 1
            if grips[k, r] != NO_TARGET:
                continue
            free += 1
            asked += bool(on[k, r])
            q = grasp_target(xy, heading[k], r, 0, n, params.GRIPPER_MAX_MISALIGNMENT)
            if q != NO_TARGET and grips[k, q] != r:
                chance += 1
                taken += bool(on[k, r])
    stop_motion = min(stop, len(x) - 1)
    speed = np.hypot(np.diff(x[start:stop_motion + 1], axis=0), np.diff(y[start:stop_motion + 1], axis=0))
    sweep = np.abs(np.angle(np.exp(1j * np.diff(heading[start:stop_motion + 1], axis=0))))
    held = grips[start:stop_motion] != NO_TARGET
    return {
        "wait": stop - start, "free": free, "on": asked, "chance": chance, "taken": taken, "releases": releases,
        "speed": float(np.median(speed)) / params.CONTROL_PERIOD * 100 if speed.size else float("nan"),
        "sweep": float(np.degrees(np.median(sweep[~held]))) / params.CONTROL_PERIOD if (~held).any() else float("nan"),
    }


def describe(trace, start: int, stop: int, every: int = 50) -> list[str]:
    """The lines of --trace (module docstring) for cycles start, start + every, ... < stop."""
    x, y, yaw, turret = (np.asarray(trace[k], dtype=float) for k in ("x", "y", "yaw", "turret"))
    wheels, grips = np.asarray(trace["wheels"], dtype=float), np.asarray(trace["grips"])
    n, lines = x.shape[1], []
    for k in range(start, min(stop, len(x)), every):
        robots = "; ".join(
            f"{i} ({x[k, i]:.3f}, {y[k, i]:.3f}) chassis {np.degrees(np.angle(np.exp(1j * yaw[k, i]))):.0f} "
            f"gripper {np.degrees(np.angle(np.exp(1j * (yaw[k, i] + turret[k, i])))):.0f} "
            f"wheels {wheels[k, i, 0]:.1f} {wheels[k, i, 1]:.1f} grips {grips[k, i]}" for i in range(n))
        gaps = " ".join(f"{i}-{j} {1000 * (np.hypot(x[k, i] - x[k, j], y[k, i] - y[k, j]) - 2 * params.SBOT_RADIUS):.1f}"
                        for i in range(n) for j in range(i + 1, n))
        lines.append(f"  cycle {k}: {robots}; gaps mm {gaps}")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("network")
    parser.add_argument("--trials", type=int, default=40)
    parser.add_argument("--cycles", type=int, default=900)
    parser.add_argument("--profiles", nargs="+", default=["fast", "planar", "3d"], choices=("fast", "planar", "3d", "fast-wheels"))
    parser.add_argument("--seed", type=int, default=0, help="the post-evaluation's --seed (default 0)")
    parser.add_argument("--workers", type=int, default=1, help="processes for the cluster's trials")
    parser.add_argument("--contact-friction", type=float, metavar="MU", help="params.CONTACT_FRICTION instead of "
                        f"{params.CONTACT_FRICTION:g} (one worker)")
    parser.add_argument("--end-wheel-mu", type=float, metavar="MU", help="params.END_WHEEL_FRICTION_3D instead of "
                        f"{params.END_WHEEL_FRICTION_3D:g} (one worker)")
    parser.add_argument("--trace", type=int, metavar="SEED", help="run this seed alone and print its waiting window")
    args = parser.parse_args(argv)
    if args.trials < 1 or args.workers < 1 or args.cycles < 1:
        parser.error("--trials, --cycles and --workers must be at least 1")
    changes = {name: value for name, value in (("CONTACT_FRICTION", args.contact_friction),
                                               ("END_WHEEL_FRICTION_3D", args.end_wheel_mu)) if value is not None}
    if changes and args.workers != 1:
        parser.error("--contact-friction and --end-wheel-mu change this process's model: they need --workers 1")
    if any(value < 0 for value in changes.values()):
        parser.error("a friction coefficient cannot be negative")
    parameters, provenance = load_network_or_exit(args.network, "joining_chances")
    seeds = fresh_seeds(args.seed, args.trials) if args.trace is None else [args.trace]
    print(f"{args.network} (generation {provenance.get('generation', '?')}), "
          + (f"{args.trials} fresh seeds (--seed {args.seed})" if args.trace is None else f"seed {args.trace}")
          + f", {args.cycles} cycles"
          + "".join(f"; params.{name} = {value:g}" for name, value in changes.items()))
    for profile in args.profiles:
        with contextlib.ExitStack() as changed:
            for name, value in changes.items():
                changed.enter_context(mock.patch.object(params, name, value))
            outcomes = fresh_trials(parameters, seeds, profile, log=lambda *_: None, workers=args.workers,
                                    cycles=args.cycles)
        print(f"\n{profile}: seed, end, join, wait, free, on, chance, taken, releases, speed cm/s, sweep deg/s")
        rows = []
        for seed, o in zip(seeds, outcomes):
            span = window(o.trace) if o.status == "ok" and has_cycles(o.trace) else None
            if span is None:
                print(f"{seed:>10}  -" + ("" if o.status == "ok" else f"  {o.status}: {o.failure}"))
                continue
            row = chances(o.trace, *span)
            rows.append(row)
            joined = span[1] if span[1] < len(o.trace["x"]) else "-"
            print(f"{seed:>10}  {span[0]} {joined} {row['wait']} {row['free']} {row['on']} {row['chance']} "
                  f"{row['taken']} {row['releases']} {row['speed']:.2f} {row['sweep']:.1f}")
            if args.trace is not None:
                print("\n".join(describe(o.trace, *span)))
        if not rows:
            print(f"{profile}: no trial brings all three to the far end")
            continue
        total = {key: sum(r[key] for r in rows) for key in ("wait", "free", "on", "chance", "taken", "releases")}
        print(f"{profile}: {len(rows)} trials with all three at the far end; median wait "
              f"{np.median([r['wait'] for r in rows]):.0f} cycles; of {total['free']} free-gripper cycles: "
              f"on {total['on'] / max(total['free'], 1):.0%}, chances {total['chance']} "
              f"({100 * total['chance'] / max(total['free'], 1):.1f} per 100), taken {total['taken']}; "
              f"releases {total['releases']}; medians: speed {np.nanmedian([r['speed'] for r in rows]):.2f} cm/s, "
              f"sweep {np.nanmedian([r['sweep'] for r in rows]):.1f} deg/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
