"""The traction sensor (sensors/traction.py) and the treel torque readings
(sensors/torque.py) in the planar profile, noise off; action equals reaction in a pulled
pair in the planar and 3d profiles.

Hand calculation for a pull (see conftest): the puller backs away at full speed, the
gripped robot's own servo resists, and both settle at v = v_max / 2, so the force through
the weld is K_v v_max / 2 = 33.6 * 0.075 = 2.52 N. The gripped robot's turret is pulled
towards the puller: its traction points there, in its chassis frame (x forward, y left).
"""
import math

import numpy as np
import pytest

from conftest import K_V, PAIR_SPACING, V_MAX, pulling_pairs, run_script, step, wrap
from sbot_drake import params
from sbot_drake.sensors.traction import encode_traction

PULL = K_V * V_MAX / 2  # 2.52 N
YAWS_DEG = (0.0, 90.0, 180.0, -45.0, 150.0)


_PULLS = {}


def _pulls(profile: str):
    """One trial with a pulling pair per gripped-robot yaw in YAWS_DEG, recorded up to 3 s
    (one per profile and module)."""
    if profile not in _PULLS:
        _, _PULLS[profile] = run_script(pulling_pairs(YAWS_DEG, profile=profile, duration=3.0),
                                        record=("traction", "traction4", "torques"))
    return _PULLS[profile]


@pytest.fixture(scope="module")
def pulls():
    return _pulls("planar")


def _in_world(record, row: int, robot: int) -> np.ndarray:
    """Robot's traction force (N) at record row `row`, rotated from its chassis frame into the world."""
    fx, fy = record.signals["traction"][row, robot, :2]
    yaw = record.poses[row, robot, 2]
    return np.array([fx * math.cos(yaw) - fy * math.sin(yaw), fx * math.sin(yaw) + fy * math.cos(yaw)])


@pytest.mark.parametrize("profile", ["planar", "3d"])
def test_action_equals_reaction_in_a_pulled_pair(profile):
    # The weld is the only link between puller and gripped robot: the turret of each is
    # pulled by the other, so in the world frame the two readings are equal and opposite
    # (within 5%) at every control step of the steady pull (2-3 s), whatever the gripped
    # robot's yaw. In 3d the gripped robot's wheel collision spheres used to stick out of
    # its body and the puller's turret pressed on them: 2.37 N against 3.79 N at yaw 90 deg.
    record = _pulls(profile)
    for pair, yaw in enumerate(YAWS_DEG):
        for row in range(step(2.0), step(3.0) + 1):
            puller, gripped = _in_world(record, row, 2 * pair), _in_world(record, row, 2 * pair + 1)
            assert np.linalg.norm(gripped) > 2.0, (profile, yaw)
            assert np.linalg.norm(puller + gripped) < 0.05 * np.linalg.norm(gripped), (
                f"{profile}, yaw {yaw}: puller {puller}, gripped {gripped} N at t = {row / 10:.1f} s")


@pytest.mark.parametrize("pair", range(len(YAWS_DEG)))
def test_pulled_robot_feels_the_pull_towards_the_puller(pulls, pair):
    # The puller sits on the world's -x side of the gripped robot: world direction pi,
    # i.e. pi - yaw in the gripped robot's chassis frame.
    yaw = math.radians(YAWS_DEG[pair])
    fx, fy, intensity, angle = pulls.signals["traction"][-1, 2 * pair + 1]
    assert intensity == pytest.approx(PULL, rel=0.01)
    assert abs(wrap(angle - (math.pi - yaw))) < math.radians(1)
    assert (fx, fy) == pytest.approx((PULL * math.cos(math.pi - yaw), PULL * math.sin(math.pi - yaw)), abs=0.03)


@pytest.mark.parametrize("pair", range(len(YAWS_DEG)))
def test_puller_feels_the_load_in_front(pulls, pair):
    # The puller's turret is held back by the gripped robot, straight ahead: angle 0.
    _, _, intensity, angle = pulls.signals["traction"][-1, 2 * pair]
    assert intensity == pytest.approx(PULL, rel=0.01)
    assert abs(angle) < math.radians(1)


def test_four_direction_encoding(pulls):
    # Gripped robot at yaw 90 deg: pull from its left, so only the 'left' unit responds,
    # with min(1, 2.52 / TRACTION_SATURATION) = 2.52 / 7.77 = 0.324 ([front, right, back, left]).
    # Puller: load in front -> [0.324, 0, 0, 0].
    level = PULL / params.TRACTION_SATURATION
    four = pulls.signals["traction4"][-1]
    assert four[3] == pytest.approx([0, 0, 0, level], abs=0.005)
    assert four[2] == pytest.approx([level, 0, 0, 0], abs=0.005)


def test_encoding_of_a_saturating_diagonal_force():
    # 10 N from 45 deg front-left: intensity beyond saturation (7.77 N) -> scale 1;
    # front and left get cos(45 deg) = 0.707, right and back 0.
    traction, four = encode_traction(np.array([10 / math.sqrt(2), 10 / math.sqrt(2)]))
    assert traction == pytest.approx([7.0711, 7.0711, 10.0, math.pi / 4], abs=1e-4)
    assert four == pytest.approx([math.sqrt(0.5), 0, 0, math.sqrt(0.5)])


def test_treel_forces_of_puller_and_pulled(pulls):
    # Puller: servo force -K_v v_max / 2 = -2.52 N along its heading, 1.26 N per treel
    # (backwards). Gripped robot at yaw 0 (pulled backwards along its heading): its servo
    # pushes forward with +2.52 N, +1.26 N per treel. At yaw 90 deg it is dragged sideways:
    # the resistance is lateral, not along the treels, so they read 0 (planar model).
    torques = pulls.signals["torques"][-1]
    assert torques[0, :2] == pytest.approx([-PULL / 2] * 2, rel=0.01)
    assert torques[1, :2] == pytest.approx([PULL / 2] * 2, rel=0.01)
    assert torques[3, :2] == pytest.approx([0, 0], abs=1e-3)
    assert np.abs(torques[:, 2]).max() < 0.01  # no turret torque: the pulls are on-axis


@pytest.mark.parametrize("profile", ["planar", "fast", "3d"])
def test_free_driving_robot_reads_no_traction(profile):
    # A robot driving at constant speed, spinning on the spot or standing: its turret is
    # not accelerated horizontally (its centre of mass is on the turning axis), so the
    # chassis exerts no horizontal force on it (its weight is vertical and not reported).
    _, record = run_script(f"""
        profile: {profile}
        duration: 2
        noise: false
        robots:
          - {{x: 0, y: 0, yaw_deg: 30, controller: {{schedule: [{{t: 0, left: 6.5, right: 6.5}}]}}}}
          - {{x: 0, y: {PAIR_SPACING}, controller: {{schedule: [{{t: 0, left: -6.5, right: 6.5}}]}}}}
          - {{x: 0, y: {-PAIR_SPACING}}}
    """, record=("traction",))
    # (The angle of a ~0 force is meaningless: check fx, fy and the intensity.)
    worst = np.abs(record.signals["traction"][step(0.5):, :, :3]).max(axis=(0, 2))
    assert worst.max() < 0.01, f"{profile}: traction of the driving, spinning, standing robot {worst} N"
