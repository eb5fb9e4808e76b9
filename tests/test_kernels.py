"""The compiled kernels on their own: sensor scaling and noise bounds, the gripper's
acceptance zone, swarm-bot sizes, the counter-based noise."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.kernels.gripper import NO_TARGET, connected, grasp_target, largest_swarmbot
from sbot_drake.kernels.noise import draw_counter_noise, fill_draws
from sbot_drake.kernels.sensors import light_front_back, sound, temperature, traction4

NOISE = params.NOISE_FRACTION


def test_traction4_directions_and_saturation():
    sat = params.TRACTION_SATURATION
    force = np.array([[sat / 2, 0.0], [0.0, -sat / 4], [-2 * sat, 0.0], [sat / 2 * math.cos(math.pi / 4), sat / 2 * math.sin(math.pi / 4)]])
    out = np.empty((4, 4))
    traction4(force, np.zeros((4, 2)), out)
    np.testing.assert_allclose(out[0], [0.5, 0, 0, 0], atol=1e-12)  # pulled from the front
    np.testing.assert_allclose(out[1], [0, 0.25, 0, 0], atol=1e-12)  # from the right
    np.testing.assert_allclose(out[2], [0, 0, 1, 0], atol=1e-12)  # from behind, saturated
    np.testing.assert_allclose(out[3], [0.5 * math.cos(math.pi / 4), 0, 0, 0.5 * math.cos(math.pi / 4)], atol=1e-12)
    assert np.all(out >= 0) and np.all(out <= 1)


def test_light_front_back_inverse_square_and_noise_bounds():
    # a bulb 2 m ahead of the chassis: the front sensor reads 1 / 2^2, the back one 0
    light_xy = np.array([[[2.5, 0.5]]])
    intensity = np.array([[1.0]])
    xy = np.array([[0.5, 0.5]])
    out = np.empty((1, 2))
    light_front_back(xy, np.zeros(1), np.array([0.3]), light_xy, intensity, 1, np.zeros((1, 8)), out)
    # the turret is turned 0.3 rad: the sensor nearest the chassis front points 0.3 - 2pi/8 * 0 ... index 0 at 0.3 rad
    assert out[0, 0] == pytest.approx(math.cos(0.3) / 4)
    assert out[0, 1] == 0.0
    for draw in (-1.0, 1.0):
        noisy = np.empty((1, 2))
        light_front_back(xy, np.zeros(1), np.array([0.3]), light_xy, intensity, 1, np.full((1, 8), draw), noisy)
        assert abs(noisy[0, 0] - out[0, 0]) == pytest.approx(NOISE)  # 5% of the saturation (1)
        assert 0 <= noisy[0, 1] <= NOISE


def test_sound_hears_only_others_in_the_same_scene():
    # scene 0: robots 0, 1; scene 1: robots 2, 3 at the same places; only robot 1 and 2 sound
    xy = np.array([[0.0, 0.0], [0.75, 0.0], [0.0, 0.0], [0.75, 0.0]])
    speaker = np.array([False, True, True, False])
    out = np.empty((4, 3))
    sound(xy, np.zeros(4), speaker, 2, np.zeros((4, 3)), out)
    loud = 1 - 0.75 / params.SOUND_RANGE
    mic_angles = np.array(params.SOUND_DIRECTIONS)
    np.testing.assert_allclose(out[0], loud * 0.5 * (1 + np.cos(0 - mic_angles)))  # hears robot 1 ahead
    np.testing.assert_allclose(out[1], 0)  # its own loudspeaker is not heard
    np.testing.assert_allclose(out[3], loud * 0.5 * (1 + np.cos(math.pi - mic_angles)))
    np.testing.assert_allclose(out[2], 0)


def test_temperature_zones_and_noise():
    zones = np.array([[[2.0, 4.0, 0.0, 1.0, 0.0], [np.inf, -np.inf, 0, 0, 0]]])
    xy = np.array([[1.0, 0.5], [2.5, 0.5]])
    clean, out = np.empty(2), np.empty(2)
    temperature(xy, np.repeat(zones, 1, axis=0), np.ones(1), 2, np.array([-1.0, 1.0]), clean, out)
    np.testing.assert_array_equal(clean, [1.0, 0.0])
    np.testing.assert_allclose(out, [1 - NOISE, NOISE])


def test_grasp_target_acceptance_zone():
    r = params.SBOT_RADIUS
    gap = 0.01
    xy = np.array([[0.0, 0.0], [2 * r + gap, 0.0], [0.0, 2 * r + gap]])
    yaw = np.zeros(3)
    assert grasp_target(xy, yaw, 0, 0, 3, params.GRIPPER_MAX_MISALIGNMENT) == 1
    assert grasp_target(xy, np.array([math.pi / 2, 0, 0]), 0, 0, 3, params.GRIPPER_MAX_MISALIGNMENT) == 2
    assert grasp_target(xy, np.array([math.pi, 0, 0]), 0, 0, 3, params.GRIPPER_MAX_MISALIGNMENT) == NO_TARGET
    far = np.array([[0.0, 0.0], [2 * r + params.GRIPPER_BARRIER_MAX + 0.005, 0.0]])
    assert grasp_target(far, np.zeros(2), 0, 0, 2, params.GRIPPER_MAX_MISALIGNMENT) == NO_TARGET


def test_swarmbot_size_and_connected():
    grips = np.array([1, NO_TARGET, NO_TARGET, 5, 3, NO_TARGET])  # scene 0: 0->1; scene 1: 3->5, 4->3
    assert largest_swarmbot(grips, 0, 3) == 2
    assert largest_swarmbot(grips, 3, 3) == 3
    assert largest_swarmbot(np.full(3, NO_TARGET), 0, 3) == 1
    assert connected(grips, 1, 0, 3) and connected(grips, 0, 0, 3) and not connected(grips, 2, 0, 3)


def test_counter_noise_depends_only_on_seed_step_robot_channel():
    a = draw_counter_noise(7, 3, 3, 34)
    assert a.min() >= -1 and a.max() < 1 and a.std() > 0.4
    np.testing.assert_array_equal(a, draw_counter_noise(7, 3, 3, 34))
    assert not np.array_equal(a, draw_counter_noise(7, 4, 3, 34))
    # the same trial in scene slot 2 of a batch draws the same numbers
    out = np.empty((9, 34))
    fill_draws(np.array([1, 2, 7], dtype=np.uint64), np.array([0, 0, 3], dtype=np.uint64), 3, np.zeros(3, dtype=np.int64), out)
    np.testing.assert_array_equal(out[6:9], a)
