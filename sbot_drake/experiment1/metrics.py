"""What one Experiment 1 trial measured (Sec. 4.3, Fig. 9), from its TrialRecord.

Definitions (the paper's where it gives them, ours otherwise, docs/CHOICES.md):
- connected: s-bots chained to the prey through welds at the end: gripping the prey, or an
  s-bot that is (Fig. 9a); an s-bot gripping a free s-bot is not; a disabled s-bot counts
  as unconnected.
- sbot_connections: grippers holding another s-bot at the end (Fig. 9b, "s-bot to s-bot
  connections", an instance of self-assembly).
- assembly_time: the first time every working s-bot is connected (s; Fig. 9c, first bar).
- success / success_time: the prey's centre entered the target zone, and when (s).
- transport_start: when transport began: the assembly time when every s-bot connected,
  else the first time the prey had moved 1 cm (s).
- transport_time: success_time - transport_start (s; Fig. 9c, second bar).
- transport_speed: the prey's path length from transport_start to success_time divided
  by transport_time (cm/s; paper: 8.20 cm/s mean).
- missed_grasps: grasps that failed (gripper closed on nothing; Sec. 4.2.1), releases.
- blocked_waiting: connected s-bots that never started transporting because they kept
  seeing a blue s-bot (Algorithm II line 1; the weakness of Sec. 4.4).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from sbot_drake.actuators.gripper import GripperStatus
from sbot_drake.experiment1.setup import prey_in_target_zone

PREY_MOVED = 0.01  # m: the prey counts as moving once it is this far from its start


def chained_to_prey(gripper: np.ndarray) -> np.ndarray:
    """(..., N) bool: which s-bots hold the prey through welds, directly or through a chain of
    s-bots that do, from gripper rows (..., N, 2) = [status, target] (target N: the prey)."""
    status, target = gripper[..., 0], gripper[..., 1].astype(int)
    n = gripper.shape[-2]
    holding = status == GripperStatus.CONNECTED
    chained = holding & (target == n)
    for _ in range(n):  # a chain is at most N long
        safe = np.clip(target, 0, n - 1)
        grown = chained | (holding & (target < n) & (target >= 0) & np.take_along_axis(chained, safe, axis=-1))
        if np.array_equal(grown, chained):
            break
        chained = grown
    return chained


@dataclass
class TrialMetrics:
    trial: int
    seed: int
    status: str
    failure: str
    robots: int
    working_robots: int
    connected: int
    sbot_connections: int
    prey_connections: int
    assembly_time: float  # s, nan if not every working s-bot connected
    success: bool
    success_time: float  # s, nan if no success
    transport_start: float  # s, nan if the prey never moved
    transport_time: float  # s, nan if no success
    transport_speed: float  # cm/s, nan if no success
    prey_distance: float  # m, the prey's net displacement towards the beacon at the end
    missed_grasps: int
    releases: int
    blocked_waiting: int  # connected s-bots that never started transporting (Sec. 4.4)
    sim_s: float
    wall_s: float

    def row(self) -> dict:
        return {k: (round(v, 3) if isinstance(v, float) and math.isfinite(v) else v) for k, v in asdict(self).items()}


def measure(record, trial: int, disabled=(), blocked: int = 0) -> TrialMetrics:
    """The metrics of one trial (module docstring). `blocked`: how many connected s-bots
    never started transporting, waiting for blue ones (from the controllers' state)."""
    n = record.num_robots
    working = [i for i in range(n) if i not in set(disabled)]
    connected_steps = chained_to_prey(record.gripper)  # (T, N)
    all_connected = connected_steps[:, working].all(axis=1) if working else np.zeros(len(record.times), bool)
    assembly_time = float(record.times[np.argmax(all_connected)]) if all_connected.any() else math.nan
    edges = record.final_edges
    prey = record.prey[:, :2]
    inside = np.array([prey_in_target_zone(p) for p in prey])
    success = bool(inside.any())
    success_time = float(record.times[np.argmax(inside)]) if success else math.nan
    moved = np.linalg.norm(prey - prey[0], axis=1) >= PREY_MOVED
    moved_time = float(record.times[np.argmax(moved)]) if moved.any() else math.nan
    transport_start = assembly_time if math.isfinite(assembly_time) else moved_time
    transport_time = transport_speed = math.nan
    if success and math.isfinite(transport_start):
        transport_time = success_time - transport_start
        window = (record.times >= transport_start) & (record.times <= success_time)
        path = float(np.linalg.norm(np.diff(prey[window], axis=0), axis=1).sum())
        transport_speed = 100.0 * path / transport_time if transport_time > 0 else math.nan
    return TrialMetrics(
        trial=trial, seed=record.seed, status=record.status, failure=record.failure, robots=n,
        working_robots=len(working),
        connected=int(sum(1 for i in np.flatnonzero(connected_steps[-1]) if i not in set(disabled))),
        sbot_connections=sum(1 for _, b in edges if b != n),
        prey_connections=sum(1 for _, b in edges if b == n),
        assembly_time=assembly_time, success=success, success_time=success_time,
        transport_start=transport_start, transport_time=transport_time, transport_speed=transport_speed,
        prey_distance=float(prey[-1, 0] - prey[0, 0]),
        missed_grasps=sum(1 for e in record.events if e[2] == "miss"),
        releases=sum(1 for e in record.events if e[2] == "release"),
        blocked_waiting=int(blocked),
        sim_s=float(record.times[-1]), wall_s=float(record.wall_s),
    )
