"""Experiment 1 calibration: how fast do teams of s-bots move the prey? (paper Sec. 4.1, 4.3)

    python experiments/prey_calibration.py [--quick] [--profiles planar,fast,3d]

Every team grips the prey at t = 0, turns its chassis to face +x (the light) if needed, and
from DRIVE_START on drives +x at full speed. Prints a table and writes
experiments/results/prey_calibration.json. Formations:

- line n: a train of n s-bots behind the prey (-x side), all facing +x with the turret
  straight ahead: sbot0 grips the prey, sbot(k) grips sbot(k-1). All forces are in line,
  so the hand calculation is exact: sliding when n F_max > F_prey, at
  v = v_max - F_prey / (n K_v) while no drive saturates.
- star 4: four s-bots gripping the prey at 0, 90, 180, 270 deg around it, each gripping
  while facing the prey, then turning its chassis under the held turret to face +x
  (turret angle relative to the chassis = the direction of the prey); all drive forward.
- around 6: six s-bots at 60 deg intervals around the prey, the same way.

The 3-s-bot line also runs 60 s to check that the prey stays put (it must: 3 x 3.88 N =
11.6 N < 13.6 N), in every profile. The planar profiles' wall time per simulated second is
measured on the 6-around team (6 s-bots + prey, 60 s). With --profiles, only those profiles
run, and their rows replace the same profiles' rows of the existing JSON (the others and
the wall times of profiles not run are kept).
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from sbot_drake import params
from sbot_drake.experiment1.calibration import F_PREY, K_V, PAPER, V_MAX, around, expected, line, run, scenario_text, speed
from sbot_drake.scenario import parse_scenario
from sbot_drake.trial import TrialRunner

OUT = Path(__file__).parent / "results" / "prey_calibration.json"

def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="20 s holds instead of 60 s, no 3d runs")
    parser.add_argument("--profiles", default=None,
                        help="comma-separated subset of planar,fast,3d (default: all; --quick: planar,fast)")
    args = parser.parse_args()
    profiles = (tuple(args.profiles.split(",")) if args.profiles
                else ("planar", "fast") + (() if args.quick else ("3d",)))
    hold = 20.0 if args.quick else 60.0
    slide, window = 16.0, (8.0, 16.0)  # the fast profile's welded trains settle within ~6 s
    rows = []

    def add(name, robots, profile, duration, window, paper=None):
        n = len(robots)
        started = time.perf_counter()
        try:
            record = run(robots, profile, duration)
        except RuntimeError as error:
            rows.append({"formation": name, "profile": profile, "robots": n, "error": str(error)})
            print(f"{name:8s} {profile:6s} {n:3d} FAILED: {error}")
            return
        wall = time.perf_counter() - started
        v = speed(record, *window)
        offsets = np.linalg.norm(record.prey[:, :2] - record.prey[0, :2], axis=1)
        half = round(duration / 2 / params.CONTROL_PERIOD)
        creep = float(np.linalg.norm(record.prey[-1, :2] - record.prey[half, :2]) / (duration / 2))
        rows.append({
            "formation": name, "profile": profile, "robots": n, "window_s": list(window),
            "speed_cm_s": 100 * v, "hand_in_line_cm_s": 100 * expected(n),
            "paper_cm_s": None if paper is None else 100 * paper,
            "max_prey_displacement_mm": 1000 * float(offsets.max()),
            "second_half_speed_mm_s": 1000 * creep,
            "final_prey_yaw_deg": math.degrees(float(record.prey[-1, 2])),
            "final_chassis_yaw_deg": [round(math.degrees(float(y)), 1) for y in record.poses[-1, :, 2]],
            "sim_s": duration, "wall_s": wall,
        })
        paper_text = "" if paper is None else f"{100 * paper:.1f}"
        print(f"{name:8s} {profile:6s} {n:3d} {100 * v:8.3f} {100 * expected(n):9.3f} {paper_text:>6s} "
              f"{1000 * offsets.max():10.2f} {1000 * creep:10.4f} {math.degrees(record.prey[-1, 2]):8.2f}")

    print(f"{'team':8s} {'prof':6s} {'n':>3s} {'v cm/s':>8s} {'hand cm/s':>9s} {'paper':>6s} "
          f"{'max dx mm':>10s} {'2nd half':>10s} {'yaw deg':>8s}  (2nd half: prey speed over the 2nd half, mm/s)")
    for profile in profiles:
        add("line3", line(3), profile, hold, (hold / 2, hold))
        add("line4", line(4), profile, slide, window)
        add("star4", around(4), profile, slide, window, PAPER["star4"])
        add("line6", line(6), profile, slide, window)
        add("around6", around(6), profile, slide, window, PAPER["around6"])

    previous = json.loads(OUT.read_text()) if args.profiles and OUT.exists() else {"rows": [], "wall_s_per_sim_s_6_robots": {}}
    costs = dict(previous["wall_s_per_sim_s_6_robots"])
    for profile in [p for p in ("planar", "fast") if p in profiles]:  # 6 s-bots + prey, 60 s simulated, best of 3
        runner = TrialRunner(parse_scenario(scenario_text(around(6), profile, 60.0), "<prey_calibration>"))
        walls = []
        for _ in range(3):
            started = time.perf_counter()
            runner.run()
            walls.append((time.perf_counter() - started) / 60.0)
        costs[profile] = min(walls)
        print(f"wall time per simulated second, 6 s-bots + prey, {profile}: {1000 * costs[profile]:.1f} ms")
    result = {
        "model": {"prey_friction_force_N": F_PREY, "prey_anchor_stiffness_N_m": params.PREY_ANCHOR_STIFFNESS,
                  "prey_stiction_travel_m": params.PREY_STICTION_TRAVEL,
                  "prey_velocity_gain": params.PREY_VELOCITY_GAIN, "drive_force_limit_N": params.DRIVE_FORCE_LIMIT,
                  "drive_velocity_gain": K_V, "v_max": V_MAX},
        "rows": [r for r in previous["rows"] if r["profile"] not in profiles] + rows,
        "wall_s_per_sim_s_6_robots": costs}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
