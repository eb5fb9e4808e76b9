"""Shared helpers of the physics tests: scenarios from YAML, trial runs, readings of a record.

Every test scenario goes through `parse_scenario`, so it is also checked by the schema.
Units: metres, seconds, radians (names ending in _deg are degrees), newtons.

Numbers the hand calculations in the tests use (all from sbot_drake.params):
    v_max = WHEEL_RADIUS * WHEEL_SPEED_LIMIT = 0.15 m/s
    K_v   = DRIVE_VELOCITY_GAIN = 33.6 N/(m/s): a planar s-bot's servo force is
            K_v (v_cmd - v), saturated at DRIVE_FORCE_LIMIT = 3.88 N
A robot that is commanded to stand still resists being dragged with K_v v: so a puller
at full speed dragging n - 1 idle robots settles where K_v (v_max - v) = (n - 1) K_v v.
"""
from __future__ import annotations

import math
import textwrap

import numpy as np
from pydrake.systems.framework import EventStatus

from sbot_drake import params
from sbot_drake.scenario import Scenario, parse_scenario
from sbot_drake.trial import TrialRecord, TrialRunner

V_MAX = params.WHEEL_RADIUS * params.WHEEL_SPEED_LIMIT  # 0.15 m/s
K_V = params.DRIVE_VELOCITY_GAIN  # 33.6 N/(m/s)
GRIP_GAP = 0.010  # m: ring edge 10 mm beyond the gripper's body edge, inside the light
#                   barrier's window [GRIPPER_BARRIER_MIN, GRIPPER_BARRIER_MAX] = [-4, 20] mm
GRIP_DISTANCE = 2 * params.SBOT_RADIUS + GRIP_GAP  # 0.126 m between gripper and gripped centres
PREY_DISTANCE = params.PREY_RADIUS + params.SBOT_RADIUS + GRIP_GAP  # m between gripper and prey centres
PULL_START = 0.5  # s: when the puller of `pulling_pairs` starts backing away
PAIR_SPACING = 0.6  # m between the pairs of `pulling_pairs` (far beyond every barrier)


def scenario(text: str) -> Scenario:
    """A validated scenario from (indented) YAML text."""
    return parse_scenario(textwrap.dedent(text), "<test>")


def run_script(text: str, record: tuple[str, ...] = (), **run_kwargs) -> tuple[TrialRunner, TrialRecord]:
    """Build a runner for the YAML scenario `text`, run one trial, check it did not diverge."""
    runner = TrialRunner(scenario(text), record=record)
    result = runner.run(**run_kwargs)
    assert result.ok, result.failure
    return runner, result


def pulling_pairs(
    target_yaws_deg=(90.0,),
    *,
    profile: str = "planar",
    duration: float = 3.0,
    release_at: float | None = None,
    noise: bool = False,
    target_turret_free: bool = False,
    puller_wheels: tuple[float, float] = (-6.5, -6.5),
) -> str:
    """YAML of independent pairs, pair k on the line y = k * PAIR_SPACING: the puller
    sbot(2k) at x = 0 facing +x closes its gripper at t = 0 on sbot(2k+1), GRIP_DISTANCE in
    front of it with chassis yaw target_yaws_deg[k], and from PULL_START on drives with
    `puller_wheels` (rad/s; default straight back at full speed), opening at `release_at`."""
    left, right = puller_wheels
    steps = [{"t": 0, "gripper": "close"}, {"t": PULL_START, "left": left, "right": right, "gripper": "close"}]
    if release_at is not None:
        steps.append({"t": release_at, "left": left, "right": right, "gripper": "open"})
    puller = "{schedule: [" + ", ".join(_flow(s) for s in steps) + "]}"
    target = "{schedule: [{t: 0, turret_free: %s}]}" % ("true" if target_turret_free else "false")
    robots = []
    for k, yaw in enumerate(target_yaws_deg):
        y = k * PAIR_SPACING
        robots.append(f"  - {{x: 0, y: {y}, controller: {puller}}}")
        robots.append(f"  - {{x: {GRIP_DISTANCE}, y: {y}, yaw_deg: {yaw}, controller: {target}}}")
    return f"profile: {profile}\nduration: {duration}\nnoise: {str(noise).lower()}\nrobots:\n" + "\n".join(robots) + "\n"


def _flow(mapping: dict) -> str:
    return "{" + ", ".join(f"{k}: {v}" for k, v in mapping.items()) + "}"


# --- reading a record -------------------------------------------------------------------
def step(t: float) -> int:
    """Index of the record row at time t (s)."""
    return int(round(t / params.CONTROL_PERIOD))


def mean_speed(record: TrialRecord, robot: int, t0: float, t1: float) -> float:
    """Straight-line displacement of robot's centre between t0 and t1, over t1 - t0 (m/s)."""
    xy = record.poses[:, robot, :2]
    return float(np.linalg.norm(xy[step(t1)] - xy[step(t0)]) / (t1 - t0))


def distance(record: TrialRecord, a: int, b: int) -> np.ndarray:
    """Distance between the centres of robots a and b at every record row (m)."""
    return np.linalg.norm(record.poses[:, a, :2] - record.poses[:, b, :2], axis=1)


def turned(record: TrialRecord, robot: int, t0: float, t1: float, column: int = 2) -> float:
    """Unwrapped change of the chassis yaw (column 2) or turret yaw (column 3) (rad)."""
    yaw = np.unwrap(record.poses[:, robot, column])
    return float(yaw[step(t1)] - yaw[step(t0)])


def wrap(angle):
    """Angle(s) wrapped into [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def turret_on_chassis(record: TrialRecord, robot: int) -> np.ndarray:
    """Turret angle relative to the chassis at every record row (rad)."""
    return wrap(record.poses[:, robot, 3] - record.poses[:, robot, 2])


# --- reading the plant ------------------------------------------------------------------
def chassis_speeds(runner: TrialRunner) -> np.ndarray:
    """Current speed of every robot's chassis (m/s), from the plant."""
    plant = runner.plant
    velocities = plant.get_body_spatial_velocities_output_port().Eval(plant.GetMyContextFromRoot(runner.context))
    return np.array([np.linalg.norm(velocities[int(r.chassis.index())].translational()) for r in runner.world.robots])


def watch_peak_speeds(runner: TrialRunner, after: float = 0.0) -> np.ndarray:
    """Install a Simulator monitor that keeps, per robot, the highest chassis speed (m/s)
    seen at the end of any plant step later than `after` (s): the returned array fills in
    as the trial runs. Catches snaps that last one plant step, which the 10 Hz record misses."""
    peaks = np.zeros(runner.world.num_robots)

    def monitor(context):
        if context.get_time() > after:
            np.maximum(peaks, chassis_speeds(runner), out=peaks)
        return EventStatus.Succeeded()

    runner.simulator.set_monitor(monitor)
    return peaks


class FailingSimulator:
    """Stands in front of an engine's Simulator and makes `AdvanceTo` raise RuntimeError
    (as Drake does when a solver fails) at its calls numbered in `fail_at` (counted from 1
    over the whole test); everything else goes to the real simulator."""

    def __init__(self, simulator, fail_at):
        self._simulator = simulator
        self._fail_at = set(fail_at)
        self.calls = 0

    def AdvanceTo(self, t):
        self.calls += 1
        if self.calls in self._fail_at:
            raise RuntimeError("solver failed (injected by the test)")
        return self._simulator.AdvanceTo(t)

    def __getattr__(self, name):
        return getattr(self._simulator, name)
