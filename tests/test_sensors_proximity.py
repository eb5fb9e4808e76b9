"""IR proximity: readings against the response curve, sensor layout, walls and prey."""
import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue

from sbot_drake.params import (
    PROXIMITY_COUNT,
    PROXIMITY_FRONT_LEFT,
    PROXIMITY_FRONT_RIGHT,
    PROXIMITY_RANGE,
    SBOT_RADIUS,
)
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.proximity import Proximity, proximity

SPACING = 2 * math.pi / PROXIMITY_COUNT


def curve(gap):
    """Hand-computed response for an obstacle `gap` metres from the sensor."""
    return (1 - gap / PROXIMITY_RANGE) ** 2


def at(angle, centre_distance):
    return centre_distance * np.array([math.cos(angle), math.sin(angle)])


@pytest.mark.parametrize("gap", [0.0, 0.03, 0.05, 0.1, 0.149])
def test_reading_follows_the_curve(gap):
    # Another s-bot straight ahead of the gripper, `gap` m between the two bodies' edges.
    scene = make_scene([[0, 0], at(0.0, 2 * SBOT_RADIUS + gap)])
    assert proximity(scene, 0)[0] == pytest.approx(curve(gap))


def test_only_the_sensors_whose_ray_meets_the_body_respond():
    # At 0.05 m gap the rays 24 deg off pass the body by: 0.166 sin(24 deg) = 0.068 > 0.058.
    scene = make_scene([[0, 0], at(0.0, 2 * SBOT_RADIUS + 0.05)])
    expected = np.zeros(PROXIMITY_COUNT)
    expected[0] = curve(0.05)
    np.testing.assert_allclose(proximity(scene, 0), expected, atol=1e-12)


def test_nothing_within_range_reads_zero():
    scene = make_scene([[0, 0], at(0.0, 2 * SBOT_RADIUS + PROXIMITY_RANGE + 0.01)])
    np.testing.assert_array_equal(proximity(scene, 0), np.zeros(PROXIMITY_COUNT))


def test_front_left_and_right_follow_the_turret():
    yaw = 1.0
    scene = make_scene(
        [[0, 0], at(yaw + SPACING, 2 * SBOT_RADIUS + 0.05), at(yaw - SPACING, 2 * SBOT_RADIUS + 0.08)],
        turret_yaw=yaw,
        chassis_yaw=-2.0,  # the chassis does not matter: the sensors sit on the turret
    )
    reading = proximity(scene, 0)
    assert PROXIMITY_FRONT_LEFT == 1 and PROXIMITY_FRONT_RIGHT == PROXIMITY_COUNT - 1
    assert reading[PROXIMITY_FRONT_LEFT] == pytest.approx(curve(0.05))
    assert reading[PROXIMITY_FRONT_RIGHT] == pytest.approx(curve(0.08))
    assert np.count_nonzero(reading) == 2


def test_wall_distance_along_each_ray():
    # A wall 0.1 m in front of the centre: sensor k at angle a meets it 0.1 / cos(a) from the
    # centre, i.e. 0.1 / cos(a) - SBOT_RADIUS from the sensor.
    scene = make_scene([[0, 0]], walls=np.array([[0.1, -1.0, 0.1, 1.0]]))
    angles = SPACING * np.arange(PROXIMITY_COUNT)
    with np.errstate(divide="ignore"):
        gap = 0.1 / np.cos(angles) - SBOT_RADIUS
    expected = np.where((gap >= 0) & (gap < PROXIMITY_RANGE), curve(np.clip(gap, 0, None)), 0.0)
    np.testing.assert_allclose(proximity(scene, 0), expected, atol=1e-12)
    assert expected[2] > 0 and expected[3] == 0  # 48 deg: 0.091 m in range; 72 deg: 0.266 m out


def test_prey_is_detected_and_contact_reads_one():
    # The prey (r = 0.1) touching the s-bot's back. Sensors 7 and 8 look 12 deg either side
    # of straight back; a ray at angle a off the line of centres (distance d) enters the prey
    # at d cos(a) - sqrt(r^2 - d^2 sin(a)^2) from the centre.
    d, r = SBOT_RADIUS + 0.1, 0.1
    scene = make_scene([[0, 0]], prey_xy=at(math.pi, d), prey_radius=r)
    off = abs(SPACING * 7 - math.pi)
    gap = d * math.cos(off) - math.sqrt(r**2 - (d * math.sin(off)) ** 2) - SBOT_RADIUS
    reading = proximity(scene, 0)
    assert reading[7] == pytest.approx(curve(gap)) and reading[8] == pytest.approx(curve(gap))
    assert reading[0] == 0.0
    touching = make_scene([[0, 0], at(0.0, 2 * SBOT_RADIUS - 0.002)])  # 2 mm interpenetration
    assert proximity(touching, 0)[0] == 1.0


def test_robot_does_not_sense_itself_and_sees_others():
    scene = make_scene([[0, 0], at(0.0, 2 * SBOT_RADIUS + 0.05)])
    assert proximity(scene, 1)[0] == 0.0  # robot 1 faces away (+x)
    facing = make_scene([[0, 0], at(0.0, 2 * SBOT_RADIUS + 0.05)], turret_yaw=[0.0, math.pi])
    assert proximity(facing, 1)[0] == pytest.approx(curve(0.05))


def test_proximity_system():
    system = Proximity(2)
    assert system.get_name() == "sbot2/proximity"
    context = system.CreateDefaultContext()
    scene = make_scene([[5, 5], [9, 9], [0, 0], at(-SPACING, 2 * SBOT_RADIUS + 0.05)])
    system.get_input_port().FixValue(context, AbstractValue.Make(scene))
    reading = system.GetOutputPort("proximity").Eval(context)
    assert reading.shape == (PROXIMITY_COUNT,)
    assert reading[PROXIMITY_FRONT_RIGHT] == pytest.approx(curve(0.05))
