"""How a swarm-bot of three moves in each profile when its members drive in set patterns,
and how an evolved network's swarm-bots lie and move: the measurements behind
docs/EXPERIMENT2_NOTES.md, section 3, the 3d transfer gap (experiments/swarmbot_pull.py prints them; tests/
test_swarmbot_mechanics.py keeps the agreements and the gap).

A pattern's chain: three scripted s-bots along +x at y = 0.5 m, each gripping the one in
front at t = 0 with every chassis facing +x. From FREE on their turrets turn freely (as a
connected s-bot's do in Experiment 2); from TURN each chassis turns on the spot at full
treel speed for as long as its heading needs (the structure stays where it is); from START
each drives with its treel speeds. Noise off. Units: m, s, rad/s, deg where named.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sbot_drake import params
from sbot_drake.experiment1.calibration import GRIP_DISTANCE  # m: gripper centre to the gripped s-bot's centre
from sbot_drake.experiment2.phases import has_cycles
from sbot_drake.scenario import parse_scenario
from sbot_drake.trial import TrialRunner

FULL = params.WHEEL_SPEED_LIMIT  # rad/s
FREE, TURN, START, MEASURE_FROM, DURATION = 0.3, 0.5, 3.0, 5.0, 12.0  # s
TURN_RATE = params.WHEEL_RADIUS * 2 * FULL / params.AXLE_TRACK  # rad/s: on the spot at full treel speed
PATTERNS = {
    # name: [(heading deg, left rad/s, right rad/s), front to back]
    "aligned": [(0, FULL, FULL)] * 3,  # the swarm-bot's top speed, no load
    "fan": [(30, FULL, FULL), (0, FULL, FULL), (-30, FULL, FULL)],  # members pulling apart sideways
    "wide fan": [(60, FULL, FULL), (0, FULL, FULL), (-60, FULL, FULL)],
    "dragged": [(0, FULL, FULL), (0, FULL, FULL), (0, 0.0, 0.0)],  # a drained s-bot (Eq. 3) dragged along
    "dragged sideways": [(0, FULL, FULL), (0, FULL, FULL), (90, 0.0, 0.0)],  # ... dragged across its treels
    "tug": [(0, FULL, FULL), (0, FULL, FULL), (180, FULL, FULL)],  # two against one
}
PROFILES = ("fast", "planar", "fast-wheels", "3d")


def chain_scenario(pattern, profile: str) -> str:
    """The scenario text of `pattern` (PATTERNS' form) in `profile` (module docstring)."""
    robots = []
    for k, (heading, left, right) in enumerate(pattern):
        steps = ["{t: 0, gripper: close}", f"{{t: {FREE}, gripper: close, turret_free: true}}"]
        if heading:
            spin = math.copysign(FULL, heading)
            turning = abs(math.radians(heading)) / TURN_RATE  # s
            steps += [f"{{t: {TURN}, gripper: close, turret_free: true, left: {-spin}, right: {spin}}}",
                      f"{{t: {TURN + turning:.4f}, gripper: close, turret_free: true}}"]
        steps.append(f"{{t: {START}, gripper: close, turret_free: true, left: {left}, right: {right}}}")
        robots.append(f"  - {{x: {-k * GRIP_DISTANCE:.6f}, y: 0.5, yaw_deg: 0, controller: {{schedule: [{', '.join(steps)}]}}}}")
    return f"profile: {profile}\nduration: {DURATION}\nnoise: false\nrobots:\n" + "\n".join(robots) + "\n"


@dataclass
class Pull:
    """A pattern's result: the centre's mean velocity from MEASURE_FROM to the end (m/s),
    the chassis' headings at MEASURE_FROM (deg, front to back), connections at the end."""

    velocity: np.ndarray
    headings: np.ndarray
    connections: int

    @property
    def speed(self) -> float:
        return float(np.hypot(*self.velocity))


def pull(pattern, profile: str) -> Pull:
    """Run `pattern` in `profile`. Raises RuntimeError if the trial fails or the chain has
    not formed before the turrets are freed."""
    record = TrialRunner(parse_scenario(chain_scenario(pattern, profile), f"<swarm-bot chain, {profile}>")).run()
    if not record.ok:
        raise RuntimeError(f"{profile}: {record.failure}")
    connected = [t for t, _, kind, _ in record.events if kind == "connect"]
    if len(connected) != len(pattern) - 1 or max(connected) >= FREE:
        raise RuntimeError(f"{profile}: the chain did not form before the turrets were freed (connections at {connected} s)")
    k0 = int(round(MEASURE_FROM / params.CONTROL_PERIOD))
    centre = record.poses[:, :, 0:2].mean(axis=1)
    velocity = (centre[-1] - centre[k0]) / (record.times[-1] - record.times[k0])
    headings = np.degrees(np.angle(np.exp(1j * record.poses[k0, :, 2])))
    return Pull(velocity, headings, len(record.final_edges))


def assembled_motion(trace) -> tuple[np.ndarray, np.ndarray]:
    """Over the cycles of `trace` (a TrialOutcome's: x, y, yaw, grips per cycle) in which the
    three s-bots are one swarm-bot (two connections): ((K,) its centre's speed from the
    cycle before, m/s; (3K,) each chassis' treel axis against the corridor's axis x, deg
    folded to [0, 90]: driving backwards along x counts as aligned). Empty for a trial
    without a trace (one whose solver failed before its first cycle was recorded)."""
    if not has_cycles(trace):
        return np.zeros(0), np.zeros(0)
    connections = (np.asarray(trace["grips"]) >= 0).sum(axis=1)
    centre = np.stack([np.asarray(trace["x"]).mean(axis=1), np.asarray(trace["y"]).mean(axis=1)], axis=1)
    speed = np.r_[0.0, np.hypot(*np.diff(centre, axis=0).T) / params.CONTROL_PERIOD]
    one = np.flatnonzero(connections == 2)
    one = one[one > 0]
    off = np.abs(np.angle(np.exp(1j * np.asarray(trace["yaw"])[one])))  # [0, pi] against +x
    return speed[one], np.degrees(np.minimum(off, math.pi - off)).ravel()
