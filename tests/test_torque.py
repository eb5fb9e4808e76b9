"""Motor torque readings (sensors/torque.py) against hand calculations."""
import numpy as np
import pytest
from pydrake.common.value import AbstractValue

from sbot_drake import params
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.torque import SATURATION, TorqueSensor


def _read(u, yaw, noise):
    sensor = TorqueSensor(0, servo_drive=True, num_actuators=4)
    context = sensor.CreateDefaultContext()
    scene = make_scene(np.zeros((1, 2)), chassis_yaw=yaw, noise_enabled=noise, noise_seed=3 if noise else None)
    sensor.GetInputPort("actuation").FixValue(context, np.asarray(u, dtype=float))
    sensor.GetInputPort("scene").FixValue(context, AbstractValue.Make(scene))
    return sensor.GetOutputPort("torques").Eval(context)


@pytest.mark.parametrize("yaw", [0.0, np.pi / 2, -2.0])
def test_treel_forces_from_the_planar_servos(yaw):
    # Actuation order: turret, x, y, yaw. A 1 N push along the heading plus a 0.02 N m turn:
    # F_l = 1/2 - 0.02/L = 0.3 N, F_r = 1/2 + 0.02/L = 0.7 N (L = 0.1 m); turret 0.1 N m.
    u = [0.1, np.cos(yaw), np.sin(yaw), 0.02]
    assert _read(u, yaw, noise=False) == pytest.approx([0.3, 0.7, 0.1], abs=1e-12)


def test_torque_noise_within_five_percent_of_saturation():
    u = [0.1, 1.0, 0.0, 0.02]
    clean, noisy = _read(u, 0.0, noise=False), _read(u, 0.0, noise=True)
    assert not np.allclose(clean, noisy)
    assert np.all(np.abs(noisy - clean) <= params.NOISE_FRACTION * SATURATION + 1e-12)


@pytest.mark.parametrize("turret, chassis, expected", [(0.5, 0.2, 0.3), (3.0, -3.0, 6.0 - 2 * np.pi), (-1.0, 0.0, -1.0)])
def test_turret_encoder_reads_turret_relative_to_chassis(turret, chassis, expected):
    sensor = TorqueSensor(0, servo_drive=True, num_actuators=4)
    context = sensor.CreateDefaultContext()
    scene = make_scene(np.zeros((1, 2)), turret_yaw=turret, chassis_yaw=chassis, noise_enabled=True, noise_seed=1)
    sensor.GetInputPort("scene").FixValue(context, AbstractValue.Make(scene))
    assert sensor.GetOutputPort("turret_angle").Eval(context)[0] == pytest.approx(expected, abs=1e-12)
