"""Experiment 1's arena and trial scenario (Sec. 4.1, Fig. 5c, Fig. 6a).

The prey (2310 g, red ring) stands at the origin; the light beacon is 2.25 m away along +x;
the target zone is the circle of radius 1 m around the beacon, which the prey enters after
1.25 m of straight travel (arenas.transport_arena). Six s-bots start at 6 of the 16 points
of `start_points()`, drawn without replacement, each facing one of 4 directions
(`params.START_YAWS_DEG`), all drawn from the trial seed.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from sbot_drake import params
from sbot_drake.scenario import Modular, PointSpec, PreySpec, RandomRobots, Scenario, validate


def start_points() -> np.ndarray:
    """(16, 2) start points (m, rounded to 0.1 mm as in experiments/scenarios/transport.yaml):
    a circle of radius START_RADIUS around the prey, every 22.5 deg from the +x axis (our
    choice for Fig. 6a)."""
    angles = 2 * math.pi * np.arange(params.START_POINT_COUNT) / params.START_POINT_COUNT
    points = np.round(params.START_RADIUS * np.column_stack([np.cos(angles), np.sin(angles)]), 4)
    return points + 0.0  # no negative zeros


def transport_scenario(
    start_rule: str = "paper",
    disabled: tuple[int, ...] = (),
    weights=(),
    profile: str = "planar",
    duration: float = params.LIFESPAN,
    noise: bool = True,
    robots: int = params.TRANSPORT_ROBOTS,
) -> Scenario:
    """The scenario of one Experiment 1 trial: the modular controller on every s-bot.

    start_rule: "paper" or "collective" (controllers/transport.py); disabled: indices of
    s-bots that never move (Sec. 4.4 variant); weights: 15 perceptron weights (default:
    the shipped evolved ones); duration (s): 300 in the paper.
    """
    controller = Modular(weights=[float(w) for w in weights], start_rule=start_rule)
    group = RandomRobots(
        count=robots,
        points=[PointSpec(float(x), float(y)) for x, y in start_points()],
        yaws_deg=list(params.START_YAWS_DEG),
        controller=controller,
    )
    scenario = Scenario(
        profile=profile, duration=duration, noise=noise, arena="transport", prey=PreySpec(0.0, 0.0),
        random_robots=[group], disabled_robots=list(disabled),
    )
    validate(scenario, "experiment 1")
    return scenario


SCENARIO_FILE = Path("experiments") / "scenarios" / "transport.yaml"
_HEADER = """# One trial of Experiment 1 (Tuci et al. 2006, Sec. 4): six s-bots with the modular
# controller (assembly module with the shipped evolved weights, then transport module)
# start at 6 of 16 points around the 2310 g prey, facing one of 4 directions, and must
# pull the prey 1.25 m into the target zone around the beacon (2.25 m away on +x).
# `sbot-drake transport` runs 30 such trials in parallel and stops each one when the
# prey arrives; this file is the same scenario for `sbot-drake simulate`, written from
# sbot_drake.experiment1.setup.transport_scenario() by `python -m sbot_drake.experiment1.setup`
# (do not edit: a test keeps it equal to what that writes).
#   sbot-drake simulate experiments/scenarios/transport.yaml --seed 3 --html out/transport.html
# Set start_rule: collective for the collective decision of Sec. 4.4; list robot indices
# in disabled_robots for broken s-bots.
"""


def scenario_file_text() -> str:
    """The text of experiments/scenarios/transport.yaml: `transport_scenario()` (seed 1) as
    YAML, so the code and the file are one definition."""
    return _HEADER + yaml_dump_typed(dataclasses.replace(transport_scenario(), seed=1))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Write Experiment 1's scenario file from transport_scenario().")
    parser.add_argument("--out", type=Path, default=SCENARIO_FILE, help=f"default: {SCENARIO_FILE} (in the current folder)")
    args = parser.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(scenario_file_text())
    print(args.out)
    return 0


def prey_in_target_zone(prey_xy) -> bool:
    """Has the prey's centre entered the target zone (Sec. 4.1)?"""
    return math.hypot(prey_xy[0] - params.BEACON_DISTANCE, prey_xy[1]) <= params.TARGET_ZONE_RADIUS


def stop_in_target_zone(runner, step: int) -> bool:
    """`TrialRunner.run`'s stop condition of an Experiment 1 trial: the prey has arrived."""
    return prey_in_target_zone(runner.scene().prey_xy)


if __name__ == "__main__":
    raise SystemExit(main())
