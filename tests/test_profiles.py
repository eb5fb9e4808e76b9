"""The fidelity profiles agree: planar (SAP, dt 0.01 s), fast (dt 0.1 s), fast-wheels (fast's
planar base on two wheels on a floor) and 3d (wheels on a floor, dt 0.01 s) give the same
drive kinematics and the same pull; the 3d s-bot stays upright, and wheels push a wall with
the drive's full force.
"""
import math

import numpy as np
import pytest
from pydrake.geometry import Role

from conftest import GRIP_DISTANCE, V_MAX, distance, mean_speed, pulling_pairs, run_script, scenario, step, turned, wrap
from sbot_drake import params
from sbot_drake.scenario import wall_push
from sbot_drake.trial import TrialRunner

PROFILES = ("planar", "fast", "fast-wheels", "3d")
TOLERANCE = {"planar": 0.01, "fast": 0.01, "fast-wheels": 0.01, "3d": 0.05}  # relative


def _drive_and_spin(profile: str) -> str:
    # sbot0 drives straight at full speed; sbot1, 1 m away, spins on the spot.
    return f"""
        profile: {profile}
        duration: 2
        noise: false
        robots:
          - {{x: 0, y: 0, yaw_deg: -60, controller: {{schedule: [{{t: 0, left: 6.5, right: 6.5}}]}}}}
          - {{x: 0, y: 1, controller: {{schedule: [{{t: 0, left: -6.5, right: 6.5}}]}}}}
    """


@pytest.mark.parametrize("profile", PROFILES)
def test_same_kinematics_in_every_profile(profile):
    # v = r 6.5 = 0.15 m/s; omega = 2 r 6.5 / L = 3 rad/s, the centre fixed.
    _, record = run_script(_drive_and_spin(profile))
    assert mean_speed(record, 0, 1.0, 2.0) == pytest.approx(V_MAX, rel=TOLERANCE[profile])
    assert turned(record, 1, 1.0, 2.0) / 1.0 == pytest.approx(3.0, rel=TOLERANCE[profile])
    assert np.abs(record.poses[:, 1, :2] - [0, 1]).max() < 2e-3


@pytest.fixture(scope="module", params=PROFILES)
def pull(request):
    """sbot0 grips sbot1 (yaw 0: dragged backwards along its own heading, so in 3d its
    wheel servos resist as the planar servos do) and backs away; one trial per profile."""
    _, record = run_script(pulling_pairs([0.0], profile=request.param, duration=3.5))
    assert record.final_edges == [(0, 1)]
    return request.param, record


def test_same_pull_in_every_profile(pull):
    # K_v (-v_max - v) + K_v (-v) = 0 -> both move at v_max / 2 = 0.075 m/s.
    profile, record = pull
    for robot in (0, 1):
        assert mean_speed(record, robot, 2.0, 3.5) == pytest.approx(V_MAX / 2, rel=TOLERANCE[profile])


def test_connection_is_rigid_in_every_profile(pull, request):
    # "Rigid when firm" (Sec. 3): under the 2.52 N pull the centres stay GRIP_DISTANCE
    # apart within 2 mm.
    profile, record = pull
    if profile in ("fast", "fast-wheels"):
        # Known limitation (docs/CHOICES.md): SAP's near-rigid weld gives with dt^2; at
        # dt = 0.1 s it stretches ~2 cm under this pull. Strict: fixing it must show here.
        request.applymarker(pytest.mark.xfail(strict=True, reason="SAP weld compliance at dt = 0.1 s"))
    stretch = distance(record, 0, 1) - GRIP_DISTANCE
    assert np.abs(stretch).max() < 2e-3, f"{profile}: the connection stretches {stretch.max() * 1000:.1f} mm"


def test_3d_robot_stays_upright():
    # Straight, spinning, arcing and stopping: the chassis' z axis stays within 3 deg of
    # vertical and its origin on the floor (within 2 mm), checked at every control step.
    tilts, heights = [], []

    def on_step(runner, k):
        plant = runner.plant
        context = plant.GetMyContextFromRoot(runner.context)
        for robot in runner.world.robots:
            X = plant.EvalBodyPoseInWorld(context, robot.chassis)
            tilts.append(math.degrees(math.acos(min(1.0, X.rotation().matrix()[2, 2]))))
            heights.append(X.translation()[2])

    run_script("""
        profile: 3d
        duration: 4
        noise: false
        robots:
          - {x: 0, y: 0, controller: {schedule: [{t: 0, left: 6.5, right: 6.5}, {t: 1, left: -6.5, right: 6.5},
              {t: 2, left: 6.5, right: 2}, {t: 3, left: 0, right: 0}]}}
    """, on_step=on_step)
    assert len(tilts) == step(4.0) + 1
    assert max(tilts) < 3.0
    assert np.abs(heights).max() < 2e-3


WHEELS = {"3d": ["wheel_left", "wheel_right", "wheel_left_front", "wheel_left_back", "wheel_right_front",
                  "wheel_right_back"], "fast-wheels": ["wheel_left", "wheel_right"]}


@pytest.mark.parametrize("profile", sorted(WHEELS))
def test_only_the_wheels_touch_the_floor_and_nothing_else(profile):
    # Read from SceneGraph's collision filters: the floor meets each s-bot's wheels (3d: six,
    # fast-wheels: its two axle wheels) and no other part of it, nor the prey (3d: but its
    # feet); the wheels meet nothing but the floor (other bodies meet an s-bot at its ring,
    # as in the planar model).
    runner = TrialRunner(scenario(f"""
        profile: {profile}
        duration: 1
        robots: [{{x: 0, y: 0}}, {{x: 0.5, y: 0}}]
        prey: {{x: 1.0, y: 0}}
    """))
    plant, world = runner.plant, runner.world
    inspector = world.scene_graph.model_inspector()
    (floor,) = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if inspector.GetName(g) == "ground"]
    geometries = lambda bodies: [g for b in bodies for g in plant.GetCollisionGeometriesForBody(b)]  # noqa: E731
    prey = [g for g in plant.GetCollisionGeometriesForBody(world.prey_body) if "foot" not in inspector.GetName(g)]
    assert prey and all(inspector.CollisionFiltered(floor, g) for g in prey)
    for robot in world.robots:
        assert sorted(body.name() for body in robot.floor_bodies) == sorted(WHEELS[profile])
        wheels = geometries(robot.floor_bodies)
        rest = geometries(plant.get_body(b) for b in plant.GetBodyIndices(robot.instance)
                          if plant.get_body(b) not in robot.floor_bodies)
        assert len(wheels) == len(WHEELS[profile]) and rest
        assert not any(inspector.CollisionFiltered(floor, g) for g in wheels)
        assert all(inspector.CollisionFiltered(floor, g) for g in rest)
        others = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g != floor and g not in wheels]
        assert all(inspector.CollisionFiltered(w, g) for w in wheels for g in others)


@pytest.mark.parametrize("profile", ["3d", "fast-wheels"])
@pytest.mark.parametrize("yaw_deg", [90, 45])
def test_wheels_push_a_wall_with_the_drives_full_force(profile, yaw_deg):
    # Driving at full speed into a wall 0.3 m ahead, the push is the drive's limit,
    # DRIVE_FORCE_LIMIT = 3.88 N, at any heading (the servo profiles: 3.89 N head-on along
    # a world axis, more on a diagonal). In 3d, pressed at ring height, the chassis tilts
    # onto its back end wheels, which drive too (a treel); with frictionless casters in
    # their place (until 2026-12-18) the weight went onto the back caster and the wheels
    # slipped at 2.71 N. fast-wheels cannot tilt: its two wheels carry W/2 each throughout.
    yaw = math.radians(yaw_deg)
    cx, cy, px, py = 0.3 * math.cos(yaw), 0.3 * math.sin(yaw), -math.sin(yaw), math.cos(yaw)
    _, record = run_script(f"""
        profile: {profile}
        duration: 3
        noise: false
        walls: [{{x0: {cx - px}, y0: {cy - py}, x1: {cx + px}, y1: {cy + py}}}]
        robots:
          - {{x: 0, y: 0, yaw_deg: {yaw_deg}, controller: {{schedule: [{{t: 0, left: 6.5, right: 6.5}}]}}}}
    """, record=("traction",))
    traction = np.asarray(record.signals["traction"])[record.times >= 2.0, 0]
    push = np.hypot(traction[:, 0], traction[:, 1])
    assert push.mean() == pytest.approx(params.DRIVE_FORCE_LIMIT, rel=0.02)
    assert np.ptp(push) < 0.05


def _heading_pressed_into_a_wall(profile: str, time_step: float | None = None) -> float:
    """The heading (deg; 90 faces the wall) after 6 s of an s-bot driving at full speed from
    the origin, heading 45 deg, into a wall along y = 0.3 m (it meets it at about 2 s); with
    `time_step` (s), the profile's plant at that step."""
    record = TrialRunner(wall_push(profile, 45, 6.0, time_step=time_step)).run()
    assert record.ok, record.failure
    return math.degrees(record.poses[-1, 0, 2])


def test_3d_end_wheels_resist_turning_while_pressed_into_a_wall(monkeypatch):
    # The planar profiles turn to face the wall within 4 s of meeting it (fast-wheels on its
    # two wheels more slowly); 3d tilts onto its back end wheels and must skid them sideways
    # to turn, so it hardly turns. With frictionless end wheels it turns as fast does: the
    # end wheels are what hold it (docs/EXPERIMENT2_NOTES.md, section 9).
    headings = {profile: _heading_pressed_into_a_wall(profile) for profile in ("fast", "fast-wheels", "3d")}
    assert headings["fast"] > 89 and 70 < headings["fast-wheels"] < 85 and headings["3d"] < 60
    monkeypatch.setattr(params, "END_WHEEL_FRICTION_3D", 0.0)
    assert _heading_pressed_into_a_wall("3d") > 89


def test_fast_wheels_turn_at_a_wall_is_mostly_friction_creep_of_its_step(monkeypatch):
    # fast-wheels' turn towards a wall it is pressed into shrinks with the plant's step
    # (76.3 deg after 6 s at its own 0.1 s, 60.2 at 3d's 0.01 s, 55.7 at 0.001 s): most of it
    # is SAP's regularised friction creeping, which grows with the step and with the wheel's
    # lightness, so a drive train's reflected inertia worth 0.1 kg at the rim shrinks it too
    # (61.7). fast's turn is its servos' sideways give, the same at any step
    # (docs/EXPERIMENT2_NOTES.md, section 9; experiments/wall_pivot.py --time-steps, --drive-inertia).
    assert _heading_pressed_into_a_wall("fast-wheels") > 70
    assert _heading_pressed_into_a_wall("fast-wheels", time_step=0.01) < 65
    assert _heading_pressed_into_a_wall("fast", time_step=0.01) > 89
    monkeypatch.setattr(params, "DRIVE_ROTOR_INERTIA", 0.1 * params.WHEEL_RADIUS**2)
    assert _heading_pressed_into_a_wall("fast-wheels") < 65


def test_3d_long_spin_keeps_a_steady_heading():
    # 30 s on the spot at +-6.5 rad/s. Drake's discrete plant lets a free body's quaternion
    # grow in norm (1.40 after 30 s, Drake issue #14800); the snapshot's yaw came from the
    # raw state and was off by up to 29 deg, its rate over 1 s wandering 2.1-3.9 rad/s.
    # Now: the snapshot's chassis yaw equals the plant's body pose at every control step,
    # the rate over every 1 s window is steady within 2%, and the state's quaternion stays
    # unit length (renormalised by the trial runner every control step).
    plant_yaw, norms = [], []

    def on_step(runner, k):
        plant = runner.plant
        context = plant.GetMyContextFromRoot(runner.context)
        chassis = runner.world.robots[0].chassis
        R = plant.EvalBodyPoseInWorld(context, chassis).rotation().matrix()
        plant_yaw.append(math.atan2(R[1, 0], R[0, 0]))
        start = chassis.floating_positions_start()
        norms.append(np.linalg.norm(plant.GetPositions(context)[start:start + 4]))

    _, record = run_script("""
        profile: 3d
        duration: 30
        noise: false
        robots:
          - {x: 0, y: 0, controller: {schedule: [{t: 0, left: 6.5, right: -6.5}]}}
    """, on_step=on_step)
    snapshot_yaw = record.poses[:, 0, 2]
    assert np.abs(wrap(snapshot_yaw - np.array(plant_yaw))).max() < 1e-9
    yaw = np.unwrap(snapshot_yaw)
    window = step(1.0)
    rates = (yaw[window:] - yaw[:-window])[step(1.0):] / 1.0  # after the first second's start-up
    assert np.ptp(rates) < 0.02 * abs(rates.mean()), f"yaw rate {rates.min():.3f}..{rates.max():.3f} rad/s"
    assert rates.mean() == pytest.approx(-3.0, rel=TOLERANCE["3d"])
    assert np.abs(np.array(norms) - 1).max() < 0.01


@pytest.mark.parametrize("profile", ["planar", "fast"])
def test_commands_act_in_the_control_period_they_are_issued(profile):
    # The controller's update runs before the plant's step at the same instant (an
    # unrestricted update), so full speed commanded from t = 0.3 s moves the robot during
    # [0.3, 0.4] in both profiles, and not before.
    _, record = run_script(f"""
        profile: {profile}
        duration: 0.5
        noise: false
        robots:
          - {{x: 0, y: 0, controller: {{schedule: [{{t: 0}}, {{t: 0.3, left: 6.5, right: 6.5}}]}}}}
    """)
    assert record.poses[step(0.3), 0, 0] == pytest.approx(0.0, abs=1e-9)
    assert record.poses[step(0.4), 0, 0] > 0.005
