"""The gripper (actuators/gripper.py): light barrier, connections as welds, release, chains,
cycles, the prey, and a free turret on a connected s-bot.

Timing: a command a controller issues for the control instant t is carried out at t (the
controller updates just before t, the runner actuates at t), so a close issued for t
connects at t and shows as CONNECTED in the record row at t + 0.1 s; an open issued for t
releases at t.
"""
import math

import numpy as np
import pytest

from conftest import (GRIP_DISTANCE, K_V, PULL_START, V_MAX, distance, mean_speed, pulling_pairs, run_script,
                      scenario, step, turned, turret_on_chassis, watch_peak_speeds, wrap)
from sbot_drake import params
from sbot_drake.actuators.gripper import NO_TARGET, GripperStatus, light_barrier
from sbot_drake.scene import Scene
from sbot_drake.trial import TrialRunner

R = params.SBOT_RADIUS
CONNECTED, OPEN, CLOSED_EMPTY = GripperStatus.CONNECTED, GripperStatus.OPEN, GripperStatus.CLOSED_EMPTY


# --- light barrier (a pure function of the scene) ----------------------------------------
def _scene(robot_xy, turret_yaw=0.0, prey_xy=None) -> Scene:
    robot_xy = np.asarray(robot_xy, dtype=float)
    n = len(robot_xy)
    yaws = np.zeros(n)
    yaws[0] = turret_yaw
    return Scene(time=0.0, step=0, robot_xy=robot_xy, chassis_yaw=yaws, turret_yaw=yaws.copy(),
                 led=np.zeros(n, int), speaker=np.zeros(n, bool), robot_radius=R,
                 prey_xy=None if prey_xy is None else np.asarray(prey_xy, float), prey_radius=params.PREY_RADIUS)


@pytest.mark.parametrize("gap_mm, seen", [(-3.9, True), (-4.1, False), (0.0, True), (19.9, True), (20.1, False)])
def test_light_barrier_window(gap_mm, seen):
    # Ring edge gap_mm beyond sbot0's edge straight ahead: seen within [-4, 20] mm.
    scene = _scene([[0, 0], [2 * R + gap_mm / 1000, 0]])
    assert light_barrier(scene, 0) == (1 if seen else NO_TARGET)


@pytest.mark.parametrize("lateral, seen", [(0.03, True), (0.04, False)])
def test_light_barrier_off_axis_ring(lateral, seen):
    # Ring centre 0.126 m ahead, `lateral` to the side: the axis meets its edge at
    # 0.126 - sqrt(R^2 - lateral^2): 0.0764 m (gap 18.4 mm, seen) for 30 mm,
    # 0.0840 m (gap 26.0 mm, not seen) for 40 mm.
    scene = _scene([[0, 0], [GRIP_DISTANCE, lateral]])
    assert light_barrier(scene, 0) == (1 if seen else NO_TARGET)


def test_light_barrier_follows_the_turret_and_sees_the_prey():
    # Turret facing +y: sbot1, in the window along +x, is ignored; the prey (index N = 2)
    # 10 mm beyond the edge along +y is seen.
    prey_y = R + 0.010 + params.PREY_RADIUS
    assert light_barrier(_scene([[0, 0], [GRIP_DISTANCE, 0]], math.pi / 2, [0, prey_y]), 0) == 2
    assert light_barrier(_scene([[0, 0], [GRIP_DISTANCE, 0]], math.pi / 2), 0) == NO_TARGET


def test_light_barrier_picks_the_nearest_ring():
    # Two rings on the axis, 15 mm and 5 mm beyond the edge (geometry only: they would
    # overlap in a world): the nearer one, sbot2, is between the teeth.
    assert light_barrier(_scene([[0, 0], [2 * R + 0.015, 0], [2 * R + 0.005, 0]]), 0) == 2


# --- connections in a trial --------------------------------------------------------------
def test_connects_and_pulls_as_one():
    # sbot0 grips sbot1 and backs away at full speed. Two servos: K_v (-v_max - v) from the
    # puller, K_v (0 - v) from the idle sbot1, sum zero -> v = -v_max / 2 = -0.075 m/s.
    _, record = run_script(pulling_pairs([90.0], duration=3.0))
    assert record.events[0] == (0.0, 0, "connect", 1)
    assert tuple(record.gripper[1, 0]) == (CONNECTED, 1)
    assert tuple(record.gripper[1, 1]) == (OPEN, NO_TARGET)
    assert record.final_edges == [(0, 1)]
    gaps = distance(record, 0, 1)
    assert np.abs(gaps - GRIP_DISTANCE).max() < 2e-3
    for robot in (0, 1):
        assert mean_speed(record, robot, 1.0, 3.0) == pytest.approx(V_MAX / 2, rel=0.02)
    assert record.poses[-1, 1, 0] < GRIP_DISTANCE - 0.1  # the gripped robot was dragged back


def test_release_lets_the_puller_drive_away():
    # Open issued for 2.0 s -> released at 2.0 s. Then sbot1 stops (its servo, time constant
    # m / K_v = 0.66 / 33.6 = 0.02 s) and sbot0 backs away alone at v_max: the gap between
    # the centres grows at 0.15 m/s.
    _, record = run_script(pulling_pairs([90.0], duration=4.0, release_at=2.0))
    release = [e for e in record.events if e[2] == "release"]
    assert len(release) == 1
    assert release[0][0] == pytest.approx(2.0) and release[0][1:] == (0, "release", 1)
    assert tuple(record.gripper[step(2.1), 0]) == (OPEN, NO_TARGET)
    assert record.final_edges == []
    growth = (distance(record, 0, 1)[-1] - distance(record, 0, 1)[step(2.5)]) / 1.5
    assert growth == pytest.approx(V_MAX, rel=0.02)
    assert mean_speed(record, 1, 2.5, 4.0) < 1e-3


def test_closing_on_nothing_is_closed_empty_for_one_step():
    # Close issued for 0.3 s only (open again at 0.4 s): the gripper tries at 0.3 s, finds
    # no ring ('miss'), reports CLOSED_EMPTY in the row at 0.4 s and is OPEN at 0.5 s.
    # A controller that keeps "close" (sbot1) retries, and misses, at every step.
    _, record = run_script("""
        profile: planar
        duration: 1
        noise: false
        robots:
          - {x: 0, y: 0, controller: {schedule: [{t: 0}, {t: 0.3, gripper: close}, {t: 0.4, gripper: open}]}}
          - {x: 0, y: 1, controller: {schedule: [{t: 0, gripper: close}]}}
    """)
    status = record.gripper[:, 0, 0]
    assert list(status[: step(0.4)]) == [OPEN] * step(0.4)
    assert status[step(0.4)] == CLOSED_EMPTY
    assert list(status[step(0.5):]) == [OPEN] * (len(status) - step(0.5))
    assert [e for e in record.events if e[1] == 0] == [(pytest.approx(0.3), 0, "miss", NO_TARGET)]
    assert sum(1 for e in record.events if e[1] == 1 and e[2] == "miss") == step(1.0)
    assert all(s == CLOSED_EMPTY for s in record.gripper[1:, 1, 0])


def test_ring_just_beyond_the_barrier_is_missed():
    # Same pair twice: ring edge 19 mm (inside the 20 mm window) and 21 mm ahead.
    _, record = run_script(f"""
        profile: planar
        duration: 0.3
        noise: false
        robots:
          - {{x: 0, y: 0, controller: {{schedule: [{{t: 0, gripper: close}}]}}}}
          - {{x: {2 * R + 0.019}, y: 0}}
          - {{x: 0, y: 1, controller: {{schedule: [{{t: 0, gripper: close}}]}}}}
          - {{x: {2 * R + 0.021}, y: 1}}
    """)
    assert (0.0, 0, "connect", 1) in record.events
    assert (0.0, 2, "miss", NO_TARGET) in record.events


def test_no_snap_at_connection():
    # A ring off the gripper's axis (30 mm to the side, chassis turned 37 deg): the weld is
    # switched on where the bodies are, so nothing moves while both stand still (no plant
    # step sees the gripped chassis faster than 1 cm/s), and when sbot0 then pulls, sbot1
    # is never faster than 0.2 m/s (a snap to the weld's declared pose would be metres/s).
    runner = TrialRunner(scenario(f"""
        profile: planar
        duration: 2
        noise: false
        robots:
          - {{x: 0, y: 0, controller: {{schedule: [{{t: 0, gripper: close}},
              {{t: {PULL_START}, left: -6.5, right: -6.5, gripper: close}}]}}}}
          - {{x: 0.12, y: 0.03, yaw_deg: 37}}
    """))
    peaks = watch_peak_speeds(runner)
    record = runner.run(duration=PULL_START)
    assert record.ok and record.events == [(0.0, 0, "connect", 1)]
    assert peaks[1] < 0.01
    assert np.abs(record.poses[-1, 1, :3] - record.poses[0, 1, :3]).max() < 1e-4
    peaks[:] = 0
    record = runner.run()
    assert record.ok
    assert peaks[1] < 0.2
    assert np.ptp(distance(record, 0, 1)) < 2e-3


def test_chain_of_three_moves_together():
    # sbot0 grips sbot1, sbot1 grips sbot2; sbot0 backs away at full speed, the other two
    # stand: K_v (-v_max - v) + 2 K_v (-v) = 0 -> v = -v_max / 3 = -0.05 m/s for all three.
    # sbot0 pulls with K_v (v_max - v_max / 3) = 3.36 N (< 3.88 N, unsaturated); sbot1
    # passes on what sbot2 resists, K_v v_max / 3 = 1.68 N.
    _, record = run_script(f"""
        profile: planar
        duration: 3
        noise: false
        robots:
          - {{x: 0, y: 0, controller: {{schedule: [{{t: 0, gripper: close}},
              {{t: {PULL_START}, left: -6.5, right: -6.5, gripper: close}}]}}}}
          - {{x: {GRIP_DISTANCE}, y: 0, controller: {{schedule: [{{t: 0, gripper: close}}]}}}}
          - {{x: {2 * GRIP_DISTANCE}, y: 0, yaw_deg: 90}}
    """, record=("traction",))
    assert sorted(record.final_edges) == [(0, 1), (1, 2)]
    for robot in range(3):
        assert mean_speed(record, robot, 1.0, 3.0) == pytest.approx(V_MAX / 3, rel=0.02)
    assert np.abs(distance(record, 0, 1) - GRIP_DISTANCE).max() < 2e-3
    assert np.abs(distance(record, 1, 2) - GRIP_DISTANCE).max() < 2e-3
    intensity = record.signals["traction"][-1, :, 2]
    assert intensity == pytest.approx([K_V * V_MAX * 2 / 3, K_V * V_MAX / 3, K_V * V_MAX / 3], rel=0.02)


def test_cycle_of_three_grippers():
    # Three s-bots on an equilateral triangle of side GRIP_DISTANCE, each facing the next
    # (yaws 0, 120, 240 deg) and gripping it: a closed loop of welds (redundant constraints
    # for SAP). sbot0 then drives an arc; the triangle must move rigidly, without divergence.
    s = GRIP_DISTANCE
    corners = [(0.0, 0.0), (s, 0.0), (s / 2, s * math.sqrt(3) / 2)]
    robots = []
    for k, ((x, y), yaw) in enumerate(zip(corners, (0, 120, 240))):
        wheels = "left: 6.5, right: 2" if k == 0 else "left: 0, right: 0"
        robots.append(f"  - {{x: {x}, y: {y}, yaw_deg: {yaw}, controller: {{schedule: [{{t: 0, gripper: close}}, "
                      f"{{t: {PULL_START}, {wheels}, gripper: close}}]}}}}")
    _, record = run_script("profile: planar\nduration: 4\nnoise: false\nrobots:\n" + "\n".join(robots))
    assert sorted(record.final_edges) == [(0, 1), (1, 2), (2, 0)]
    for a, b in [(0, 1), (1, 2), (2, 0)]:
        assert np.abs(distance(record, a, b) - s).max() < 2e-3
    assert np.linalg.norm(record.poses[-1, 0, :2] - record.poses[0, 0, :2]) > 0.05  # it moved


# --- the prey ------------------------------------------------------------------------------
def _distance_to_prey(record, robot: int = 0) -> np.ndarray:
    """Distance between robot's centre and the prey's at every record row (m)."""
    return np.linalg.norm(record.poses[:, robot, :2] - record.prey[:, :2], axis=1)


def test_prey_can_be_gripped_but_not_moved_by_one():
    # One s-bot gripping the prey (target index N = 1) and backing away demands
    # K_v v_max = 5.04 N, saturating at 3.88 N (1.94 N per treel), far below the prey's
    # friction 0.6 * 2.31 * 9.81 = 13.6 N. The prey's stick-slip anchor spring yields by
    # 3.88 N / PREY_ANCHOR_STIFFNESS = 0.29 mm and holds it there (tests/test_prey.py).
    prey_x = R + 0.010 + params.PREY_RADIUS
    _, record = run_script(f"""
        profile: planar
        duration: 3
        noise: false
        prey: {{x: {prey_x}, y: 0}}
        robots:
          - {{x: 0, y: 0, controller: {{schedule: [{{t: 0, gripper: close}},
              {{t: {PULL_START}, left: -6.5, right: -6.5, gripper: close}}]}}}}
    """, record=("torques",))
    assert record.events[0] == (0.0, 0, "connect", 1)
    assert tuple(record.gripper[1, 0]) == (CONNECTED, 1)
    assert record.final_edges == [(0, 1)]
    elastic = params.DRIVE_FORCE_LIMIT / params.PREY_ANCHOR_STIFFNESS
    assert record.prey[-1, 0] - prey_x == pytest.approx(-elastic, rel=0.05)
    assert abs(record.prey[-1, 0] - record.prey[step(2.0), 0]) < 1e-5  # no creep
    assert np.abs(_distance_to_prey(record) - (R + params.PREY_RADIUS + 0.010)).max() < 2e-3
    left, right, _ = record.signals["torques"][-1, 0]
    assert (left, right) == pytest.approx((-params.DRIVE_FORCE_LIMIT / 2,) * 2, rel=0.02)


def _prey_team(count: int) -> str:
    """`count` s-bots at equal angles around the prey, facing it, grip it at t = 0; then each
    turret motor turns its chassis under the held turret to face +x (as Algorithm II's
    alignment does), and from 2 s on all drive +x at full speed."""
    d = params.PREY_RADIUS + R + 0.010
    robots = []
    for k in range(count):
        theta = 2 * math.pi * k / count
        facing = math.degrees(wrap(theta + math.pi))  # chassis yaw towards the prey's centre
        robots.append(
            f"  - {{x: {d * math.cos(theta):.6f}, y: {d * math.sin(theta):.6f}, yaw_deg: {facing:.4f}, "
            f"controller: {{schedule: [{{t: 0, gripper: close}}, {{t: 0.2, turret_deg: {facing:.4f}, gripper: close}}, "
            f"{{t: 2.0, left: 6.5, right: 6.5, turret_deg: {facing:.4f}, gripper: close}}]}}}}")
    return "profile: planar\nduration: 4\nnoise: false\nprey: {x: 0, y: 0}\nrobots:\n" + "\n".join(robots)


@pytest.mark.parametrize("count, speed", [
    # Sliding prey: friction saturates at F = 13.6 N, so n K_v (v_max - v) = F and
    # v = v_max - F / (n K_v): 6 -> 0.0825 m/s (the paper's 55% of v_max, by the choice
    # of K_v); 4 -> 0.0488 m/s. Three can give at most 3 * 3.88 = 11.6 N < 13.6 N: the
    # prey does not move (its anchor spring holds it, 0.86 mm from where it started).
    (6, V_MAX - params.PREY_FRICTION_FORCE / (6 * K_V)),
    (4, V_MAX - params.PREY_FRICTION_FORCE / (4 * K_V)),
    (3, 0.0),
])
def test_prey_transport_speed_by_team_size(count, speed):
    _, record = run_script(_prey_team(count))
    assert sorted(record.final_edges) == [(i, count) for i in range(count)]
    prey_speed = (record.prey[-1, 0] - record.prey[step(3.0), 0]) / 1.0  # steady, 1 s after the start
    assert prey_speed == pytest.approx(speed, rel=0.02, abs=1e-5)


# --- a free turret on a connected s-bot ------------------------------------------------
@pytest.mark.parametrize("free", [True, False])
def test_free_turret_lets_the_gripped_chassis_keep_its_heading(free):
    # sbot0 grips sbot1's ring and turns on the spot, swinging the ring round with it.
    # Free turret (Exp. 2): sbot1's turret turns with sbot0's (welded) while its chassis
    # keeps its heading: only the bearing's damping, 0.002 N m/(rad/s) * ~0.7 rad/s =
    # 1.4e-3 N m, reaches the chassis, whose yaw servo (K_v (L/2)^2 = 0.084 N m s) lets it
    # turn at 1.4e-3 / 0.084 = 0.017 rad/s: < 3 deg in 2.5 s.
    # Motorised turret: the motor holds the turret on the chassis, so the chassis turns too.
    _, record = run_script(pulling_pairs([90.0], duration=3.0, target_turret_free=free, puller_wheels=(-6.5, 6.5)))
    assert record.final_edges == [(0, 1)]
    swing = turned(record, 0, PULL_START, 3.0, column=3)
    assert swing > math.radians(60)
    assert turned(record, 1, PULL_START, 3.0, column=3) == pytest.approx(swing, abs=math.radians(2))
    chassis = turned(record, 1, PULL_START, 3.0)
    if free:
        assert abs(chassis) < math.radians(5)
    else:
        assert chassis == pytest.approx(swing, abs=math.radians(5))
        assert np.abs(turret_on_chassis(record, 1)).max() < math.radians(5)


def test_connection_graph_is_a_diagram_output_at_every_step():
    # world/connections mirrors every gripper's state: a chain sbot0 -> sbot1 -> sbot2.
    from sbot_drake.scenario import parse_scenario
    from sbot_drake.trial import TrialRunner

    runner = TrialRunner(parse_scenario("""
        noise: false
        duration: 1
        robots:
          - {x: 0, y: 0, controller: {schedule: [{t: 0, gripper: close}]}}
          - {x: 0.13, y: 0, controller: {schedule: [{t: 0, gripper: close}]}}
          - {x: 0.26, y: 0}
    """))
    seen = []
    runner.run(on_step=lambda r, k: seen.append(r.connection_edges()))
    assert seen[0] == []
    assert seen[-1] == [(0, 1), (1, 2)]
    connections = runner.simulation.connections
    targets = connections.GetOutputPort("targets").Eval(connections.GetMyContextFromRoot(runner.context))
    assert list(targets) == [1, 2, -1]


def test_no_two_sbots_grip_each_other():
    from sbot_drake.actuators.gripper import refuse_mutual_grips

    O, C, E = float(GripperStatus.OPEN), float(GripperStatus.CONNECTED), float(GripperStatus.CLOSED_EMPTY)
    # 0 and 1 face each other and both close in the same instant: the first in order holds
    before = np.array([[O, -1], [O, -1], [O, -1]])
    after = np.array([[C, 1], [C, 0], [O, -1]])
    assert refuse_mutual_grips(before, after, [0, 1]) == [1]
    np.testing.assert_array_equal(after, [[C, 1], [E, -1], [O, -1]])
    # 2 already holds 1: 1 cannot grip 2 back, but may grip the prey (index 3) or 0
    before = np.array([[O, -1], [O, -1], [C, 1]])
    after = np.array([[O, -1], [C, 2], [C, 1]])
    assert refuse_mutual_grips(before, after, [1]) == [1]
    for target in (3, 0):
        after = np.array([[O, -1], [C, target], [C, 1]])
        assert refuse_mutual_grips(before, after, [1]) == []
    # 1 releases 0 in this instant while 0 grips 1: 0 comes first and sees 1's hold as it
    # was before the instant (the batched engine's order), so it is refused this instant
    before = np.array([[O, -1], [C, 0], [O, -1]])
    after = np.array([[C, 1], [O, -1], [O, -1]])
    assert refuse_mutual_grips(before, after, [0, 1]) == [0]


def test_two_sbots_facing_each_other_and_closing_together_make_one_connection():
    text = f"""
profile: planar
duration: 0.5
noise: false
robots:
  - {{x: 0, y: 0, yaw_deg: 0, controller: {{schedule: [{{t: 0, gripper: close}}]}}}}
  - {{x: {GRIP_DISTANCE}, y: 0, yaw_deg: 180, controller: {{schedule: [{{t: 0, gripper: close}}]}}}}
"""
    from sbot_drake.scenario import parse_scenario

    record = TrialRunner(parse_scenario(text, "<facing pair>")).run()
    assert record.final_edges == [(0, 1)]
    assert (0.0, 1, "miss", -1) in record.events
