"""Sensor noise: within 5% of saturation of the noiseless reading, reproducible per seed."""
import dataclasses
import math

import numpy as np
import pytest

from sbot_drake.params import CAMERA_RANGE, LIGHT_SATURATION, NOISE_FRACTION
from sbot_drake.scene import Colour, Light, TemperatureZone, draw_noise
from sbot_drake.sensors.scene_sensor import make_scene
from sbot_drake.sensors.camera import detect
from sbot_drake.sensors.light import front_back, light
from sbot_drake.sensors.proximity import proximity
from sbot_drake.sensors.sound import sound
from sbot_drake.sensors.temperature import temperature

# Mid-range readings everywhere, so that clipping does not hide the noise.
CLEAN = make_scene(
    [[0, 0], [0.2, 0.02], [0.15, 0.25], [-0.6, -0.3]],
    turret_yaw=[0.3, 2.0, -1.0, 0.5],
    chassis_yaw=[0.0, 2.0, -1.2, 0.4],
    led=[Colour.BLUE, Colour.RED, Colour.BLUE, Colour.RED],
    speaker=True,
    prey_xy=np.array([0.5, -0.4]),
    prey_radius=0.1,
    walls=np.array([[-1.0, -0.5, 1.0, -0.5]]),
    lights=(Light(np.array([3.0, 1.0]), 3.0),),
    zones=(TemperatureZone(-1.0, 0.1, -1.0, 1.0, 0),),
)


def noisy(seed=7, step=3):
    return dataclasses.replace(CLEAN, noise=draw_noise(seed, step, CLEAN.num_robots), noise_enabled=True)


@pytest.mark.parametrize(
    "sensor, saturation",
    [(proximity, 1.0), (light, LIGHT_SATURATION), (front_back, LIGHT_SATURATION), (sound, 1.0), (temperature, 1.0)],
)
def test_noise_is_bounded_and_present(sensor, saturation):
    scene = noisy()
    for i in range(CLEAN.num_robots):
        clean, noisy_reading = sensor(CLEAN, i), sensor(scene, i)
        assert np.all(np.abs(noisy_reading - clean) <= NOISE_FRACTION * saturation + 1e-12)
        assert np.all((noisy_reading >= 0) & (noisy_reading <= saturation))
    all_clean = np.concatenate([sensor(CLEAN, i) for i in range(CLEAN.num_robots)])
    all_noisy = np.concatenate([sensor(scene, i) for i in range(CLEAN.num_robots)])
    assert np.count_nonzero(all_noisy != all_clean) > 0


def test_noise_is_reproducible_per_seed_and_step():
    for sensor in (proximity, light, sound, temperature):
        np.testing.assert_array_equal(sensor(noisy(7, 3), 0), sensor(noisy(7, 3), 0))
    assert not np.array_equal(light(noisy(7, 3), 0), light(noisy(7, 4), 0))
    assert not np.array_equal(light(noisy(7, 3), 0), light(noisy(8, 3), 0))


def test_noise_off_means_noiseless():
    off = dataclasses.replace(CLEAN, noise=draw_noise(7, 3, CLEAN.num_robots), noise_enabled=False)
    np.testing.assert_array_equal(light(off, 0), light(CLEAN, 0))


def test_camera_noise_is_one_shift_per_robot():
    scene = noisy()
    for i in range(CLEAN.num_robots):
        clean, shaken = detect(CLEAN, i), detect(scene, i)
        assert [d.index for d in shaken] == [d.index for d in clean] and clean
        range_shift = NOISE_FRACTION * CAMERA_RANGE * scene.noise_for(i, "camera_range")[0]
        bearing_shift = NOISE_FRACTION * math.pi * scene.noise_for(i, "camera_bearing")[0]
        assert range_shift != 0 and bearing_shift != 0
        for c, s in zip(clean, shaken):
            assert s.range == pytest.approx(c.range + range_shift)
            turned = math.remainder(s.bearing - c.bearing - bearing_shift, 2 * math.pi)
            assert turned == pytest.approx(0.0, abs=1e-12)


def test_lazy_noise_seed_draws_the_same_noise():
    lazy = dataclasses.replace(CLEAN, step=3, noise_seed=7, noise_enabled=True)
    eager = dataclasses.replace(noisy(7, 3), step=3)
    for sensor in (proximity, light, sound, temperature):
        np.testing.assert_array_equal(sensor(lazy, 1), sensor(eager, 1))
