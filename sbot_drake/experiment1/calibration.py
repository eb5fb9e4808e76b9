"""Teams of s-bots gripping the prey and pulling it, scripted (Sec. 4.1, 4.3): the model's
calibration, measured in the physics.

`run(formation, profile, duration)` runs a team: every s-bot grips the prey (or the s-bot in
front) at t = 0, turns its chassis to face +x (the light) if needed, and drives +x at full
speed from DRIVE_START on. Formations: `line(n)` (a train behind the prey, all forces in
line, so the hand calculation `expected(n)` is exact), `around(n)` (n s-bots at equal
angles around it: `around(4)` is the paper's star of four). `star_of_four_speed(profile)`
is what `sbot-drake transport` measures for its "model properties" table;
experiments/prey_calibration.py measures every team in every profile.
Units: m, s, m/s.
"""
from __future__ import annotations

import math

import numpy as np

from sbot_drake import params
from sbot_drake.scenario import parse_scenario
from sbot_drake.trial import TrialRunner

R = params.SBOT_RADIUS
GAP = 0.010  # m: ring edge 10 mm in front of the gripper's body edge (light barrier window)
PREY_DISTANCE = params.PREY_RADIUS + R + GAP  # gripper centre to prey centre
GRIP_DISTANCE = 2 * R + GAP  # gripper centre to gripped s-bot centre
DRIVE_START = 2.0  # s
V_MAX = params.MAX_LINEAR_SPEED
K_V = params.DRIVE_VELOCITY_GAIN
F_PREY = params.PREY_FRICTION_FORCE
PAPER = {"star4": 0.01, "around6": 0.082}  # m/s: Sec. 4.3 (star of four ~1 cm/s; six self-assembled 8.2 cm/s)


def _robot(x, y, yaw_deg, turret_deg=None) -> str:
    """An s-bot that closes its gripper at t = 0, turns its turret to `turret_deg` relative
    to the chassis from 0.2 s on (the held turret stays, the chassis turns under it), and
    drives forward at full speed from DRIVE_START on."""
    turret = "" if turret_deg is None else f", turret_deg: {turret_deg:.4f}"
    schedule = (f"[{{t: 0, gripper: close}}, {{t: 0.2, gripper: close{turret}}}, "
                f"{{t: {DRIVE_START}, left: 6.5, right: 6.5, gripper: close{turret}}}]")
    return f"  - {{x: {x:.6f}, y: {y:.6f}, yaw_deg: {yaw_deg:.4f}, controller: {{schedule: {schedule}}}}}"


def line(n: int) -> list[str]:
    """n s-bots in a train behind the prey, facing +x, each gripping the body in front."""
    return [_robot(-PREY_DISTANCE - k * GRIP_DISTANCE, 0.0, 0.0) for k in range(n)]


def around(n: int) -> list[str]:
    """n s-bots at equal angles around the prey (the first on +x), facing +x, grippers on it."""
    robots = []
    for k in range(n):
        theta = 2 * math.pi * k / n
        facing = math.degrees((theta + 2 * math.pi) % (2 * math.pi) - math.pi)  # towards the prey
        robots.append(_robot(PREY_DISTANCE * math.cos(theta), PREY_DISTANCE * math.sin(theta), facing, facing))
    return robots


def scenario_text(robots: list[str], profile: str, duration: float) -> str:
    return (f"profile: {profile}\nduration: {duration}\nnoise: false\nprey: {{x: 0, y: 0}}\nrobots:\n"
            + "\n".join(robots) + "\n")


def run(robots: list[str], profile: str = "planar", duration: float = 8.0):
    runner = TrialRunner(parse_scenario(scenario_text(robots, profile, duration), "<prey_calibration>"))
    record = runner.run()
    if not record.ok:
        raise RuntimeError(record.failure)
    if len(record.final_edges) != len(robots):
        raise RuntimeError(f"only {len(record.final_edges)} of {len(robots)} connections: {record.final_edges}")
    return record


def speed(record, t0: float, t1: float) -> float:
    """Mean prey speed between t0 and t1 (m/s), from its displacement."""
    k0, k1 = (round(t / params.CONTROL_PERIOD) for t in (t0, t1))
    return float(np.linalg.norm(record.prey[k1, :2] - record.prey[k0, :2]) / (t1 - t0))


def expected(n: int) -> float:
    """Hand calculation for n s-bots pulling in line (m/s): 0 if they cannot overcome friction."""
    if n * params.DRIVE_FORCE_LIMIT <= F_PREY:
        return 0.0
    return V_MAX - F_PREY / (n * K_V)



SLIDE_DURATION, SLIDE_WINDOW = 16.0, (8.0, 16.0)  # s: welded teams settle within ~6 s


def team_speed(robots: list[str], profile: str = "planar") -> float:
    """The prey's mean speed (m/s) over SLIDE_WINDOW of a team's SLIDE_DURATION run."""
    return speed(run(robots, profile, SLIDE_DURATION), *SLIDE_WINDOW)


def star_of_four_speed(profile: str = "planar") -> float:
    """Sec. 4.3's star of four: four s-bots around the prey, all pulling towards +x (m/s)."""
    return team_speed(around(4), profile)


def three_in_line_displacement(profile: str = "planar", duration: float = 30.0) -> float:
    """How far (m) three s-bots pulling in line move the prey in `duration` s (paper: not at all)."""
    record = run(line(3), profile, duration)
    return float(np.linalg.norm(record.prey[-1, :2] - record.prey[0, :2]))


def model_properties(profile: str = "planar") -> dict:
    """The figures of report.model_table, measured now: speeds in m/s, displacement in m."""
    return {"star_speed": star_of_four_speed(profile), "line6_speed": team_speed(line(6), profile),
            "line3_displacement": three_in_line_displacement(profile), "profile": profile}
