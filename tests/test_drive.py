"""The treels drive (actuators/drive.py) and the turret motor, in the planar profile,
against the kinematics of a differential drive:
    v = r (w_l + w_r) / 2,  omega = r (w_r - w_l) / L,  wheel speeds clipped to +-6.5 rad/s.
"""
import math

import numpy as np
import pytest

from conftest import V_MAX, mean_speed, run_script, step, turned, turret_on_chassis
from sbot_drake import params

R = params.SBOT_RADIUS


def test_top_speed_on_a_straight_line():
    # v = r (6.5 + 6.5) / 2 = 0.0231 * 6.5 = 0.15 m/s, along the heading (30 deg here).
    _, record = run_script("""
        profile: planar
        duration: 3
        noise: false
        robots:
          - {x: 0, y: 0, yaw_deg: 30, controller: {schedule: [{t: 0, left: 6.5, right: 6.5}]}}
    """)
    assert mean_speed(record, 0, 1.0, 3.0) == pytest.approx(V_MAX, rel=0.01)
    dx, dy = record.poses[-1, 0, :2] - record.poses[step(1.0), 0, :2]
    assert math.degrees(math.atan2(dy, dx)) == pytest.approx(30.0, abs=0.1)
    assert abs(turned(record, 0, 0.0, 3.0)) < 1e-3


def test_wheel_commands_beyond_the_limit_are_clipped():
    # Commands of +-20 and -30 rad/s act as +-6.5: forward 0.15 m/s, backward 0.15 m/s,
    # and a spin at omega = 2 r 6.5 / L = 3 rad/s (not 2 r 20 / L = 9.2 rad/s).
    _, record = run_script("""
        profile: planar
        duration: 2
        noise: false
        robots:
          - {x: 0, y: 0, controller: {schedule: [{t: 0, left: 20, right: 20}]}}
          - {x: 0, y: 1, controller: {schedule: [{t: 0, left: -30, right: -30}]}}
          - {x: 0, y: -1, controller: {schedule: [{t: 0, left: -20, right: 20}]}}
    """)
    assert mean_speed(record, 0, 1.0, 2.0) == pytest.approx(V_MAX, rel=0.01)
    assert record.poses[-1, 1, 0] < 0
    assert mean_speed(record, 1, 1.0, 2.0) == pytest.approx(V_MAX, rel=0.01)
    assert turned(record, 2, 1.0, 2.0) / 1.0 == pytest.approx(2 * V_MAX / params.AXLE_TRACK, rel=0.01)


def test_turning_on_the_spot():
    # Opposite speeds: v = 0, omega = r (6.5 - (-6.5)) / L = 2 * 0.15 / 0.10 = 3 rad/s
    # counter-clockwise (right treel forward); the centre stays where it is.
    _, record = run_script("""
        profile: planar
        duration: 2
        noise: false
        robots:
          - {x: 0.3, y: -0.2, controller: {schedule: [{t: 0, left: -6.5, right: 6.5}]}}
    """)
    assert turned(record, 0, 0.5, 2.0) / 1.5 == pytest.approx(3.0, rel=0.01)
    assert np.abs(record.poses[:, 0, :2] - [0.3, -0.2]).max() < 1e-3


def test_arc_radius():
    # left 6.5, right 3.25: v = r (9.75) / 2 = 0.1125 m/s, omega = r (3.25 - 6.5) / L
    # = -0.75 rad/s (clockwise); the centre runs on a circle of radius v / |omega| = 0.15 m.
    _, record = run_script("""
        profile: planar
        duration: 3
        noise: false
        robots:
          - {x: 0, y: 0, controller: {schedule: [{t: 0, left: 6.5, right: 3.25}]}}
    """)
    v = params.WHEEL_RADIUS * 9.75 / 2
    assert turned(record, 0, 1.0, 3.0) / 2.0 == pytest.approx(-0.75, rel=0.01)
    # Circle centre: 0.15 m to the right of the start, i.e. (0, -0.15).
    radii = np.linalg.norm(record.poses[step(0.5):, 0, :2] - [0.0, -v / 0.75], axis=1)
    assert radii == pytest.approx(v / 0.75, abs=2e-3)


def test_stalls_against_a_wall_without_penetrating():
    # Corridor's far wall: centred on x = 4 m, 20 mm thick, inner face at x = 3.99 m.
    # Driving into it the servo demands K_v v_max = 33.6 * 0.15 = 5.04 N > DRIVE_FORCE_LIMIT
    # = 3.88 N, so it saturates: the robot stops, pressing with 3.88 N (1.94 N per treel).
    # Penetration: two point-contact springs of 2e4 N/m in series -> 3.88 / 1e4 = 0.39 mm.
    runner, record = run_script("""
        profile: planar
        duration: 3
        noise: false
        arena: corridor
        robots:
          - {x: 3.75, y: 0.5, controller: {schedule: [{t: 0, left: 6.5, right: 6.5}]}}
    """, record=("torques",))
    face = params.CORRIDOR_LENGTH - params.WALL_THICKNESS / 2
    gaps = face - record.poses[:, 0, 0] - R
    assert gaps.min() > -1e-3  # never deeper than 1 mm into the wall
    assert gaps[-1] == pytest.approx(-params.DRIVE_FORCE_LIMIT / (params.CONTACT_STIFFNESS / 2), abs=0.2e-3)
    assert mean_speed(record, 0, 2.0, 3.0) < 1e-3  # stopped
    left, right, _ = record.signals["torques"][-1, 0]
    assert left == pytest.approx(params.DRIVE_FORCE_LIMIT / 2, rel=0.02)
    assert right == pytest.approx(params.DRIVE_FORCE_LIMIT / 2, rel=0.02)
    assert abs(record.poses[-1, 0, 1] - 0.5) < 1e-3  # pushes straight, no sliding along the wall


# --- the turret motor -------------------------------------------------------------------
def test_turret_holds_the_commanded_angle():
    # The turret motor holds the commanded angle on the chassis (turret yaw - chassis yaw)
    # at rest (60 deg), while the chassis spins at 3 rad/s under it (60 deg), and after a
    # half-turn command while driving (-120 deg). The turret's inertia (~3e-4 kg m^2) needs
    # no torque at constant spin, so the motor (2 N m/rad) holds it to well under 1 deg.
    _, record = run_script("""
        profile: planar
        duration: 3
        noise: false
        robots:
          - {x: 0, y: 0, controller: {schedule: [
              {t: 0, turret_deg: 60},
              {t: 1, left: -6.5, right: 6.5, turret_deg: 60},
              {t: 2, left: 6.5, right: 6.5, turret_deg: -120}]}}
    """)
    angle = np.degrees(turret_on_chassis(record, 0))
    assert angle[step(0.3):step(1.0) + 1] == pytest.approx(60.0, abs=1.0)
    assert angle[step(1.2):step(2.0) + 1] == pytest.approx(60.0, abs=1.0)
    assert angle[step(2.3):] == pytest.approx(-120.0, abs=1.0)
    assert turned(record, 0, 1.0, 2.0) == pytest.approx(3.0, rel=0.03)  # it did spin
