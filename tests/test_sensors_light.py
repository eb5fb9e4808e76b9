"""Light sensors: cosine law, inverse square, saturation, front/back selection."""
import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue

from sbot_drake.params import LIGHT_COUNT, LIGHT_SATURATION, SBOT_RADIUS
from sbot_drake.scene import Light
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.light import LightSensors, front_back, front_back_indices, light

SPACING = 2 * math.pi / LIGHT_COUNT


def scene_with_light(xy, intensity=0.5, **robot):
    return make_scene([[0, 0]], lights=(Light(np.asarray(xy, dtype=float), intensity),), **robot)


def test_cosine_law_around_the_turret():
    # Light 2 m along the turret's heading: sensor k reads I max(0, cos(k 45 deg)) / 4.
    scene = scene_with_light([0, 2], turret_yaw=math.pi / 2, chassis_yaw=0.0)
    expected = 0.5 * np.maximum(0.0, np.cos(SPACING * np.arange(LIGHT_COUNT))) / 4
    np.testing.assert_allclose(light(scene, 0), expected, atol=1e-12)


def test_inverse_square_below_saturation():
    near = light(scene_with_light([1.5, 0]), 0)
    far = light(scene_with_light([3.0, 0]), 0)
    assert near[0] < LIGHT_SATURATION
    np.testing.assert_allclose(far, near / 4, atol=1e-12)


def test_saturation_and_distance_floor():
    assert light(scene_with_light([0.3, 0], intensity=1.0), 0)[0] == LIGHT_SATURATION
    # 1e-3 / 0.03^2 = 1.1 would saturate; floored at SBOT_RADIUS it is 1e-3 / 0.058^2 = 0.30.
    reading = light(scene_with_light([0.03, 0], intensity=1e-3), 0)[0]
    assert reading == pytest.approx(1e-3 / SBOT_RADIUS**2)


def test_lights_add_up():
    scene = make_scene([[0, 0]], lights=(Light(np.array([2.0, 0]), 0.4), Light(np.array([0, 2.0]), 0.8)))
    reading = light(scene, 0)
    assert reading[0] == pytest.approx(0.1, abs=1e-12)  # the light ahead; the other at 90 deg adds 0
    assert reading[1] == pytest.approx((0.4 + 0.8) * math.cos(SPACING) / 4)
    assert reading[2] == pytest.approx(0.2, abs=1e-12)


def test_no_light_reads_zero():
    np.testing.assert_array_equal(light(make_scene([[0, 0]]), 0), np.zeros(LIGHT_COUNT))


@pytest.mark.parametrize(
    "chassis, turret, indices",
    [
        (0.0, 0.0, (0, 4)),
        (0.0, math.pi / 2, (6, 2)),  # turret turned 90 deg left: sensor 6 faces the chassis front
        (1.0, 1.0 - math.radians(20), (0, 4)),  # 20 deg off: still nearest
        (1.0, 1.0 - math.radians(30), (1, 5)),  # 30 deg off: the next sensor is nearer
        (3.0, -3.0, (0, 4)),  # chassis - turret = 6 rad = -16 deg after wrapping
    ],
)
def test_front_back_indices(chassis, turret, indices):
    assert front_back_indices(chassis, turret) == indices


def test_front_back_reads_relative_to_the_chassis():
    # Light 2 m ahead of the chassis, turret turned 90 deg: front = sensor 6, back = sensor 2.
    scene = scene_with_light([2, 0], chassis_yaw=0.0, turret_yaw=math.pi / 2)
    np.testing.assert_allclose(front_back(scene, 0), [0.5 / 4, 0.0], atol=1e-12)


def test_light_sensors_system():
    system = LightSensors(1)
    assert system.get_name() == "sbot1/light"
    context = system.CreateDefaultContext()
    scene = make_scene([[5, 5], [0, 0]], lights=(Light(np.array([-2.0, 0]), 0.5),))
    system.get_input_port().FixValue(context, AbstractValue.Make(scene))
    np.testing.assert_allclose(system.GetOutputPort("light").Eval(context), light(scene, 1))
    np.testing.assert_allclose(system.GetOutputPort("front_back").Eval(context), [0.0, 0.5 / 4], atol=1e-12)
