"""The prey's friction with the floor in the planar profiles (world.make_prey_anchor): it
"cannot be moved by fewer than four s-bots" (Sec. 4.1), and slides at the hand-calculated
speed under four or more. experiments/prey_calibration.py measures the same formations.

Hand calculation (sbot_drake.params): the prey's friction F = 0.6 * 2.31 kg * g = 13.6 N;
one s-bot pushes or pulls with at most F_max = 3.88 N; three give 11.6 N < F, four 15.5 N.
While the prey slides, n s-bots pulling in line at K_v (v_max - v) each hold it at
    n K_v (v_max - v) = F  =>  v = v_max - F / (n K_v): 4 -> 4.88 cm/s, 6 -> 8.25 cm/s.
Below F the anchor spring (stiffness F / PREY_STICTION_TRAVEL) yields elastically by
n F_max / k: 3 -> 0.86 mm, and the prey stays there (no creep).

In the 3d profile the same F is real Coulomb friction of the prey's feet on the floor, and
F_max the drive's motor limit with the wheels carrying ~92% of the weight (docs/CHOICES.md,
"3d profile"); the same checks hold within 5% (SAP's friction is regularised: below F the
prey creeps at ~0.02 mm/s).
"""
import math

import numpy as np
import pytest
from conftest import GRIP_DISTANCE, K_V, PREY_DISTANCE, V_MAX, run_script, scenario, step, wrap
from pydrake.systems.framework import EventStatus

from sbot_drake import params
from sbot_drake.trial import TrialRunner

F = params.PREY_FRICTION_FORCE
DRIVE = 1.0  # s: when the team starts driving +x at full speed


def _schedule(turret_deg=None, stop=None) -> str:
    """Close the gripper at 0, turn the turret (so the chassis turns under the held turret)
    from 0.2 s, drive forward at full speed from DRIVE, stop at `stop`."""
    turret = "" if turret_deg is None else f", turret_deg: {turret_deg:.4f}"
    steps = [f"{{t: 0, gripper: close}}, {{t: 0.2, gripper: close{turret}}}",
             f"{{t: {DRIVE}, left: 6.5, right: 6.5, gripper: close{turret}}}"]
    if stop is not None:
        steps.append(f"{{t: {stop}, gripper: close{turret}}}")
    return "{schedule: [" + ", ".join(steps) + "]}"


def _line(n: int, stop=None) -> list[str]:
    """n s-bots in a train behind the prey, facing +x, each gripping the body in front."""
    return [f"  - {{x: {-PREY_DISTANCE - k * GRIP_DISTANCE:.6f}, y: 0, controller: {_schedule(stop=stop)}}}"
            for k in range(n)]


def _star(n: int) -> list[str]:
    """n s-bots at equal angles around the prey gripping it, chassis then turned to +x."""
    robots = []
    for k in range(n):
        theta = 2 * math.pi * k / n
        facing = math.degrees(wrap(theta + math.pi))
        robots.append(f"  - {{x: {PREY_DISTANCE * math.cos(theta):.6f}, y: {PREY_DISTANCE * math.sin(theta):.6f}, "
                      f"yaw_deg: {facing:.4f}, controller: {_schedule(facing)}}}")
    return robots


def _text(robots: list[str], profile: str, duration: float) -> str:
    return (f"profile: {profile}\nduration: {duration}\nnoise: false\nprey: {{x: 0, y: 0}}\nrobots:\n"
            + "\n".join(robots) + "\n")


def _run(robots, profile, duration):
    _, record = run_script(_text(robots, profile, duration))
    assert len(record.final_edges) == len(robots)  # every s-bot holds the prey or the one in front
    return record


def _prey_speed(record, t0: float, t1: float) -> float:
    return float((record.prey[step(t1), 0] - record.prey[step(t0), 0]) / (t1 - t0))


@pytest.mark.parametrize("profile, duration", [("fast", 60.0), ("planar", 20.0)])
def test_three_cannot_move_the_prey(profile, duration):
    # 3 x 3.88 = 11.6 N < 13.6 N: the prey yields elastically by 11.6 N / k = 0.86 mm and
    # stays put (the former velocity servo let it creep at 11.6 / 2000 = 5.8 mm/s).
    record = _run(_line(3), profile, duration)
    x = record.prey[:, 0]
    elastic = 3 * params.DRIVE_FORCE_LIMIT / params.PREY_ANCHOR_STIFFNESS
    assert np.abs(x).max() == pytest.approx(elastic, rel=0.1)
    assert abs(x[-1] - x[step(duration / 2)]) < 1e-5  # no creep
    assert np.abs(record.prey[:, 1:]).max() < 1e-5


def test_three_cannot_move_the_prey_in_3d():
    # Real friction on the floor: 11.7 N of push against 13.6 N. Before the 3d fixes the
    # prey, resting on one rim point of its cylinder, rocked forward at 1.9 cm/s (55 cm in
    # 30 s). Measured now: 0.5 mm in 30 s, 0.23 mm of it in the second half.
    record = _run(_line(3), "3d", 30.0)
    moved = np.linalg.norm(record.prey[:, :2] - record.prey[0, :2], axis=1)
    assert moved.max() < 0.02  # the bound
    assert moved[-1] - moved[step(15.0)] < 1e-3  # no creep to speak of: < 1 mm in 15 s
    assert abs(record.prey[-1, 1]) < 1e-4 and abs(record.prey[-1, 2]) < 1e-3


@pytest.mark.parametrize("profile, formation, window", [
    ("planar", "line", (3.0, 6.0)),
    ("planar", "star", (3.0, 6.0)),
    # The fast profile's welds stretch under load (docs/CHOICES.md): a train of four
    # settles only after ~6 s, so the fast case is the star (all grip the prey directly).
    ("fast", "star", (3.0, 6.0)),
    # 3d: measured 4.78 (line) and 4.79 cm/s (star) against 4.875 (wheel slip, SAP's
    # regularised friction); 4.76 and 4.70 with the casters of the 3d model until
    # 2026-12-18; before the 3d fixes the star's chassis could not turn to +x.
    ("3d", "line", (3.0, 6.0)),
    ("3d", "star", (3.0, 6.0)),
])
def test_four_slide_the_prey_at_the_hand_calculated_speed(profile, formation, window):
    robots = _line(4) if formation == "line" else _star(4)
    record = _run(robots, profile, window[1])
    tolerance = 0.03 if profile == "3d" else 0.02
    assert _prey_speed(record, *window) == pytest.approx(V_MAX - F / (4 * K_V), rel=tolerance)
    assert np.abs(wrap(record.poses[-1, :, 2])).max() < math.radians(2)  # every chassis faces +x


def test_six_in_line_slide_the_prey_at_55_percent_of_top_speed():
    record = _run(_line(6), "planar", 5.0)
    speed = _prey_speed(record, 3.0, 5.0)
    assert speed == pytest.approx(V_MAX - F / (6 * K_V), rel=0.02)
    assert speed == pytest.approx(0.55 * V_MAX, rel=0.01)  # the paper's 8.2 cm/s, by the choice of K_v


def test_stick_slip_transitions_are_smooth():
    # Four in line start (stick -> slip) at 1 s and stop at 3 s (slip -> stick). Plant step
    # by plant step the prey never exceeds its sliding speed, and once stopped it springs
    # back by at most the stiction travel and rests.
    runner = TrialRunner(scenario(_text(_line(4, stop=3.0), "planar", 4.5)))
    plant, instance = runner.plant, runner.world.prey_instance
    log = []

    def monitor(context):
        state = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(context), instance)
        log.append((context.get_time(), state[0], state[3]))
        return EventStatus.Succeeded()

    runner.simulator.set_monitor(monitor)
    record = runner.run()
    assert record.ok, record.failure
    t, x, v = np.array(log).T
    sliding = V_MAX - F / (4 * K_V)
    assert v.max() < 1.001 * sliding
    stopped = x[t >= 3.0]
    assert stopped[0] - stopped.min() < params.PREY_STICTION_TRAVEL
    assert np.ptp(x[t >= 4.0]) < 1e-5
    assert np.abs(v[t >= 4.0]).max() < 1e-4


def test_the_anchor_starts_where_the_prey_is_placed():
    # A fresh context has no anchor yet: the first plant step takes the prey's own position,
    # so a prey placed anywhere starts at rest, in every trial of a reused runner.
    runner = TrialRunner(scenario("""
        profile: fast
        duration: 1
        noise: false
        prey: {x: 0.7, y: -0.4}
        robots:
          - {x: -0.5, y: 0.5}
    """))
    for _ in range(2):
        record = runner.run()
        assert record.ok
        assert np.abs(record.prey - [0.7, -0.4, 0.0]).max() < 1e-7
